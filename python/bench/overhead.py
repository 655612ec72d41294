"""The Python layer's cost (issue 13, item 5): ``tractive.run`` against the native run it wraps,
and a sweep from Python against ``tractive sweep``.

    python python/bench/overhead.py --tractive target/release/tractive [--runs 10000]

1. ``tractive.run("muev", "udds")`` (range estimate on, as the CLI) and with ``range=False``:
   the wall time of the call plus reading ``.summary``, against ``native_s`` — the time the
   native code spent in the same call (loading the preset, simulating, checking; measured inside
   the module with ``Instant``). Overhead = wall / native − 1; goal < 10 %. Median of N calls.
2. A sweep of ``--runs`` quasi-static UDDS runs of ``bmw-i3`` (a 100 × runs/100 grid of curb mass
   and gear ratio): ``tractive.sweep`` (into a DataFrame) against ``tractive sweep --out``
   (process start and Parquet files included, as a user sees it); goal ≥ 80 % of the CLI's
   runs per second.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import tempfile
import time

import numpy as np

import tractive


def run_overhead(n: int, vehicle: str = "muev", **kw) -> tuple[float, float]:
    """(median wall s, median native s) of ``n`` calls."""
    walls, natives = [], []
    tractive.run(vehicle, "udds", **kw).summary  # warm
    for _ in range(n):
        t0 = time.perf_counter()
        r = tractive.run(vehicle, "udds", **kw)
        r.summary
        walls.append(time.perf_counter() - t0)
        natives.append(r.native_s)
    return statistics.median(walls), statistics.median(natives)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tractive", required=True, help="the tractive binary (release)")
    ap.add_argument("--runs", type=int, default=10_000)
    ap.add_argument("--calls", type=int, default=200)
    a = ap.parse_args()
    print(f"load average before: {os.getloadavg()}")
    cases = [
        ("muev", "range estimate on (the CLI default)", {}),
        ("muev", "range=False", {"range": False}),
        ("bmw-i3", "range=False", {"range": False}),
    ]
    for vehicle, label, kw in cases:
        wall, native = run_overhead(a.calls, vehicle, **kw)
        print(
            f"tractive.run {vehicle} udds, {label}: wall {wall * 1e6:.0f} us, native {native * 1e6:.0f} us, "
            f"overhead {100 * (wall / native - 1):.1f} %"
        )
    v = tractive.Vehicle.load("bmw-i3")
    k = a.runs // 100
    grid = {
        "body.curb_mass_kg": list(v["body.curb_mass_kg"] * np.linspace(0.8, 1.2, 100)),
        "driveline.gear_ratio": list(v["driveline.gear_ratio"] * np.linspace(0.8, 1.2, k)),
    }
    texts = tractive.axes(grid)
    with tempfile.TemporaryDirectory() as tmp:
        args = [a.tractive, "sweep", "--vehicle", "bmw-i3", "--cycle", "udds", "--out", os.path.join(tmp, "cli")]
        for t in texts:
            args += ["--set", t]
        t0 = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        cli_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    df = tractive.sweep("bmw-i3", "udds", grid)
    py_s = time.perf_counter() - t0
    assert len(df) == 100 * k
    cli_rate, py_rate = 100 * k / cli_s, 100 * k / py_s
    print(
        f"sweep of {100 * k} runs: CLI {cli_s:.2f} s ({cli_rate * 60:.0f} runs/min), "
        f"Python {py_s:.2f} s ({py_rate * 60:.0f} runs/min): {100 * py_rate / cli_rate:.0f} % of the CLI"
    )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
