"""The level-set engine's fields (cut FEM, ngsxfem) against the closed forms of the model.

Flat front (``monolayer.baseflow``), disc (``monolayer.radial``) and a small cosine edge
(``monolayer.linear.growth_rate``), with the edge cut through the background mesh (L0 = 1.03
on unstructured meshes), and convergence rates fitted over nested refinements.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest

import monolayer as ml
from monolayer import radial
from monolayer.parameters import Parameters

ngs = pytest.importorskip("ngsolve")
levelset = pytest.importorskip("monolayer.levelset")
from monolayer.levelset import (  # noqa: E402
    CutGeometry,
    OutsideBackgroundError,
    cosine_front,
    cosine_front_distance,
    disc,
    flat_front,
    quadrant,
    solve_fields,
    strip,
)

L0 = 1.03  # not on a mesh line: the edge cuts the background elements
K_FLAT = 10.0  # a narrow half-cell (width pi/10) for the flat front: x plays no role
H0 = 0.2  # coarsest mesh size; refinements halve it


@pytest.fixture(autouse=True, scope="module")
def _one_thread() -> None:
    ngs.SetNumThreads(1)


def slope(h: np.ndarray, err: np.ndarray) -> float:
    """Observed order: the slope of log err against log h."""
    return float(np.polyfit(np.log(h), np.log(np.abs(err)), 1)[0])


def polarity_exact(Lam: float, L: float):  # noqa: ANN201
    """p0 = sinh(Lambda y)/sinh(Lambda L0) e_y (y/L0 at Lambda = 0)."""
    py = ngs.y / L if Lam == 0 else ngs.sinh(Lam * ngs.y) / math.sinh(Lam * L)
    return ngs.CF((0.0, py))


# --- flat front -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("Lam", "beta", "alpha"),
    [(1.0, 1.0, -0.5), (8.0, 1.5, -1.4), (0.5, 0.0, -0.9), (2.0, 3.0, 0.0)],
)
def test_flat_front_edge_speed_and_polarity(Lam: float, beta: float, alpha: float) -> None:
    bg = strip(K_FLAT, 1.5, H0, refinements=2)  # h = 0.05
    f = solve_fields(Parameters(Lam, beta, alpha), bg, flat_front(L0))
    assert f.geometry.cut.NumSet() > 0
    exact = float(ml.edge_speed(L0, Lam, beta, alpha))
    # P2: the edge speed (a functional) converges like h^4, the polarity like h^3 in L2
    assert f.mean_normal_velocity() == pytest.approx(exact, abs=2e-6)
    assert f.l2_error(f.p, polarity_exact(Lam, L0)) < 3e-5
    # the velocity is along y (u_x = 0 to the accuracy of the edge speed)
    assert abs(f.edge_mean(f.u[0])) < 2e-6
    # p = n on the edge by Nitsche: p.n = 1 to the discretisation error (O(h^3))
    assert f.edge_mean(f.p * f.geometry.normal) == pytest.approx(1.0, abs=1e-4)


def test_flat_front_polynomial_exactness() -> None:
    """Lambda = beta = alpha = 0: p = y/L0 lies in P2, and the edge speed L0^2/6 is exact
    (its Green's function, y, is linear): both to rounding, on a cut mesh."""
    bg = strip(K_FLAT, 1.5, 0.1)
    f = solve_fields(Parameters(0.0, 0.0, 0.0), bg, flat_front(L0))
    assert f.mean_normal_velocity() == pytest.approx(L0**2 / 6, abs=1e-12)
    assert f.l2_error(f.p, polarity_exact(0.0, L0)) < 1e-12


def test_flat_front_convergence_rates() -> None:
    """Boundary layer Lambda = 8: L2 errors of p in the tissue and of p - n on the edge
    (Nitsche) at order 3, edge speed at order 4 (P2)."""
    Lam, beta, alpha = 8.0, 1.5, -1.4
    exact = float(ml.edge_speed(L0, Lam, beta, alpha))
    h, ep, eg, eu = [], [], [], []
    for r in range(4):
        bg = strip(K_FLAT, 1.5, H0, refinements=r)
        f = solve_fields(Parameters(Lam, beta, alpha), bg, flat_front(L0))
        h.append(bg.h)
        ep.append(f.l2_error(f.p, polarity_exact(Lam, L0)))
        d = f.p - f.geometry.normal
        eg.append(math.sqrt(f.edge_mean(ngs.InnerProduct(d, d))))
        eu.append(f.mean_normal_velocity() - exact)
    h = np.array(h)
    assert slope(h, np.array(ep)) == pytest.approx(3.0, abs=0.15)
    assert slope(h, np.array(eg)) == pytest.approx(3.0, abs=0.15)
    assert slope(h, np.array(eu)) == pytest.approx(4.0, abs=0.3)


def test_tiny_cut_is_stable() -> None:
    """The edge a hair above a row of vertices leaves slivers of cut elements in the tissue;
    the ghost penalty keeps the solution as accurate as for a generic cut."""
    bg = strip(K_FLAT, 1.5, 0.05)
    mesh = bg.mesh
    ys = np.array([v.point[1] for v in mesh.vertices])
    y_vertex = ys[np.argmin(np.abs(ys - 1.0))]
    Lam, beta, alpha = 1.0, 1.0, -0.5
    errors = []
    for L in (y_vertex + 1e-9, y_vertex - 1e-9, y_vertex + 0.37 * bg.h):
        f = solve_fields(Parameters(Lam, beta, alpha), bg, flat_front(L))
        errors.append(abs(f.mean_normal_velocity() - float(ml.edge_speed(L, Lam, beta, alpha))))
    assert max(errors) < 1e-7


# --- disc -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("Lam", "beta", "alpha", "Ca"),
    [(0.0, 0.0, 0.0, 0.0), (1.0, 1.0, -0.5, 0.0), (2.0, 1.0, -0.5, 0.1), (1.0, 0.5, 0.0, 0.3)],
)
def test_disc_edge_speed(Lam: float, beta: float, alpha: float, Ca: float) -> None:
    """A quarter disc (mirrors x = 0, y = 0) against the radial closed form, with the edge
    tension Ca kappa n from the Laplace-Beltrami form."""
    R = 1.0
    bg = quadrant(1.3, 0.1, refinements=1)
    f = solve_fields(Parameters(Lam, beta, alpha, Ca), bg, disc(R))
    exact = float(radial.edge_speed(R, Lam, beta, alpha, Ca))
    assert f.mean_normal_velocity() == pytest.approx(exact, abs=1e-7)


def test_disc_geometry_and_speed_converge() -> None:
    """Isoparametric P2 geometry: area and edge length of the quarter disc, and its edge
    speed with tension, converge at order 4 (super-convergent functionals)."""
    R, P = 1.0, Parameters(2.0, 1.0, -0.5, 0.1)
    exact = float(radial.edge_speed(R, P.Lambda, P.beta, P.alpha, P.Ca))
    h, ea, el, eu = [], [], [], []
    for r in range(4):
        bg = quadrant(1.3, H0, refinements=r)
        f = solve_fields(P, bg, disc(R))
        h.append(bg.h)
        ea.append(f.geometry.area() - math.pi * R**2 / 4)
        el.append(f.geometry.edge_length() - math.pi * R / 2)
        eu.append(f.mean_normal_velocity() - exact)
    h = np.array(h)
    for err in (ea, el, eu):
        assert slope(h, np.array(err)) == pytest.approx(4.0, abs=0.4)


# --- a small cosine edge against the linear theory ---------------------------------------
@pytest.mark.parametrize(
    ("k", "Lam", "beta", "alpha", "Ca"),
    [(1.0, 0.0, 0.0, 0.0, 0.0), (2.0, 1.0, 1.0, -0.5, 0.0), (2.0, 2.0, 1.0, -0.5, 0.05)],
)
def test_cosine_edge_grows_at_the_linear_rate(
    k: float, Lam: float, beta: float, alpha: float, Ca: float
) -> None:
    """Edge y = 1 + a cos kx: the cos kx mode of dL/dt is omega(k, 1) a + O(a^3).

    The O(a^2) deviation of c1/a is checked to be O(a^2) (its increments from a to 2a to 4a
    quadruple) and removed by extrapolation from a and 2a."""
    P = Parameters(Lam, beta, alpha, Ca)
    omega = float(ml.growth_rate(k, 1.0, Lam, beta, alpha, Ca))
    bg = strip(k, 1.5, 0.1)
    a = 0.01
    amplitudes = (a, 2 * a, 4 * a)
    rate = [solve_fields(P, bg, cosine_front(1.0, b, k)).edge_speed_mode(1) / b for b in amplitudes]
    assert (rate[2] - rate[1]) / (rate[1] - rate[0]) == pytest.approx(4.0, rel=0.05)
    extrapolated = (4 * rate[0] - rate[1]) / 3
    assert extrapolated == pytest.approx(omega, abs=5e-6)


# --- level-set helpers and refusals -------------------------------------------------------
def test_cosine_level_set_is_a_distance_on_the_edge() -> None:
    a, k = 0.1, 2.0
    xs = np.linspace(0, math.pi / k, 7)
    ys = 1.0 + a * np.cos(k * xs)
    d = cosine_front_distance(xs, ys + 1e-3, 1.0, a, k)
    # a point 1e-3 above the edge is at distance 1e-3 cos(theta) of it (to O(1e-6 kappa))
    slope_angle = np.arctan(a * k * np.sin(k * xs))
    assert np.allclose(d, 1e-3 * np.cos(slope_angle), atol=1e-6)
    mesh = strip(k, 1.5, 0.1).mesh
    phi = cosine_front(1.0, a, k)
    for x0, y0 in zip(xs[1:-1], ys[1:-1], strict=True):
        assert abs(phi(mesh(x0, y0))) < 1e-12
        assert phi(mesh(x0, y0 - 0.01)) < 0 < phi(mesh(x0, y0 + 0.01))


def test_tissue_reaching_the_far_side_is_refused() -> None:
    bg = strip(K_FLAT, 1.0, 0.2)
    with pytest.raises(OutsideBackgroundError, match="far side"):
        CutGeometry(bg, flat_front(1.2))
    with pytest.raises(ValueError, match="empty"):
        CutGeometry(bg, ngs.CF(1.0) + 0 * ngs.x)


def test_import_is_lazy_and_quiet() -> None:
    """``import monolayer`` and ``from monolayer import levelset`` load no ngsxfem; the first
    solve does, without its banner on standard output."""
    code = (
        "import sys, monolayer\n"
        "from monolayer import levelset\n"
        "assert 'xfem' not in sys.modules\n"
        "from monolayer.levelset import strip, flat_front, solve_fields\n"
        "f = solve_fields(monolayer.Parameters(0, 0, 0), strip(10, 1.5, 0.2), flat_front(1.03))\n"
        "assert 'xfem' in sys.modules\n"
        "print(round(f.mean_normal_velocity(), 6))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.split() == [f"{L0**2 / 6:.6f}"]


def test_topology_counts_pieces() -> None:
    """Tissue and edge pieces on a quadrant: a disc, two islands, a ring (two edges ending on
    the mirrors), a disc with a hole (a closed inner edge)."""
    from monolayer.levelset import count_pieces

    bg = quadrant(2.0, 0.05)
    r = ngs.sqrt(ngs.x**2 + ngs.y**2)

    def union(a, b):  # noqa: ANN001, ANN202
        return ngs.IfPos(a - b, b, a)

    def minus(a, b):  # noqa: ANN001, ANN202 (a without b)
        return ngs.IfPos(a + b, a, -b)

    hole = disc(0.2, (0.5, 0.5))
    cases = {
        (1, 1): disc(1.0),
        (2, 2): union(disc(0.3, (0.5, 0.5)), disc(0.3, (1.4, 1.4))),
        (1, 2): minus(r - 1.5, r - 0.8),
        (1, 2, "hole"): minus(disc(1.0), hole),
    }
    for expected, phi in cases.items():
        top = count_pieces(CutGeometry(bg, phi))
        assert (top.tissue_pieces, top.edge_pieces) == expected[:2], expected
