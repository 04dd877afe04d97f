"""Axisymmetric discs and rings: closed form (Bessel + Green's identity) against collocation,
exact limits, the strip limit R -> infinity and ring symmetries."""

import itertools

import numpy as np
import pytest

import monolayer
from monolayer import radial
from monolayer.radial.collocation import (
    edge_speed_chebyshev,
    ring_speeds_chebyshev,
    solve_disc,
)


def _scale(parts, alpha, Ca):
    E0, E1, EC = parts
    return abs(E0) + abs(alpha * E1) + Ca * abs(EC)


def test_parameter_free_disc_is_R2_over_8():
    R = np.array([1e-3, 0.1, 1.0, 3.0, 100.0])
    np.testing.assert_allclose(radial.edge_speed(R, 0.0, 0.0, 0.0), R**2 / 8, rtol=1e-14)


def test_lambda_beta_zero_closed_form_with_alpha_and_Ca():
    R = np.geomspace(0.01, 50, 9)
    u = radial.edge_speed(R, 0.0, 0.0, -1.3, 0.07)
    np.testing.assert_allclose(u, (R**2 - 1.3 * R) / 8 - 0.07 / 2, rtol=1e-13, atol=1e-15)


def test_disc_polarity_solves_bessel_equation():
    R, lam = 2.0, 3.0
    r = np.linspace(0.2, 2.0, 41)
    h = 1e-3
    p = radial.disc_polarity(r, R, lam)
    pm = radial.disc_polarity(r - h, R, lam)
    pp = radial.disc_polarity(np.minimum(r + h, R), R, lam)
    inner = r + h <= R
    res = ((pp - 2 * p + pm) / h**2 + (pp - pm) / (2 * h) / r - p / r**2 - lam**2 * p)[inner]
    assert np.max(np.abs(res)) < 1e-5
    assert radial.disc_polarity(R, R, lam) == pytest.approx(1.0)
    assert radial.disc_polarity(0.0, R, lam) == 0.0
    assert radial.ring_polarity(0.5, 0.5, 2.0, lam) == pytest.approx(-1.0)
    assert radial.ring_polarity(2.0, 0.5, 2.0, lam) == pytest.approx(1.0)


GRID = list(
    itertools.product(
        [0.0, 0.3, 1.0, 8.0, 100.0],  # Lambda (Lambda R up to 2e4)
        [0.0, 0.1, 2.0, 10.0],  # beta (beta = 2 Lambda^2 at Lambda = 1, beta = 2)
        [0.0, -1.0, -5.0],  # alpha
        [0.01, 0.5, 3.0, 200.0],  # R
    )
)


@pytest.mark.parametrize("Ca", [0.0, 0.02])
def test_disc_closed_form_matches_collocation(Ca):
    worst = 0.0
    for lam, beta, alpha, R in GRID:
        exact = float(radial.edge_speed(R, lam, beta, alpha, Ca))
        cheb = edge_speed_chebyshev(R, lam, beta, alpha, Ca)
        scale = _scale([float(v) for v in radial.edge_speed_parts(R, lam, beta)], alpha, Ca)
        worst = max(worst, abs(exact - cheb) / scale)
    assert worst < 1e-9


def test_disc_near_resonance_is_smooth():
    # beta = 2 Lambda^2 is the removable 0/0 of Lommel's integral: no jump across it.
    lam = 1.5
    b = 2 * lam**2 * (1 + np.array([-0.3, -0.2, -1e-9, 0.0, 1e-9, 0.2, 0.3]))
    u = np.array([float(radial.edge_speed(2.0, lam, bi, -0.7)) for bi in b])
    cheb = np.array([edge_speed_chebyshev(2.0, lam, bi, -0.7) for bi in b])
    np.testing.assert_allclose(u, cheb, rtol=1e-10)


def test_ring_closed_form_matches_collocation():
    worst = 0.0
    cases = itertools.product(
        [0.0, 1.0, 8.0, 100.0],
        [0.0, 1.0, 10.0],
        [0.0, -2.0],
        [(0.01, 1.0), (0.5, 1.0), (1.0, 3.0), (10.0, 12.0), (0.1, 50.0)],
    )
    for lam, beta, alpha, (ri, ro) in cases:
        exact = radial.ring_speeds(ri, ro, lam, beta, alpha, 0.03)
        cheb = ring_speeds_chebyshev(ri, ro, lam, beta, alpha, 0.03)
        parts = radial.ring_speed_parts(ri, ro, lam, beta)
        for x, y, pa in zip(exact, cheb, parts, strict=True):
            worst = max(worst, abs(float(x) - y) / _scale([float(v) for v in pa], alpha, 0.03))
    assert worst < 1e-9


def test_collocation_regularity_at_centre():
    sol = solve_disc(2.0, 1.0, 1.0, -1.0, 0.1)
    assert abs(sol.p[0, 0]) < 1e-13 and abs(sol.u[0, 0]) < 1e-13
    p, u = sol.evaluate(np.array([1e-3, 2e-3]))
    assert abs(p[1] / p[0] - 2) < 1e-5 and abs(u[1] / u[0] - 2) < 1e-5  # both ~ r at 0


@pytest.mark.parametrize(("lam", "beta", "alpha"), [(1.0, 1.0, -0.5), (0.3, 0.1, 0.0), (8, 2, -1)])
def test_large_disc_tends_to_strip_with_1_over_R_correction(lam, beta, alpha):
    R = np.geomspace(200.0, 2e4, 6)
    diff = np.abs(
        radial.edge_speed(R, lam, beta, alpha) - monolayer.edge_speed(R, lam, beta, alpha)
    )
    slope = np.polyfit(np.log(R), np.log(diff), 1)[0]
    assert abs(slope + 1) < 0.05
    assert diff[-1] < 1e-3 * abs(float(monolayer.edge_speed(R[-1], lam, beta, alpha)))


def test_surface_tension_part_of_ring_is_exact_at_zero_friction():
    # Lambda = beta = 0: u = A r + B / r, both edges move at -(Ca/2)(R_in + R_out)/(R_out - R_in)
    for ri, ro in [(0.2, 1.0), (1.0, 1.5), (3.0, 40.0)]:
        inner, outer = radial.ring_speed_parts(ri, ro, 0.0, 0.0)
        expected = -0.5 * (ri + ro) / (ro - ri)
        assert inner[2] == pytest.approx(expected, rel=1e-12)
        assert outer[2] == pytest.approx(expected, rel=1e-12)


def test_ring_with_vanishing_hole_tends_to_disc():
    lam, beta, alpha = 1.0, 1.0, -0.3
    disc = float(radial.edge_speed(2.0, lam, beta, alpha))
    R_in = np.array([1e-2, 1e-3, 1e-4])
    u_in, u_out = radial.ring_speeds(R_in, 2.0, lam, beta, alpha)
    err = np.abs(u_out - disc)
    assert np.all(np.diff(err) < 0) and err[-1] < 1e-4 * abs(disc)
    assert np.polyfit(np.log(R_in), np.log(err), 1)[0] == pytest.approx(1.0, abs=0.05)
    # Ca = 0: the hole's edge comes to rest in proportion to R_in
    assert np.all(np.abs(u_in) < 1.0 * R_in)


def test_thin_ring_far_from_centre_moves_like_a_strip():
    lam, beta, alpha, Ca = 1.0, 1.0, -0.3, 0.01
    strip = float(monolayer.edge_speed(0.5, lam, beta, alpha))
    Rc = np.array([1e2, 1e3, 1e4])
    u_in, u_out = radial.ring_speeds(Rc - 0.5, Rc + 0.5, lam, beta, alpha, Ca)
    for u in (u_out, -u_in):
        err = np.abs(u - strip)
        assert np.polyfit(np.log(Rc), np.log(err), 1)[0] == pytest.approx(-1.0, abs=0.05)
        assert err[-1] < 2e-3 * strip
    asym = np.abs(u_in + u_out)
    assert np.polyfit(np.log(Rc), np.log(asym), 1)[0] == pytest.approx(-1.0, abs=0.05)


@pytest.mark.parametrize(
    "call",
    [
        lambda: radial.edge_speed(-1.0, 1, 1, 0),
        lambda: radial.edge_speed(0.0, 1, 1, 0),
        lambda: radial.edge_speed(np.nan, 1, 1, 0),
        lambda: radial.edge_speed(1.0, np.nan, 1, 0),
        lambda: radial.edge_speed(1.0, 1, -1, 0),
        lambda: radial.edge_speed(1.0, 1, 1, 0, -0.1),
        lambda: radial.edge_speed(1.0, 1, 1, np.inf),
        lambda: radial.ring_speeds(2.0, 1.0, 1, 1, 0),
        lambda: radial.ring_speeds(1.0, 1.0, 1, 1, 0),
        lambda: radial.ring_speeds(-0.5, 1.0, 1, 1, 0),
        lambda: radial.ring_speeds(0.5, np.nan, 1, 1, 0),
        lambda: radial.disc_polarity(3.0, 2.0, 1.0),
    ],
)
def test_bad_input_refused(call):
    with pytest.raises(ValueError):
        call()
