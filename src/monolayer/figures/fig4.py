"""Fig. 4: substrate friction, :math:`\\alpha = 0`.

(a, b) :math:`L_0(t)` for several :math:`\\beta` at :math:`\\Lambda = 1, 8` (linear growth
at :math:`V = 1/(\\beta + \\sqrt{2\\beta}\\Lambda)`, dotted); (c, d) :math:`L_1(t)/L_{1,0}`
at :math:`\\beta = 0.1` - linear theory (lines) and free-boundary runs (filled circles),
among them :math:`k = 0.1`, whose amplitude almost reaches a plateau in linear theory;
(e, f) snapshots of the edge in the nonlinear regime, :math:`|u|` (left wavelength) and
:math:`|p|` (right), for :math:`\\Lambda = 1, k = 0.25, t = 31.613` and
:math:`\\Lambda = 8, k = 0.5, t = 116.960`. Added here: (g) the run of (e) from a ten
times larger initial amplitude, through the changes of topology of its edge; (h) the
harmonics of every run, :math:`\\max_{m \\ge 2}|a_m|/|a_1|` of the edge's cosine series.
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
    crest_prominences,
    half_relief,
    harmonic_summary,
    linear_departure,
    linear_selection,
)
from monolayer.figures.panels import (
    draw_snapshot,
    field_norm,
    nonlinear_notes,
    overlay_amplitude,
    panel_label,
    shared_colorbar,
    status_text,
)
from monolayer.figures.runner import RunRecord

TITLE = "Substrate friction (α = 0)"
BETAS = (0.0, 0.01, 0.1, 0.5, 1.0)
BETA = 0.1
CASES = {  # Lambda: (k values, snapshot k, snapshot time = t_max of the panel)
    1.0: ((0.1, 0.25, 0.5, 1.0, 2.0), 0.25, 31.613),
    8.0: ((0.1, 0.5, 1.0, 2.0, 5.0), 0.5, 116.960),
}
# initial amplitude of the snapshot runs, as examples/fig4e.toml and fig4f.toml: from 1e-2 the
# trough of (e) closes on the mirror at t = 19.9, a finite-time singularity at Ca = 0 ...
SNAPSHOT_L10 = 1e-3
# ... through which (g) goes on, its troughs sealed at the mirror (contact = "merge")
CONTINUATION_L10 = 1e-2
#: The wavenumber whose linear amplitude almost reaches a plateau, and how long it is run:
#: past the paper's time at Lambda = 1, so that its growth after the plateau shows.
K_PLATEAU = 0.1
T_PLATEAU = {1.0: 40.0, 8.0: 116.960}
T_QUICK = {1.0: 5.0, 8.0: 10.0}


def compute(ctx: Context) -> dict:
    """Fronts, V, amplitudes (library), the snapshot runs, the L10 = 1e-2 continuation and
    the k = 0.1 runs (all through the changes of topology), their harmonics."""
    ta = np.linspace(0.0, 60.0, ctx.pick(400, 120))
    out: dict = {"ta": ta, "fronts": {}, "cases": {}}
    for lam in CASES:
        out["fronts"][lam] = {b: ml.front_position(ta, lam, b, 0.0, L_max=1e6).L0 for b in BETAS}
        out["fronts"][lam]["V"] = {b: float(ml.long_time_speed(lam, b)) for b in BETAS if b}
    for lam, (ks, k_snap, t_snap) in CASES.items():
        snap = _run(ctx, lam, k_snap, t_snap, SNAPSHOT_L10)
        plateau = _run(ctx, lam, K_PLATEAU, T_PLATEAU[lam], 0.01)
        cont = _run(ctx, lam, k_snap, t_snap, CONTINUATION_L10) if lam == 1.0 else None
        t = np.linspace(0.0, max(t_snap, T_PLATEAU[lam]), ctx.pick(500, 150))
        amp = ml.perturbation_amplitude(ks, t, lam, BETA, 0.0, **ctx.tolerance)
        runs = {"snapshot": snap, "plateau": plateau, **({"continuation": cont} if cont else {})}
        out["cases"][lam] = {
            "t": t,
            "k": np.asarray(ks),
            "amp": amp.amplitude,
            "runs": runs,
            "harmonics": {name: harmonic_summary(r) for name, r in runs.items()},
            "t_snap": t_snap,
            "omega_S": float(
                ml.LinearStability(ml.Parameters(lam, BETA, 0.0)).short_time_rate([K_PLATEAU])[0]
            ),
        }
    return out


def _run(ctx: Context, lam: float, k: float, t_end: float, amplitude: float) -> RunRecord:
    """A run of the figure, through the changes of topology (41 outputs at k = 0.1)."""
    spec = ctx.spec(
        lam, BETA, 0.0, k, t_end=t_end, t_end_quick=T_QUICK[lam], snapshots=True,
        amplitude=amplitude, n_out=ctx.pick(41, None) if k == K_PLATEAU else None,
    )  # fmt: skip
    return ctx.run(replace(spec, contact="merge"))


def _snapshot_title(letter: str, rec: RunRecord, t_paper: float, extra: str = "") -> str:
    shown = f"{rec.t_last:.6g}" if rec.usable else "-"
    events = "" if rec.events is None else f", {len(rec.events)} changes of topology"
    return (
        rf"$\bf({letter})$  $\Lambda = {rec.spec.Lambda:g}$, $\beta = {rec.spec.beta:g}$, "
        rf"$k = {rec.spec.k:g}$, $L_{{1,0}} = {rec.spec.amplitude:g}${extra}" + "\n"
        rf"$t = {shown}$ (paper: $t = {t_paper:.5g}$; {status_text(rec)}){events}"
    )


def _amplitudes(ax, c: dict, lam: float) -> None:
    """(c, d): linear curves, the snapshot run (|a_1|) and the k = 0.1 run (its amplitude
    half_relief filled, the cosine amplitude |a_1| open)."""
    for j, k in enumerate(c["k"]):
        ax.plot(c["t"], c["amp"][:, j], color=f"C{j}", label=f"$k = {k:g}$")
    snap, plateau = c["runs"]["snapshot"], c["runs"]["plateau"]
    j = int(np.argmin(np.abs(c["k"] - snap.spec.k)))
    overlay_amplitude(ax, snap, f"C{j}")
    j0 = int(np.argmin(np.abs(c["k"] - K_PLATEAU)))
    if plateau.usable:
        a = half_relief(plateau) / plateau.spec.amplitude
        ok = np.isfinite(a) & (a > 0)
        ax.plot(plateau.t[ok], a[ok], "o", color=f"C{j0}", ms=4, mec="k", mew=0.4, zorder=5)
        ac = np.abs(plateau.L1_cos) / plateau.spec.amplitude
        ok = np.isfinite(ac) & (ac > 0)
        ax.plot(plateau.t[ok], ac[ok], "s", mfc="none", color=f"C{j0}", ms=3.5, mew=0.8)
    ax.plot([], [], "ko", ms=4, label=r"runs: $|a_1|$; $k = 0.1$: $\frac{1}{2}(\max y - \min y)$")
    ax.plot([], [], "ks", mfc="none", ms=3.5, label=r"$k = 0.1$: $|a_1|$ (seeded mode)")
    nonlinear_notes(ax, [snap, plateau])
    ax.set_yscale("log")
    ax.set_xlabel("$t$")
    ax.set_ylabel("$L_1/L_{1,0}$")
    ax.set_title(rf"$\Lambda = {lam:g}$, $\beta = {BETA:g}$, $\alpha = 0$", fontsize=9)
    ax.legend(fontsize=6.5, loc="upper left", ncol=2)


def _harmonics(ax, d: dict) -> None:
    """(h): the largest harmonic over the seeded mode against time, every run."""
    styles = {"snapshot": "-", "continuation": "--", "plateau": ":"}
    for lam, c in d["cases"].items():
        for name, h in c["harmonics"].items():
            if h is None:
                continue
            rec = c["runs"][name]
            last = h.last()
            ax.plot(
                h.t,
                h.ratio,
                styles[name],
                marker="o",
                ms=2.5,
                color="C0" if lam == 1.0 else "C3",
                label=rf"$\Lambda = {lam:g}$, $k = {rec.spec.k:g}$, $L_{{1,0}} = "
                rf"{rec.spec.amplitude:g}$: fingers {last.get('fingers', float('nan')):.0f}",
            )
    ax.axhline(1.0, color="k", lw=0.5)
    ax.set_yscale("log")
    ax.set_xlabel("$t$")
    ax.set_ylabel(r"$\max_{m \geq 2}|a_m| \,/\, |a_1|$")
    ax.set_title(
        r"harmonics of the edge ($k_m = mk \leq 3k_{S,m}$); fingers per $2\pi/k$ at the end",
        fontsize=8,
    )
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=6, loc="lower right")


def plot(d: dict) -> Figure:
    fig = plt.figure(figsize=(13, 12.5), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[2.0, 1.35])
    axes = top.subplots(2, 2)
    for col, (lam, fr) in enumerate(d["fronts"].items()):
        ax = axes[0, col]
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
        _amplitudes(axes[1, col], c, lam)
        panel_label(axes[1, col], "cd"[col])
    snaps = [c["runs"]["snapshot"] for c in d["cases"].values()]
    cont = d["cases"][1.0]["runs"].get("continuation")
    shown = snaps + ([cont] if cont is not None else [])
    norms = {"u": field_norm(shown, "u"), "p": field_norm(shown, "p")}
    grid = bottom.subplots(2, 2)
    (ax_e, ax_f), (ax_g, ax_h) = grid
    for ax, rec, c, letter in zip((ax_e, ax_f), snaps, d["cases"].values(), "ef", strict=True):
        draw_snapshot(ax, rec, fields=("u", "p"), n_wavelengths=2, norms=norms)
        ax.set_title(_snapshot_title(letter, rec, c["t_snap"]), fontsize=8.5)
    if cont is not None:
        draw_snapshot(ax_g, cont, fields=("u", "p"), n_wavelengths=2, norms=norms)
        ax_g.set_title(
            _snapshot_title("g", cont, d["cases"][1.0]["t_snap"], ", through topology changes"),
            fontsize=8.5,
        )
    for ax in (ax_e, ax_f, ax_g):
        ax.set_xlabel("$x$")
        ax.set_ylabel("$y$")
    _harmonics(ax_h, d)
    panel_label(ax_h, "h")
    for name in ("u", "p"):
        shared_colorbar(bottom, [ax_e, ax_f, ax_g, ax_h], name, norms[name])
    return fig


def _fmt(x: float) -> str:
    return f"{x:.3g}" if np.isfinite(x) else "-"


def summary(d: dict) -> list[str]:
    """Measured numbers of the runs: time reached, changes of topology, amplitudes, the
    harmonics and the fingers at the end, the k = 0.1 growth after the linear plateau."""
    lines = []
    for lam, c in d["cases"].items():
        for name, rec in c["runs"].items():
            h: HarmonicSummary | None = c["harmonics"][name]
            if not rec.usable:
                lines.append(f"{rec.spec.label()}: no data ({rec.message})")
                continue
            ev = rec.event_counts()
            events = (
                "changes of topology not recorded"
                if rec.events is None
                else f"{len(rec.events)} changes of topology"
                + (f" from t = {rec.first_event():.4g} (" if rec.events else "")
                + ", ".join(f"{n} {kind}" for kind, n in ev.items())
                + (")" if rec.events else "")
            )
            last = h.last() if h is not None else {}
            m, harm = last.get("m", 0), _fmt(last.get("harmonic", np.nan))
            lines.append(
                f"Λ = {lam:g}, k = {rec.spec.k:g}, L₁,₀ = {rec.spec.amplitude:g} ({name}): "
                f"{status_text(rec)} at t = {rec.t_last:.6g}; {events}; "
                f"final L1 = {rec.L1[-1]:.4g}, "
                f"|a1| = {_fmt(last.get('a1', np.nan))}, L_mean = {rec.L_mean[-1]:.4g}; "
                f"largest harmonic |a_{m:.0f}| = {harm}"
                f" ({_fmt(last.get('ratio', np.nan))} of |a1|); "
                f"fingers per 2π/k: {last.get('fingers', float('nan')):.0f} at the end"
                + (f", at most {np.nanmax(h.fingers):.0f}" if h is not None else "")
                + "; crest prominences / relief: "
                + ", ".join(f"{p:.3g}" for p in crest_prominences(rec))
            )
        plateau = c["runs"]["plateau"]
        if plateau.usable:
            lines.append(_plateau_line(lam, plateau, c))
    return lines


def _plateau_line(lam: float, rec: RunRecord, c: dict) -> str:
    """Growth of the k = 0.1 run's amplitude (half its relief) against linear theory: where
    the two part (10 %), and its mean growth rate after that, against omega_S(0.1)."""
    dep = linear_departure(rec)
    if dep is None:
        return f"Λ = {lam:g}, k = 0.1: no comparison"
    text = (
        f"Λ = {lam:g}, k = 0.1: amplitude ½(max y − min y) = {dep.ratio:.4g} × linear theory "
        f"at t = {dep.t_last:.6g}"
    )
    k_sel, gain = linear_selection(rec, dep.t_last)
    text += (
        f"; linear theory amplifies k = {k_sel:.3g} most by then, {gain:.3g} times more "
        "than k = 0.1"
    )
    if np.isfinite(dep.t):
        text += (
            f"; it leaves linear theory (by 10 %) at t = {dep.t:.4g}, then grows at "
            f"{dep.rate:.3g} on average to the end (at most {dep.max_rate:.3g} between outputs), "
            f"against ω_S(0.1) = {c['omega_S']:.3g}"
        )
    else:
        text += "; within 10 % of linear theory throughout"
    return text
