"""Flat-front base flow: closed form vs independent collocation, ODE residual, limits,
continuity across the resonance lines, critical contractility and front kinematics."""

import numpy as np
import pytest
from scipy.optimize import brentq

from monolayer import (
    Parameters,
    base_flow,
    critical_alpha,
    edge_speed,
    front_position,
    long_time_speed,
    wetting_state,
)
from monolayer.linear.chebyshev import base_flow_chebyshev
from monolayer.numerics.chebyshev import chebyshev_points, differentiation_matrices

# (L0, Lambda, beta, alpha): generic points, both resonance lines and the limits.
CASES = [
    (1.0, 0.0, 0.0, 0.0),
    (1.0, 1.0, 1.0, -0.9),
    (1.3, 1.0, 2.0, -0.7),  # beta = 2 Lambda^2
    (1.3, 1.0, 8.0, -0.7),  # beta = 8 Lambda^2
    (0.1, 8.0, 0.04, -10.0),
    (20.0, 8.0, 3.2, -0.25),
    (5.0, 1e-9, 0.5, -1.0),
    (2.0, 3.0, 1e-10, -2.0),
    (0.7, 0.5, 0.5, 0.3),  # beta = 2 Lambda^2 again, extensile
]


@pytest.mark.parametrize("L0, Lambda, beta, alpha", CASES)
def test_closed_form_matches_chebyshev_collocation(L0, Lambda, beta, alpha):
    y = np.linspace(0.0, L0, 9)
    p_cf, u_cf = base_flow(y, L0, Lambda, beta, alpha)
    p_ch, u_ch = base_flow_chebyshev(y, L0, Lambda, beta, alpha)
    scale = np.max(np.abs(u_ch))
    np.testing.assert_allclose(p_cf, p_ch, rtol=0, atol=1e-12)
    np.testing.assert_allclose(u_cf, u_ch, rtol=0, atol=1e-10 * scale)
    # Two closed-form code paths: profile (complex-step divided differences) and edge
    # speed (analytic-derivative divided differences, compiled).
    assert edge_speed(L0, Lambda, beta, alpha) == pytest.approx(u_cf[-1], rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("L0, Lambda, beta, alpha", CASES[:6])
def test_closed_form_solves_the_ode(L0, Lambda, beta, alpha):
    """Residual of 2u'' - beta u - alpha (p^2)' + p with spectral derivatives."""
    n = 80
    y = chebyshev_points(n, 0.0, L0)
    D1, D2 = differentiation_matrices(n, 2, 0.0, L0)
    p, u = base_flow(y, L0, Lambda, beta, alpha)
    residual = 2 * D2 @ u - beta * u - alpha * D1 @ (p * p) + p
    scale = 1 + np.max(np.abs(2 * D2 @ u))
    if Lambda * L0 < 30:  # resolved by 81 points
        assert np.max(np.abs(residual)) < 1e-8 * scale
        np.testing.assert_allclose(D2 @ p, Lambda**2 * p, atol=1e-8 * (1 + Lambda**2))
    # Boundary conditions: u(0) = 0, p(0) = 0, p(L0) = 1, 2 u'(L0) = alpha.
    i_edge = int(np.argmax(y))
    i_mid = int(np.argmin(y))
    assert u[i_mid] == 0.0 and p[i_mid] == 0.0
    assert p[i_edge] == pytest.approx(1.0, abs=1e-14)
    if Lambda * L0 < 30:
        assert 2 * (D1 @ u)[i_edge] == pytest.approx(alpha, abs=1e-8 * scale)


def test_parameter_free_limit():
    y = np.linspace(0, 2.0, 7)
    p, u = base_flow(y, 2.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(p, y / 2.0, atol=1e-15)
    np.testing.assert_allclose(u, y * 2.0 / 4 * (1 - y**2 / 12.0), atol=1e-15)
    L = np.array([0.1, 1.0, 3.0])
    np.testing.assert_allclose(edge_speed(L, 0, 0, 0), L**2 / 6, rtol=1e-14)


@pytest.mark.parametrize("Lambda", [0.3, 1.0, 8.0])
def test_frictionless_kinematics(Lambda):
    L = np.array([0.1, 1.0, 4.0, 20.0])
    expected = L / np.tanh(Lambda * L) / (2 * Lambda) - 1 / (2 * Lambda**2)
    np.testing.assert_allclose(edge_speed(L, Lambda, 0.0, 0.0), expected, rtol=1e-11)


@pytest.mark.parametrize("Lambda, beta", [(1.0, 0.1), (8.0, 0.1), (1.0, 1.0), (8.0, 3.2)])
def test_long_time_speed(Lambda, beta):
    V = 1 / (beta + np.sqrt(2 * beta) * Lambda)
    assert long_time_speed(Lambda, beta) == pytest.approx(V, rel=1e-15)
    # The edge speed approaches V exponentially in L0 (screening length sqrt(2/beta)).
    assert edge_speed(400.0, Lambda, beta, 0.0) == pytest.approx(V, rel=1e-10)
    gaps = np.abs(edge_speed(np.array([0.5, 1.0, 2.0]), Lambda, beta, 0.0) - V)
    assert np.all(np.diff(gaps) < 0) and gaps[0] > 1e-3  # approached, not constant


@pytest.mark.parametrize("ratio", [2.0, 8.0])
@pytest.mark.parametrize("Lambda", [0.5, 1.0, 3.0])
def test_smooth_across_resonance_lines(ratio, Lambda):
    """No jump at beta = ratio * Lambda^2: the values at (1 -+ 1e-6) and on the line lie on
    one smooth curve (second difference at rounding level)."""
    b0 = ratio * Lambda**2
    betas = b0 * np.array([1 - 1e-6, 1.0, 1 + 1e-6])
    for L0, alpha in [(1.0, -0.9), (3.0, 0.0)]:
        u = edge_speed(L0, Lambda, betas, alpha)
        assert np.all(np.isfinite(u))
        first = np.diff(u)
        assert abs(first[1] - first[0]) < 1e-12 * max(1.0, abs(u[1]))
        _, prof = base_flow(np.array([0.3 * L0, L0]), L0, Lambda, betas[:, None], alpha)
        assert np.all(np.isfinite(prof))
        np.testing.assert_allclose(prof[:, 1], u, rtol=1e-12, atol=1e-15)
        assert abs(prof[2, 0] - 2 * prof[1, 0] + prof[0, 0]) < 1e-12 * max(1, abs(prof[1, 0]))
        # And the collocation solution agrees on the line itself.
        _, u_ch = base_flow_chebyshev(np.array([L0]), L0, Lambda, b0, alpha)
        assert u[1] == pytest.approx(u_ch[0], rel=1e-10, abs=1e-13)


def test_limits_lambda_and_beta_to_zero_are_continuous():
    for L0 in (0.5, 2.0):
        base = edge_speed(L0, 0.0, 0.0, -0.3)
        for small in (1e-12, 1e-8, 1e-5):
            assert edge_speed(L0, small, 0.0, -0.3) == pytest.approx(base, rel=1e-9)
            assert edge_speed(L0, 0.0, small, -0.3) == pytest.approx(base, rel=10 * small)


def _printed_alpha_c(Lambda, beta):
    """Eq. (criticalalpha) exactly as printed in the paper."""
    sb, s2 = np.sqrt(beta), np.sqrt(2.0)
    num = 2 * (beta - 8 * Lambda**2) * (sb - s2 * Lambda / np.tanh(Lambda) * np.tanh(sb / s2))
    den = (beta - 2 * Lambda**2) * (
        s2 * (beta + 4 * Lambda**2 / np.sinh(Lambda) ** 2) * np.tanh(sb / s2)
        - 4 * sb * Lambda / np.tanh(Lambda)
    )
    return num / den


def test_critical_alpha_value_and_sign_erratum():
    ac = float(critical_alpha(1.0, 1.0))
    assert ac == pytest.approx(-0.964, abs=5e-4)  # the paper's text
    assert edge_speed(1.0, 1.0, 1.0, ac) == pytest.approx(0.0, abs=1e-14)
    root = brentq(lambda a: edge_speed(1.0, 1.0, 1.0, a), -5.0, 0.0, xtol=1e-14)
    assert ac == pytest.approx(root, rel=1e-12)
    # The printed closed form has the opposite overall sign.
    for Lambda, beta in [(1.0, 1.0), (8.0, 0.1), (2.0, 3.2), (1.0, 0.04)]:
        assert _printed_alpha_c(Lambda, beta) == pytest.approx(
            -float(critical_alpha(Lambda, beta)), rel=1e-10
        )


def test_critical_alpha_root_find_and_limits():
    Lambda = np.array([0.0, 1.0, 1.0, 1.0, 2.0, 8.0])
    beta = np.array([0.0, 2.0, 8.0, 1e-12, 8.0, 1.0])  # includes both resonance lines
    ac = critical_alpha(Lambda, beta)
    assert np.all(np.isfinite(ac)) and np.all(ac < 0)
    for a, lam, b in zip(ac, Lambda, beta, strict=True):
        root = brentq(lambda x, lam=lam, b=b: edge_speed(1.0, lam, b, x), -50.0, 0.0, xtol=1e-14)
        assert a == pytest.approx(root, rel=1e-10)
    # alpha_c -> 0 as beta -> infinity; |alpha_c| decreases with beta, increases with Lambda.
    betas = np.array([0.04, 0.4, 4.0, 40.0, 4e4])
    acb = critical_alpha(1.0, betas)
    assert np.all(np.diff(np.abs(acb)) < 0) and abs(acb[-1]) < 0.02
    acl = critical_alpha(np.array([1.0, 2.0, 4.0, 8.0]), 1.0)
    assert np.all(np.diff(np.abs(acl)) > 0)


def test_wetting_state():
    ac = float(critical_alpha(1.0, 1.0))
    assert wetting_state(Parameters(1.0, 1.0, -0.9)) == "spreading"
    assert wetting_state(Parameters(1.0, 1.0, -1.0)) == "retracting"
    assert wetting_state(Parameters(1.0, 1.0, ac)) == "critical"


def test_front_blow_up_at_t6():
    t = np.linspace(0, 5.9, 60)
    res = front_position(t, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(res.L0, 1 / (1 - t / 6), rtol=1e-9)
    late = front_position([1.0, 6.0, 7.0], 0.0, 0.0, 0.0)
    assert late.status == "blow-up" and late.event == "blow-up"
    assert late.t_singular == pytest.approx(6.0, abs=1e-5)
    assert np.isnan(late.L0[1:]).all() and np.isfinite(late.L0[0])
    assert np.asarray(late).shape == (3,)


def test_front_exponential_spreading_without_friction():
    Lambda = 8.0
    t = np.array([150.0, 160.0])
    L = front_position(t, Lambda, 0.0, 0.0, L_max=1e12).L0
    assert np.log(L[1] / L[0]) / 10.0 == pytest.approx(1 / (2 * Lambda), rel=1e-3)


def test_front_retracts_below_critical_contractility_and_events():
    res = front_position(np.linspace(0, 400, 5), 1.0, 1.0, -1.0)
    assert res.status == "retracted" and np.isnan(res.L0[-1])
    assert np.all(np.diff(res.L0[np.isfinite(res.L0)]) < 0)
    target = front_position([0, 100], 1.0, 0.1, 0.0, L_target=2.0)
    assert target.status == "target"
    assert target.sol(target.t_end) == pytest.approx(2.0, rel=1e-9)
    crit = front_position([0, 50], 1.0, 1.0, float(critical_alpha(1.0, 1.0)))
    assert crit.status == "completed" and crit.L0[-1] == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(t=[1.0, 0.5]),
        dict(t=[-1.0]),
        dict(t=[np.nan]),
        dict(L0_initial=0.0),
        dict(Lambda=-1.0),
    ],
)
def test_front_position_bad_input(kwargs):
    args = dict(t=[0, 1], Lambda=1.0, beta=0.1, alpha=0.0)
    args.update(kwargs)
    with pytest.raises(ValueError):
        front_position(**args)


def test_edge_speed_bad_input():
    with pytest.raises(ValueError, match="L0"):
        edge_speed(0.0, 1.0, 0.1, 0.0)
    with pytest.raises(ValueError, match="beta"):
        edge_speed(1.0, 1.0, -0.1, 0.0)
