"""Linear stability of a disc to azimuthal edge modes (docs/radial.md, Sec. 6): the
reciprocity closed form against collocation, the derivation's operators against Cartesian
finite differences, m = 0 (change of radius), m = 1 (translation), the hand-derived
Lambda = beta = alpha = 0 rates, the strip limit and surface tension."""

import itertools
import json
import warnings

import numpy as np
import pytest

import monolayer
from monolayer import radial
from monolayer.radial.stability import _ratio, _series, edge_velocity
from monolayer.radial.stability_collocation import solve_mode


def _scale(m, R, Lambda, beta, alpha, Ca):
    """|u0'(R)| + |U(R)| + |V(R)|: the size of the terms omega is built from."""
    U, V = edge_velocity(m, R, Lambda, beta, alpha, Ca)
    return abs(alpha - Ca / R) / 2 + abs(U) + abs(V)


def _exact_parameter_free(m, R, Ca):
    """Lambda = beta = alpha = 0, m >= 2 (derived by hand in docs/radial.md)."""
    return R * (7 - m) / (8 * (m + 2)) - Ca * m / R


# --- the two methods -----------------------------------------------------------------------
GRID = [
    case
    for case in itertools.product(
        [0.0, 0.3, 1.0, 8.0],  # Lambda
        [0.0, 0.1, 2.0],  # beta (beta = 2 Lambda^2 at Lambda = 1)
        [0.0, -1.0],  # alpha
        [0.5, 3.0, 50.0],  # R
        [0, 1, 2, 5, 30],  # m
    )
    if not (case[4] == 1 and case[1] == 0.0)
]


@pytest.mark.parametrize("Ca", [0.0, 0.02])
def test_closed_form_matches_collocation(Ca):
    worst = 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tails of 1e-13..1e-12 at the finest degree
        for Lambda, beta, alpha, R, m in GRID:
            a = float(radial.growth_rate(m, R, Lambda, beta, alpha, Ca))
            b = solve_mode(m, R, Lambda, beta, alpha, Ca).omega
            worst = max(worst, abs(a - b) / _scale(m, R, Lambda, beta, alpha, Ca))
    assert worst < 1e-8  # measured 5.5e-10


@pytest.mark.parametrize(
    "case",
    [
        (0.0, 0.0, 0.0, 1000.0, 1000, 0.0),  # m = R = 1000, polynomial fields
        (0.01, 1e-6, 0.0, 100.0, 300, 0.0),  # power-series test fields and polarity
        (1.0, 2.0, -1.0, 200.0, 200, 0.01),
        (100.0, 1.0, -1.0, 2.0, 50, 0.0),  # Lambda R = 200
        (0.5, 0.5, -2.0, 20.0, 1000, 0.0),  # m = M_MAX
        (1.0, 1e-3, 0.0, 1000.0, 1000, 0.0),
        (0.1, 0.03, 0.0, 1e4, 100, 0.0),
        (2.0, 8.0, -1.0, 5.0, 3, 0.1),
    ],
)
def test_closed_form_matches_collocation_awkward(case):
    Lambda, beta, alpha, R, m, Ca = case
    args = (m, R, Lambda, beta, alpha, Ca)
    a = float(radial.growth_rate(*args))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        b = solve_mode(*args).omega
    assert abs(a - b) < 1e-8 * _scale(*args)


def test_series_and_scaled_bessel_ratios_agree():
    r = np.linspace(0.05, 3.0, 30)
    for n, k in [(0, 0.7), (3, 2.0), (12, 5.0), (40, 1.0)]:
        f, df, d2f = _ratio(n, k, r, 3.0)
        series = (r / 3.0) ** n * _series(n, k * r) / _series(n, np.array(3.0 * k))
        np.testing.assert_allclose(f, series, rtol=1e-13, atol=1e-300)
        # f solves the modified Bessel equation of order n in r
        np.testing.assert_allclose(d2f + df / r - (n**2 / r**2 + k**2) * f, 0, atol=1e-9)


def test_growth_rate_continuous_where_the_test_fields_switch():
    # the power-series test field is used for beta R^2 / 4 < m + 1: no jump across it
    m, R = 4, 2.0
    beta = 4 * (m + 1) / R**2
    d = 1e-9
    w = {s: float(radial.growth_rate(m, R, 1.0, beta * (1 + s * d), -0.5)) for s in (-1, 1, 3)}
    assert abs((w[1] - w[-1]) - (w[3] - w[1])) < 1e-12


# --- the derivation's operators against Cartesian finite differences --------------------
M, X0, TH0 = 3, 1.1, 0.37


def _U(r):
    return np.sin(r) + r**2, np.cos(r) + 2 * r, -np.sin(r) + 2


def _V(r):
    return (
        r * np.cos(2 * r),
        np.cos(2 * r) - 2 * r * np.sin(2 * r),
        (-4 * np.sin(2 * r) - 4 * r * np.cos(2 * r)),
    )


def _p0(r):
    return r**2 + 0.5 * r, 2 * r + 0.5


def _cartesian(x, y, F, G):
    """Cartesian components of F(r) cos(M th) e_r + G(r) sin(M th) e_th."""
    r, th = np.hypot(x, y), np.arctan2(y, x)
    fr, ft = F(r)[0] * np.cos(M * th), G(r)[0] * np.sin(M * th)
    return fr * np.cos(th) - ft * np.sin(th), fr * np.sin(th) + ft * np.cos(th)


def _fd(fun, x, y, h=2.5e-3):
    """4th-order central first and second derivatives of fun(x, y) (any array output)."""
    w1 = np.array([1, -8, 0, 8, -1]) / (12 * h)
    w2 = np.array([-1, 16, -30, 16, -1]) / (12 * h * h)
    s = np.arange(-2, 3) * h
    fx = [fun(x + d, y) for d in s]
    fy = [fun(x, y + d) for d in s]
    dx = sum(w * f for w, f in zip(w1, fx, strict=True))
    dy = sum(w * f for w, f in zip(w1, fy, strict=True))
    dxx = sum(w * f for w, f in zip(w2, fx, strict=True))
    dyy = sum(w * f for w, f in zip(w2, fy, strict=True))
    dxy = sum(
        w1[i] * w1[j] * fun(x + s[i], y + s[j]) for i in range(5) for j in range(5) if w1[i] * w1[j]
    )
    return dx, dy, dxx, dyy, dxy


def _polar(vx, vy):
    th = TH0
    return vx * np.cos(th) + vy * np.sin(th), -vx * np.sin(th) + vy * np.cos(th)


def test_force_balance_operator_matches_cartesian():
    beta = 0.7
    x, y = X0 * np.cos(TH0), X0 * np.sin(TH0)
    dx, dy, dxx, dyy, dxy = _fd(lambda a, b: np.array(_cartesian(a, b, _U, _V)), x, y)
    u = np.array(_cartesian(x, y, _U, _V))
    ddiv = np.array([dxx[0] + dxy[1], dxy[0] + dyy[1]])  # grad(div u)
    Lu = dxx + dyy + ddiv - beta * u  # div(grad u + grad u^T) - beta u
    Lr, Lt = _polar(*Lu)
    r, m = X0, M
    U, dU, d2U = _U(r)
    V, dV, d2V = _V(r)
    ode_r = 2 * d2U + 2 * dU / r - (2 + m * m) * U / r**2 + m * dV / r - 3 * m * V / r**2 - beta * U
    ode_t = d2V + dV / r - (1 + 2 * m * m) * V / r**2 - m * dU / r - 3 * m * U / r**2 - beta * V
    assert Lr / np.cos(m * TH0) == pytest.approx(ode_r, abs=1e-7)
    assert Lt / np.sin(m * TH0) == pytest.approx(ode_t, abs=1e-7)


def test_polarity_and_active_stress_operators_match_cartesian():
    x, y = X0 * np.cos(TH0), X0 * np.sin(TH0)
    r, m = X0, M
    _, _, dxx, dyy, _ = _fd(lambda a, b: np.array(_cartesian(a, b, _U, _V)), x, y)
    Lr, Lt = _polar(dxx[0] + dyy[0], dxx[1] + dyy[1])  # vector Laplacian, P = U, Q = V
    P, dP, d2P = _U(r)
    Q, dQ, d2Q = _V(r)
    assert Lr / np.cos(m * TH0) == pytest.approx(
        d2P + dP / r - (m * m + 1) * P / r**2 - 2 * m * Q / r**2, abs=1e-7
    )
    assert Lt / np.sin(m * TH0) == pytest.approx(
        d2Q + dQ / r - (m * m + 1) * Q / r**2 - 2 * m * P / r**2, abs=1e-7
    )

    def T(a, b):  # (p p)_1 = p0 e_r p1 + p1 p0 e_r, Cartesian components
        rr, th = np.hypot(a, b), np.arctan2(b, a)
        er = np.array([np.cos(th), np.sin(th)])
        p1 = np.array(_cartesian(a, b, _U, _V))
        return _p0(rr)[0] * (np.outer(er, p1) + np.outer(p1, er))

    dx, dy, *_ = _fd(T, x, y)
    divT = dx[:, 0] + dy[:, 1]
    Tr, Tt = _polar(*divT)
    p0, dp0 = _p0(r)
    assert Tr / np.cos(m * TH0) == pytest.approx(
        2 * (dp0 * P + p0 * dP) + 2 * p0 * P / r + m * p0 * Q / r, abs=1e-7
    )
    assert Tt / np.sin(m * TH0) == pytest.approx((dp0 * Q + p0 * dQ) + 2 * p0 * Q / r, abs=1e-7)


# --- m = 0 and m = 1 ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "params",
    [(0.0, 0.0, 0.0, 0.0), (1.0, 1.0, -0.5, 0.02), (8.0, 2.0, -1.0, 0.0), (0.3, 0.1, 0.0, 0.1)],
)
def test_mode_zero_is_the_derivative_of_the_edge_speed(params):
    # R -> R + R1 is another disc: dR1/dt = (d u0(R)/dR) R1
    R = 2.0
    h = 1e-3 * R
    u = [float(radial.edge_speed(R + j * h, *params)) for j in (-2, -1, 1, 2)]
    d = (u[0] - 8 * u[1] + 8 * u[2] - u[3]) / (12 * h)
    assert float(radial.growth_rate(0, R, *params)) == pytest.approx(d, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize(
    "params",
    [(1.0, 1.0, -0.5, 0.0), (0.0, 0.5, -2.0, 0.05), (8.0, 2.0, -1.0, 0.0), (0.3, 1e-3, 0.0, 0.1)],
)
@pytest.mark.parametrize("R", [0.3, 2.0, 40.0])
@pytest.mark.filterwarnings("ignore::monolayer.radial.collocation.ResolutionWarning")
def test_mode_one_is_a_neutral_translation(params, R):
    # The translated disc is a base state: U = -u0', V = u0 / r, P = -p0', Q = p0 / r.
    w = float(radial.growth_rate(1, R, *params))
    assert abs(w) < 1e-11 * _scale(1, R, *params)
    sol = solve_mode(1, R, *params)
    assert abs(sol.omega) < 1e-8 * _scale(1, R, *params)  # 2e-9 at beta = 1e-3
    r = sol.mesh.points
    du0 = sol.mesh.derivative(sol.u0)
    size = np.max(np.abs(sol.u0 / np.where(r > 0, r, 1))) + np.max(np.abs(du0))
    np.testing.assert_allclose(sol.U, -du0, atol=1e-9 * size)
    inner = r > 0
    np.testing.assert_allclose(
        sol.V[inner], (sol.u0 / np.where(inner, r, 1))[inner], atol=1e-9 * size
    )


def test_mode_one_without_friction_is_zero_by_continuity():
    assert float(radial.growth_rate(1, 3.0, 1.0, 0.0, -0.5, 0.02)) == 0.0
    for beta in (1e-2, 1e-4):  # conditioning ~ eps / beta
        assert abs(float(radial.growth_rate(1, 3.0, 1.0, beta, -0.5, 0.02))) < 1e-10
    with pytest.raises(ValueError, match="translation"):
        solve_mode(1, 3.0, 1.0, 0.0, -0.5)


# --- Lambda = beta = alpha = 0 by hand ------------------------------------------------------
@pytest.mark.parametrize("Ca", [0.0, 0.03])
@pytest.mark.parametrize("R", [0.1, 1.0, 7.0, 300.0])
def test_parameter_free_rates_are_exact(R, Ca):
    m = np.arange(2, 40)
    w = radial.growth_rate(m, R, 0.0, 0.0, 0.0, Ca)
    np.testing.assert_allclose(w, _exact_parameter_free(m, R, Ca), rtol=1e-12, atol=1e-13 * R)
    assert float(radial.growth_rate(0, R, 0.0, 0.0, 0.0, Ca)) == pytest.approx(R / 4, rel=1e-13)


def test_parameter_free_amplitude_is_a_power_of_the_radius():
    # dR/dt = R^2/8 and omega_m = c_m R give R1(t)/R1(0) = (R/R0)^(8 c_m)
    m = np.array([0, 1, 2, 3, 7, 9])
    t = np.linspace(0.0, 7.0, 8)
    res = radial.perturbation_amplitude(m, t, 1.0, 0.0, 0.0, 0.0)
    assert res.status == "completed"
    np.testing.assert_allclose(res.R, 1 / (1 - t / 8), rtol=1e-9)
    power = np.where(m >= 2, (7 - m) / np.maximum(m + 2, 1), np.where(m == 0, 2.0, 0.0))
    np.testing.assert_allclose(res.amplitude, res.R[:, None] ** power[None, :], rtol=1e-8)
    np.testing.assert_allclose(
        res.omega_inst, radial.growth_rate(m[None, :], res.R[:, None], 0, 0, 0), rtol=1e-12
    )


# --- the strip limit ------------------------------------------------------------------------
@pytest.mark.parametrize(
    "params", [(1.0, 1.0, -0.5, 0.0), (0.3, 0.1, 0.0, 0.01), (8.0, 2.0, -1.0, 0.0)]
)
def test_large_disc_tends_to_the_strip_like_one_over_R(params):
    k = 1.0
    R = np.array([40.0, 80.0, 160.0, 320.0, 640.0])
    disc = radial.growth_rate((k * R).astype(int), R, *params)
    strip = monolayer.growth_rate(k, R, *params)
    rel = np.abs(disc - strip) / np.abs(strip)
    assert np.all(np.diff(rel) < 0) and rel[-1] < 2e-2
    slope = np.polyfit(np.log(R), np.log(rel), 1)[0]
    assert slope == pytest.approx(-1.0, abs=0.05)  # measured -0.99 .. -1.00


# --- surface tension ------------------------------------------------------------------------
def test_surface_tension_stabilises_high_modes():
    R, P = 50.0, (1.0, 1.0, 0.0)
    m = np.arange(2, 400)
    w = {Ca: radial.growth_rate(m, R, *P, Ca) for Ca in (0.0, 0.01, 0.05)}
    drop = w[0.0] - w[0.05]
    assert np.all(drop > 0) and np.all(np.diff(drop) > 0)  # lowered, more so at higher m
    # at Ca = 0 every mode up to m = 399 grows; tension cuts the band and lowers the peak
    assert np.all(w[0.0] > 0)
    top = [m[v > 0].max() for v in w.values()]
    peak = [m[np.argmax(v)] for v in w.values()]
    assert top[0] > top[1] > top[2] and peak[0] > peak[1] > peak[2]  # 399, 372, 153; 92, 84, 65
    assert np.all(w[0.05][m > 160] < 0)
    np.testing.assert_allclose(w[0.05] - w[0.01], 4 * (w[0.01] - w[0.0]), rtol=1e-8, atol=1e-13)


# --- API ---------------------------------------------------------------------------------------
def test_most_unstable_mode():
    best = radial.most_unstable_mode(3.0, 0.0, 0.0, 0.0)
    assert best.m == 2 and best.omega == pytest.approx(_exact_parameter_free(2, 3.0, 0.0))
    res = radial.most_unstable_mode(np.array([10.0, 200.0]), 1.0, 1.0, -0.5)
    assert not np.any(res.at_boundary)
    w = radial.growth_rate(
        np.arange(2, res.m_max + 1)[None, :], np.array([[10.0], [200.0]]), 1, 1, -0.5
    )
    np.testing.assert_array_equal(res.m, 2 + np.argmax(w, axis=1))
    # for a large disc m* / R approaches the strip's most-amplified wavenumber
    k_strip = (
        monolayer.linear.stability.LinearStability(
            monolayer.Parameters(1.0, 1.0, -0.5), L0_initial=200.0
        )
        .most_unstable()
        .k
    )
    assert res.m[1] / 200.0 == pytest.approx(k_strip, rel=0.05)
    capped = radial.most_unstable_mode(200.0, 1.0, 1.0, -0.5, m_max=20)
    assert capped.m == 20 and capped.at_boundary


def test_perturbation_amplitude_follows_radius_and_events():
    t = np.linspace(0, 4, 5)
    res = radial.perturbation_amplitude([2, 5], t, 1.0, 1.0, 1.0, -0.5, 0.01)
    traj = radial.radius(t, 1.0, 1.0, 1.0, -0.5, 0.01)
    np.testing.assert_allclose(res.R, traj.R, rtol=1e-8)
    assert res.amplitude.shape == res.omega_inst.shape == (5, 2)
    ds = res.to_dataset()
    assert ds.attrs["R0"] == 1.0 and ds["amplitude"].dims == ("t", "m")
    blow = radial.perturbation_amplitude(2, [0.0, 10.0], 1.0, 0.0, 0.0, 0.0)
    assert blow.status == "blow-up" and np.isnan(blow.amplitude[-1, 0])


@pytest.mark.parametrize(
    "m, R",
    [(2.5, 1.0), (-1, 1.0), (radial.stability.M_MAX + 1, 1.0), (2, 0.0), (2, np.nan)],
)
def test_bad_input_is_refused(m, R):
    with pytest.raises(ValueError):
        radial.growth_rate(m, R, 1.0, 1.0, -0.5)


def test_cli_modes(capsys):
    from monolayer.cli import main

    argv = ["disc", "--Lambda", "0", "--beta", "0", "--alpha", "0", "--R", "2,4"]
    assert main([*argv, "--modes", "2,3,9", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = _exact_parameter_free(np.array([2, 3, 9])[None, :], np.array([[2.0], [4.0]]), 0.0)
    np.testing.assert_allclose(out["omega_m"], expected, rtol=1e-12)
    for bad in (["--modes", "2.5"], ["--modes", "-1"], ["--R-in", "1", "--modes", "2"]):
        assert main([*argv, *bad]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("monolayer disc: error:")
