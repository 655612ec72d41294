"""tractive: electric-vehicle powertrain simulation from Python.

The simulations are tractive's Rust library (the native module ``tractive._tractive``); this
package adds what is Python's: keyword arguments, DataFrames, Dask.

>>> import tractive
>>> r = tractive.run("muev", "udds")                      # doctest: +SKIP
>>> r.summary["battery_net_wh_per_km"]                    # the CLI's summary.json, as a dict
>>> r.timeseries()                                        # timeseries.csv as a pandas DataFrame
>>> tractive.run("muev", "udds", **{"driveline.gear_ratio": 5.0})   # an override: a dotted file key

- :func:`run` — one vehicle over one cycle; :class:`Result` — ``summary``, ``timeseries()``,
  ``to_polars()``, ``to_arrow()``, ``ledger``, ``report(path)``;
- :class:`Vehicle` — a preset, file or dict, its keys by item access; :class:`Cycle`,
  :func:`cycles`; :class:`Plant` — the open plant, stepped from Python (numpy in and out);
- :func:`sweep` — a parameter sweep on this machine; ``tractive.dask.sweep`` — the same sweep
  over a ``dask.distributed`` cluster;
- errors: :class:`TractiveError` and its subclasses, with the library's file, line and key.
"""

from __future__ import annotations

import os
import tempfile
from typing import TYPE_CHECKING, Any, Mapping, Sequence, Union

from . import _tractive
from ._tractive import (
    Cycle,
    CycleFileError,
    OutputError,
    ParameterError,
    Plant,
    SimulationError,
    SweepError,
    TractiveError,
    Vehicle,
    __version__,
    cycles,
    vehicles,
)

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    import polars
    import pyarrow

__all__ = [
    "Cycle",
    "CycleFileError",
    "OutputError",
    "ParameterError",
    "Plant",
    "Result",
    "SimulationError",
    "SweepError",
    "TractiveError",
    "Vehicle",
    "VehicleFileError",
    "__version__",
    "cycles",
    "run",
    "sweep",
    "vehicles",
]

VehicleFileError = _tractive.VehicleFileError

VehicleLike = Union[str, "os.PathLike[str]", Mapping[str, Any], Vehicle]
CycleLike = Union[str, "os.PathLike[str]", Cycle]


class Result:
    """A finished run: ``summary`` (``summary.json``), ``timeseries()`` (``timeseries.csv``),
    ``ledger`` (energies, J), ``report(path)`` (the HTML report)."""

    __slots__ = ("_native",)

    def __init__(self, native: _tractive.RunResult) -> None:
        self._native = native

    @property
    def summary(self) -> dict[str, Any]:
        """The run's summary, equal to the CLI's ``summary.json`` (docs/summary.md)."""
        return self._native.summary

    @property
    def ledger(self) -> dict[str, float]:
        """Every energy integrated over the run, J (``battery_internal_j``, ``motor_loss_j``, …)."""
        return self._native.ledger

    @property
    def mode(self) -> str:
        """``quasi_static`` or ``dynamic``."""
        return self._native.mode

    @property
    def native_s(self) -> float:
        """Seconds spent in the native run (loading, simulating, checking)."""
        return self._native.native_s

    def columns(self) -> list[str]:
        """The time-series column names, in ``timeseries.csv`` order."""
        return [name for name, _, _ in self._native.columns()]

    def units(self) -> dict[str, str]:
        """Each column's unit."""
        return {name: unit for name, unit, _ in self._native.columns()}

    def timeseries(self) -> "pandas.DataFrame":
        """The time series as a pandas DataFrame: every column of ``timeseries.csv``, SI units
        in the names (docs/timeseries.md)."""
        import pandas as pd

        return pd.DataFrame({name: values for name, _, values in self._native.columns()})

    def to_polars(self) -> "polars.DataFrame":
        """The time series as a polars DataFrame."""
        import polars as pl

        return pl.DataFrame({name: values for name, _, values in self._native.columns()})

    def to_arrow(self) -> "pyarrow.Table":
        """The time series as a pyarrow Table, each field's unit in its metadata (as in
        ``timeseries.parquet``)."""
        import pyarrow as pa

        cols = self._native.columns()
        fields = [pa.field(name, pa.float64(), nullable=False, metadata={"unit": unit}) for name, unit, _ in cols]
        return pa.Table.from_arrays([pa.array(v) for _, _, v in cols], schema=pa.schema(fields))

    def report(self, path: "str | os.PathLike[str]") -> str:
        """Writes the self-contained HTML report (``tractive run --report``); returns the path."""
        self._native.report(os.fspath(path))
        return os.fspath(path)

    def __repr__(self) -> str:
        return repr(self._native)


def run(
    vehicle: VehicleLike = "bmw-i3",
    cycle: CycleLike = "nedc",
    mode: str = "quasi_static",
    *,
    soc0: float | None = None,
    range: bool = True,
    dt: float | None = None,
    sample: float | None = None,
    solver: str = "rk4",
    rtol: float | None = None,
    overrides: Mapping[str, Any] | None = None,
    **more_overrides: Any,
) -> Result:
    """Runs ``vehicle`` over ``cycle`` as ``tractive run`` does.

    vehicle: a preset name (``tractive.vehicles()``), a vehicle TOML path, a dict of the file's
        tables, or a :class:`Vehicle`.
    cycle: a built-in name (``tractive.cycles()``), a cycle CSV path, or a :class:`Cycle`.
    mode: ``"quasi_static"`` (backward) or ``"dynamic"`` (forward, driver and VCU).
    soc0: initial SOC (default: the file's). range: the range estimate (quasi-static; on, as in
        the CLI). dt, sample, solver (``rk4``, ``dopri5``, ``rodas4``), rtol: the dynamic mode's
        ``--dt``, ``--sample``, ``--solver``, ``--rtol``.
    overrides / **more_overrides: dotted vehicle-file keys and their values
        (``**{"body.curb_mass_kg": 1300}``; ``body__curb_mass_kg=1300`` is the same key).

    Raises a :class:`TractiveError` subclass with the CLI's message on bad input.
    """
    ov = dict(overrides or {})
    ov.update(more_overrides)
    if not isinstance(vehicle, (Vehicle, Mapping)):
        vehicle = os.fspath(vehicle)
    if not isinstance(cycle, Cycle):
        cycle = os.fspath(cycle)
    native = _tractive.run(vehicle, cycle, mode, ov or None, soc0, range, dt, sample, solver, rtol)
    return Result(native)


def _axis(key: str, values: Any, lhs: int | None) -> str:
    """One ``--set`` text from a grid entry: a list of values (``key=v1,v2,…``), a ``(lo, hi)``
    pair with ``lhs`` (``key=lo:hi``), or the axis text itself (``"1100:1300:3"``)."""
    if isinstance(values, str):
        return f"{key}={values}"
    vals = list(values)
    if lhs is not None:
        if len(vals) != 2:
            raise SweepError(f"`{key}`: a Latin hypercube samples a range; give (low, high), not {len(vals)} values")
        return f"{key}={float(vals[0])!r}:{float(vals[1])!r}"
    if not vals:
        raise SweepError(f"`{key}`: no values")
    return f"{key}=" + ",".join(repr(float(v)) for v in vals)


def axes(grid: Mapping[str, Any], lhs: int | None = None) -> list[str]:
    """The ``--set`` texts of a grid (see :func:`sweep`), in the grid's order."""
    if not grid:
        raise SweepError("no key to sweep; give at least one key in grid")
    return [_axis(k, v, lhs) for k, v in grid.items()]


def _read_folder(folder: str) -> "pyarrow.Table | None":
    """A sweep folder's rows as one Arrow table, in run order (``None``: no rows)."""
    import pyarrow.parquet as pq

    parts = sorted(f for f in os.listdir(folder) if f.startswith("part-") and f.endswith(".parquet"))
    if not parts:
        return None
    import pyarrow as pa

    tables = [pq.read_table(os.path.join(folder, f)) for f in parts]
    return pa.concat_tables(tables).replace_schema_metadata(None)


def sweep(
    vehicle: str,
    cycle: str,
    grid: Mapping[str, Any],
    *,
    lhs: int | None = None,
    seed: int = 0,
    mode: str = "quasi_static",
    threads: int = 0,
    range: bool = True,
    out: "str | os.PathLike[str] | None" = None,
    runs_per_part: int = 0,
) -> "pandas.DataFrame":
    """A parameter sweep on this machine — the library's ``tractive sweep`` — as a DataFrame
    with one row per run: ``run``, the swept keys, every summary figure, ``error``.

    grid: ``{dotted_key: values}`` — a list of values (their full factorial, the first key
        varying slowest), or an axis text as ``--set`` takes it (``"1100:1300:3"``); with
        ``lhs=N``, ``(low, high)`` ranges sampled by a Latin hypercube of N runs from ``seed``.
    out: keep the Parquet folder there (resumable, as ``--out``); default a temporary folder.
    threads: worker threads (0: one per core). range: each run's range estimate (quasi-static).
    """
    ax = axes(grid, lhs)
    with tempfile.TemporaryDirectory(prefix="tractive-sweep-") as tmp:
        folder = os.fspath(out) if out is not None else os.path.join(tmp, "sweep")
        _tractive.sweep(
            os.fspath(vehicle), os.fspath(cycle), ax, folder, lhs, seed, mode, threads, None, runs_per_part, range
        )
        table = _read_folder(folder)
    if table is None:
        raise SweepError("the sweep wrote no rows")
    return table.to_pandas()
