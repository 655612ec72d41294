"""``tractive.dask.sweep`` on a ``LocalCluster`` of 1 and of 2 single-threaded worker processes
(docs/scaling.md), against the local ``tractive.sweep`` with 1 and 2 threads.

    python python/bench/dask_scaling.py [--runs 4000]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import pandas as pd
from distributed import Client, LocalCluster

import tractive
import tractive.dask


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=4000)
    a = ap.parse_args()
    v = tractive.Vehicle.load("bmw-i3")
    k = a.runs // 100
    grid = {
        "body.curb_mass_kg": list(v["body.curb_mass_kg"] * np.linspace(0.8, 1.2, 100)),
        "driveline.gear_ratio": list(v["driveline.gear_ratio"] * np.linspace(0.8, 1.2, k)),
    }
    print(f"load average before: {os.getloadavg()}")
    ref = None
    for threads in (1, 2):
        t0 = time.perf_counter()
        df = tractive.sweep("bmw-i3", "udds", grid, threads=threads)
        s = time.perf_counter() - t0
        print(f"local tractive.sweep, {threads} thread(s): {s:.2f} s, {len(df) / s * 60:.0f} runs/min")
        ref = df
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None) as c:
            with Client(c) as client:
                tractive.dask.sweep(client, "bmw-i3", "udds", {"body.curb_mass_kg": [1200.0, 1300.0]})  # warm
                t0 = time.perf_counter()
                df = tractive.dask.sweep(client, "bmw-i3", "udds", grid, partitions=4 * workers)
                s = time.perf_counter() - t0
        pd.testing.assert_frame_equal(df, ref)
        print(f"dask, {workers} worker(s) x 1 thread: {s:.2f} s, {len(df) / s * 60:.0f} runs/min (rows equal)")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
