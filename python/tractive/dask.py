"""The same sweep as :func:`tractive.sweep` over a ``dask.distributed`` cluster.

The runs are the local sweep's run list (the grid's full factorial, or the Latin hypercube of
``lhs`` runs from ``seed``), split into ``partitions`` shards as ``tractive sweep --shard K/N``
splits them (run ``i`` goes to shard ``i mod N``); each task runs one shard in the library on a
worker and returns its rows as an Arrow table; the rows, put back in run order, are the local
sweep's, value for value (python/tests/test_dask.py holds them equal to ``tractive sweep``).

>>> from dask.distributed import Client, LocalCluster             # doctest: +SKIP
>>> client = Client(LocalCluster(n_workers=2, threads_per_worker=1))
>>> df = tractive.dask.sweep(client, vehicle="muev", cycle="udds",
...                          grid={"driveline.gear_ratio": [4, 5, 6], "battery.parallel": [1, 2]})
"""

from __future__ import annotations

import builtins
import os
import tempfile
from typing import TYPE_CHECKING, Any, Mapping

from . import _read_folder, _tractive, axes

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    import pyarrow
    from distributed import Client

__all__ = ["sweep", "run_shard"]


def run_shard(
    vehicle: str,
    cycle: str,
    axis_texts: list[str],
    lhs: int | None,
    seed: int,
    mode: str,
    shard: tuple[int, int],
    range: bool,
    threads: int,
) -> "pyarrow.Table | None":
    """One shard ``(K, N)`` of the sweep, run here (on a worker): its rows as an Arrow table,
    ``None`` when the shard has no runs."""
    with tempfile.TemporaryDirectory(prefix="tractive-shard-") as tmp:
        folder = os.path.join(tmp, "sweep")
        _tractive.sweep(vehicle, cycle, axis_texts, folder, lhs, seed, mode, threads, shard, 0, range)
        return _read_folder(folder)


def sweep(
    client: "Client",
    vehicle: str,
    cycle: str,
    grid: Mapping[str, Any],
    *,
    lhs: int | None = None,
    seed: int = 0,
    mode: str = "quasi_static",
    range: bool = True,
    partitions: int | None = None,
    threads_per_task: int = 1,
) -> "pandas.DataFrame":
    """The sweep of :func:`tractive.sweep` (same ``grid``, ``lhs``, ``seed``, ``mode``, ``range``)
    partitioned over ``client``'s workers; returns the same DataFrame as the local sweep.

    partitions: shards, one task each (default: the cluster's worker threads; more shards
        balance a loaded cluster better). threads_per_task: library threads in each task (1
        suits one Dask thread per core).

    ``vehicle`` and ``cycle`` are preset or built-in names, or paths every worker can read.
    """
    import pyarrow as pa

    ax = axes(grid, lhs)
    if partitions is None:
        partitions = max(1, sum(client.nthreads().values()))
    if partitions < 1:
        raise _tractive.SweepError(f"partitions = {partitions}; allowed: 1 or more")
    vehicle, cycle = os.fspath(vehicle), os.fspath(cycle)
    futures = [
        client.submit(
            run_shard, vehicle, cycle, ax, lhs, seed, mode, (k, partitions), range, threads_per_task, pure=False
        )
        for k in builtins.range(partitions)  # `range` is the range-estimate flag here
    ]
    tables = [t for t in client.gather(futures) if t is not None]
    if not tables:
        raise _tractive.SweepError("the sweep has no runs")
    table = pa.concat_tables(tables)
    return table.sort_by("run").to_pandas()
