"""Do holes heal? The edge speed of a hole in a large monolayer against its radius.

A circular hole of radius R_in in a monolayer that is large around it (a ring with R_out >>
R_in, the screening length sqrt(2/beta) and the polarity length 1/Lambda) has the edge speed
dR_in/dt of monolayer.radial.ring_speeds; dR_in/dt < 0 means the hole closes (the sheet
heals over it). The finite-element solver's hole (a hole in the strip's tissue, deep below
the edge: monolayer.freeboundary.topology) is computed at a few radii as an independent check.

Run: python validation/hole_healing.py
(writes docs/img/hole_healing.png and validation/results/hole_healing.json)
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from monolayer.freeboundary.curves import BoundaryCurve  # noqa: E402
from monolayer.freeboundary.discretisation import Discretisation  # noqa: E402
from monolayer.freeboundary.edge import EdgeCurve  # noqa: E402
from monolayer.freeboundary.mesh import MeshSpec  # noqa: E402
from monolayer.parameters import Parameters  # noqa: E402
from monolayer.radial import ring_speeds  # noqa: E402

R_OUT = 200.0
CASES = [
    (Parameters(Lambda=2.0, beta=4.0, alpha=0.0, Ca=0.0), "α = 0"),
    (Parameters(Lambda=2.0, beta=4.0, alpha=-0.5, Ca=0.0), "α = −0.5"),
    (Parameters(Lambda=2.0, beta=4.0, alpha=-0.5, Ca=0.02), "α = −0.5, Ca = 0.02"),
    (Parameters(Lambda=2.0, beta=4.0, alpha=-1.0, Ca=0.0), "α = −1"),
]
FEM_RADII = (0.5, 1.0, 2.0)


def hole_speed_fem(params: Parameters, radius: float, h_edge: float = 0.05) -> float:
    """dR/dt of a circular hole deep in the strip's tissue (k = 0.25, edge at y = 16 + 4R)."""
    width = np.pi / 0.25
    centre_y = 8.0 + 2.0 * radius
    edge = EdgeCurve.cosine(0.25, 0.0, mean=2.0 * centre_y)
    th = np.linspace(0.0, 2.0 * np.pi, max(64, int(2 * np.pi * radius / (0.5 * h_edge))), False)
    hole = BoundaryCurve(
        np.column_stack([width / 2 + radius * np.cos(th), centre_y + radius * np.sin(th)]), None
    )
    d = Discretisation(edge, params, MeshSpec(h_edge=h_edge, h_bulk=0.3), holes=(hole,))
    d.rhs(np.zeros(d.size))
    return -float(np.mean(d.motion.edge_values(d._un, "hole1")))  # n points into the hole


def main() -> None:
    radii = np.geomspace(0.05, 20.0, 120)
    out: dict = {"R_out": R_OUT, "cases": []}
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for params, label in CASES:
        speed = np.array(
            [
                ring_speeds(r, R_OUT, params.Lambda, params.beta, params.alpha, params.Ca)[0]
                for r in radii
            ]
        )
        line = ax.semilogx(radii, speed, label=label)[0]
        fem = [hole_speed_fem(params, r) for r in FEM_RADII]
        theory = [
            float(ring_speeds(r, R_OUT, params.Lambda, params.beta, params.alpha, params.Ca)[0])
            for r in FEM_RADII
        ]
        ax.plot(FEM_RADII, fem, "o", color=line.get_color(), mfc="none")
        change = np.flatnonzero(np.diff(np.sign(speed)))
        out["cases"].append(
            {
                "params": params.to_dict(),
                "label": label,
                "speed_small": float(speed[0]),
                "speed_large": float(speed[-1]),
                "sign_change_R": [float(radii[i]) for i in change],
                "fem_radii": list(FEM_RADII),
                "fem": fem,
                "theory": theory,
                "fem_rel_error": [abs(f / t - 1) for f, t in zip(fem, theory, strict=True)],
            }
        )
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel(r"hole radius $R_{in}$")
    ax.set_ylabel(r"$dR_{in}/dt$  (< 0: the hole closes)")
    ax.set_title(
        "A hole in a large monolayer, Λ = 2, β = 4\n"
        "(lines: radial theory; circles: finite elements)",
        fontsize=10,
    )
    ax.legend(fontsize=8)
    fig.tight_layout()
    root = Path(__file__).resolve().parents[1]
    fig.savefig(root / "docs" / "img" / "hole_healing.png", dpi=110)
    (root / "validation" / "results").mkdir(exist_ok=True)
    (root / "validation" / "results" / "hole_healing.json").write_text(json.dumps(out, indent=1))
    for case in out["cases"]:
        print(json.dumps(case))


if __name__ == "__main__":
    main()
