"""Fig. 5: contractility, :math:`\\Lambda = \\beta = 1`.

(a, b) :math:`u_y^0(y)` at several times for :math:`\\alpha = -0.9 > \\alpha_c` and
:math:`\\alpha = -1 < \\alpha_c`; (c) :math:`L_0(t)` for the expanding, critical
(:math:`\\alpha = \\alpha_c \\simeq -0.964`) and contracting cases; (d)
:math:`L_1(t)/L_{1,0}` at :math:`k = 0.1` - linear theory (lines) and free-boundary runs
(filled circles); (e-g) snapshots of :math:`|u|` of the three runs at their last time.
Added here: (h) the harmonics :math:`|a_m|(t)` of the expanding run's edge and (i) its
cosine spectrum at five times, where a secondary instability would show.
"""

from __future__ import annotations

from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.harmonics import (
    HarmonicSummary,
    catch_up,
    half_relief,
    harmonic_summary,
    linear_selection,
    mode_gains,
)
from monolayer.figures.panels import (
    draw_mode_history,
    draw_snapshot,
    draw_spectra,
    field_norm,
    nonlinear_notes,
    overlay_amplitude,
    panel_label,
    shared_colorbar,
    status_text,
)
from monolayer.figures.runner import RunRecord

TITLE = "Contractility (Λ = β = 1)"
LAMBDA, BETA, K = 1.0, 1.0, 0.1
TIMES_AB = (0.0, 5.0, 10.0, 20.0, 30.0)
#: Final time of the critical and contracting runs (ours: the paper does not state it).
T_END = 30.0
#: The expanding run goes on until its harmonics would show (Fig. 7's Lambda = 1,
#: beta = 1 panel is the same run).
T_EXPANDING = 130.0
#: How far the harmonics are projected at their linear rates (:func:`catch_up`).
T_PROJECT = 400.0


def alphas() -> dict[str, float]:
    """Expanding, critical (library alpha_c) and contracting contractility."""
    return {
        "expanding": -0.9,
        "critical": float(ml.critical_alpha(LAMBDA, BETA)),
        "contracting": -1.0,
    }


def expanding_run(ctx: Context) -> RunRecord:
    """The expanding run (alpha = -0.9, k = 0.1) to :data:`T_EXPANDING`, 41 outputs, through
    the changes of topology; shared with Fig. 7 (its Lambda = 1, beta = 1 panel)."""
    spec = ctx.spec(
        LAMBDA, BETA, -0.9, K, t_end=T_EXPANDING, t_end_quick=6.0, snapshots=True,
        n_out=ctx.pick(41, None),
    )  # fmt: skip
    return ctx.run(replace(spec, contact="merge"))


def compute(ctx: Context) -> dict:
    t = np.linspace(0.0, T_EXPANDING if not ctx.quick else 6.0, ctx.pick(500, 120))
    cases = {}
    for name, alpha in alphas().items():
        front = ml.front_position(t, LAMBDA, BETA, alpha)
        amp = ml.perturbation_amplitude([K], t, LAMBDA, BETA, alpha, **ctx.tolerance)
        if name == "expanding":
            rec = expanding_run(ctx)
        else:
            spec = ctx.spec(LAMBDA, BETA, alpha, K, t_end=T_END, t_end_quick=6.0, snapshots=True)
            rec = ctx.run(replace(spec, contact="merge"))
        cases[name] = {
            "alpha": alpha,
            "L0": front.L0,
            "amp": amp.amplitude[:, 0],
            "run": rec,
            "harmonics": harmonic_summary(rec),
        }
    profiles = {}
    for alpha in (-0.9, -1.0):
        fr = ml.front_position(np.asarray(TIMES_AB), LAMBDA, BETA, alpha)
        prof = {}
        for tb, L0 in zip(TIMES_AB, fr.L0, strict=True):
            if np.isfinite(L0):
                y = np.linspace(0.0, L0, 200)
                prof[tb] = (y, ml.base_flow(y, L0, LAMBDA, BETA, alpha)[1])
        profiles[alpha] = prof
    exp = cases["expanding"]["run"]
    h = cases["expanding"]["harmonics"]
    return {
        "t": t,
        "cases": cases,
        "profiles": profiles,
        "harmonics": h,
        "catch_up": catch_up(exp, h, T_PROJECT) if h is not None else None,
        "gains": _gains(exp, h),
    }


def _gains(rec: RunRecord, h: HarmonicSummary | None) -> dict:
    """Measured and linear growth, over the second half of the run, of the modes 2, 3, the
    largest harmonic at the end and the one nearest k_S,m."""
    if h is None:
        return {}
    last = h.last()
    if not np.isfinite(last.get("t", np.nan)):
        return {}
    modes = [2, 3, int(last["m"])]
    if np.isfinite(h.k_sm):
        modes.append(round(h.k_sm / rec.spec.k))
    t0, t1 = 0.5 * last["t"], last["t"]
    return {"t0": t0, "t1": t1, "modes": mode_gains(rec, h, sorted(set(modes)), t0, t1)}


def plot(d: dict) -> Figure:
    fig = plt.figure(figsize=(13, 13.0), layout="constrained")
    top, middle, bottom = fig.subfigures(3, 1, height_ratios=[1, 1.25, 0.85])
    axes_top = top.subplots(1, 4)
    # (e-g) one above the other: a wavelength (63 wide) at true aspect is a strip
    axes_mid = middle.subplots(3, 1)
    cm = plt.colormaps["viridis"]
    for col, (alpha, prof) in enumerate(d["profiles"].items()):
        ax = axes_top[col]
        for i, (tb, (y, u)) in enumerate(prof.items()):
            ax.plot(y, u, color=cm(i / max(1, len(prof) - 1)), label=f"$t = {tb:g}$")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xlabel("$y$")
        ax.set_ylabel("$u_y^0(y)$")
        ax.set_title(rf"$\Lambda = \beta = 1$, $\alpha = {alpha:g}$", fontsize=9)
        ax.legend(fontsize=7)
        panel_label(ax, "ab"[col])
    axc, axd = axes_top[2], axes_top[3]
    colors = {"expanding": "C0", "critical": "C2", "contracting": "C3"}
    for name, c in d["cases"].items():
        lab = rf"$\alpha = {c['alpha']:.4g}$ ({name})"
        upto = d["t"] <= (T_EXPANDING if name == "expanding" else T_END) + 1e-9
        axc.plot(d["t"][upto], c["L0"][upto], color=colors[name], label=lab)
        axd.plot(d["t"][upto], c["amp"][upto], color=colors[name], label=lab)
        rec = c["run"]
        if rec.usable:
            axc.plot(rec.t, rec.L_mean, "o", mfc="none", color=colors[name], ms=3.5)
            a = half_relief(rec) / rec.spec.amplitude
            ok = np.isfinite(a) & (a > 0)
            axd.plot(rec.t[ok], a[ok], "o", color=colors[name], ms=3.5, mec="k", mew=0.4)
        if name == "expanding":
            overlay_amplitude(axd, rec, colors[name])
            axd.lines[-1].set(marker="s", mfc="none", ms=3, mec=colors[name])
    axc.plot([], [], "ko", mfc="none", ms=3.5, label="simulation, mean front")
    axc.set_xlabel("$t$")
    axc.set_ylabel("$L_0$")
    axc.set_yscale("log")
    axc.legend(fontsize=6.5)
    axd.plot([], [], "ko", ms=3.5, label=r"runs: $\frac{1}{2}(\max y - \min y)$")
    axd.plot([], [], "ks", mfc="none", ms=3, label=r"expanding: $|a_1|$")
    axd.set_yscale("log")
    axd.set_xlabel("$t$")
    axd.set_ylabel("$L_1/L_{1,0}$ ($k = 0.1$)")
    axd.legend(fontsize=6, loc="lower right")
    nonlinear_notes(axd, [c["run"] for c in d["cases"].values()], loc="upper left", name="alpha")
    panel_label(axc, "c")
    panel_label(axd, "d")
    recs = [c["run"] for c in d["cases"].values()]
    norm = field_norm(recs, "u", log=True, decades=2.0)
    for col, (name, c) in enumerate(d["cases"].items()):
        ax = axes_mid[col]
        rec = c["run"]
        draw_snapshot(ax, rec, fields=("u",), n_wavelengths=1, norms={"u": norm})
        shown = f"{rec.t_last:.6g}" if rec.usable else "-"
        h = c["harmonics"]
        fingers = rf", {h.last()['fingers']:.0f} finger(s) per $2\pi/k$" if h else ""
        ax.set_title(
            rf"{name}, $\Lambda = \beta = 1$, $\alpha = {c['alpha']:.4g}$, $k = 0.1$, "
            rf"$t = {shown}$ ({status_text(rec)}){fingers}",
            fontsize=9,
        )
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
        panel_label(ax, "efg"[col])
    shared_colorbar(middle, list(axes_mid), "u", norm)
    axh, axi = bottom.subplots(1, 2)
    h = d["harmonics"]
    if h is not None:
        draw_mode_history(axh, h, modes=(1, 2, 3, 5))
        cu = d["catch_up"]
        if cu is not None:
            when = f"t = {cu.t:.3g}" if np.isfinite(cu.t) else f"not by t = {cu.t_max:g}"
            axh.set_title(
                rf"expanding run: harmonics ($k_m \leq 3k_{{S,m}}$); at their linear rates "
                rf"the first reaches $|a_1|$ {when} ($m = {cu.m}$)",
                fontsize=8,
            )
        axh.legend(fontsize=6.5, loc="lower right", ncol=2)
        draw_spectra(axi, h)
        axi.set_title("expanding run: edge spectrum at five times", fontsize=8)
        axi.legend(fontsize=6.5, loc="upper right")
    panel_label(axh, "h")
    panel_label(axi, "i")
    return fig


def summary(d: dict) -> list[str]:
    """Each run: status, time reached, mean front and L1 against theory; the expanding
    run's harmonics: the largest, its growth against the linear theory, and when it would
    reach the seeded mode at the linear rates."""
    lines = []
    for name, c in d["cases"].items():
        rec = c["run"]
        if not rec.usable:
            lines.append(f"{name}: no data ({rec.message})")
            continue
        L0 = float(np.interp(rec.t[-1], d["t"], c["L0"]))
        lin = float(np.interp(rec.t[-1], d["t"], c["amp"])) * rec.spec.amplitude
        events = "?" if rec.events is None else str(len(rec.events))
        h = c["harmonics"]
        a1 = h.last().get("a1", np.nan) if h is not None else abs(rec.L1_cos[-1])
        amp = half_relief(rec)[-1]
        lines.append(
            f"{name} (α = {c['alpha']:.5g}): {status_text(rec)} at t = {rec.t_last:.6g}; "
            f"{events} changes of topology; L_mean = {rec.L_mean[-1]:.4g} "
            f"(flat front {L0:.4g}); ½(max y − min y) = {amp:.4g}, |a1| = {a1:.4g} "
            f"(linear {lin:.4g})"
        )
    h, cu = d["harmonics"], d["catch_up"]
    if h is not None:
        last = h.last()
        i = int(np.flatnonzero(np.isclose(h.t, last["t"]))[0])
        m = int(last["m"])
        k_sel, gain = linear_selection(d["cases"]["expanding"]["run"], last["t"])
        lines.append(
            f"expanding, t = {last['t']:.6g}: |a1| = {last['a1']:.3g}; largest harmonic "
            f"|a_{m}| = {h.amplitudes[i, m]:.3g} (k = {h.wavenumbers[m]:.3g}; "
            f"{last['ratio']:.3g} of |a1|); fingers per 2π/k: {last['fingers']:.0f}; linear "
            f"theory amplifies k = {k_sel:.3g} most by then, {gain:.3g} times more than "
            f"k = 0.1 (k_S,m = {h.k_sm:.3g} at t = 0)"
        )
        g = d["gains"]
        if g:
            parts = [
                f"m = {mm} (k = {h.wavenumbers[mm]:.3g}): x{meas:.3g} (linear x{lin:.3g})"
                for mm, (meas, lin) in g["modes"].items()
            ]
            lines.append(
                f"expanding, growth of the harmonics from t = {g['t0']:.4g} to {g['t1']:.6g}: "
                + "; ".join(parts)
            )
        if cu is not None:
            when = f"at t = {cu.t:.4g}" if np.isfinite(cu.t) else f"not by t = {cu.t_max:g}"
            lines.append(
                f"expanding: projected at the linear rates from t = {cu.t_last:.6g}, the "
                f"first harmonic to reach |a1| is m = {cu.m} (k = {h.wavenumbers[cu.m]:.3g}), "
                f"{when}"
            )
    return lines
