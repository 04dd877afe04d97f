"""Frozen domain: the cos(kx) part of the edge normal velocity equals the linear growth rate.

Physics: on the fixed domain y < 1 + eps cos(kx), the linearised kinematic condition gives
dL1/dt = omega(k, L0 = 1) L1, so the cos(kx) Fourier coefficient of u.n over eps equals
``monolayer.growth_rate(k, 1, Lambda, beta, alpha, Ca)`` up to O(eps^2) (the coefficient is
taken as the centred difference of +eps and -eps). Cases: Lambda=beta=alpha=0; friction;
contractility; edge tension Ca > 0; a thin polarity layer (Lambda = 4).

Run: ``.venv/bin/python validation/freeboundary_frozen_growth.py`` (about 1 minute).
Output: ``validation/output/freeboundary_frozen_growth.json``.
"""

from __future__ import annotations

import warnings

import numpy as np
from freeboundary_common import save

import monolayer
from monolayer import Parameters
from monolayer.freeboundary.diagnostics import cosine_amplitude
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec

# Parameters
CASES = [
    Parameters(0, 0, 0),
    Parameters(1, 0.1, 0),
    Parameters(1, 1, -0.9),
    Parameters(1, 1, -1.0),
    Parameters(1, 0, 0, Ca=0.05),
    Parameters(4, 1, -1),
]
KS = [0.1, 0.5, 1.0, 1.48, 3.0, 6.0]
EPS = 1e-3


def frozen_rate(p: Parameters, k: float, spec: MeshSpec) -> float:
    c = []
    for s in (1.0, -1.0):
        d = Discretisation(EdgeCurve.cosine(k, -s * EPS, n=801), p, spec)
        d.set_state(np.zeros(d.size))
        d.solve()
        pts = d.edge_points()
        c.append(-cosine_amplitude(np.column_stack([pts[:, 0], d.normal_speed()]), k))
    return (c[0] - c[1]) / (2 * EPS)


def main() -> None:
    rows = []
    for p in CASES:
        spec = MeshSpec(min(0.05, 0.1 / max(p.Lambda, 1)), 0.1)
        for k in KS:
            spec_k = MeshSpec(min(spec.h_edge, 0.3 / k), min(spec.h_bulk, 1.0 / k))
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                w = frozen_rate(p, k, spec_k)
                ref = float(monolayer.growth_rate(k, 1.0, p.Lambda, p.beta, p.alpha, Ca=p.Ca))
            row = {
                "params": str(p),
                "k": k,
                "h_edge": spec_k.h_edge,
                "omega_fem": w,
                "omega_linear": ref,
                "abs_error": abs(w - ref),
                "rel_error": abs(w - ref) / abs(ref),
            }
            rows.append(row)
            print(row, flush=True)
    print("max rel error", max(r["rel_error"] for r in rows))
    print("wrote", save("freeboundary_frozen_growth", {"eps": EPS, "rows": rows}))


if __name__ == "__main__":
    main()
