"""Benchmark of the time-series file of a run: append in place vs rewrite at every output.

A run records, at each output time, eleven diagnostics and the edge curve (here 400 points,
varying by a few points as remeshing would) in ``timeseries.nc``. Two ways of keeping the
file current after every output are timed on the same 2000 records:

  (a) ``rewrite``: the former approach, the whole dataset rebuilt and written atomically
      (temporary file, fsync, rename) after each output: O(N) per output, O(N^2) per run;
  (b) ``append``: :class:`monolayer.io.timeseries.TimeseriesRecorder`, which extends a file
      with unlimited ``t`` and ``point`` dimensions by one record per output: O(1).

Both files are read back with xarray and compared. Writes
benchmarks/results/timeseries_append.json and prints a summary.

Run: .venv/bin/python benchmarks/bench_timeseries.py   (about 1-3 minutes, mostly (a))
"""

from __future__ import annotations

import json
import platform
import tempfile
import time
from pathlib import Path

import numpy as np
import xarray as xr

from monolayer._version import __version__
from monolayer.io.atomic import atomic_write_text, write_netcdf_atomic
from monolayer.io.timeseries import TimeseriesRecorder, timeseries_dataset

RESULTS = Path(__file__).parent / "results" / "timeseries_append.json"
N_RECORDS = 2000
N_POINTS = 400
NAMES = "dt L1 L1_cos L_mean area speed_min speed_max fingers min_quality n_nodes remeshes".split()


def records(n: int, n_points: int):
    """``(t, diagnostics, edge)`` of a slowly fingering edge, point count varying by +-3."""
    rng = np.random.default_rng(1)
    for i in range(n):
        t = 0.01 * i
        m = n_points + int(rng.integers(-3, 4))
        x = np.linspace(0.0, np.pi, m)
        edge = np.column_stack([x, 1.0 + t - 0.01 * np.exp(0.1 * t) * np.cos(x)])
        yield t, {name: float(rng.random()) for name in NAMES}, edge


def rewrite_every_output(path: Path, n: int, n_points: int) -> list[float]:
    """The former recorder: rebuild the dataset and rewrite the file atomically each time."""
    times, rows, edges, seconds = [], [], [], []
    attrs = {"status": "running", "message": "", "k": 1.0}
    for t, row, edge in records(n, n_points):
        t0 = time.perf_counter()
        times.append(t)
        rows.append(row)
        edges.append(edge)
        diag = {k: [r[k] for r in rows] for k in NAMES}
        write_netcdf_atomic(timeseries_dataset(times, diag, edges, attrs), path)
        seconds.append(time.perf_counter() - t0)
    return seconds


def append_every_output(path: Path, n: int, n_points: int) -> list[float]:
    rec = TimeseriesRecorder(path, attrs={"k": 1.0})
    seconds = []
    for t, row, edge in records(n, n_points):
        t0 = time.perf_counter()
        rec.append(t, row, edge)
        seconds.append(time.perf_counter() - t0)
    return seconds


def summary(seconds: list[float]) -> dict[str, float]:
    s = np.asarray(seconds)
    k = max(1, len(s) // 10)
    return {
        "total_s": round(float(s.sum()), 3),
        "mean_ms_per_output": round(1e3 * float(s.mean()), 3),
        "first_10pct_mean_ms": round(1e3 * float(s[:k].mean()), 3),
        "last_10pct_mean_ms": round(1e3 * float(s[-k:].mean()), 3),
    }


def main() -> None:
    with tempfile.TemporaryDirectory() as folder:
        old, new = Path(folder) / "rewrite.nc", Path(folder) / "append.nc"
        t_new = append_every_output(new, N_RECORDS, N_POINTS)
        t_old = rewrite_every_output(old, N_RECORDS, N_POINTS)
        with (
            xr.open_dataset(old, engine="h5netcdf") as a,
            xr.open_dataset(new, engine="h5netcdf") as b,
        ):
            xr.testing.assert_identical(a.load(), b.load())
            size = {"rewrite_bytes": old.stat().st_size, "append_bytes": new.stat().st_size}
    result = {
        "benchmark": "timeseries.nc kept current after every output time",
        "records": N_RECORDS,
        "edge_points": N_POINTS,
        "diagnostics": len(NAMES),
        "rewrite": summary(t_old),
        "append": summary(t_new),
        "speedup_total": round(sum(t_old) / sum(t_new), 1),
        "files_identical": True,
        **size,
        "monolayer_version": __version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "date": time.strftime("%Y-%m-%d"),
    }
    atomic_write_text(RESULTS, json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
