"""Benchmark: the paper's Fig. 4(e) run (``examples/fig4e.toml``) to t = 31.613, profiled.

The target is Fig. 4(e) to t = 31.6 in under 5 minutes on the 2-core test machine. This
runs ``Simulation.from_config`` of the configuration (no outputs) and writes
wall time, steps, rejections, evaluations, remeshes, the time spent per stage of the solver
(assemble, factorise, solve, motion, meshing) and the final L1 to
``benchmarks/results/fig4e.json``.

Run: ``.venv/bin/python benchmarks/bench_fig4e.py`` (about a minute).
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


def main() -> dict:
    sim = Simulation.from_config(ROOT / "examples" / "fig4e.toml")
    t0 = time.perf_counter()
    res = sim.run()  # to the configuration's t_end, at its output times
    wall = time.perf_counter() - t0
    st = res.stats
    out = {
        "case": "examples/fig4e.toml (Lambda = 1, beta = 0.1, k = 0.25, L10 = 1e-3, t = 31.613)",
        "status": res.message,
        "t_reached": float(res.t),
        "wall_s": wall,
        "steps": st["steps"],
        "rejected": st["rejected"],
        "evaluations": st["evaluations"],
        "remeshes": st["remeshes"],
        "nodes_final": st["n_nodes_final"],
        "seconds_per_evaluation": wall / max(1, st["evaluations"]),
        "timings_s": {k: round(float(v), 2) for k, v in st["timings"].items()},
        "L1_final": float(res.timeseries.L1.values[-1]),
        "fingers_final": int(np.nan_to_num(res.timeseries.fingers.values[-1])),
        "target_s": 300.0,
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
