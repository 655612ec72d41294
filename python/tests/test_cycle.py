"""``tractive.cycles()``, ``Cycle.load`` and ``Cycle.from_arrays``: names as ``tractive cycles``
lists them, distances in closed form, bad traces refused with the CLI's words."""

from __future__ import annotations

import numpy as np
import pytest

import tractive


def test_cycles_are_the_clis(cli):
    table = cli.run("cycles").stdout
    names = [c["name"] for c in tractive.cycles()]
    assert {"nedc", "udds", "hwfet", "wltc3b", "euv-route"} <= set(names)
    for n in names:
        assert n in table
    udds = next(c for c in tractive.cycles() if c["name"] == "udds")
    assert udds["duration_s"] == 1369.0  # 40 CFR 86 App. I: 1369 s
    assert udds["distance_km"] == pytest.approx(11.99, abs=0.01)  # 7.45 mi


def test_from_arrays_closed_form():
    t = np.arange(0.0, 61.0)
    v = np.minimum(t, 20.0)  # 1 m/s² to 20 m/s, then steady
    c = tractive.Cycle.from_arrays(t, v, name="ramp")
    assert len(c) == 61 and c.name == "ramp" and c.duration_s == 60.0
    assert c.distance_m == pytest.approx(0.5 * 20 * 20 + 20 * 40, rel=1e-12)
    np.testing.assert_array_equal(c.grade_rad, np.zeros(61))
    g = tractive.Cycle.from_arrays(list(t), list(v), grade=np.full(61, 0.05))
    np.testing.assert_array_equal(g.grade_rad, np.full(61, 0.05))


def test_bad_traces_are_refused():
    with pytest.raises(tractive.CycleFileError, match="increasing"):
        tractive.Cycle.from_arrays([0.0, 2.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(tractive.CycleFileError):
        tractive.Cycle.from_arrays([0.0, 1.0], [0.0, -1.0])
    with pytest.raises(tractive.CycleFileError) as e:
        tractive.Cycle.load("no-such-cycle")
    assert "udds" in str(e.value)


def test_a_bad_csv_names_file_and_line(cli, tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("time_s,speed_kmh\n0,0\n1,10\n1,20\n")
    with pytest.raises(tractive.CycleFileError) as e:
        tractive.Cycle.load(p)
    assert e.value.file == str(p) and e.value.line == 4
    err = cli.run("run", "--cycle", str(p), check=False)
    assert err.returncode == 2 and str(e.value) in err.stderr
