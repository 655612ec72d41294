"""``tractive.Vehicle``: every key by item access (values as the preset's own TOML text has
them), overrides validated as the file is, and errors with the CLI's file, line and key."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

import tractive


def preset_text(cli, name: str) -> str:
    return cli.run("vehicles", "show", name).stdout


def flatten(tree, prefix=""):
    """The dotted keys and values of a parsed TOML tree (arrays of tables by index)."""
    for k, v in tree.items():
        p = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from flatten(v, p)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                yield from flatten(x, f"{p}[{i}]")
        else:
            yield p, v


@pytest.mark.parametrize("name", ["muev", "bmw-i3", "golf-cart", "parcar", "elba"])
def test_every_key_of_the_preset_file_reads_back(cli, name):
    file_keys = dict(flatten(tomllib.loads(preset_text(cli, name))))
    v = tractive.Vehicle.load(name)
    keys = v.keys()
    assert len(keys) == len(v) >= len(file_keys) > 10
    for k, want in file_keys.items():
        assert k in v, k
        assert v[k] == want, k
    for k in keys:
        v[k]  # every listed key reads
    assert v.name == file_keys["name"]


def test_array_entries_and_tables():
    v = tractive.Vehicle.load("muev")
    arrays = [k for k in v.keys() if isinstance(v[k], list) and v[k] and isinstance(v[k][0], float)]
    assert arrays, "muev has numeric arrays"
    k = arrays[0]
    assert v[f"{k}[0]"] == v[k][0]
    assert isinstance(v["body"], dict) and v["body"]["curb_mass_kg"] == v["body.curb_mass_kg"]
    with pytest.raises(KeyError):
        v["body.no_such_key"]


def test_setting_a_key_revalidates_and_a_bad_value_changes_nothing():
    v = tractive.Vehicle.load("muev")
    before = v["body.curb_mass_kg"]
    v["body.curb_mass_kg"] = before + 10
    assert v["body.curb_mass_kg"] == before + 10
    assert v.overrides == {"body.curb_mass_kg": before + 10}
    with pytest.raises(tractive.VehicleFileError) as e:
        v["body.wheel_radius_m"] = -0.2
    assert e.value.key == "body.wheel_radius_m"
    assert "override `body.wheel_radius_m`" in str(e.value)
    assert v["body.wheel_radius_m"] > 0
    assert v["body.curb_mass_kg"] == before + 10
    with pytest.raises(tractive.VehicleFileError, match="unknown"):
        tractive.Vehicle.load("muev", **{"body.mass_kgg": 3.0})
    w = v.with_overrides(driveline__gear_ratio=7.0)
    assert w["driveline.gear_ratio"] == 7.0 and v["driveline.gear_ratio"] != 7.0


def bad_file(cli, tmp_path: Path, pattern: str, replacement: str) -> tuple[Path, int]:
    text = preset_text(cli, "muev")
    lines = text.splitlines()
    line = next(i for i, l in enumerate(lines) if re.match(pattern, l)) + 1
    lines[line - 1] = replacement
    p = tmp_path / "bad.toml"
    p.write_text("\n".join(lines) + "\n")
    return p, line


def cli_error(cli, vehicle: Path) -> str:
    p = cli.run("run", "--vehicle", str(vehicle), "--cycle", "udds", check=False)
    assert p.returncode == 2, p.stderr
    return p.stderr.strip()


def test_a_value_out_of_range_names_file_line_and_key_as_the_cli(cli, tmp_path):
    path, line = bad_file(cli, tmp_path, r"^wheel_radius_m\s*=", "wheel_radius_m = -0.2")
    with pytest.raises(tractive.VehicleFileError) as e:
        tractive.Vehicle.load(str(path))
    msg = str(e.value)
    assert msg in cli_error(cli, path)
    assert (e.value.file, e.value.line, e.value.key) == (str(path), line, "body.wheel_radius_m")
    assert f"{path}:{line}" in msg
    with pytest.raises(tractive.VehicleFileError) as e2:
        tractive.run(str(path), "udds")
    assert str(e2.value) == msg


def test_a_syntax_error_and_an_unknown_key_name_their_line(cli, tmp_path):
    path, line = bad_file(cli, tmp_path, r"^wheel_radius_m\s*=", "wheel_radius_m 0.2")
    with pytest.raises(tractive.VehicleFileError) as e:
        tractive.Vehicle.load(path)
    assert e.value.line == line and str(e.value) in cli_error(cli, path)
    path, line = bad_file(cli, tmp_path, r"^wheel_radius_m\s*=", "wheel_radius_mm = 0.2")
    with pytest.raises(tractive.VehicleFileError) as e:
        tractive.Vehicle.load(path)
    assert e.value.line == line and str(e.value) in cli_error(cli, path)


def test_an_unknown_preset_lists_the_presets():
    with pytest.raises(tractive.VehicleFileError) as e:
        tractive.Vehicle.load("tesla")
    for name, _ in tractive.vehicles():
        assert name in str(e.value)
    with pytest.raises(TypeError):
        tractive.Vehicle.load(42)


def test_a_dict_vehicle_loads_and_its_errors_name_the_key():
    d = tractive.Vehicle.load("golf-cart").to_dict()
    assert tractive.Vehicle.load(d).to_dict() == d
    d["body"]["curb_mass_kg"] = -5.0
    with pytest.raises(tractive.VehicleFileError) as e:
        tractive.Vehicle.load(d)
    assert e.value.key == "body.curb_mass_kg" and e.value.file == "vehicle dict"
