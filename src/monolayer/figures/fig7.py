"""Fig. 7: snapshots in the :math:`(\\Lambda, \\beta)` plane at :math:`k = 0.1`.

Top row :math:`\\Lambda = 8`, :math:`\\alpha = -1`; bottom row :math:`\\Lambda = 1`,
:math:`\\alpha = -0.9` (both above :math:`\\alpha_c`, so the tissue spreads); columns
:math:`\\beta = 0, 0.1, 1`. Colour: :math:`|u|`. The paper's times are printed in its
panel labels, which the text does not give; ours are stated in each title. Added here:
(g) the largest harmonic of each run's edge over its seeded mode against time, and (h)
the edge spectra at the last time, where the secondary instability would show.
"""

from __future__ import annotations

from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures import fig5
from monolayer.figures.context import Context
from monolayer.figures.harmonics import catch_up, harmonic_summary, linear_selection, mode_gains
from monolayer.figures.panels import (
    draw_snapshot,
    field_norm,
    panel_label,
    shared_colorbar,
    status_text,
)

TITLE = "Snapshots in the (Λ, β) plane, k = 0.1"
K = 0.1
ROWS = ((8.0, -1.0), (1.0, -0.9))  # Lambda, alpha
BETAS = (0.0, 0.1, 1.0)
#: Final times (ours; the paper's are in its panel labels): as long as the machine allows,
#: to where the harmonics would show. (Lambda, beta) = (1, 1) is Fig. 5's expanding run.
T_END = {
    (8.0, 0.0): 60.0,
    (8.0, 0.1): 130.0,
    (8.0, 1.0): 150.0,
    (1.0, 0.0): 20.0,
    (1.0, 0.1): 40.0,
    (1.0, 1.0): fig5.T_EXPANDING,
}
T_PROJECT = 400.0


def compute(ctx: Context) -> dict:
    runs = {}
    for lam, alpha in ROWS:
        for b in BETAS:
            if (lam, b, alpha) == (fig5.LAMBDA, fig5.BETA, -0.9):
                rec = fig5.expanding_run(ctx)
            else:
                spec = ctx.spec(
                    lam, b, alpha, K, t_end=T_END[(lam, b)], t_end_quick=4.0, snapshots=True,
                    n_out=ctx.pick(41, None),
                )  # fmt: skip
                rec = ctx.run(replace(spec, contact="merge"))
            h = harmonic_summary(rec)
            gains = {}
            if h is not None and np.isfinite(h.last().get("t", np.nan)):
                last = h.last()
                modes = sorted(
                    {2, int(last["m"])} | ({round(h.k_sm / K)} if np.isfinite(h.k_sm) else set())
                )
                gains = mode_gains(rec, h, modes, 0.5 * last["t"], last["t"])
            runs[(lam, b)] = {
                "alpha": alpha,
                "alpha_c": float(ml.critical_alpha(lam, b)),
                "run": rec,
                "harmonics": h,
                "gains": gains,
                "catch_up": catch_up(rec, h, T_PROJECT) if h is not None else None,
            }
    return {"runs": runs}


def plot(d: dict) -> Figure:
    # one panel a row: a wavelength (63 wide) at true aspect is a strip
    fig = plt.figure(figsize=(13, 14.0), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[3.2, 1.0])
    n = len(ROWS) * len(BETAS)
    axes = top.subplots(n, 1)
    recs = [item["run"] for item in d["runs"].values()]
    norm = field_norm(recs, "u", log=True, decades=3.0)
    letters = iter("abcdef")
    for r, (lam, _alpha) in enumerate(ROWS):
        for c, b in enumerate(BETAS):
            ax = axes[r * len(BETAS) + c]
            item = d["runs"][(lam, b)]
            rec = item["run"]
            draw_snapshot(ax, rec, fields=("u",), n_wavelengths=1, norms={"u": norm})
            shown = f"{rec.t_last:.6g}" if rec.usable else "-"
            h = item["harmonics"]
            fingers = f", {h.last()['fingers']:.0f} finger(s) per $2\\pi/k$" if h else ""
            ax.set_title(
                rf"$\Lambda = {lam:g}$, $\beta = {b:g}$, $\alpha = {item['alpha']:g}$"
                rf" ($\alpha_c = {item['alpha_c']:.3f}$), $t = {shown}$ ({status_text(rec)})"
                + fingers,
                fontsize=8,
            )
            ax.set_xlabel("$x$")
            ax.set_ylabel("$y$")
            panel_label(ax, next(letters))
    shared_colorbar(top, list(axes), "u", norm, shrink=0.5)
    axg, axh = bottom.subplots(1, 2)
    styles = {0.0: "-", 0.1: "--", 1.0: ":"}
    for (lam, b), item in d["runs"].items():
        h = item["harmonics"]
        if h is None:
            continue
        color = "C3" if lam == 8.0 else "C0"
        lab = rf"$\Lambda = {lam:g}$, $\beta = {b:g}$"
        axg.plot(h.t, h.ratio, styles[b], marker="o", ms=2.5, color=color, label=lab)
        last = h.last()
        if np.isfinite(last.get("t", np.nan)):
            i = int(np.flatnonzero(np.isclose(h.t, last["t"]))[0])
            band = (np.arange(h.wavenumbers.size) >= 1) & (h.wavenumbers <= h.k_max)
            axh.plot(
                h.wavenumbers[band] / h.k_sm,
                h.amplitudes[i, band] / h.amplitudes[i, 1],
                styles[b],
                color=color,
                lw=0.9,
                label=lab + f", t = {last['t']:.6g}",
            )
    axg.axhline(1.0, color="k", lw=0.5)
    axg.set_yscale("log")
    axg.set_xlabel("$t$")
    axg.set_ylabel(r"$\max_{m \geq 2}|a_m| \,/\, |a_1|$")
    axg.set_title(r"largest harmonic ($k_m = mk \leq 3k_{S,m}$) over the seeded mode", fontsize=8)
    if axg.get_legend_handles_labels()[0]:
        axg.legend(fontsize=6.5, ncol=2)
    axh.axvline(1.0, color="k", ls="--", lw=0.7)
    axh.set_yscale("log")
    axh.set_xlabel(r"$k_m / k_{S,m}$")
    axh.set_ylabel(r"$|a_m| / |a_1|$")
    axh.set_title(r"edge spectrum at the last time ($k_{S,m}$ dashed)", fontsize=8)
    if axh.get_legend_handles_labels()[0]:
        axh.legend(fontsize=6.5)
    panel_label(axg, "g")
    panel_label(axh, "h")
    return fig


def summary(d: dict) -> list[str]:
    """Each panel's run: status, time reached, changes of topology, mean front and L1
    against theory; its harmonics, their growth against linear theory, and when the first
    would reach the seeded mode at the linear rates."""
    lines = []
    for (lam, b), item in d["runs"].items():
        rec, h = item["run"], item["harmonics"]
        if not rec.usable:
            lines.append(f"Λ = {lam:g}, β = {b:g}: no data ({rec.message})")
            continue
        s = rec.spec
        L0 = float(
            ml.front_position(np.array([0.0, rec.t_last]), lam, b, s.alpha, L_max=1e6).L0[-1]
        )
        lin = float(
            ml.perturbation_amplitude([K], np.array([0.0, rec.t_last]), lam, b, s.alpha).amplitude[
                -1, 0
            ]
        )
        events = "?" if rec.events is None else str(len(rec.events))
        text = (
            f"Λ = {lam:g}, β = {b:g}, α = {s.alpha:g}: {status_text(rec)} at "
            f"t = {rec.t_last:.6g}, "
            f"{events} changes of topology; L_mean = {rec.L_mean[-1]:.4g} (flat front {L0:.4g}), "
            f"L1/L1,0 = {rec.L1[-1] / s.amplitude:.4g} (linear {lin:.4g})"
        )
        if h is not None and np.isfinite(h.last().get("t", np.nan)):
            last = h.last()
            k_sel, gain = linear_selection(rec, last["t"])
            text += (
                f"; largest harmonic |a_{last['m']:.0f}|/|a1| = {last['ratio']:.3g} "
                f"(k = {h.wavenumbers[int(last['m'])]:.3g}), {last['fingers']:.0f} finger(s) "
                f"per 2π/k; linear theory amplifies k = {k_sel:.3g} most by then, "
                f"{gain:.3g} times more than k = 0.1 (k_S,m = {h.k_sm:.3g} at t = 0)"
            )
            if item["gains"]:
                text += "; growth over the second half: " + ", ".join(
                    f"m = {m} x{meas:.3g} (linear x{linr:.3g})"
                    for m, (meas, linr) in item["gains"].items()
                )
            cu = item["catch_up"]
            if cu is not None:
                text += (
                    f"; at the linear rates m = {cu.m} reaches |a1| at t = {cu.t:.4g}"
                    if np.isfinite(cu.t)
                    else f"; at the linear rates no harmonic reaches |a1| by t = {cu.t_max:g} "
                    f"(m = {cu.m} gets to {cu.ratio:.2g} of it)"
                )
        elif rec.t.size:
            text += "; no spectrum of the last edge (the edge does not span the cell)"
        lines.append(text)
    return lines
