"""Chebyshev-collocation base flow and growth rate: convergence, paper limits, and agreement
with the closed forms of :mod:`monolayer.baseflow` / :mod:`monolayer.linear.exact`."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import monolayer
from monolayer.linear.chebyshev import (
    TAIL_TOLERANCE,
    base_flow_chebyshev,
    edge_speed_chebyshev,
    growth_rate_chebyshev,
    solve_base_flow,
    solve_perturbation,
)


def _closed_form(name):
    """The lead's closed form ``monolayer.<name>``, or skip while it has not landed."""
    fn = getattr(monolayer, name, None)
    if fn is None:
        pytest.skip(f"monolayer.{name} not available yet")
    return fn


# ---- the paper's formulas, coded here from the paper (independent of the package) ------
def _u0_paper(y, L0, Lam, beta, alpha):
    """Paper eq. (u_flat_complete), evaluated in extended precision."""
    ld = np.longdouble
    y, L0, Lam, beta, alpha = (np.asarray(v, dtype=ld) for v in (y, L0, Lam, beta, alpha))
    s = np.sqrt(beta / 2)
    S = np.sinh(Lam * L0)
    cth = 1 / np.tanh(Lam * L0)
    r = beta / (2 * Lam**2)
    part = (alpha / (S * 2 * Lam)) * (
        np.sinh(Lam * y) / (alpha * Lam * (r - 1)) - np.sinh(2 * Lam * y) / (S * (r - 4))
    )
    hom = (
        (alpha / (np.cosh(s * L0) * 2 * s))
        * (1 - cth / (alpha * Lam * (r - 1)) + 2 * (1 + cth**2) / (r - 4))
        * np.sinh(s * y)
    )
    return part + hom


def _alpha_c_paper(Lam, beta):
    """Paper eq. (criticalalpha) exactly as printed."""
    sb, th = np.sqrt(beta), np.tanh(np.sqrt(beta / 2))
    cth, csch = 1 / np.tanh(Lam), 1 / np.sinh(Lam)
    num = 2 * (beta - 8 * Lam**2) * (sb - np.sqrt(2) * Lam * cth * th)
    den = (beta - 2 * Lam**2) * (
        np.sqrt(2) * (beta + 4 * Lam**2 * csch**2) * th - 4 * sb * Lam * cth
    )
    return num / den


# ---- base flow ---------------------------------------------------------------------------
@pytest.mark.parametrize("L0", [0.1, 1.0, 20.0])
def test_base_flow_parameter_free_limit(L0):
    """Lambda = beta = alpha = 0: p0 = y/L0, u0 = (y L0/4)(1 - y^2/(3 L0^2)) (paper eq.
    baseflow_lambda0), so dL0/dt = L0^2/6."""
    y = np.linspace(0.0, L0, 17)
    p0, u0 = base_flow_chebyshev(y, L0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(p0, y / L0, rtol=0, atol=1e-13)
    exact = y * L0 / 4 * (1 - y**2 / (3 * L0**2))
    np.testing.assert_allclose(u0, exact, rtol=0, atol=1e-13 * exact.max())
    assert edge_speed_chebyshev(L0, 0.0, 0.0, 0.0) == pytest.approx(L0**2 / 6, rel=1e-13)


GENERIC = list(
    itertools.product([0.1, 1.0, 3.0, 20.0], [0.3, 1.0, 3.7, 8.0], [0.07, 1.3, 10.0], [-0.9, -7.3])
)


def test_base_flow_matches_paper_formula():
    """Collocation (p0 solved too) against eq. u_flat_complete in long double, at generic
    parameters (the printed formula is singular at beta = 2 Lambda^2, 8 Lambda^2)."""
    worst = 0.0
    for L0, Lam, beta, alpha in GENERIC:
        sol = solve_base_flow(L0, Lam, beta, alpha)
        assert sol.tail < TAIL_TOLERANCE
        ref = _u0_paper(sol.mesh.points, L0, Lam, beta, alpha)
        err = float(np.max(np.abs(sol.u0 - ref)) / np.max(np.abs(ref)))
        worst = max(worst, err)
        np.testing.assert_allclose(
            sol.p0, np.sinh(Lam * sol.mesh.points) / np.sinh(Lam * L0), rtol=0, atol=1e-12
        )
    assert worst < 3e-12


def test_critical_alpha_of_the_paper_has_the_wrong_sign():
    """u0(L0=1) = E0 + alpha E1 vanishes at alpha_c = -E0/E1 < 0 (Sec. 4.4: alpha_c ~ -0.964
    at Lambda = beta = 1); eq. criticalalpha as printed gives +|alpha_c|."""
    for Lam, beta in [(1.0, 1.0), (1.0, 0.3), (8.0, 1.5), (3.0, 10.0), (0.5, 0.04)]:
        E0 = edge_speed_chebyshev(1.0, Lam, beta, 0.0)
        E1 = edge_speed_chebyshev(1.0, Lam, beta, 1.0) - E0
        alpha_c = -E0 / E1
        assert alpha_c < 0
        assert alpha_c == pytest.approx(-_alpha_c_paper(Lam, beta), rel=1e-11)
        assert abs(edge_speed_chebyshev(1.0, Lam, beta, alpha_c)) < 1e-13
    E0 = edge_speed_chebyshev(1.0, 1.0, 1.0, 0.0)
    E1 = edge_speed_chebyshev(1.0, 1.0, 1.0, 1.0) - E0
    assert round(-E0 / E1, 3) == -0.964


# ---- growth rate: convergence -----------------------------------------------------------
@pytest.mark.parametrize(
    "point",
    [(1.5, 1.0, 1.0, 1.0, -0.9, 0.05), (30.0, 4.0, 2.0, 0.3, -3.0, 0.01)],
    ids=["smooth", "edge-layer"],
)
def test_growth_rate_spectral_convergence(point):
    """Error against a fine solution falls geometrically with the degree per panel."""
    ref = solve_perturbation(*point, n=48).omega
    ns = np.arange(4, 15, 2) if point[0] < 10 else np.arange(8, 21, 4)
    err = np.array([abs(solve_perturbation(*point, n=n).omega - ref) / abs(ref) for n in ns])
    assert np.all(np.diff(np.log(err)) < 0)
    slope = np.polyfit(ns, np.log10(err), 1)[0]
    assert slope < -0.6  # more than 0.6 decades per degree
    assert err[-1] < 1e-10


@pytest.mark.parametrize(
    "point",
    [
        (1e-3, 20.0, 0.0, 0.0, -10.0, 0.0),
        (1e-3, 0.1, 8.0, 3.2, 0.0, 0.05),
        (100.0, 20.0, 8.0, 3.2, -10.0, 0.05),
        (100.0, 0.1, 0.0, 0.0, 0.0, 0.0),
        (5.0, 20.0, 0.0, 0.0, -1.0, 0.0),
    ],
)
def test_adaptive_solution_is_resolved_and_stable(point):
    """Adaptive degree meets the tail tolerance; refining further changes omega < 1e-10."""
    sol = solve_perturbation(*point)
    assert sol.tail < TAIL_TOLERANCE
    finer = solve_perturbation(*point, n=sol.n + 16).omega
    scale = max(abs(sol.omega), abs(point[4]) / 2)
    assert abs(finer - sol.omega) < 1e-10 * scale


# ---- growth rate: the paper's numbers at Lambda = beta = alpha = 0, L0 = 1 -------------
def test_long_wave_limit_one_third():
    w = [growth_rate_chebyshev(k, 1.0, 0.0, 0.0, 0.0) for k in (1e-3, 2e-3)]
    assert w[0] == pytest.approx(1.0 / 3.0, abs=1e-5)
    # omega - 1/3 = O(k^2)
    assert (w[1] - 1 / 3) / (w[0] - 1 / 3) == pytest.approx(4.0, rel=1e-3)


def test_most_amplified_wavenumber():
    res = minimize_scalar(
        lambda k: -growth_rate_chebyshev(k, 1.0, 0.0, 0.0, 0.0), bracket=(1.0, 1.5, 2.0), tol=1e-8
    )
    assert abs(res.x - 1.48) < 0.01  # paper: k ~ 1.48
    assert -res.fun > growth_rate_chebyshev(1e-3, 1.0, 0.0, 0.0, 0.0)


def test_short_wave_decay_like_one_over_k():
    ks = np.array([100.0, 200.0, 400.0])
    w = np.array([growth_rate_chebyshev(k, 1.0, 0.0, 0.0, 0.0) for k in ks])
    assert np.polyfit(np.log(ks), np.log(w), 1)[0] == pytest.approx(-1.0, abs=0.01)


# ---- agreement with the closed forms --------------------------------------------------
def _awkward_betas(Lam):
    """beta = 0, the resonances beta = Lambda^2, 2 Lambda^2, 8 Lambda^2, and two generic."""
    return sorted({b for b in (0.0, 0.3, 3.2, Lam**2, 2 * Lam**2, 8 * Lam**2) if b <= 10.0})


def test_base_flow_and_edge_speed_match_closed_forms():
    base_flow = _closed_form("base_flow")
    edge_speed = _closed_form("edge_speed")
    worst_u, worst_e = 0.0, 0.0
    for L0, Lam, alpha in itertools.product([0.1, 1.0, 20.0], [0.0, 1.0, 8.0], [0.0, -1.0, -10.0]):
        for beta in _awkward_betas(Lam):
            sol = solve_base_flow(L0, Lam, beta, alpha)
            y = sol.mesh.points.ravel()
            p_ref, u_ref = (np.asarray(v) for v in base_flow(y, L0, Lam, beta, alpha))
            scale = np.max(np.abs(u_ref))
            worst_u = max(worst_u, float(np.max(np.abs(sol.u0.ravel() - u_ref)) / scale))
            assert np.max(np.abs(sol.p0.ravel() - p_ref)) < 1e-12
            e = float(edge_speed(L0, Lam, beta, alpha))
            worst_e = max(worst_e, abs(sol.edge_speed - e) / max(abs(e), abs(alpha) / 2))
    assert worst_u < 1e-10
    assert worst_e < 1e-10


def _growth_rate_disagreements(Lambdas):
    growth_rate = _closed_form("growth_rate")
    bad = []
    for k, L0, Lam, alpha in itertools.product(
        [1e-3, 0.5, 1.48, 10.0, 100.0], [0.1, 1.0, 20.0], Lambdas, [0.0, -1.0, -10.0]
    ):
        for beta, Ca in itertools.product(_awkward_betas(Lam), [0.0, 0.05]):
            w = growth_rate_chebyshev(k, L0, Lam, beta, alpha, Ca)
            ref = float(growth_rate(k, L0, Lam, beta, alpha, Ca))
            tol = 1e-8 * max(abs(ref), abs(alpha) / 2) + 1e-12
            if not abs(w - ref) <= tol:
                bad.append((k, L0, Lam, beta, alpha, Ca, w, ref))
    return bad


def test_growth_rate_matches_closed_form_on_awkward_grid():
    """|Δω| <= 1e-8 max(|ω|, |α|/2) + 1e-12 (absolute where ω ~ 0; α/2 = u0'(L0) is the
    term B(L0) cancels) for Lambda > 0, at beta = 0 and the resonances."""
    bad = _growth_rate_disagreements([1.0, 8.0])
    assert not bad, f"{len(bad)} disagree, e.g. (k, L0, Λ, β, α, Ca, cheb, closed) = {bad[:4]}"


def test_growth_rate_matches_closed_form_at_lambda_zero():
    """As above at Lambda = 0 (the closed form's small-Lambda branch)."""
    bad = _growth_rate_disagreements([0.0])
    assert not bad, f"{len(bad)} disagree, e.g. (k, L0, Λ, β, α, Ca, cheb, closed) = {bad[:4]}"


def test_critical_alpha_matches_closed_form():
    """alpha_c(Lambda, beta; L0) = -E0/E1 from two collocation edge speeds."""
    critical_alpha = _closed_form("critical_alpha")
    for L0, Lam in itertools.product([0.1, 1.0, 20.0], [0.0, 1.0, 8.0]):
        for beta in [0.04, *_awkward_betas(Lam)[1:]]:
            E0 = edge_speed_chebyshev(L0, Lam, beta, 0.0)
            E1 = edge_speed_chebyshev(L0, Lam, beta, 1.0) - E0
            assert float(critical_alpha(Lam, beta, L0)) == pytest.approx(-E0 / E1, rel=1e-10)
