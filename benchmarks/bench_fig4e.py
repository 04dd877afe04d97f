"""Benchmark: the paper's Fig. 4(e) run (``examples/fig4e.toml``) to t = 31.613, the defaults
against the baseline method, in one process one after the other.

The baseline is ``linear_solver="direct", stepper="rk45"`` (refactorise at every evaluation,
explicit Dormand-Prince, landing on the 41 output times); the defaults are ``"reuse"`` (one
factorisation per step attempt, CG preconditioned by it at the other solves) and ``"abm4"``
(Adams PECE, two evaluations a step, output times read off the step's Hermite interpolant).
Also timed: the defaults landing on the output times (``interpolate_outputs=False``, what
the interpolation saves) and the defaults at ``Ca = 0.05`` (steps against ``Ca = 0``). Each
run is ``Simulation.from_config`` of the configuration (no writers); ``PAIRS`` rounds of
all four, one after the other in one process. The benchmark writes, per run, wall and CPU
time, steps, rejections, evaluations, remeshes, the time per stage of the solver
(assemble, factorise, solve, motion, meshing) and L1 at t = 20, 25 and 31.613, and the
median speed-ups, to ``benchmarks/results/fig4e.json``.

Run: ``.venv/bin/python benchmarks/bench_fig4e.py`` (about four minutes on an idle machine).
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

import monolayer._version
from monolayer.freeboundary import Simulation

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "examples" / "fig4e.toml"
RUNS = {
    "baseline": {"linear_solver": "direct", "stepper": "rk45"},
    "defaults": {},
    "defaults_landing": {"interpolate_outputs": False},
    "defaults_Ca0.05": {"Ca": 0.05},
}
PAIRS = 3


def run(overrides: dict) -> dict:
    """One run of the configuration with ``overrides``; its statistics."""
    sim = Simulation.from_config(CONFIG, **overrides)
    t0, c0 = time.perf_counter(), time.process_time()
    res = sim.run()  # to the configuration's t_end, at its output times
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    st = res.stats
    ts = res.timeseries
    L1_at = {f"{t:g}": float(ts.L1.sel(t=t, method="nearest")) for t in (20.0, 25.0)}
    return {
        "linear_solver": sim.linear_solver,
        "stepper": sim.stepper.name,
        "status": res.message,
        "wall_s": round(wall, 2),
        "cpu_s": round(cpu, 2),
        "steps": st["steps"],
        "rejected": st["rejected"],
        "evaluations": st["evaluations"],
        "remeshes": st["remeshes"],
        "nodes_final": st["n_nodes_final"],
        "timings_s": {k: round(float(v), 2) for k, v in st["timings"].items()},
        "L1": {**L1_at, "31.613": float(ts.L1.values[-1])},
        "L1_cos_final": float(ts.L1_cos.values[-1]),
        "fingers_final": int(np.nan_to_num(ts.fingers.values[-1])),
    }


def main() -> dict:
    rounds = [{name: run(kw) for name, kw in RUNS.items()} for _ in range(PAIRS)]
    runs = rounds[0]
    base, new = runs["baseline"], runs["defaults"]

    def median(a: str, b: str, key: str) -> float:
        return round(float(np.median([r[a][key] / r[b][key] for r in rounds])), 2)

    out = {
        "case": "examples/fig4e.toml (Lambda = 1, beta = 0.1, k = 0.25, L10 = 1e-3, t = 31.613)",
        "runs": runs,
        "speedup_wall": median("baseline", "defaults", "wall_s"),
        "speedup_cpu": median("baseline", "defaults", "cpu_s"),
        "speedup_wall_landing": median("baseline", "defaults_landing", "wall_s"),
        "speedup_cpu_landing": median("baseline", "defaults_landing", "cpu_s"),
        "rounds": [
            {name: {k: r[name][k] for k in ("wall_s", "cpu_s", "evaluations")} for name in r}
            for r in rounds
        ],
        "steps_Ca0.05_over_Ca0": round(runs["defaults_Ca0.05"]["steps"] / new["steps"], 2),
        "L1_final_relative_difference": abs(new["L1"]["31.613"] / base["L1"]["31.613"] - 1),
        "monolayer_version": monolayer._version.__version__,
        "machine": platform.platform(),
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
    }
    path = ROOT / "benchmarks" / "results" / "fig4e.json"
    path.parent.mkdir(exist_ok=True)
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
