"""Benchmark: the linear solvers of the free-boundary field problems.

Two measurements, written to ``benchmarks/results/linear_solvers.json`` (and a table
``linear_solvers.md`` and a log-log plot ``linear_solvers_scaling.png``):

1. *Runs*: ``Simulation.from_config("examples/fig4e.toml")`` with ``linear_solver="direct"``
   (refactorise at every evaluation, the baseline) and ``"reuse"`` (one factorisation per
   step attempt preconditioning CG at the other stages), one after the other in one process:
   wall time, evaluations, factorisations, final L1.
2. *Scaling*: the time of one evaluation's linear algebra for the force-balance system
   (P2 ``VectorH1``, ``2 eps(u):eps(v) + beta u.v``, the half-cell of ``k = 0.5``) against
   its number of unknowns, from 1e3 to 2e5: reassembly, then either the direct path
   (sparse Cholesky refactorisation with the symbolic analysis reused, and the solve) or the
   iterative path (CG preconditioned by NGSolve's BDDC, set up at assembly).

Run: ``.venv/bin/python benchmarks/bench_linear_solvers.py [--no-runs]`` (about 3 minutes).
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import platform
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"


def runs() -> list[dict]:
    from monolayer.freeboundary import Simulation

    out = []
    for solver in ("direct", "reuse"):
        sim = Simulation.from_config(ROOT / "examples" / "fig4e.toml", linear_solver=solver)
        t0 = time.perf_counter()
        res = sim.run()
        wall = time.perf_counter() - t0
        out.append(
            {
                "linear_solver": solver,
                "wall_s": round(wall, 2),
                "steps": res.stats["steps"],
                "evaluations": res.stats["evaluations"],
                "remeshes": res.stats["remeshes"],
                "timings_s": {k: round(float(v), 2) for k, v in res.stats["timings"].items()},
                "L1_final": float(res.timeseries.L1.values[-1]),
                "L1_t20": float(np.interp(20.0, res.timeseries.t, res.timeseries.L1)),
            }
        )
        print(out[-1], flush=True)
    return out


def _time(func, repeat: int) -> float:
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        func()
        best = min(best, time.perf_counter() - t0)
    return best


def scaling(sizes: tuple[float, ...]) -> list[dict]:
    import ngsolve as ngs
    from ngsolve.krylovspace import CGSolver

    from monolayer.freeboundary.edge import EdgeCurve
    from monolayer.freeboundary.equations import deterministic_threads
    from monolayer.freeboundary.mesh import MeshSpec, build_mesh

    deterministic_threads()
    rows = []
    edge = EdgeCurve.cosine(0.5, 0.05)
    for h in sizes:
        mesh = build_mesh(edge, MeshSpec(h, h))
        V = ngs.VectorH1(mesh, order=2, dirichletx="left|right", dirichlety="bottom")
        u, v = V.TnT()
        form = 2 * ngs.InnerProduct(ngs.Sym(ngs.grad(u)), ngs.Sym(ngs.grad(v))) * ngs.dx
        form += 0.1 * u * v * ngs.dx
        f = ngs.LinearForm(ngs.CoefficientFunction((0.0, 1.0)) * v * ngs.dx).Assemble()
        x = ngs.GridFunction(V)
        repeat = 3 if V.ndof < 50_000 else 1
        # direct: reassemble, refactorise (symbolic analysis reused), solve
        a = ngs.BilinearForm(form)
        a.Assemble()
        inv = a.mat.Inverse(V.FreeDofs(), "sparsecholesky")
        t_assemble = _time(a.Assemble, repeat)
        t_factor = _time(inv.Update, repeat)
        t_solve = _time(functools.partial(_solve, x, inv, f), repeat)
        # iterative: BDDC set up at assembly, CG
        b = ngs.BilinearForm(form)
        pre = ngs.Preconditioner(b, "bddc")
        t_setup = _time(b.Assemble, repeat)
        cg = CGSolver(b.mat, pre.mat, tol=1e-9, maxiter=2000)
        t_cg = _time(functools.partial(_solve, x, cg, f), repeat)
        rows.append(
            {
                "h": h,
                "ndof": V.ndof,
                "direct_assemble_s": t_assemble,
                "direct_factorise_s": t_factor,
                "direct_solve_s": t_solve,
                "direct_total_s": t_assemble + t_factor + t_solve,
                "bddc_assemble_setup_s": t_setup,
                "bddc_cg_s": t_cg,
                "bddc_iterations": int(cg.iterations),
                "bddc_total_s": t_setup + t_cg,
            }
        )
        print({k: (round(v, 4) if isinstance(v, float) else v) for k, v in rows[-1].items()})
    return rows


def _solve(x, inv, f) -> None:  # noqa: ANN001
    x.vec.data = inv * f.vec


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = [r["ndof"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.loglog(
        n,
        [r["direct_total_s"] for r in rows],
        "o-",
        label="direct (assemble + refactorise + solve)",
    )
    ax.loglog(n, [r["direct_factorise_s"] for r in rows], "o--", label="  of which refactorise")
    ax.loglog(n, [r["bddc_total_s"] for r in rows], "s-", label="CG + BDDC (assemble/setup + CG)")
    ax.set_xlabel("unknowns of the force-balance system")
    ax.set_ylabel("seconds per solve")
    ax.set_title("P2 force balance, one core")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def table(rows: list[dict]) -> str:
    lines = [
        "| unknowns | direct total (s) | refactorise (s) | solve (s) | CG+BDDC total (s) "
        "| CG iterations |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['ndof']} | {r['direct_total_s']:.4f} | {r['direct_factorise_s']:.4f} | "
            f"{r['direct_solve_s']:.4f} | {r['bddc_total_s']:.4f} | {r['bddc_iterations']} |"
        )
    return "\n".join(lines) + "\n"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--no-runs", action="store_true", help="only the scaling measurement")
    args = p.parse_args()
    from monolayer._version import __version__

    out: dict = {
        "monolayer_version": __version__,
        "machine": platform.platform(),
        "date_utc": time.strftime("%Y-%m-%d %H:%M", time.gmtime()),
    }
    if not args.no_runs:
        out["fig4e_runs"] = runs()
    rows = scaling((0.3, 0.2, 0.12, 0.08, 0.05, 0.035, 0.025, 0.018))
    out["scaling"] = rows
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "linear_solvers.json").write_text(json.dumps(out, indent=2))
    (RESULTS / "linear_solvers.md").write_text(table(rows))
    plot(rows, RESULTS / "linear_solvers_scaling.png")
    print(table(rows))


if __name__ == "__main__":
    main()
