"""Chebyshev collocation library: polynomial exactness and spectral convergence."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer.numerics.chebyshev import (
    BoundaryCondition,
    PiecewiseChebyshev,
    barycentric_matrix,
    chebyshev_points,
    clenshaw_curtis_weights,
    coefficients_to_values,
    differentiation_matrices,
    evaluate_coefficients,
    geometric_edge_breaks,
    solve_linear_bvp,
    values_to_coefficients,
)


@pytest.fixture
def rng():
    return np.random.default_rng(20260412)


def _slope(x, err):
    """Least-squares slope of log10(err) against x."""
    return np.polyfit(np.asarray(x, float), np.log10(err), 1)[0]


# Analytic test function with a pole at x = 2: Chebyshev coefficients decay like rho^-n,
# rho = 2 + sqrt(3) (the Bernstein ellipse through the pole).
RHO = 2.0 + np.sqrt(3.0)


def _f(x):
    return 1.0 / (2.0 - x)


def _df(x):
    return 1.0 / (2.0 - x) ** 2


def _d2f(x):
    return 2.0 / (2.0 - x) ** 3


def test_points_ascending_symmetric_and_end_exact():
    for n in (1, 2, 7, 32):
        y = chebyshev_points(n, -0.5, 3.0)
        assert y[0] == -0.5 and y[-1] == 3.0
        assert np.all(np.diff(y) > 0)
        x = chebyshev_points(n)
        np.testing.assert_allclose(x, -x[::-1], atol=1e-15)
        np.testing.assert_allclose(x, -np.cos(np.pi * np.arange(n + 1) / n), atol=1e-15)


@pytest.mark.parametrize("n", [3, 8, 17])
def test_differentiation_exact_for_polynomials(n, rng):
    a, b = -0.3, 2.2
    y = chebyshev_points(n, a, b)
    c = rng.standard_normal(n + 1)
    p = np.polynomial.Polynomial(c)
    D1, D2, D3 = differentiation_matrices(n, 3, a, b)
    scale = np.max(np.abs(p(y)))
    for D, order in ((D1, 1), (D2, 2), (D3, 3)):
        exact = p.deriv(order)(y)
        assert np.max(np.abs(D @ p(y) - exact)) < 1e-11 * scale * (2.0 / (b - a)) ** order * n**4


def test_differentiation_converges_at_the_bernstein_rate():
    ns = np.arange(6, 31, 4)
    err1, err2 = [], []
    for n in ns:
        x = chebyshev_points(n)
        D1, D2 = differentiation_matrices(n, 2)
        err1.append(np.max(np.abs(D1 @ _f(x) - _df(x))))
        err2.append(np.max(np.abs(D2 @ _f(x) - _d2f(x))))
    # geometric convergence at rate rho: the m-th derivative error is ~ n^(2m) rho^-n
    assert _slope(ns, np.array(err1) / ns**2) == pytest.approx(-np.log10(RHO), rel=0.1)
    assert _slope(ns, np.array(err2) / ns**4) == pytest.approx(-np.log10(RHO), rel=0.1)


def test_clenshaw_curtis_exact_and_convergent():
    for n in (4, 5, 12):
        w = clenshaw_curtis_weights(n, 1.0, 3.0)
        y = chebyshev_points(n, 1.0, 3.0)
        for d in range(n + 1):
            assert w @ y**d == pytest.approx((3.0 ** (d + 1) - 1.0) / (d + 1), rel=1e-13)
    ns = np.arange(4, 25, 4)
    err = [abs(clenshaw_curtis_weights(n) @ _f(chebyshev_points(n)) - np.log(3.0)) for n in ns]
    assert _slope(ns, err) < -0.9 * np.log10(RHO)


def test_coefficients_round_trip_and_known_values(rng):
    n = 9
    x = chebyshev_points(n)
    for j in range(n + 1):
        Tj = np.cos(j * np.arccos(np.clip(x, -1, 1)))
        c = values_to_coefficients(Tj)
        e = np.zeros(n + 1)
        e[j] = 1.0
        np.testing.assert_allclose(c, e, atol=1e-14)
    v = rng.standard_normal((n + 1, 3))
    np.testing.assert_allclose(coefficients_to_values(values_to_coefficients(v)), v, atol=1e-14)
    c = rng.standard_normal(n + 1)
    yy = np.linspace(-2.0, 5.0, 13)
    ref = np.polynomial.chebyshev.chebval((2 * yy - 3.0) / 7.0, c)
    np.testing.assert_allclose(evaluate_coefficients(c, yy, -2.0, 5.0), ref, atol=1e-13)


def test_coefficient_decay_of_analytic_function():
    c = np.abs(values_to_coefficients(_f(chebyshev_points(40))))
    ks = np.arange(5, 25)
    assert _slope(ks, c[5:25]) == pytest.approx(-np.log10(RHO), rel=0.02)


def test_barycentric_interpolation(rng):
    n = 11
    a, b = 0.5, 4.0
    p = np.polynomial.Polynomial(rng.standard_normal(n + 1))
    nodes = chebyshev_points(n, a, b)
    y = np.concatenate([rng.uniform(a, b, 20), nodes[[0, 4, -1]]])
    B = barycentric_matrix(n, y, a, b)
    np.testing.assert_allclose(B @ p(nodes), p(y), rtol=1e-12, atol=1e-12 * np.abs(p(y)).max())


def test_piecewise_operators_exact_for_polynomials(rng):
    mesh = PiecewiseChebyshev(np.array([0.0, 0.3, 1.1, 1.2, 2.0]), 6)
    p = np.polynomial.Polynomial(rng.standard_normal(7))
    v = p(mesh.points)
    np.testing.assert_allclose(mesh.derivative(v), p.deriv()(mesh.points), atol=1e-10)
    np.testing.assert_allclose(mesh.derivative(v, 2), p.deriv(2)(mesh.points), atol=1e-8)
    y = rng.uniform(0.0, 2.0, 25)
    np.testing.assert_allclose(mesh.evaluate(v, y), p(y), atol=1e-12)
    P = p.integ()
    assert mesh.integrate(v) == pytest.approx(P(2.0) - P(0.0), rel=1e-13)
    cubic = np.polynomial.Polynomial([1.0, -2.0, 0.5, 3.0])(mesh.points)
    assert mesh.tail(cubic) < 1e-14


def test_geometric_breaks():
    br = geometric_edge_breaks(20.0, 0.01, 3.0)
    assert br[0] == 0.0 and br[-1] == 20.0
    w = np.diff(br)[::-1]  # edge first
    assert w[0] == pytest.approx(0.01)
    np.testing.assert_allclose(w[1:-1] / w[:-2], 2.0 * np.r_[1.0, np.full(w.size - 3, 1.5)])
    assert w[-1] / w[-2] <= 3.5
    np.testing.assert_array_equal(geometric_edge_breaks(1.0, 0.5), [0.0, 1.0])


def test_bvp_polynomial_solution_exact():
    # u'' + y u' - 3u = f with u = y^3 - 2y + 1 ; u(0) = 1, u'(2) + u(2) = 10 + 5
    def u(y):
        return y**3 - 2 * y + 1

    mesh = PiecewiseChebyshev(np.array([0.0, 0.5, 2.0]), 5)
    y = mesh.points
    f = 6 * y + y * (3 * y**2 - 2) - 3 * u(y)
    one, zero = np.eye(1), np.zeros((1, 1))
    sol = solve_linear_bvp(
        mesh,
        [[1.0]],
        [[y]],
        [[-3.0]],
        [f],
        BoundaryCondition(one, zero, np.array([1.0])),
        BoundaryCondition(one, one, np.array([u(2.0) + 10.0])),
    )[0]
    np.testing.assert_allclose(sol, u(y), atol=1e-12)


def test_bvp_coupled_system():
    # u'' = v, v'' = u on [0, 1]: u = cosh y + sinh y, v = cosh y + sinh y (= e^y)
    mesh = PiecewiseChebyshev(np.array([0.0, 1.0]), 20)
    eye, zero = np.eye(2), np.zeros((2, 2))
    e = np.e
    sol = solve_linear_bvp(
        mesh,
        second=[[1.0, 0.0], [0.0, 1.0]],
        first=[[0.0, 0.0], [0.0, 0.0]],
        zeroth=[[0.0, -1.0], [-1.0, 0.0]],
        forcing=[0.0, 0.0],
        left=BoundaryCondition(eye, zero, np.array([1.0, 1.0])),
        right=BoundaryCondition(zero, eye, np.array([e, e])),
    )
    np.testing.assert_allclose(sol[0], np.exp(mesh.points), rtol=1e-12)
    np.testing.assert_allclose(sol[1], np.exp(mesh.points), rtol=1e-12)


@pytest.mark.parametrize("rate", [1.0, 30.0, 1000.0])
def test_bvp_edge_layer_on_graded_panels(rate):
    # u'' = r^2 u, u'(0) = 0, u(L) = 1: u = cosh(r y)/cosh(r L), layer of width 1/r at y = L
    L = 20.0
    mesh = PiecewiseChebyshev(geometric_edge_breaks(L, 8.0 / rate, 3.0), 32)
    one, zero = np.eye(1), np.zeros((1, 1))
    sol = solve_linear_bvp(
        mesh,
        [[1.0]],
        [[0.0]],
        [[-(rate**2)]],
        [0.0],
        BoundaryCondition(zero, one, np.zeros(1)),
        BoundaryCondition(one, zero, np.ones(1)),
    )[0]
    y = mesh.points
    exact = np.exp(rate * (y - L)) * (1 + np.exp(-2 * rate * y)) / (1 + np.exp(-2 * rate * L))
    # fixed degree 32 resolves every rate; what remains is collocation rounding (~n^2 eps per
    # joint, measured 2e-12 at r = 1000 with 9 panels)
    assert np.max(np.abs(sol - exact)) < 1e-11
    assert mesh.panels <= 10
