"""Work per accuracy: the adaptive RK pairs against variable-order BDF on the same edge ODE.

The paper integrates with variable-step, variable-order BDF (2-5). Here the same spatially
discrete edge ODE dy/dt = F(y) (one F = polarity + velocity solve on the moved mesh) is
integrated to t = 2 with SciPy's ``BDF`` (variable order 1-5, finite-difference Jacobian)
and ``LSODA``, and with our ``rk45``/``rk23``, at several tolerances. Reported: error of L1
(first cosine coefficient) at t = 2 against a tight rk45 reference, and the number of F
evaluations (the unit of work: each is two sparse factorisations).

Run: ``.venv/bin/python validation/freeboundary_bdf_comparison.py`` (about 5 minutes).
Output: ``validation/output/freeboundary_bdf_comparison.json``.
"""

from __future__ import annotations

import warnings

import numpy as np
from freeboundary_common import save
from scipy.integrate import solve_ivp

from monolayer import Parameters
from monolayer.freeboundary.diagnostics import cosine_amplitude
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.stepping import get_stepper

# Parameters
P = Parameters(1, 0.1, 0)
K, L10, T = 1.0, 0.05, 2.0
SPEC = MeshSpec(0.1, 0.2)


def main() -> None:
    disc = Discretisation(EdgeCurve.cosine(K, L10), P, SPEC)
    y0 = np.zeros(disc.size)
    scale = float(np.max(np.abs(disc.edge0.points)))
    counter = {"n": 0}

    def F(y):
        counter["n"] += 1
        return disc.rhs(y)

    def L1_of(y):
        disc.set_state(y)
        return cosine_amplitude(disc.edge_points(), K)

    def run_rk(name, rtol):
        method = get_stepper(name)
        counter["n"] = 0
        y, f, t, dt = y0.copy(), F(y0), 0.0, 0.01
        while t < T - 1e-14:
            dt = min(dt, T - t)
            out = method.step(F, y, f, dt, rtol, rtol * 1e-3, scale)
            if out.accepted:
                t += dt
                y = out.y
                f = out.f_new if out.f_new is not None else F(y)
            dt = out.dt_next
        return L1_of(y), counter["n"]

    def run_scipy(method, rtol):
        counter["n"] = 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sol = solve_ivp(
                lambda t, y: F(y), (0, T), y0, method=method, rtol=rtol, atol=rtol * 1e-3 * scale
            )
        return L1_of(sol.y[:, -1]), counter["n"]

    ref, _ = run_rk("rk45", 1e-11)
    rows = []
    for rtol in (1e-3, 1e-4, 1e-5, 1e-6, 1e-7):
        for name in ("rk45", "rk23"):
            v, n = run_rk(name, rtol)
            rows.append({"method": name, "rtol": rtol, "error": abs(v - ref), "evaluations": n})
            print(rows[-1], flush=True)
        for name in ("BDF", "LSODA"):
            v, n = run_scipy(name, rtol)
            rows.append({"method": name, "rtol": rtol, "error": abs(v - ref), "evaluations": n})
            print(rows[-1], flush=True)
    print("wrote", save("freeboundary_bdf_comparison", {"state_size": disc.size, "rows": rows}))


if __name__ == "__main__":
    main()
