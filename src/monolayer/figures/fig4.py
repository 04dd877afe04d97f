"""Fig. 4: substrate friction, :math:`\\alpha = 0`.

(a, b) :math:`L_0(t)` for several :math:`\\beta` at :math:`\\Lambda = 1, 8` (linear growth
at :math:`V = 1/(\\beta + \\sqrt{2\\beta}\\Lambda)`, dotted); (c, d) :math:`L_1(t)/L_{1,0}`
at :math:`\\beta = 0.1` - linear theory (lines) and free-boundary runs (filled circles);
(e, f) snapshots of the edge in the nonlinear regime, :math:`|u|` (left wavelength) and
:math:`|p|` (right), for :math:`\\Lambda = 1, k = 0.25, t = 31.613` and
:math:`\\Lambda = 8, k = 0.5, t = 116.960`.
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

TITLE = "Substrate friction (alpha = 0)"
BETAS = (0.0, 0.01, 0.1, 0.5, 1.0)
BETA = 0.1
CASES = {  # Lambda: (k values, snapshot k, snapshot time = t_max of the panel)
    1.0: ((0.1, 0.25, 0.5, 1.0, 2.0), 0.25, 31.613),
    8.0: ((0.1, 0.5, 1.0, 2.0, 5.0), 0.5, 116.960),
}
# initial amplitude of the snapshot runs, as examples/fig4e.toml and fig4f.toml: from 1e-2 the
# trough pinches off (a finite-time singularity at Ca = 0) long before the paper's times
SNAPSHOT_L10 = 1e-3


def compute(ctx: Context) -> dict:
    """Fronts, V, amplitudes (library) and the two snapshot runs (also the circles)."""
    ta = np.linspace(0.0, 60.0, ctx.pick(400, 120))
    out: dict = {"ta": ta, "fronts": {}, "cases": {}}
    for lam in CASES:
        out["fronts"][lam] = {b: ml.front_position(ta, lam, b, 0.0, L_max=1e6).L0 for b in BETAS}
        out["fronts"][lam]["V"] = {b: float(ml.long_time_speed(lam, b)) for b in BETAS if b}
    for lam, (ks, k_snap, t_snap) in CASES.items():
        t = np.linspace(0.0, t_snap, ctx.pick(500, 150))
        amp = ml.perturbation_amplitude(ks, t, lam, BETA, 0.0, **ctx.tolerance)
        quick_t = 5.0 if lam < 2 else 10.0
        rec = ctx.run(
            ctx.spec(
                lam,
                BETA,
                0.0,
                k_snap,
                t_end=t_snap,
                t_end_quick=quick_t,
                snapshots=True,
                amplitude=SNAPSHOT_L10,
            )
        )
        out["cases"][lam] = {
            "t": t,
            "k": np.asarray(ks),
            "amp": amp.amplitude,
            "run": rec,
            "t_snap": t_snap,
        }
    return out


def plot(d: dict) -> Figure:
    fig = plt.figure(figsize=(13, 8.6), layout="constrained")
    gs = fig.add_gridspec(3, 2, height_ratios=[1, 1, 0.6])  # (e, f): true-aspect strips
    for col, (lam, fr) in enumerate(d["fronts"].items()):
        ax = fig.add_subplot(gs[0, col])
        t = d["ta"]
        for i, b in enumerate(BETAS):
            ax.plot(t, fr[b], color=f"C{i}", label=rf"$\beta = {b:g}$")
            if b:
                V = fr["V"][b]
                ax.plot(t, fr[b][-1] + V * (t - t[-1]), ":", color=f"C{i}", lw=0.9)
        ax.plot([], [], "k:", lw=0.9, label=r"slope $V = 1/(\beta + \sqrt{2\beta}\Lambda)$")
        ax.set_ylim(0.0, 1.15 * float(np.nanmax(fr[BETAS[1]])))
        ax.set_xlabel("$t$")
        ax.set_ylabel("$L_0$")
        ax.set_title(rf"$\Lambda = {lam:g}$, $\alpha = 0$", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        panel_label(ax, "ab"[col])
    for col, (lam, c) in enumerate(d["cases"].items()):
        ax = fig.add_subplot(gs[1, col])
        for j, k in enumerate(c["k"]):
            ax.plot(c["t"], c["amp"][:, j], color=f"C{j}", label=f"$k = {k:g}$")
        rec = c["run"]
        j = int(np.argmin(np.abs(c["k"] - rec.spec.k)))
        overlay_amplitude(ax, rec, f"C{j}")
        nonlinear_notes(ax, [rec])
        ax.set_yscale("log")
        ax.set_xlabel("$t$")
        ax.set_ylabel("$L_1/L_{1,0}$")
        ax.set_title(rf"$\Lambda = {lam:g}$, $\beta = {BETA:g}$", fontsize=9)
        ax.legend(fontsize=7, loc="upper left")
        panel_label(ax, "cd"[col])
        ax = fig.add_subplot(gs[2, col])
        draw_snapshot(ax, rec, fields=("u", "p"), n_wavelengths=2, fig=fig)
        shown = rec.t_last if rec.usable else float("nan")
        # the label goes into the title: the equal-aspect snapshot is narrower than its title
        ax.set_title(
            rf"$\bf({'ef'[col]})$  $\Lambda = {lam:g}$, $k = {rec.spec.k:g}$, "
            rf"$L_{{1,0}} = {rec.spec.amplitude:g}$" + "\n"
            rf"$t = {shown:.5g}$ (paper: $t = {c['t_snap']:.5g}$)",
            fontsize=9,
        )
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
    return fig
