"""Flat front (L1(0) = 0): the free-boundary edge follows the base flow.

Physics: with a flat initial edge the solution stays the flat-front base flow and the edge
moves with dL0/dt = u0(L0) (paper eqn baseflow_kinematic); for Lambda = beta = alpha = 0,
L0 = 1/(1 - t/6). Compares the mean front position of the FEM run with
``monolayer.front_position`` for Lambda=beta=alpha=0 up to t=4 and Lambda=1, beta=0.1,
alpha=0 up to t=10 (the domain grows ~10-fold: remeshing is exercised), at two meshes.

Run: ``.venv/bin/python validation/freeboundary_flat_front.py`` (about 1-2 minutes).
Output: ``validation/output/freeboundary_flat_front.json``.
"""

from __future__ import annotations

import time
import warnings

import numpy as np
from freeboundary_common import front, save

from monolayer import Parameters
from monolayer.freeboundary import MeshSpec, Simulation

# Parameters
CASES = [(Parameters(0, 0, 0), 4.0), (Parameters(1, 0.1, 0), 10.0)]
MESHES = [MeshSpec(0.05, 0.1), MeshSpec(0.05, 0.25)]


def main() -> None:
    rows = []
    for p, t_end in CASES:
        t = np.linspace(0, t_end, 21)
        ref = front(t, p)
        for spec in MESHES:
            sim = Simulation(p, k=1.0, amplitude=0.0, mesh=spec, rtol=1e-7, atol=1e-10)
            t0 = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = sim.run(t_end, output_times=t)
            ts = res.timeseries
            err = np.abs(ts.L_mean.values - ref) / ref
            row = {
                "params": str(p),
                "t_end": t_end,
                "h_edge": spec.h_edge,
                "h_bulk": spec.h_bulk,
                "status": res.status,
                "L0_final_ref": float(ref[-1]),
                "L0_final_fem": float(ts.L_mean.values[-1]),
                "max_rel_error_L_mean": float(err.max()),
                "max_abs_L1": float(np.abs(ts.L1.values).max()),
                "remeshes": res.stats["remeshes"],
                "steps": res.stats["steps"],
                "wall_s": time.perf_counter() - t0,
            }
            rows.append(row)
            print(row, flush=True)
    print("wrote", save("freeboundary_flat_front", {"rows": rows}))


if __name__ == "__main__":
    main()
