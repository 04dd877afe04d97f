"""Fig. 8: most amplified short-time mode over :math:`(\\Lambda, \\beta)`.

:math:`\\omega_{S,m}` and :math:`k_{S,m}` for (a, b) :math:`\\alpha = 0` and (c, d)
:math:`\\alpha = -1` (:func:`monolayer.most_unstable_map`); the white line is
:math:`\\omega_{S,m} = 0` (all modes decay at short time beyond it).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import panel_label
from monolayer.plotting.style import CMAP_SPEED, figure

TITLE = "Most amplified short-time mode over (Λ, β)"
ALPHAS = (0.0, -1.0)


def compute(ctx: Context) -> dict:
    lam = np.linspace(0.0, 8.0, ctx.pick(121, 25))
    beta = np.linspace(0.0, 3.2, ctx.pick(121, 25))
    maps = {a: ml.most_unstable_map(lam, beta, alpha=a) for a in ALPHAS}
    return {
        "Lambda": lam,
        "beta": beta,
        "maps": {
            a: (m.omega_max.values, m.k_max.values, m.at_boundary.values) for a, m in maps.items()
        },
    }


def plot(d: dict) -> Figure:
    fig, ax = figure(2, 2, figsize=(10, 7.2))
    letters = iter("abcd")
    for row, (alpha, (w, k, edge)) in enumerate(d["maps"].items()):
        for col, (z, label) in enumerate(((w, r"$\omega_{S,m}$"), (k, r"$k_{S,m}$"))):
            a = ax[row, col]
            m = a.pcolormesh(
                d["beta"], d["Lambda"], z, shading="auto", cmap=CMAP_SPEED, rasterized=True
            )
            fig.colorbar(m, ax=a, label=label)
            if np.nanmin(w) < 0 < np.nanmax(w):
                a.contour(d["beta"], d["Lambda"], w, levels=[0.0], colors="w", linewidths=1.0)
            if col == 1 and np.any(edge):
                a.contourf(
                    d["beta"], d["Lambda"], edge, levels=[0.5, 1.5], colors="none", hatches=["///"]
                )
            a.set_xlabel(r"$\beta$")
            a.set_ylabel(r"$\Lambda$")
            a.set_title(rf"{label}, $\alpha = {alpha:g}$", fontsize=9)
            a.grid(False)
            panel_label(a, next(letters))
    return fig
