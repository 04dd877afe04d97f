"""Benchmark of the sweep layer: the example sweeps, in the calling process and on a local
Dask cluster of two single-threaded workers.

Measures, for ``examples/sweep_alpha_c.toml`` (``critical_alpha``), ``sweep_kmax.toml``
(``most_unstable``) and ``sweep_nonlinear_small.toml`` (``simulation``): the number of jobs,
the wall time of ``monolayer.sweep(FILE, serial=True)`` and of ``monolayer.sweep(FILE,
n_workers=2)`` (cluster start-up and shut-down included), each into a fresh folder, and the
median job time the sweep records (``wall_time``). Writes ``benchmarks/results/sweeps.json``
and ``benchmarks/results/sweeps.md`` (the table of ``docs/sweeps.md``, *Measured*).

Run: NUMBA_NUM_THREADS=1 .venv/bin/python benchmarks/bench_sweeps.py   (about 2 minutes)
"""

from __future__ import annotations

import json
import os
import platform
import tempfile
import time
from pathlib import Path

import numpy as np

import monolayer
from monolayer.examples import example_path

RESULTS = Path(__file__).parent / "results"
SWEEPS = ("sweep_alpha_c", "sweep_kmax", "sweep_nonlinear_small")


def _run(name: str, **how) -> dict:
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        ds = monolayer.sweep(example_path(name), out=Path(folder) / name, progress=False, **how)
        wall = time.perf_counter() - start
    job = np.asarray(ds.wall_time.values, dtype=float)
    return {
        "jobs": int(ds.attrs["n_jobs"]),
        "done": int(ds.attrs["n_done"]),
        "wall_s": round(wall, 2),
        "median_job_s": float(f"{np.nanmedian(job):.3g}"),
    }


def main() -> None:
    rows = {}
    for name in SWEEPS:
        rows[name] = {
            "kind": _kind(name),
            "serial": _run(name, serial=True),
            "cluster_2_workers": _run(name, n_workers=2),
        }
        print(name, rows[name])
    info = {
        "monolayer_version": monolayer.__version__,
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "load_average_1min": round(os.getloadavg()[0], 2),
        "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS", ""),
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "sweeps.json").write_text(json.dumps({"info": info, "sweeps": rows}, indent=2))
    lines = [
        "| sweep | kind | jobs | median job | `serial=True` | local cluster, 2 workers |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for name, row in rows.items():
        serial, cluster = row["serial"], row["cluster_2_workers"]
        lines.append(
            f"| `{name}.toml` | `{row['kind']}` | {serial['jobs']} "
            f"| {serial['median_job_s']:.2g} s | {serial['wall_s']:.1f} s "
            f"| {cluster['wall_s']:.1f} s |"
        )
    lines.append("")
    lines.append(
        f"monolayer {info['monolayer_version']}, {info['cpus']} CPUs, load average "
        f"{info['load_average_1min']} at the end, NUMBA_NUM_THREADS="
        f"{info['NUMBA_NUM_THREADS'] or 'unset'}."
    )
    (RESULTS / "sweeps.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


def _kind(name: str) -> str:
    import tomllib

    return tomllib.loads(example_path(name).read_text())["kind"]


if __name__ == "__main__":
    main()
