"""Benchmark: work-precision of the time integrators on the Fig. 4(e) run.

``Simulation.from_config("examples/fig4e.toml", stepper=..., rtol=...)`` to t = 20 (the
growth of the fingers before the late, strongly nonlinear stage) for ``rk45``, ``rk23`` and
``abm4`` (variable-step Adams-Bashforth-Moulton PECE) and ``sbdf3`` (variable-step IMEX
BDF, one evaluation a step) at several tolerances, against an
``rk45`` reference at ``rtol = 1e-8``. The error is the largest difference of the edge height
at t = 20 from the reference (the edges compared on a common x grid) and of L1(20). Writes
``benchmarks/results/steppers.json`` and the diagram ``steppers_work_precision.png``
(error against right-hand-side evaluations and against wall time).

Run: ``.venv/bin/python benchmarks/bench_steppers.py`` (about 10 minutes).
"""

from __future__ import annotations

import json
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
T = 20.0
CONFIG = ROOT / "examples" / "fig4e.toml"


def run(stepper: str, rtol: float) -> dict:
    from monolayer.freeboundary import Simulation

    sim = Simulation.from_config(CONFIG, stepper=stepper, rtol=rtol, atol=rtol * 1e-4)
    t0 = time.perf_counter()
    res = sim.run(T, output_times=[0.0, T])
    wall = time.perf_counter() - t0
    edge = res.edges[T]
    return {
        "stepper": stepper,
        "rtol": rtol,
        "wall_s": wall,
        "steps": res.stats["steps"],
        "rejected": res.stats["rejected"],
        "evaluations": res.stats["evaluations"],
        "remeshes": res.stats["remeshes"],
        "L1": float(res.timeseries.L1.values[-1]),
        "edge": edge,
    }


def _height(edge: np.ndarray, x: np.ndarray) -> np.ndarray:
    order = np.argsort(edge[:, 0])
    return np.interp(x, edge[order, 0], edge[order, 1])


def main() -> None:
    from monolayer._version import __version__

    ref = run("rk45", 1e-8)
    x = np.linspace(0.0, float(ref["edge"][-1, 0]), 2001)
    y_ref = _height(ref["edge"], x)
    rows = []
    for stepper in ("rk45", "rk23", "abm4", "sbdf3"):
        for rtol in (1e-3, 1e-4, 1e-5, 1e-6):
            r = run(stepper, rtol)
            r["edge_error"] = float(np.max(np.abs(_height(r["edge"], x) - y_ref)))
            r["L1_error"] = abs(r["L1"] - ref["L1"]) / abs(ref["L1"])
            del r["edge"]
            rows.append(r)
            print({k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.items()})
    del ref["edge"]
    out = {
        "case": f"examples/fig4e.toml to t = {T}",
        "reference": ref,
        "runs": rows,
        "monolayer_version": __version__,
        "machine": platform.platform(),
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
    }
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "steppers.json").write_text(json.dumps(out, indent=2))
    plot(rows, RESULTS / "steppers_work_precision.png")


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for stepper, marker in (("rk45", "o"), ("rk23", "s"), ("abm4", "^"), ("sbdf3", "v")):
        sel = [r for r in rows if r["stepper"] == stepper]
        err = [r["edge_error"] for r in sel]
        axes[0].loglog([r["evaluations"] for r in sel], err, marker + "-", label=stepper)
        axes[1].loglog([r["wall_s"] for r in sel], err, marker + "-", label=stepper)
    axes[0].set_xlabel("right-hand-side evaluations")
    axes[1].set_xlabel("wall time (s)")
    for ax in axes:
        ax.set_ylabel("max edge-height error at t = 20")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
    fig.suptitle("Fig. 4(e) to t = 20: work-precision of the integrators")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
