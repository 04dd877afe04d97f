"""The paper's quantitative statements next to the values our library computes.

:func:`compute_statements` evaluates every checkable number or trend stated in the paper's
captions and Secs. 3-4 with the library (nothing is typed in) and marks each ``agree`` or
``differ`` with the reason; :func:`nonlinear_statements` adds the linear-versus-simulation
comparisons of the runs behind Figs. 1c, 2b,c, 4c,d and 5d; :func:`statements_markdown`
renders the table that ``docs/gallery.md`` reproduces (``monolayer figures --statements``).
"""

from __future__ import annotations

import warnings

import numpy as np

import monolayer as ml
from monolayer.figures.runner import RunRecord

__all__ = [
    "compute_statements",
    "nonlinear_statements",
    "printed_alpha_c",
    "secondary_growth_statements",
    "statements_markdown",
]


def printed_alpha_c(Lambda: float, beta: float) -> float:
    """The paper's eq. (criticalalpha) evaluated exactly as printed."""
    sb, s2 = np.sqrt(beta), np.sqrt(2.0)
    num = 2 * (beta - 8 * Lambda**2) * (sb - s2 * Lambda / np.tanh(Lambda) * np.tanh(sb / s2))
    den = (beta - 2 * Lambda**2) * (
        s2 * (beta + 4 * Lambda**2 / np.sinh(Lambda) ** 2) * np.tanh(sb / s2)
        - 4 * sb * Lambda / np.tanh(Lambda)
    )
    return float(num / den)


def _row(fig: str, statement: str, paper: str, ours: str, agree: bool, note: str = "") -> dict:
    return {
        "figure": fig,
        "statement": statement,
        "paper": paper,
        "ours": ours,
        "verdict": "agree" if agree else "differ",
        "note": note,
    }


def _monotone(a: np.ndarray, axis: int, sign: int) -> bool:
    d = np.diff(a, axis=axis) * sign
    return bool(np.all(d[np.isfinite(d)] > -1e-12))


def compute_statements() -> list[dict]:
    """Every checkable statement of the paper, with our value and a verdict."""
    rows: list[dict] = []
    # --- Fig. 1 ---------------------------------------------------------------------------
    fr = ml.front_position(np.linspace(0, 5.5, 56), 0, 0, 0)
    err = float(np.max(np.abs(fr.L0 * (1 - fr.t / 6) - 1)))
    t_est = ml.front_position([0.0, 7.0], 0, 0, 0).t_singular
    t_sing = float("nan") if t_est is None else float(t_est)
    rows.append(
        _row(
            "1a",
            "L0(t) = (1 - t/6)^-1, singular at t = 6",
            "t* = 6",
            f"t* = {t_sing:.6f}; max rel. dev. from (1-t/6)^-1 on [0, 5.5]: {err:.1e}",
            abs(t_sing - 6) < 1e-3 and err < 1e-8,
        )
    )
    w0 = float(ml.growth_rate(1e-4, 1.0, 0, 0, 0))
    rows.append(
        _row(
            "1c",
            "omega(k -> 0) = 1/3 (Lambda = alpha = beta = 0)",
            "1/3",
            f"omega(1e-4) = {w0:.6f}",
            abs(w0 - 1 / 3) < 1e-4,
        )
    )
    mu = ml.LinearStability(ml.Parameters(0, 0, 0)).most_unstable()
    rows.append(
        _row(
            "1c",
            "omega_S has its maximum at k ~ 1.48",
            "k_S,m ~ 1.48",
            f"k_S,m = {mu.k:.4f}, omega_S,m = {mu.omega:.4f}",
            abs(mu.k - 1.48) < 0.01,
            f"{100 * (mu.k / 1.48 - 1):+.1f} % (ours rounds to 1.47; within the "
            "paper's two-digit precision of a value read off a curve)",
        )
    )
    k_hi = np.array([100.0, 200.0])
    w_hi = ml.growth_rate(k_hi, 1.0, 0, 0, 0)
    slope = float(np.log(w_hi[1] / w_hi[0]) / np.log(2.0))
    rows.append(
        _row(
            "1c",
            "beyond the maximum omega_S decreases as k^-1",
            "slope -1",
            f"d ln omega/d ln k at k = 100-200: {slope:.4f}; k omega -> "
            f"{float(k_hi[1] * w_hi[1]):.4f} (9/8 = 1.125)",
            abs(slope + 1) < 0.01,
        )
    )
    t = np.array([4.0, 5.9])
    a = ml.perturbation_amplitude([0.01, 0.05], t, 0, 0, 0).amplitude
    rel = np.abs(a[:, 1] / a[:, 0] - 1)
    rows.append(
        _row(
            "1c",
            "for k <~ 0.05, L1(t) is independent of k except close to t = 6",
            "independent",
            f"L1(k=0.05)/L1(k=0.01) - 1 = {rel[0]:.1e} at t = 4, {rel[1]:.1e} at t = 5.9",
            bool(rel[0] < 0.02 and rel[1] > rel[0]),
        )
    )
    # --- Fig. 2 ---------------------------------------------------------------------------
    for lam in (1.0, 8.0):
        tt = np.linspace(0, 40 * lam, 4001)
        f = ml.front_position(tt, lam, 0, 0, L_max=1e12)
        ok = np.isfinite(f.L0) & (f.L0 > 1e2)
        rate = np.gradient(np.log(f.L0[ok]), tt[ok])[-10] * 2 * lam
        rows.append(
            _row(
                "2a",
                f"L0 ~ exp(t/(2 Lambda)), Lambda = {lam:g}",
                "2 Lambda d ln L0/dt -> 1",
                f"{rate:.5f} (at L0 > 100)",
                abs(rate - 1) < 0.01,
            )
        )
    # --- Fig. 3 ---------------------------------------------------------------------------
    lam_grid = np.linspace(0, 8, 81)
    mp = ml.most_unstable_map(lam_grid, [0.0], alpha=0.0)
    km, wm = mp.k_max.values[:, 0], mp.omega_max.values[:, 0]
    rows.append(
        _row(
            "3b,c",
            "omega_S,m decreases and k_S,m increases monotonically with Lambda",
            "monotone",
            f"omega_S,m {wm[0]:.3f} -> {wm[-1]:.3f}, k_S,m {km[0]:.3f} -> "
            f"{km[-1]:.3f} on Lambda = 0..8 (81 points)",
            _monotone(wm, 0, -1) and _monotone(km, 0, +1),
        )
    )
    k = np.geomspace(1e-2, 30, 60)
    lines = []
    ok_all = True
    coincide = []
    for lam in (1.0, 2.0, 4.0, 8.0):
        ls = ml.LinearStability(ml.Parameters(lam, 0, 0))
        lt = ls.long_time_rate(k)
        mu_l = ls.most_unstable()
        j = int(np.nanargmax(lt.omega))
        lines.append(
            f"Lambda={lam:g}: max omega_L = {lt.omega[j]:.3f} at k = {k[j]:.3g} "
            f"vs omega_S,m = {mu_l.omega:.3f}"
        )
        ok_all &= bool(lt.omega[j] > mu_l.omega and k[j] < 0.5)
        i10 = int(np.argmin(np.abs(k - 10)))
        ws10 = float(ls.short_time_rate(k[i10]))
        coincide.append(abs(lt.omega[i10] / ws10 - 1))
    rows.append(
        _row(
            "3a",
            "at long time the maximum growth is at k << 1 and exceeds omega_S,m for every Lambda",
            "omega_L,max > omega_S,m",
            "; ".join(lines),
            ok_all,
        )
    )
    rows.append(
        _row(
            "3a",
            "omega_S and omega_L coincide for k >~ 5-10",
            "coincide",
            f"|omega_L/omega_S - 1| at k = 10: max {max(coincide):.1e} over Lambda = 1, 2, 4, 8",
            max(coincide) < 0.05,
        )
    )
    ws = np.array([ml.growth_rate(k, 1.0, lam, 0, 0) for lam in (0, 1, 2, 4, 8)])
    rows.append(
        _row(
            "3a",
            "omega_S decreases monotonically with Lambda for every k",
            "monotone",
            "checked on k = 0.01..30 at Lambda = 0, 1, 2, 4, 8",
            _monotone(ws, 0, -1),
        )
    )
    # --- Fig. 4 ---------------------------------------------------------------------------
    parts = []
    good = True
    for lam in (1.0, 8.0):
        for b in (0.1, 1.0):
            V = float(ml.long_time_speed(lam, b))
            tt = np.array([0.0, 4000.0, 4001.0])
            f = ml.front_position(tt, lam, b, 0.0)
            v_num = float(f.L0[2] - f.L0[1])
            parts.append(f"(Lambda={lam:g}, beta={b:g}): dL0/dt = {v_num:.5f}, V = {V:.5f}")
            good &= abs(v_num / V - 1) < 0.01
    rows.append(
        _row(
            "4a,b",
            "L0 grows linearly at V = 1/(beta + sqrt(2 beta) Lambda)",
            "V",
            "; ".join(parts) + " (at t = 4000)",
            good,
        )
    )
    parts, good = [], True
    for lam in (1.0, 8.0):
        m0 = ml.LinearStability(ml.Parameters(lam, 0, 0)).most_unstable()
        m1 = ml.LinearStability(ml.Parameters(lam, 0.1, 0)).most_unstable()
        parts.append(
            f"Lambda={lam:g}: omega_S,m {m0.omega:.4f} -> {m1.omega:.4f}, "
            f"k_S,m {m0.k:.3f} -> {m1.k:.3f}"
        )
        good &= bool(m1.omega < m0.omega and m1.k > m0.k)
    rows.append(
        _row(
            "4c,d",
            "friction (beta = 0.1) stabilises and shifts k_S,m to larger k",
            "omega down, k up",
            "; ".join(parts),
            good,
        )
    )
    tt = np.linspace(0, 31.613, 400)
    amp = ml.perturbation_amplitude([0.1], tt, 1.0, 0.1, 0.0)
    late = tt > 10
    rows.append(
        _row(
            "4c",
            "for k = 0.1 the amplitude almost reaches a plateau (linear theory)",
            "plateau",
            f"omega_inst falls from {amp.omega_inst[0, 0]:.3f} to "
            f"{np.min(amp.omega_inst[late, 0]):.3f} (t > 10); L1 grows only x"
            f"{amp.amplitude[-1, 0] / amp.amplitude[np.argmax(late), 0]:.2f} "
            "from t = 10 to 31.6",
            np.min(amp.omega_inst[late, 0]) < 0.05,
            "the secondary growth after the plateau is nonlinear (needs the full run)",
        )
    )
    # --- Figs. 5, 6 -----------------------------------------------------------------------
    ac = float(ml.critical_alpha(1.0, 1.0))
    rows.append(
        _row(
            "5c",
            "alpha_c ~ -0.964 at Lambda = beta = 1 (text)",
            "-0.964",
            f"{ac:.5f}",
            abs(ac + 0.964) < 5e-4,
        )
    )
    pr = printed_alpha_c(1.0, 1.0)
    rows.append(
        _row(
            "eq. criticalalpha",
            "printed closed form of alpha_c",
            "formula",
            f"evaluates to {pr:+.5f} = -alpha_c",
            False,
            "sign erratum: the printed formula is -alpha_c at every (Lambda, beta) "
            "(docs/model.md section 4); the text's -0.964 is right",
        )
    )
    u_m09 = float(ml.edge_speed(1.0, 1.0, 1.0, -0.9))
    u_m1 = float(ml.edge_speed(1.0, 1.0, 1.0, -1.0))
    rows.append(
        _row(
            "5a,b",
            "the edge velocity u0(L0) can be negative (alpha = -1 retracts, -0.9 spreads)",
            "sign change",
            f"u0(L0=1) = {u_m09:+.4f} (alpha=-0.9), {u_m1:+.4f} (alpha=-1)",
            u_m09 > 0 > u_m1,
        )
    )
    ymax = []
    for lam in (1.0, 8.0):
        y = np.linspace(0, 1, 20001)
        u = ml.base_flow(y, 1.0, lam, 1.0, -0.9)[1]
        ymax.append(float(y[np.argmax(u)]))
    rows.append(
        _row(
            "5a",
            "with contractility u0 peaks inside the bulk: between edge and "
            "middle for Lambda ~ 1, near the edge (y_max ~ 1/Lambda from it) for "
            "large Lambda",
            "y_max ~ 1/Lambda",
            f"L0 = 1, beta = 1, alpha = -0.9: y_max = {ymax[0]:.3f} (Lambda = 1), "
            f"{ymax[1]:.3f} (Lambda = 8; 1 - y_max = {1 - ymax[1]:.3f}, "
            f"1/Lambda = 0.125)",
            0.3 < ymax[0] < 0.9 and ymax[1] > 0.8,
        )
    )
    tt = np.linspace(0, 30, 601)
    a1 = ml.perturbation_amplitude([0.1], tt, 1.0, 1.0, -1.0).amplitude[:, 0]
    i = int(np.nanargmax(a1))
    rows.append(
        _row(
            "5d",
            "contracting case: L1 first grows, then decays at long time",
            "grows then decays",
            f"k = 0.1: peak L1/L1,0 = {a1[i]:.2f} at t = {tt[i]:.1f}, {a1[-1]:.2f} at t = 30",
            bool(0 < i < len(tt) - 1),
        )
    )
    lam_g = np.linspace(0, 8, 81)
    beta_g = np.linspace(0, 10, 101)
    AC = ml.critical_alpha(lam_g[:, None], beta_g[None, :])
    rows.append(
        _row(
            "6",
            "|alpha_c| decreases with beta for every Lambda and increases with "
            "Lambda for every beta; alpha_c -> 0 as beta -> infinity",
            "monotone, -> 0",
            f"monotone on Lambda = 0..8 x beta = 0..10; alpha_c(1, 1e4) = "
            f"{float(ml.critical_alpha(1.0, 1e4)):.4f}",
            _monotone(np.abs(AC), 1, -1)
            and _monotone(np.abs(AC[1:]), 0, +1)
            and abs(float(ml.critical_alpha(1.0, 1e4))) < 0.05,
        )
    )
    # --- Fig. 8 ---------------------------------------------------------------------------
    big = np.geomspace(3.2, 100.0, 31)
    lam3 = np.array([0.0, 1.0, 8.0])
    m8 = ml.most_unstable_map(lam3, big, alpha=-1.0)
    w8 = m8.omega_max.values
    first_neg = [
        f"beta ~ {big[np.argmax(w8[i] < 0)]:.3g} (Lambda = {lam3[i]:g})"
        if np.any(w8[i] < 0)
        else f"none up to 100 (Lambda = {lam3[i]:g})"
        for i in range(lam3.size)
    ]
    m8r = ml.most_unstable_map(np.linspace(0, 8, 41), np.linspace(0, 3.2, 41), alpha=-1.0)
    wmin_range = float(np.nanmin(m8r.omega_max.values))
    rows.append(
        _row(
            "8c",
            "alpha = -1: for large beta omega_S,m becomes negative (all modes decay)",
            "omega_S,m < 0",
            f"min omega_S,m = {wmin_range:.4f} for beta "
            f"<= 3.2; first negative at {', '.join(first_neg)}",
            bool(np.any(w8 < 0)),
            "holds, but only beyond the beta range our Fig. 8 shows (0-3.2); the "
            "paper's axis range is not stated in its text",
        )
    )
    m80 = ml.most_unstable_map(np.linspace(0, 8, 41), np.linspace(0, 3.2, 41), alpha=0.0)
    inc0 = _monotone(m80.k_max.values, 0, 1) and _monotone(m80.k_max.values, 1, 1)
    k1 = m8r.k_max.values
    inc1_beta = _monotone(k1, 1, 1)
    bad_lam = [float(b) for j, b in enumerate(m8r.beta.values) if not _monotone(k1[:, j], 0, 1)]
    i_min = int(np.argmin(k1[:, 0]))
    rows.append(
        _row(
            "8b,d",
            "k_S,m increases with beta and with Lambda",
            "increasing",
            f"alpha = 0: {'monotone in both' if inc0 else 'not monotone'}; "
            f"alpha = -1: {'monotone' if inc1_beta else 'not monotone'} in beta, "
            + (
                "monotone in Lambda"
                if not bad_lam
                else f"not monotone in Lambda for beta <= {max(bad_lam):.2g} (at beta = 0 "
                f"k_S,m has a minimum {k1[i_min, 0]:.3f} at Lambda = "
                f"{float(m8r.Lambda.values[i_min]):.2g})"
            ),
            inc0 and inc1_beta and not bad_lam,
            ""
            if not bad_lam
            else "the paper states the trend in words only; with "
            "contractility our k_S,m first decreases with Lambda at small Lambda, "
            "then increases",
        )
    )
    # --- Fig. 0 ---------------------------------------------------------------------------
    # The caption prints T = 1 kPa, a misprint for T = 0.1 kPa (docs/model.md section 5).
    caption = dict(ell=100, mu=1e4, h=5, Lc=12.5, zeta=-2.8, xi=1.5)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ml.ParameterRangeWarning)
        phys = ml.PhysicalParameters(T=0.1, **caption)
        printed = ml.PhysicalParameters(T=1.0, **caption).to_dimensionless()
    p = phys.to_dimensionless()
    a_c = float(ml.critical_alpha(p.Lambda, p.beta))
    rows.append(
        _row(
            "0",
            "caption and text: Lambda = 8, beta = 1.5, alpha = -1.4 from the listed physical "
            "values",
            "alpha = -1.4",
            f"Lambda = {p.Lambda:g}, beta = {p.beta:g}, alpha = zeta h/(ell T) = {p.alpha:g} "
            f"with T = 0.1 kPa; alpha_c(8, 1.5) = {a_c:.4f}, so the layer spreads",
            bool(np.isclose(p.alpha, -1.4) and p.alpha > a_c),
            "the caption's T = 1 kPa is a misprint for T = 0.1 kPa (docs/model.md section 5): "
            f"as printed it gives alpha = {printed.alpha:g}",
        )
    )
    u_edge, u_1 = (
        np.array([float(ml.edge_speed(L0, p.Lambda, p.beta, p.alpha)) for L0 in L0s])
        * phys.velocity_scale
        for L0s in ([2.0, 3.0, 4.0], [1.0])
    )
    t18 = 18 / phys.time_scale
    L0_18 = float(np.asarray(ml.front_position([0.0, t18], p.Lambda, p.beta, p.alpha).L0)[-1])
    rows.append(
        _row(
            "0",
            "edge cells move at ~25 +- 5 um/h (experiments the text compares with)",
            "25 +- 5 um/h",
            f"flat-front edge speed {u_edge.min():.0f}-{u_edge.max():.0f} um/h at L0 = 2-4; "
            f"18 h = t {t18:.0f}, when L0 = {L0_18:.3g}",
            bool(np.all((u_edge >= 20) & (u_edge <= 30))),
            f"time unit mu h/(ell T) = {60 * phys.time_scale:.2g} min, velocity unit "
            f"{phys.velocity_scale:.0f} um/h (T = 0.1 kPa); the front starts slowly "
            f"({u_1[0]:.1f} um/h at L0 = 1: alpha is close to alpha_c)",
        )
    )
    return rows


def nonlinear_statements(records: list[tuple[str, RunRecord]], mode: str) -> list[dict]:
    """Linear theory against each usable free-boundary run, in the linear regime.

    ``records`` pairs each run with the figure it belongs to (``("fig4", rec)``). The
    comparison is over the output times before the edge's amplitude first reaches 0.1
    (small amplitude: :math:`|L_1|` and half the edge's relief, which sees the harmonics
    too, both below 0.1); the linear value comes from :func:`monolayer.perturbation_amplitude`
    at the run's times.
    """
    from monolayer.figures.harmonics import half_relief

    rows = []
    seen = set()
    for fig, rec in records:
        s = rec.spec
        key = s.key()
        if key in seen or not rec.usable or s.random_modes or s.amplitude == 0:
            continue  # random modes: no single-mode linear reference
        seen.add(key)
        lin = ml.perturbation_amplitude([s.k], rec.t, s.Lambda, s.beta, s.alpha, s.Ca).amplitude[
            :, 0
        ]
        nl = rec.amplitude_ratio()
        size = np.fmax(np.abs(nl * s.amplitude), half_relief(rec))
        small = np.cumprod(np.isfinite(nl) & np.isfinite(lin) & (size < 0.1)).astype(bool)
        if small.sum() < 2:
            continue
        dev = float(np.max(np.abs(nl[small] / lin[small] - 1)))
        rows.append(
            _row(
                f"{fig[3:]} (sim.)",
                f"simulation L1 follows linear theory in the linear regime ({s.label()})",
                "agreement",
                f"max |L1_sim/L1_lin - 1| = {dev:.2e} over t <= {rec.t[small][-1]:.3g} "
                f"({mode} mode, {rec.status})",
                dev < 0.05,
                "" if dev < 0.05 else "coarse quick-mode numerics" if mode == "quick" else "",
            )
        )
    return rows


def secondary_growth_statements(records: list[tuple[str, RunRecord]], mode: str) -> list[dict]:
    """Sec. 4.3 on Figs. 4(c, d): for k = 0.1 the linear amplitude almost plateaus, but in
    the simulations "after the plateau, L1 increases with a larger slope than its short-time
    growth rate". Checked on every Fig. 4 run at k = 0.1: where its amplitude
    (:func:`~monolayer.figures.harmonics.half_relief`, half the trough-to-crest height, which
    sees every harmonic) leaves the linear theory by 10 %, and its mean growth rate after
    that against omega_S(0.1)."""
    from monolayer.figures.harmonics import linear_departure

    rows = []
    for fig, rec in records:
        s = rec.spec
        if fig != "fig4" or not np.isclose(s.k, 0.1) or not rec.usable:
            continue
        dep = linear_departure(rec)
        if dep is None:
            continue
        omega_s = float(ml.LinearStability(s.params).short_time_rate([s.k])[0])
        if np.isfinite(dep.t):
            ours = (
                f"Lambda = {s.Lambda:g}: L1 = (max y - min y)/2 leaves linear theory (10 %) at "
                f"t = {dep.t:.3g}, then grows at {dep.rate:.3f} on average to t = "
                f"{dep.t_last:.6g}, at most {dep.max_rate:.3f} between outputs (omega_S(0.1) = "
                f"{omega_s:.3f}); L1/L1_lin = {dep.ratio:.3g} at the end"
            )
            agree = dep.ratio > 1 and dep.max_rate > omega_s
        else:
            ours = (
                f"Lambda = {s.Lambda:g}: L1 = (max y - min y)/2 within 10 % of linear theory "
                f"up to t = {dep.t_last:.6g} (L1/L1_lin = {dep.ratio:.3g})"
            )
            agree = False
        rows.append(
            _row(
                f"4{'c' if s.Lambda < 2 else 'd'} (sim.)",
                "k = 0.1: after the linear plateau L1 grows with a larger slope than its "
                "short-time growth rate (secondary instability)",
                "rate > omega_S",
                ours + f" ({mode} mode, {rec.status})",
                agree,
                ""
                if agree
                else "grows beyond linear theory, but not faster than omega_S"
                if np.isfinite(dep.t) and dep.ratio > 1
                else "not seen by the run's final time",
            )
        )
    return rows


def statements_markdown(rows: list[dict]) -> str:
    """A Markdown table of the statements (``|`` in cells escaped)."""

    def esc(x: str) -> str:
        return str(x).replace("|", "\\|")

    out = [
        "| Fig. | The paper says | Paper | Ours (computed) | Verdict | Reason / note |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        v = "**agree**" if r["verdict"] == "agree" else "**differ**"
        out.append(
            f"| {esc(r['figure'])} | {esc(r['statement'])} | {esc(r['paper'])} | "
            f"{esc(r['ours'])} | {v} | {esc(r['note'])} |"
        )
    return "\n".join(out) + "\n"
