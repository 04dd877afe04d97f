"""Benchmark: the `monolayer figures --quick` set with the baseline method and with the
defaults, one after the other in one process.

Every nonlinear run of the figure modules is a :class:`~monolayer.figures.runner.RunSpec`
turned into a configuration; the baseline pass adds ``[time] stepper = "rk45"`` and
``[solver] linear = "direct"`` to each (refactorise at every evaluation, explicit
Dormand-Prince, landing on the output times), the defaults pass leaves them out (``"reuse"``,
``"abm4"``, output times interpolated, the tension implicit in the corrector where
``Ca > 0``). Each pass computes into its own empty cache, so both run every simulation. The
discs figure's runs are not RunSpecs and take the defaults in both passes. The quick set is
the one whose cost can be compared: the full set runs for hours and its runs stop at wall-time
caps.

Writes, per figure and in total, the wall and CPU seconds of both passes and their ratio,
to ``benchmarks/results/figures_quick.json``.

Run: ``.venv/bin/python benchmarks/bench_figures.py`` (about ten minutes on an idle machine).
"""

from __future__ import annotations

import json
import platform
import tempfile
import time
from pathlib import Path
from typing import Any

import monolayer._version
from monolayer.figures import make_figures
from monolayer.figures.runner import RunSpec

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "results" / "figures_quick.json"
BASELINE = {"stepper": "rk45", "linear_solver": "direct"}


def one_pass(baseline: bool) -> dict[str, Any]:
    """The quick set into fresh folders; seconds per figure (wall, CPU)."""
    original = RunSpec.config

    def config(self: RunSpec) -> dict[str, Any]:
        cfg = original(self)
        cfg["time"].setdefault("stepper", BASELINE["stepper"])
        cfg.setdefault("solver", {}).setdefault("linear", BASELINE["linear_solver"])
        return cfg

    if baseline:
        RunSpec.config = config  # type: ignore[method-assign]
    try:
        with tempfile.TemporaryDirectory() as tmp:
            t0, c0 = time.perf_counter(), time.process_time()
            reports = make_figures(
                Path(tmp) / "out", quick=True, cache=Path(tmp) / "cache", formats=("png",)
            )
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    finally:
        RunSpec.config = original  # type: ignore[method-assign]
    per_figure = {
        r.name: {
            "wall_s": round(r.seconds, 2),
            "runs": len(r.runs),
            "run_wall_s": [round(float(run.wall_time), 2) for run in r.runs],
            "run_ends": [f"{run.status} at t = {float(run.t[-1]):.6g}" for run in r.runs],
        }
        for r in reports
    }
    return {"wall_s": round(wall, 1), "cpu_s": round(cpu, 1), "figures": per_figure}


def main() -> dict[str, Any]:
    base = one_pass(baseline=True)
    new = one_pass(baseline=False)
    ratio = {
        name: round(base["figures"][name]["wall_s"] / max(f["wall_s"], 1e-9), 2)
        for name, f in new["figures"].items()
        if f["runs"]
    }
    out = {
        "case": "monolayer figures --quick, every figure, PNG only, empty caches",
        "baseline": {"method": BASELINE, **base},
        "defaults": new,
        "speedup_wall_total": round(base["wall_s"] / new["wall_s"], 2),
        "speedup_cpu_total": round(base["cpu_s"] / new["cpu_s"], 2),
        "speedup_wall_per_nonlinear_figure": ratio,
        "version": monolayer._version.__version__,
        "machine": platform.platform(),
    }
    OUT.write_text(json.dumps(out, indent=2) + "\n")
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
