"""Fig. 1: the parameter-free limit :math:`\\Lambda = \\alpha = \\beta = 0`.

(a) :math:`L_0(t) = (1 - t/6)^{-1}` (blow-up at :math:`t = 6`); (b) :math:`u_y^0(y)` at
several times, inset :math:`u_y^0(L_0)` against :math:`t`; (c) :math:`L_1(t)/L_{1,0}` for
several :math:`k` - linear theory (lines) and free-boundary runs (filled circles) - with
the short-time rate :math:`\\omega_S(k)` in the inset.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import nonlinear_notes, overlay_amplitude, panel_label
from monolayer.plotting.style import figure

TITLE = "Limit Λ = α = β = 0"
K_LINEAR = (0.01, 0.05, 0.1, 0.5, 1.0, 1.48, 5.0)
K_NONLINEAR = (0.5, 1.48)
TIMES_B = (0.0, 2.0, 4.0, 5.0, 5.5)


def compute(ctx: Context) -> dict:
    """Base flow, amplitudes and short-time rates (library calls) and the nonlinear runs."""
    t = np.linspace(0.0, 5.95, ctx.pick(600, 150))
    front = ml.front_position(t, 0.0, 0.0, 0.0)
    profiles = {}
    for tb in TIMES_B:
        L0 = float(ml.front_position([0.0, tb], 0, 0, 0).L0[-1]) if tb > 0 else 1.0
        y = np.linspace(0.0, L0, 200)
        profiles[tb] = (y, ml.base_flow(y, L0, 0, 0, 0)[1])
    edge_u = ml.edge_speed(front.L0, 0, 0, 0)
    amp = ml.perturbation_amplitude(K_LINEAR, t, 0.0, 0.0, 0.0, **ctx.tolerance)
    ks = np.geomspace(1e-2, 1e2, ctx.pick(300, 80))
    ls = ml.LinearStability(ml.Parameters(0, 0, 0))
    runs = [
        ctx.run(ctx.spec(0, 0, 0, k, t_end=5.0, t_end_quick=2.0))
        for k in ctx.pick(K_NONLINEAR, K_NONLINEAR[1:])
    ]
    return {
        "t": t,
        "L0": front.L0,
        "t_singular": front.t_singular,
        "profiles": profiles,
        "edge_u": edge_u,
        "amp": amp.amplitude,
        "k": np.asarray(K_LINEAR),
        "ks": ks,
        "omega_s": ls.short_time_rate(ks),
        "most": ls.most_unstable(),
        "runs": runs,
    }


def plot(d: dict) -> Figure:
    """Three panels as in the paper."""
    fig, ax = figure(1, 3, figsize=(14, 3.9))
    ax[0].plot(d["t"], d["L0"], color="C0", label="$L_0(t)$ (library)")
    tt = d["t"][d["t"] < 6]
    ax[0].plot(tt, 1 / (1 - tt / 6), "k:", lw=1, label=r"$(1 - t/6)^{-1}$")
    ax[0].axvline(6.0, color="0.5", lw=0.6, ls="--")
    ax[0].set_yscale("log")
    ax[0].set_xlabel("$t$")
    ax[0].set_ylabel("$L_0$")
    ax[0].legend(fontsize=8)
    cm = __import__("matplotlib").colormaps["viridis"]
    for i, (tb, (y, u)) in enumerate(d["profiles"].items()):
        ax[1].plot(y, u, color=cm(i / (len(d["profiles"]) - 1)), label=f"$t = {tb:g}$")
    ax[1].set_xlabel("$y$")
    ax[1].set_ylabel("$u_y^0(y)$")
    ax[1].legend(fontsize=8, loc="upper left")
    ins = ax[1].inset_axes([0.55, 0.12, 0.4, 0.38])
    ins.plot(d["t"], d["edge_u"], color="C3")
    ins.set_yscale("log")
    ins.set_xlabel("$t$", fontsize=7, labelpad=0)
    ins.set_ylabel("$u_y^0(L_0)$", fontsize=7, labelpad=0)
    ins.tick_params(labelsize=6)
    for j, k in enumerate(d["k"]):
        ax[2].plot(d["t"], d["amp"][:, j], color=f"C{j}", label=f"$k = {k:g}$")
    for rec in d["runs"]:
        j = int(np.argmin(np.abs(d["k"] - rec.spec.k)))
        overlay_amplitude(ax[2], rec, f"C{j}")
    nonlinear_notes(ax[2], d["runs"], loc="lower right")
    ax[2].set_yscale("log")
    ax[2].set_xlabel("$t$")
    ax[2].set_ylabel("$L_1/L_{1,0}$")
    ax[2].legend(
        fontsize=7,
        loc="upper left",
        bbox_to_anchor=(1.0, 1.0),
        title="lines: linear theory\ncircles: simulation",
        title_fontsize=6,
    )
    ins = ax[2].inset_axes([0.1, 0.6, 0.36, 0.33])
    ins.plot(d["ks"], d["omega_s"], color="k")
    ins.plot(d["most"].k, d["most"].omega, "o", color="C3", ms=3)
    ins.set_xscale("log")
    ins.set_xlabel("$k$", fontsize=7, labelpad=0)
    ins.set_ylabel(r"$\omega_S$", fontsize=7, labelpad=0)
    ins.tick_params(labelsize=6)
    for a, letter in zip(ax, "abc", strict=True):
        panel_label(a, letter)
    return fig
