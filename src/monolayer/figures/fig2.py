"""Fig. 2: edge polarisation, :math:`\\Lambda > 0`, :math:`\\alpha = \\beta = 0`.

(a) :math:`L_0(t)` for several :math:`\\Lambda` (exponential, :math:`L_0 \\sim
e^{t/(2\\Lambda)}`); (b, c) :math:`L_1(t)/L_{1,0}` at :math:`\\Lambda = 1` and :math:`8`
- linear theory (lines) and free-boundary runs (filled circles); (d, e) the instantaneous
exponent :math:`\\omega_{inst} = d\\ln L_1/dt` for the same cases.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

import monolayer as ml
from monolayer.figures.context import Context
from monolayer.figures.panels import nonlinear_notes, overlay_amplitude, panel_label

TITLE = "Edge polarisation (α = β = 0)"
LAMBDAS_A = (0.0, 1.0, 2.0, 4.0, 8.0)
CASES = {  # Lambda: (k values, t_max of the linear curves, nonlinear k, t_end full)
    1.0: ((0.1, 0.5, 1.0, 2.0, 5.0), 12.0, (0.5, 2.0), 6.0),
    8.0: ((0.1, 0.5, 1.0, 2.0, 5.0), 60.0, (1.0, 2.0), 30.0),
}


def compute(ctx: Context) -> dict:
    """Fronts, amplitudes and instantaneous rates (library) and the nonlinear runs."""
    ta = np.linspace(0.0, 40.0, ctx.pick(400, 120))
    fronts = {lam: ml.front_position(ta, lam, 0.0, 0.0, L_max=1e6).L0 for lam in LAMBDAS_A}
    out: dict = {"ta": ta, "fronts": fronts, "cases": {}}
    for lam, (ks, tmax, k_nl, t_end) in CASES.items():
        t = np.linspace(0.0, tmax, ctx.pick(500, 120))
        amp = ml.perturbation_amplitude(ks, t, lam, 0.0, 0.0, **ctx.tolerance)
        runs = [
            ctx.run(ctx.spec(lam, 0, 0, k, t_end=t_end, t_end_quick=3.0 if lam < 2 else 6.0))
            for k in ctx.pick(k_nl, k_nl[:1])
        ]
        out["cases"][lam] = {
            "t": t,
            "k": np.asarray(ks),
            "amp": amp.amplitude,
            "omega": amp.omega_inst,
            "runs": runs,
        }
    return out


def plot(d: dict) -> Figure:
    """(a) on the left, (b, c) top and (d, e) bottom of the right block."""
    fig = plt.figure(figsize=(13, 6.2), layout="constrained")
    gs = fig.add_gridspec(2, 3)
    axa = fig.add_subplot(gs[:, 0])
    for i, (lam, L0) in enumerate(d["fronts"].items()):
        axa.plot(d["ta"], L0, color=f"C{i}", label=rf"$\Lambda = {lam:g}$")
    for lam in (4.0, 8.0):
        t = d["ta"]
        L0 = d["fronts"][lam]
        axa.plot(t, L0[-1] * np.exp((t - t[-1]) / (2 * lam)), "k:", lw=0.8)
    axa.plot([], [], "k:", lw=0.8, label=r"$\propto e^{t/(2\Lambda)}$")
    axa.set_yscale("log")
    axa.set_ylim(0.8, 1e3)
    axa.set_xlabel("$t$")
    axa.set_ylabel("$L_0$")
    axa.legend(fontsize=8)
    panel_label(axa, "a")
    for col, (lam, c) in enumerate(d["cases"].items()):
        a1 = fig.add_subplot(gs[0, col + 1])
        a2 = fig.add_subplot(gs[1, col + 1])
        for j, k in enumerate(c["k"]):
            a1.plot(c["t"], c["amp"][:, j], color=f"C{j}", label=f"$k = {k:g}$")
            a2.plot(c["t"], c["omega"][:, j], color=f"C{j}")
        for rec in c["runs"]:
            j = int(np.argmin(np.abs(c["k"] - rec.spec.k)))
            overlay_amplitude(a1, rec, f"C{j}")
        nonlinear_notes(a1, c["runs"])
        a1.set_yscale("log")
        a1.set_xlabel("$t$")
        a1.set_ylabel("$L_1/L_{1,0}$")
        a1.set_title(rf"$\Lambda = {lam:g}$", fontsize=9)
        a1.legend(fontsize=7, loc="upper left")
        a2.set_xlabel("$t$")
        a2.set_ylabel(r"$\omega_{\rm inst}$")
        a2.axhline(0, color="k", lw=0.5)
        panel_label(a1, "bc"[col])
        panel_label(a2, "de"[col])
    return fig
