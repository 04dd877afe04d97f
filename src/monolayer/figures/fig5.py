"""Fig. 5: contractility, :math:`\\Lambda = \\beta = 1`.

(a, b) :math:`u_y^0(y)` at several times for :math:`\\alpha = -0.9 > \\alpha_c` and
:math:`\\alpha = -1 < \\alpha_c`; (c) :math:`L_0(t)` for the expanding, critical
(:math:`\\alpha = \\alpha_c \\simeq -0.964`) and contracting cases; (d)
:math:`L_1(t)/L_{1,0}` at :math:`k = 0.1` - linear theory (lines) and free-boundary runs
(filled circles); (e-g) snapshots of :math:`|u|` of the three runs at their last time.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import (
    draw_snapshot,
    nonlinear_notes,
    overlay_amplitude,
    panel_label,
)

TITLE = "Contractility (Lambda = beta = 1)"
LAMBDA, BETA, K = 1.0, 1.0, 0.1
TIMES_AB = (0.0, 5.0, 10.0, 20.0, 30.0)
T_END = 30.0


def alphas() -> dict[str, float]:
    """Expanding, critical (library alpha_c) and contracting contractility."""
    return {
        "expanding": -0.9,
        "critical": float(ml.critical_alpha(LAMBDA, BETA)),
        "contracting": -1.0,
    }


def compute(ctx: Context) -> dict:
    t = np.linspace(0.0, T_END, ctx.pick(400, 120))
    cases = {}
    for name, alpha in alphas().items():
        front = ml.front_position(t, LAMBDA, BETA, alpha)
        amp = ml.perturbation_amplitude([K], t, LAMBDA, BETA, alpha, **ctx.tolerance)
        rec = ctx.run(
            ctx.spec(LAMBDA, BETA, alpha, K, t_end=T_END, t_end_quick=6.0, snapshots=True)
        )
        cases[name] = {"alpha": alpha, "L0": front.L0, "amp": amp.amplitude[:, 0], "run": rec}
    profiles = {}
    for alpha in (-0.9, -1.0):
        fr = ml.front_position(np.asarray(TIMES_AB), LAMBDA, BETA, alpha)
        prof = {}
        for tb, L0 in zip(TIMES_AB, fr.L0, strict=True):
            if np.isfinite(L0):
                y = np.linspace(0.0, L0, 200)
                prof[tb] = (y, ml.base_flow(y, L0, LAMBDA, BETA, alpha)[1])
        profiles[alpha] = prof
    return {"t": t, "cases": cases, "profiles": profiles}


def plot(d: dict) -> Figure:
    fig = plt.figure(figsize=(13, 9.6), layout="constrained")
    gs = fig.add_gridspec(2, 1, height_ratios=[1, 1.25])
    top, bottom = fig.add_subfigure(gs[0]), fig.add_subfigure(gs[1])
    axes_top = top.subplots(1, 4)
    # (e-g) one above the other: a wavelength (63 wide) at true aspect is a strip
    axes_bottom = bottom.subplots(3, 1)
    cm = plt.colormaps["viridis"]
    for col, (alpha, prof) in enumerate(d["profiles"].items()):
        ax = axes_top[col]
        for i, (tb, (y, u)) in enumerate(prof.items()):
            ax.plot(y, u, color=cm(i / max(1, len(prof) - 1)), label=f"$t = {tb:g}$")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("$y$")
        ax.set_ylabel("$u_y^0(y)$")
        ax.set_title(rf"$\alpha = {alpha:g}$", fontsize=9)
        ax.legend(fontsize=7)
        panel_label(ax, "ab"[col])
    axc, axd = axes_top[2], axes_top[3]
    colors = {"expanding": "C0", "critical": "C2", "contracting": "C3"}
    for name, c in d["cases"].items():
        lab = rf"$\alpha = {c['alpha']:.4g}$ ({name})"
        axc.plot(d["t"], c["L0"], color=colors[name], label=lab)
        axd.plot(d["t"], c["amp"], color=colors[name], label=lab)
        rec = c["run"]
        if rec.usable:
            axc.plot(rec.t, rec.L_mean, "o", mfc="none", color=colors[name], ms=4)
        overlay_amplitude(axd, rec, colors[name])
    axc.plot([], [], "ko", mfc="none", ms=4, label="simulation, mean front")
    axc.set_xlabel("$t$")
    axc.set_ylabel("$L_0$")
    axc.set_yscale("log")
    axc.legend(fontsize=7)
    axd.set_yscale("log")
    axd.set_xlabel("$t$")
    axd.set_ylabel("$L_1/L_{1,0}$ ($k = 0.1$)")
    nonlinear_notes(axd, [c["run"] for c in d["cases"].values()], loc="upper left", name="alpha")
    panel_label(axc, "c")
    panel_label(axd, "d")
    for col, (name, c) in enumerate(d["cases"].items()):
        ax = axes_bottom[col]
        rec = c["run"]
        draw_snapshot(ax, rec, fields=("u",), n_wavelengths=1, fig=bottom)
        shown = rec.t_last if rec.usable else float("nan")
        ax.set_title(rf"{name}, $\alpha = {c['alpha']:.4g}$, $t = {shown:.4g}$", fontsize=9)
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
        panel_label(ax, "efg"[col])
    return fig
