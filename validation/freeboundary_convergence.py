"""Convergence of L1 at a fixed time under mesh refinement and tighter time tolerances.

Physics/numerics: Lambda = 1, beta = 0.1, alpha = 0, k = 1, L1(0) = 0.05 to t = 2 (nonlinear
enough that L1 is not just the linear rate). Space: P2 (and P3) with h_edge = h_bulk / 2
halved three times at a tight time tolerance; the error against the finest mesh should
fall like h^(p+1). Time: fixed steps of each integrator against a tight adaptive
reference, slopes 2 (heun21), 3 (rk23), 5 (rk45); adaptive runs at rtol = 1e-3 .. 1e-8
give the error per right-hand-side evaluation (work) of each method.

Run: ``.venv/bin/python validation/freeboundary_convergence.py`` (about 5 minutes).
Output: ``validation/output/freeboundary_convergence.json``.
"""

from __future__ import annotations

import warnings

import numpy as np
from freeboundary_common import save

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation

# Parameters
P = Parameters(1, 0.1, 0)
K, L10, T = 1.0, 0.05, 2.0


def L1_at(spec: MeshSpec, **kw) -> tuple[float, dict]:
    sim = Simulation(P, k=K, amplitude=L10, mesh=spec, **kw)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sim.run(T, output_times=[0.0, T])
    return float(res.timeseries.L1_cos.values[-1]), res.stats


def slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def main() -> None:
    out: dict = {"space": {}, "time_fixed": {}, "time_adaptive": {}}
    # Space
    for order in (2, 3):
        hs = np.array([0.2, 0.1, 0.05, 0.025]) if order == 2 else np.array([0.2, 0.1, 0.05])
        vals = [L1_at(MeshSpec(h, 2 * h, order=order), rtol=1e-9, atol=1e-12)[0] for h in hs]
        ref = vals[-1]
        errs = np.abs(np.array(vals[:-1]) - ref)
        out["space"][f"P{order}"] = {
            "h_edge": hs.tolist(),
            "L1": vals,
            "error_vs_finest": errs.tolist(),
            "slope": slope(hs[:-1], errs),
        }
        print(f"P{order}", out["space"][f"P{order}"], flush=True)
    # Time, fixed steps (coarse mesh: the time error is what is measured)
    spec = MeshSpec(0.1, 0.2)
    ref, _ = L1_at(spec, rtol=1e-11, atol=1e-14)
    for name, ns in (("heun21", [8, 16, 32, 64]), ("rk23", [4, 8, 16, 32]), ("rk45", [2, 4, 8])):
        errs = []
        for n in ns:
            v, _ = L1_at(spec, stepper=name, rtol=1e3, atol=1e3, dt_initial=T / n, dt_max=T / n)
            errs.append(abs(v - ref))
        out["time_fixed"][name] = {"steps": ns, "error": errs, "slope": -slope(ns, errs)}
        print(name, out["time_fixed"][name], flush=True)
    # Adaptive: error against work
    for name in ("rk23", "rk45"):
        rows = []
        for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
            v, st = L1_at(spec, stepper=name, rtol=rtol, atol=rtol * 1e-3)
            rows.append(
                {
                    "rtol": rtol,
                    "error": abs(v - ref),
                    "evaluations": st["evaluations"],
                    "steps": st["steps"],
                    "rejected": st["rejected"],
                }
            )
        out["time_adaptive"][name] = rows
        print(name, rows, flush=True)
    print("wrote", save("freeboundary_convergence", out))


if __name__ == "__main__":
    main()
