"""Fig. 3: short- and long-time growth rates, :math:`\\alpha = \\beta = 0`.

(a) :math:`\\omega_S(k)` (solid) and :math:`\\omega_L(k)` (dashed, where the plateau
criterion :math:`|d\\omega_{inst}/dt| < 10^{-2}` holds) for several :math:`\\Lambda`;
(b) :math:`\\omega_{S,m}(\\Lambda)`; (c) :math:`k_{S,m}(\\Lambda)`.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import note, panel_label
from monolayer.plotting.style import figure

TITLE = "Short- and long-time growth rates (α = β = 0)"
LAMBDAS = (0.0, 1.0, 2.0, 4.0, 8.0)


def compute(ctx: Context) -> dict:
    """omega_S, omega_L (LinearStability) and the most unstable mode over Lambda."""
    k = np.geomspace(1e-2, 30.0, ctx.pick(80, 12))
    rates = {}
    for lam in LAMBDAS:
        ls = ml.LinearStability(ml.Parameters(lam, 0.0, 0.0))
        t_max = ctx.pick(100.0, 40.0)
        front = ml.front_position([0.0, t_max], lam, 0.0, 0.0, L_max=1e5)
        if front.status == "blow-up":  # no plateau can exist (Lambda = 0: t* = 6)
            rates[lam] = (
                ls.short_time_rate(k),
                np.full(k.size, np.nan),
                [f"no long-time plateau: {front.message}"] * k.size,
            )
            continue
        lt = ls.long_time_rate(k, t_max=t_max, n_t=ctx.pick(2001, 601))
        rates[lam] = (ls.short_time_rate(k), lt.omega, lt.reason)
    lam_grid = np.linspace(0.0, 8.0, ctx.pick(81, 17))
    mp = ml.most_unstable_map(lam_grid, [0.0], alpha=0.0)
    return {
        "k": k,
        "rates": rates,
        "Lambda": lam_grid,
        "k_max": mp.k_max.values[:, 0],
        "omega_max": mp.omega_max.values[:, 0],
    }


def plot(d: dict) -> Figure:
    fig, ax = figure(1, 3, figsize=(13, 3.9))
    missing = []
    for i, (lam, (ws, wl, reason)) in enumerate(d["rates"].items()):
        ax[0].plot(d["k"], ws, color=f"C{i}", label=rf"$\Lambda = {lam:g}$")
        if np.any(np.isfinite(wl)):
            ax[0].plot(d["k"], wl, color=f"C{i}", ls="--")
        else:
            why = reason[0].split(": ")[1] if ": " in reason[0] else reason[0]
            missing.append(rf"$\Lambda = {lam:g}$: no $\omega_L$ ({why})")
    if missing:
        note(ax[0], "; ".join(missing), loc="upper right")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("$k$")
    ax[0].set_ylabel(r"$\omega_S$ (solid), $\omega_L$ (dashed)")
    ax[0].legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax[1].plot(d["Lambda"], d["omega_max"], color="k")
    ax[1].set_xlabel(r"$\Lambda$")
    ax[1].set_ylabel(r"$\omega_{S,m}$")
    ax[2].plot(d["Lambda"], d["k_max"], color="k")
    ax[2].set_xlabel(r"$\Lambda$")
    ax[2].set_ylabel(r"$k_{S,m}$")
    for a, letter in zip(ax, "abc", strict=True):
        panel_label(a, letter)
    return fig
