"""Benchmark of the free-boundary solver: Lambda = 1, beta = 0.1, alpha = 0, k = 0.5,
L1(0) = 0.01, integrated to t = 10.

Reports nodes, steps, rejected steps, right-hand-side evaluations, wall time per step and in
total, and the profile (assembly, factorisation, solves, mesh motion, meshing). The accuracy
of L1(t = 10) is measured against a reference run on a finer mesh at a tighter tolerance.
Results are written to ``benchmarks/bench_freeboundary_results.json``.

Run: ``.venv/bin/python benchmarks/bench_freeboundary.py`` (about 5-10 minutes on 2 cores,
most of it the reference run).
"""

from __future__ import annotations

import json
import sys
import time
import warnings
from pathlib import Path

import ngsolve as ngs
import numpy as np

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation

# Parameters
PARAMS = Parameters(Lambda=1.0, beta=0.1, alpha=0.0)
K, L10, T_END = 0.5, 0.01, 10.0
CASES = {
    # the defaults: h_edge = 0.05, h_bulk = 0.1 (monolayer.freeboundary.mesh.default_mesh)
    "rk45_rtol1e-5": dict(rtol=1e-5, atol=1e-8),
    "rk45_rtol1e-6": dict(rtol=1e-6, atol=1e-9),
    "rk23_rtol1e-4": dict(rtol=1e-4, atol=1e-7, stepper="rk23"),
    "coarse_bulk_rk45_rtol1e-5": dict(mesh=MeshSpec(0.05, 0.25), rtol=1e-5, atol=1e-8),
}
REFERENCE = dict(mesh=MeshSpec(0.03, 0.06), rtol=1e-8, atol=1e-11)


def run(name: str, kw: dict) -> dict:
    sim = Simulation(PARAMS, k=K, amplitude=L10, **kw)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sim.run(T_END, output_times=np.linspace(0, T_END, 11))
    wall = time.perf_counter() - t0
    ts = res.timeseries
    s = res.stats
    out = {
        "case": name,
        "status": res.status,
        "message": res.message,
        "h_edge": sim.mesh_spec.h_edge,
        "h_bulk": sim.mesh_spec.h_bulk,
        "stepper": s["stepper"],
        "rtol": kw["rtol"],
        "dt_max": kw.get("dt_max"),
        "nodes_initial": int(ts.n_nodes.values[0]),
        "nodes_final": int(s["n_nodes_final"]),
        "steps": s["steps"],
        "rejected": s["rejected"],
        "evaluations": s["evaluations"],
        "remeshes": s["remeshes"],
        "wall_total_s": wall,
        "wall_per_step_s": wall / max(1, s["steps"]),
        "wall_per_evaluation_s": wall / max(1, s["evaluations"]),
        "profile_s": s["timings"],
        "L1_t10": float(ts.L1.values[-1]),
        "L1_cos_t10": float(ts.L1_cos.values[-1]),
        "L_mean_t10": float(ts.L_mean.values[-1]),
        "t_reached": float(res.t),
        "L1_series": ts.L1.values.tolist(),
    }
    print(json.dumps({k: v for k, v in out.items() if k != "L1_series"}), flush=True)
    return out


def main() -> None:
    ngs.SetNumThreads(1)  # NOTES.md: two threads were slower than one on this VM
    results = [run(name, kw) for name, kw in CASES.items()]
    if "--no-reference" not in sys.argv:
        ref = run("reference", REFERENCE)
        for r in results:
            r["L1_rel_error_vs_reference"] = abs(r["L1_t10"] - ref["L1_t10"]) / abs(ref["L1_t10"])
            print(r["case"], "L1 rel. error vs reference", r["L1_rel_error_vs_reference"])
        results.append(ref)
    path = Path(__file__).with_name("bench_freeboundary_results.json")
    path.write_text(json.dumps(results, indent=2))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
