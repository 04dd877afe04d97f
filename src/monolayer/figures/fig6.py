"""Fig. 6: the critical contractility :math:`\\alpha_c(\\Lambda, \\beta)` (wetting above).

(a) colour map over :math:`(\\Lambda, \\beta)`; (b) :math:`\\alpha_c(\\Lambda)` at fixed
:math:`\\beta`; (c) :math:`\\alpha_c(\\beta)` at fixed :math:`\\Lambda`. Computed by
:func:`monolayer.critical_alpha` (the paper's printed formula has the opposite sign, see
``docs/model.md``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import panel_label
from monolayer.plotting.style import figure

TITLE = r"Critical contractility $\alpha_c$"
BETAS = (0.0, 0.1, 0.5, 1.0, 3.0)
LAMBDAS = (0.0, 1.0, 2.0, 4.0, 8.0)


def compute(ctx: Context) -> dict:
    lam = np.linspace(0.0, 8.0, ctx.pick(161, 41))
    beta = np.linspace(0.0, 3.2, ctx.pick(161, 41))
    b_line = np.linspace(0.0, 10.0, ctx.pick(201, 51))
    return {
        "Lambda": lam,
        "beta": beta,
        "map": ml.critical_alpha(lam[:, None], beta[None, :]),
        "vs_Lambda": {b: ml.critical_alpha(lam, b) for b in BETAS},
        "beta_line": b_line,
        "vs_beta": {L: ml.critical_alpha(L, b_line) for L in LAMBDAS},
    }


def plot(d: dict) -> Figure:
    fig, ax = figure(1, 3, figsize=(13, 3.9))
    m = ax[0].contourf(d["beta"], d["Lambda"], d["map"], levels=24, cmap="viridis")
    cs = ax[0].contour(
        d["beta"], d["Lambda"], d["map"], levels=[-1.5, -1.0, -0.5], colors="w", linewidths=0.6
    )
    ax[0].clabel(cs, fontsize=7)
    fig.colorbar(m, ax=ax[0], label=r"$\alpha_c$")
    ax[0].set_xlabel(r"$\beta$")
    ax[0].set_ylabel(r"$\Lambda$")
    ax[0].grid(False)
    for i, (b, ac) in enumerate(d["vs_Lambda"].items()):
        ax[1].plot(d["Lambda"], ac, color=f"C{i}", label=rf"$\beta = {b:g}$")
    ax[1].set_xlabel(r"$\Lambda$")
    ax[1].set_ylabel(r"$\alpha_c$")
    ax[1].legend(fontsize=8)
    for i, (L, ac) in enumerate(d["vs_beta"].items()):
        ax[2].plot(d["beta_line"], ac, color=f"C{i}", label=rf"$\Lambda = {L:g}$")
    ax[2].set_xlabel(r"$\beta$")
    ax[2].set_ylabel(r"$\alpha_c$")
    ax[2].legend(fontsize=8)
    for a, letter in zip(ax, "abc", strict=True):
        panel_label(a, letter)
    ax[0].text(
        0.97,
        0.03,
        "wets for $\\alpha > \\alpha_c$",
        transform=ax[0].transAxes,
        ha="right",
        fontsize=7,
        color="w",
    )
    return fig
