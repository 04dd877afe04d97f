"""Small perturbation L1(0) = 1e-3: the nonlinear run grows at the linear-theory rate.

Physics: while L1 << 1 the edge amplitude follows L1(t)/L1(0) = exp(int omega(k, L0) dt)
(paper eqn L1_sol), computed by ``perturbation_amplitude``. The cases of the issue: Lambda =
beta = alpha = 0 (k = 0.5, 1.5, t <= 4); Lambda = 1, beta = alpha = 0 (k = 0.1, 1, t <= 10);
Lambda = 1, beta = 0.1 (k = 0.5, t <= 10); Lambda = beta = 1 with alpha = -0.9 and -1
(k = 0.1); and Ca = 0.05 (Lambda = 1, k = 1). Both measures of L1 (the mirror heights
and the first cosine coefficient) are compared while |L1| < 1e-2.

Run: ``.venv/bin/python validation/freeboundary_perturbation.py`` (about 5-10 minutes).
Output: ``validation/output/freeboundary_perturbation.json``.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from freeboundary_common import linear_amplitude, save

from monolayer import Parameters
from monolayer.freeboundary import Simulation

# Parameters
L10 = 1e-3
CASES = [
    (Parameters(0, 0, 0), 0.5, 4.0),
    (Parameters(0, 0, 0), 1.5, 4.0),
    (Parameters(1, 0, 0), 0.1, 10.0),
    (Parameters(1, 0, 0), 1.0, 10.0),
    (Parameters(1, 0.1, 0), 0.5, 10.0),
    (Parameters(1, 1, -0.9), 0.1, 10.0),
    (Parameters(1, 1, -1.0), 0.1, 10.0),
    (Parameters(1, 0, 0, Ca=0.05), 1.0, 10.0),
]


def main() -> None:
    rows = []
    for p, k, t_end in CASES:
        t = np.linspace(0, t_end, 21)
        amp = linear_amplitude(k, t, p)
        # default mesh (monolayer.freeboundary.mesh.default_mesh)
        sim = Simulation(p, k=k, amplitude=L10, rtol=1e-6, atol=1e-10, L1_max=0.015)
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = sim.run(t_end, output_times=t)
        ts = res.timeseries
        n = len(ts.t)
        ok = np.abs(ts.L1.values) < 1e-2
        e_end = np.abs(ts.L1.values / L10 - amp[:n]) / np.abs(amp[:n])
        e_cos = np.abs(ts.L1_cos.values / L10 - amp[:n]) / np.abs(amp[:n])
        row = {
            "params": str(p),
            "k": k,
            "t_end": t_end,
            "status": res.status,
            "message": res.message,
            "n_compared": int(ok.sum()),
            "t_last_compared": float(ts.t.values[ok][-1]),
            "amplitude_linear_last": float(amp[:n][ok][-1]),
            "amplitude_fem_last": float(ts.L1.values[ok][-1] / L10),
            "max_rel_error_L1_mirror": float(e_end[ok].max()),
            "max_rel_error_L1_cos": float(e_cos[ok].max()),
            "steps": res.stats["steps"],
            "remeshes": res.stats["remeshes"],
            "nodes": int(ts.n_nodes.values[-1]),
            "h_edge": sim.mesh_spec.h_edge,
            "h_bulk": sim.mesh_spec.h_bulk,
            "wall_s": time.perf_counter() - t0,
        }
        rows.append(row)
        print(row, flush=True)
    print("wrote", save("freeboundary_perturbation", {"L10": L10, "rows": rows}))


if __name__ == "__main__":
    main()
