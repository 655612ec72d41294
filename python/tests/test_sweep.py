"""Sweeps from Python: ``tractive.sweep`` and ``tractive.dask.sweep`` (a 2-worker
``LocalCluster``) give the rows ``tractive sweep`` writes — 1000 runs, the CLI with 1 and with 2
threads — value for value, and so does a Latin hypercube."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import tractive
import tractive.dask


def cli_sweep(cli, tmp: Path, name: str, texts: list[str], *extra: str) -> pd.DataFrame:
    out = tmp / name
    args = ["sweep", "--vehicle", "bmw-i3", "--cycle", "udds", "--out", str(out), *extra]
    for t in texts:
        args += ["--set", t]
    cli.run(*args)
    parts = sorted(out.glob("part-*.parquet"))
    assert parts
    return pa.concat_tables([pq.read_table(p) for p in parts]).replace_schema_metadata(None).to_pandas()


@pytest.fixture(scope="module")
def grid() -> dict[str, list[float]]:
    v = tractive.Vehicle.load("bmw-i3")
    m, n = v["body.curb_mass_kg"], v["driveline.gear_ratio"]
    return {
        "body.curb_mass_kg": list(m * np.linspace(0.8, 1.2, 40)),
        "driveline.gear_ratio": list(n * np.linspace(0.7, 1.3, 25)),
    }


@pytest.fixture(scope="module")
def cli_rows(cli, tmp_path_factory, grid) -> pd.DataFrame:
    tmp = tmp_path_factory.mktemp("cli-sweep")
    texts = tractive.axes(grid)
    # Without the range estimate (laps to the SOC floor: most of a run's time); the Latin
    # hypercube below keeps it.
    one = cli_sweep(cli, tmp, "t1", texts, "--threads", "1", "--no-range")
    two = cli_sweep(cli, tmp, "t2", texts, "--threads", "2", "--no-range")
    assert len(one) == 1000
    pd.testing.assert_frame_equal(one, two)
    return one


def test_the_cli_rows_are_the_grid(cli_rows, grid):
    assert list(cli_rows.columns[:3]) == ["run", "body.curb_mass_kg", "driveline.gear_ratio"]
    np.testing.assert_array_equal(cli_rows["run"].to_numpy(), np.arange(1000))
    # First key slowest: run i = 25·i_mass + i_ratio.
    np.testing.assert_array_equal(cli_rows["body.curb_mass_kg"].to_numpy()[::25], grid["body.curb_mass_kg"])
    np.testing.assert_array_equal(cli_rows["driveline.gear_ratio"].to_numpy()[:25], grid["driveline.gear_ratio"])
    assert cli_rows["battery_net_wh_per_km"].notna().sum() > 900
    assert cli_rows["range_km"].isna().all()


def test_local_sweep_equals_the_cli(cli_rows, grid):
    pd.testing.assert_frame_equal(tractive.sweep("bmw-i3", "udds", grid, threads=2, range=False), cli_rows)


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_dask_sweep_on_two_workers_equals_the_cli(client, cli_rows, grid):
    assert len(client.nthreads()) == 2
    df = tractive.dask.sweep(client, vehicle="bmw-i3", cycle="udds", grid=grid, range=False)
    pd.testing.assert_frame_equal(df, cli_rows)
    # More partitions than workers: the same rows.
    df7 = tractive.dask.sweep(client, vehicle="bmw-i3", cycle="udds", grid=grid, partitions=7, range=False)
    pd.testing.assert_frame_equal(df7, cli_rows)


def test_dask_latin_hypercube_equals_the_cli(client, cli, tmp_path):
    n = tractive.Vehicle.load("bmw-i3")["driveline.gear_ratio"]
    grid = {"body.curb_mass_kg": (1100.0, 1400.0), "driveline.gear_ratio": (0.8 * n, 1.2 * n)}
    texts = tractive.axes(grid, lhs=32)
    expected = cli_sweep(cli, tmp_path, "lhs", texts, "--lhs", "32", "--seed", "7")
    df = tractive.dask.sweep(client, vehicle="bmw-i3", cycle="udds", grid=grid, lhs=32, seed=7)
    pd.testing.assert_frame_equal(df, expected)
    assert len(df) == 32
    assert df["range_km"].notna().sum() > 16


def test_sweep_errors():
    with pytest.raises(tractive.SweepError) as e:
        tractive.sweep("bmw-i3", "udds", {"body.no_such_key": [1.0, 2.0]})
    assert e.value.key == "body.no_such_key"
    with pytest.raises(tractive.SweepError):
        tractive.sweep("bmw-i3", "udds", {})
