"""``tractive.run``: the summary equals the CLI's ``summary.json``, the time series has every
column (and value) of ``timeseries.csv``, overrides equal an edited file, and the ledger's road
work equals its closed form at constant speed."""

from __future__ import annotations

import csv
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import tractive


def read_csv(path: Path) -> tuple[list[str], dict[str, np.ndarray]]:
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    cols = {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(header)}
    return header, cols


@pytest.mark.parametrize("vehicle,cycle", [("muev", "udds"), ("bmw-i3", "nedc"), ("golf-cart", "euv-route")])
def test_summary_equals_the_clis_summary_json(cli, tmp_path, vehicle, cycle):
    expected = cli.summary(tmp_path, "--vehicle", vehicle, "--cycle", cycle)
    got = tractive.run(vehicle, cycle).summary
    assert got == expected


def test_timeseries_has_every_column_and_value_of_timeseries_csv(cli, tmp_path):
    out = cli.run_out(tmp_path, "--vehicle", "muev", "--cycle", "udds")
    header, cols = read_csv(out / "timeseries.csv")
    r = tractive.run("muev", "udds")
    df = r.timeseries()
    assert list(df.columns) == header
    assert len(df) == len(cols["time_s"]) == 1370
    for h in header:
        np.testing.assert_array_equal(df[h].to_numpy(), cols[h], err_msg=h)
    pl = r.to_polars()
    assert pl.columns == header and pl.height == len(df)
    np.testing.assert_array_equal(pl["soc"].to_numpy(), cols["soc"])
    tab = r.to_arrow()
    assert tab.column_names == header
    assert tab.schema.field("speed_mps").metadata == {b"unit": b"m/s"}
    np.testing.assert_array_equal(tab.column("battery_current_a").to_numpy(), cols["battery_current_a"])


def short_cycle_csv(tmp_path: Path) -> Path:
    """UDDS's first 120 s as a CSV file (km/h), written here."""
    c = tractive.Cycle.load("udds")
    p = tmp_path / "udds120.csv"
    with open(p, "w") as f:
        f.write("time_s,speed_kmh\n")
        for t, v in zip(c.time_s[:121], c.speed_mps[:121]):
            f.write(f"{float(t)!r},{float(v) * 3.6!r}\n")
    return p


def test_dynamic_summary_and_timeseries_equal_the_clis(cli, tmp_path):
    cyc = short_cycle_csv(tmp_path)
    out = cli.run_out(tmp_path, "--mode", "dynamic", "--vehicle", "muev", "--cycle", str(cyc))
    expected = json.loads((out / "summary.json").read_text())
    r = tractive.run("muev", str(cyc), mode="dynamic")
    assert r.summary == expected
    header, cols = read_csv(out / "timeseries.csv")
    df = r.timeseries()
    assert list(df.columns) == header
    for h in header:
        np.testing.assert_array_equal(df[h].to_numpy(), cols[h], err_msg=h)


def test_overrides_equal_an_edited_vehicle_file(cli, tmp_path):
    text = cli.run("vehicles", "show", "bmw-i3").stdout
    edited = re.sub(r"(?m)^curb_mass_kg = [0-9.]+", "curb_mass_kg = 1400.0", text, count=1)
    edited = re.sub(r"(?m)^gear_ratio = [0-9.]+", "gear_ratio = 8.5", edited, count=1)
    assert edited != text
    path = tmp_path / "i3-edited.toml"
    path.write_text(edited)
    expected = cli.summary(tmp_path, "--vehicle", str(path), "--cycle", "wltc3b")
    got = tractive.run("bmw-i3", "wltc3b", **{"body.curb_mass_kg": 1400, "driveline__gear_ratio": 8.5}).summary
    assert got == expected
    assert got != tractive.run("bmw-i3", "wltc3b").summary
    # The same through a Vehicle and through a dict.
    v = tractive.Vehicle.load("bmw-i3", **{"body.curb_mass_kg": 1400.0})
    v["driveline.gear_ratio"] = 8.5
    assert tractive.run(v, "wltc3b").summary == expected
    assert tractive.run(v.to_dict(), "wltc3b").summary == expected


def test_soc0_and_no_range_as_the_cli(cli, tmp_path):
    expected = cli.summary(tmp_path, "--vehicle", "muev", "--cycle", "udds", "--soc0", "0.7", "--no-range")
    assert tractive.run("muev", "udds", soc0=0.7, range=False).summary == expected


def test_constant_speed_road_work_is_the_closed_form():
    """bmw-i3 at 20 m/s for 100 s on a level road: rolling work m·g·(a + b·v)·v·T and aero work
    ½·ρ·C_d·A·v³·T (ρ = 1.225 kg/m³, g = 9.80665 m/s²: the file has no [environment])."""
    v0, T = 20.0, 100.0
    t = np.linspace(0.0, T, 101)
    cyc = tractive.Cycle.from_arrays(t, np.full_like(t, v0), name="steady")
    assert cyc.distance_m == pytest.approx(v0 * T, rel=1e-12)
    veh = tractive.Vehicle.load("bmw-i3")
    assert "environment.air_density_kg_m3" not in veh or veh["environment.air_density_kg_m3"] is None
    m = veh["body.curb_mass_kg"] + veh["body.payload_mass_kg"]
    a, b = veh["road_load.rolling.a"], veh["road_load.rolling.b_s_per_m"]
    cd, area = veh["road_load.drag_coefficient"], veh["road_load.frontal_area_m2"]
    r = tractive.run(veh, cyc, range=False)
    led = r.ledger
    rolling = m * 9.80665 * (a + b * v0) * v0 * T
    aero = 0.5 * 1.225 * cd * area * v0**3 * T
    assert led["rolling_j"] == pytest.approx(rolling, rel=1e-9)
    assert led["aero_j"] == pytest.approx(aero, rel=1e-9)
    assert led["wheel_positive_j"] == pytest.approx(rolling + aero, rel=1e-9)
    assert r.summary["losses_kwh"]["rolling_resistance"] == pytest.approx(rolling / 3.6e6, rel=1e-12)


def test_the_ledger_closes_and_matches_the_summary():
    r = tractive.run("muev", "udds")
    led, s = r.ledger, r.summary
    accounted = (
        led["battery_loss_j"]
        + led["auxiliary_j"]
        + led["converter_loss_j"]
        + led["motor_loss_j"]
        + led["driveline_loss_j"]
        + led["friction_brake_j"]
        + led["rolling_j"]
        + led["aero_j"]
        + led["grade_j"]
        + s["kinetic_delta_kwh"] * 3.6e6
    )
    assert abs(led["battery_internal_j"] - accounted) <= 1e-9 * led["battery_internal_discharge_j"]
    assert led["battery_discharge_j"] / 3.6e6 == pytest.approx(s["battery_discharge_kwh"], rel=1e-12)
    assert led["motor_loss_j"] / 3.6e6 == pytest.approx(s["losses_kwh"]["motor"], rel=1e-12)


def test_report_writes_the_html_report(tmp_path):
    r = tractive.run("muev", "udds")
    path = r.report(tmp_path / "muev.html")
    html = Path(path).read_text()
    assert html.lstrip().lower().startswith("<!doctype html")
    assert "MUEV" in html or "muev" in html
    assert f"{r.summary['battery_net_wh_per_km']:.1f}" in html


def test_run_options_are_checked():
    with pytest.raises(tractive.ParameterError, match="mode"):
        tractive.run("muev", "udds", mode="backwards")
    with pytest.raises(tractive.ParameterError, match="dynamic"):
        tractive.run("muev", "udds", dt=0.1)
    with pytest.raises(tractive.ParameterError, match="rtol"):
        tractive.run("muev", "udds", mode="dynamic", rtol=1e-6)
    with pytest.raises(tractive.ParameterError) as e:
        tractive.run("muev", "udds", soc0=1.5)
    assert e.value.key == "soc0"
    assert isinstance(e.value, tractive.TractiveError)


def test_native_time_is_part_of_the_call():
    r = tractive.run("muev", "udds", range=False)
    assert 0.0 < r.native_s < 10.0
    assert math.isfinite(r.summary["battery_net_wh_per_km"])
