"""Edge curves and diagnostics (no finite elements)."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer.freeboundary.diagnostics import (
    amplitude_L1,
    cosine_amplitude,
    finger_count,
    polygon_area,
)
from monolayer.freeboundary.edge import EdgeCurve


@pytest.fixture
def rng():
    return np.random.default_rng(20261212)


def test_cosine_edge_amplitudes_and_area():
    k, a = 0.7, 0.05
    e = EdgeCurve.cosine(k, a, n=401)
    assert e.width == pytest.approx(np.pi / k)
    assert amplitude_L1(e.points) == pytest.approx(a, rel=1e-12)
    # 2N+1 points: Simpson with midpoints; the cosine coefficient of 1 - a cos kx is -a
    assert cosine_amplitude(e.points, k) == pytest.approx(a, rel=1e-8)
    # mean height 1: area = width (cos integrates to zero), up to polyline error O(h^2)
    h = e.width / 400
    assert polygon_area(e.points) == pytest.approx(e.width, abs=a * k**2 * h**2 * e.width)


def test_extra_modes_do_not_change_L1_cos_but_odd_modes_change_L1():
    k = 1.0
    e = EdgeCurve.cosine(k, 0.01, {2: 0.003, 3: 0.002}, n=801)
    # L1 = (h(pi/k) - h(0))/2 picks the odd modes: 0.01 - 0.002
    assert amplitude_L1(e.points) == pytest.approx(0.01 - 0.002, rel=1e-12)
    assert cosine_amplitude(e.points, k) == pytest.approx(0.01, rel=1e-7)


def test_random_modes_reproducible(rng):
    seed = int(rng.integers(1 << 30))
    a = EdgeCurve.random_modes(1.0, 1e-3, 5, seed)
    b = EdgeCurve.random_modes(1.0, 1e-3, 5, seed)
    c = EdgeCurve.random_modes(1.0, 1e-3, 5, seed + 1)
    np.testing.assert_array_equal(a.points, b.points)
    assert not np.allclose(a.points, c.points)


def test_curvature_of_circular_arc():
    # edge y = sqrt(R^2 - (x - W)^2) + c: a circle of radius R, crest at x = W
    R, W = 3.0, 1.0
    x = np.linspace(0, W, 201)
    e = EdgeCurve(np.column_stack([x, np.sqrt(R**2 - (x - W) ** 2) - 1.0]), W)
    kappa = e.curvature()
    np.testing.assert_allclose(kappa[1:-1], 1.0 / R, rtol=1e-3)


def test_resampled_keeps_curve_and_equalises_spacing():
    e = EdgeCurve.cosine(1.0, 0.2, n=51)
    r = e.resampled(n=301)
    seg = np.linalg.norm(np.diff(r.points, axis=0), axis=1)
    assert seg.max() / seg.min() < 1.01
    # the resampled points lie on y = 1 - 0.2 cos x
    np.testing.assert_allclose(r.y, 1 - 0.2 * np.cos(r.x), atol=1e-5)
    assert r.points[0, 0] == 0.0 and r.points[-1, 0] == pytest.approx(np.pi)


def test_graph_and_self_intersection():
    e = EdgeCurve.cosine(1.0, 0.1)
    assert e.is_graph() and not e.self_intersects()
    # a loop: go right, back left above, then right again
    pts = np.array([[0, 1.0], [2, 1.0], [2, 1.5], [1, 1.5], [1, 0.5], [3, 0.5]])
    loop = EdgeCurve(pts, 3.0)
    assert not loop.is_graph()
    assert loop.self_intersects()


def test_finger_count():
    k = 1.0
    assert finger_count(EdgeCurve.cosine(k, 0.0).points) == 0
    assert finger_count(EdgeCurve.cosine(k, 0.01).points) == 1
    # mode 3 dominates: three crests per wavelength
    e = EdgeCurve.cosine(k, 0.0, {3: 0.05}, n=601)
    assert finger_count(e.points) == 3
    # a tiny ripple below the prominence threshold is not a finger
    e = EdgeCurve.cosine(k, 0.05, {9: 1e-5}, n=601)
    assert finger_count(e.points, prominence=1e-3) == 1


def test_invalid_edges_rejected():
    with pytest.raises(ValueError, match="above the mirror"):
        EdgeCurve(np.array([[0, 1.0], [1, -0.1], [2, 1.0]]), 2.0)
    with pytest.raises(ValueError, match="wavenumber"):
        EdgeCurve.cosine(0.0, 0.1)
    with pytest.raises(ValueError, match="integers"):
        EdgeCurve.cosine(1.0, 0.1, {1.5: 0.1})


def test_resampling_a_steep_wall_does_not_cross_the_mirror():
    # a deep narrow trough at x = 0: the wall rises almost vertically next to the mirror
    W = np.pi
    x = np.concatenate([[0.0, 0.002, 0.004, 0.006], np.linspace(0.01, W, 120)])
    y = 1.0 + 2.0 * np.tanh(x / 0.01) + 0.1 * x
    e = EdgeCurve(np.column_stack([x, y]), W)
    r = e.resampled(spacing=0.02)
    assert np.all(r.x >= 0.0) and np.all(r.x <= W)
    assert r.is_graph()


@pytest.mark.parametrize("gap", [0.02, 0.005])
def test_resampling_a_hairpin_never_makes_it_cross_itself(gap):
    """A thin tongue folding back near the mirror (seen before a failed remesh in a Fig. 0
    run): the cubic spline through it crosses itself, the resampled edge must not."""
    from scipy.interpolate import CubicSpline

    from monolayer.freeboundary.edge import _self_intersects

    top = np.column_stack([np.linspace(0, 0.2, 9), np.full(9, 1.0)])
    back = np.column_stack([np.linspace(0.18, 0.06, 6), np.full(6, 1.0 - gap)])
    xs = np.linspace(0.07, 1.0, 30)
    down = np.column_stack([xs, 1.0 - gap - 0.3 * np.sin(np.linspace(0, np.pi, 30))])
    c = EdgeCurve(np.vstack([top, back, down]), 1.0)
    assert not c.is_graph() and not c.self_intersects()
    ext = c._mirror_extended(3)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ext, axis=0), axis=1))])
    assert _self_intersects(CubicSpline(s, ext, axis=0)(np.linspace(s[3], s[-4], 600)))
    r = c.resampled(spacing=0.01)
    assert not r.self_intersects()
    seg = np.linalg.norm(np.diff(r.points, axis=0), axis=1)
    assert seg.max() < 0.0105 and abs(r.length() - c.length()) < 1e-9 + 0.02 * c.length()


def test_curvature_graded_resampling_keeps_a_trough_tip():
    """Uniform resampling at spacing h cuts the tip of a cusp-like trough by O(h); grading by
    curvature (max_turn) puts points on it, keeps the spacing where the curve is straight, and
    never goes below spacing / refine."""
    x = np.linspace(0, 3, 301)
    c = EdgeCurve(np.column_stack([x, 2 + 0.4 * np.abs(x - 1.5) ** 0.5]), 3.0)
    uniform = c.resampled(spacing=0.05)
    graded = c.resampled(spacing=0.05, max_turn=0.15, refine=4.0)
    assert uniform.y.min() - 2.0 > 0.02  # the tip is cut
    assert graded.y.min() - 2.0 < 1e-3  # the tip is kept
    seg = np.linalg.norm(np.diff(graded.points, axis=0), axis=1)
    assert seg.min() > 0.05 / 4 * 0.9 and seg.max() < 0.05 * 1.05
    # straight parts keep the spacing (not the ends: the mirror images make corners there)
    dist = np.abs(graded.points[:-1, 0] - 1.5)
    assert np.all(seg[(dist > 0.75) & (dist < 1.2)] > 0.04)
    # a smooth curve gains at most a few points
    smooth = EdgeCurve.cosine(1.0, 0.05)
    assert (
        len(smooth.resampled(spacing=0.05, max_turn=0.15).points)
        <= len(smooth.resampled(spacing=0.05).points) + 2
    )
