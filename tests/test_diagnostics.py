"""Finger counts of synthetic edges: exact crest numbers per wavelength 2 pi/k.

The edge is given on the half-cell 0 <= x <= pi/k and mirrored about x = 0, so
``cos(m k x)`` has m crests per wavelength.
"""

import numpy as np
import pytest
from scipy.signal import find_peaks, peak_prominences

from monolayer.freeboundary.diagnostics import finger_count, periodic_prominences
from monolayer.freeboundary.edge import EdgeCurve

K = 0.7
W = np.pi / K  # half-cell width
L0 = 3.0


def irregular_x(rng: np.random.Generator, n: int = 301) -> np.ndarray:
    """Sorted random nodes on [0, W], both mirrors included."""
    return np.sort(np.concatenate([[0.0, W], rng.uniform(0.0, W, n - 2)]))


def edge(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.column_stack([x, y])


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5])
def test_cosine_modes_on_irregular_nodes(rng, m):
    x = irregular_x(rng)
    pts = edge(x, L0 + 0.1 * np.cos(m * K * x))
    assert finger_count(pts) == m
    assert finger_count(pts, prominence=0.1) == m
    assert finger_count(pts, prominence=0.25) == 0


@pytest.mark.parametrize("m", [1, 2, 3, 4, 5])
def test_plateaus_count_once(rng, m):
    x = irregular_x(rng)
    c = np.cos(m * K * x)
    # flat tops and flat troughs: runs of equal values at every crest and trough
    clipped = edge(x, L0 + 0.1 * np.clip(c, -0.7, 0.8))
    assert finger_count(clipped) == m
    assert finger_count(clipped, prominence=0.1) == m
    # heights quantised to 1e-3: many equal neighbours everywhere
    quantised = edge(x, np.round(L0 + 0.1 * c, 3))
    assert finger_count(quantised) == m
    assert finger_count(quantised, prominence=0.05) == m


def test_equal_values_at_adjacent_nodes_are_one_crest(rng):
    x = irregular_x(rng)
    y = L0 + 0.1 * np.cos(3 * K * x)
    i = int(np.argmin(np.abs(x - 2 * W / 3)))  # the interior crest
    y[i + 1] = y[i]
    y[1] = y[0]  # the crest on the mirror x = 0
    assert finger_count(edge(x, y)) == 3
    # a plateau equal only up to round-off: c, c - ulp, c, c - ulp at the crest
    c = y[i]
    y[i - 1 : i + 3] = [c, np.nextafter(c, 0.0), c, np.nextafter(c, 0.0)]
    assert finger_count(edge(x, y)) == 3


def test_noise_below_the_prominence(rng):
    x = irregular_x(rng, 601)
    y = L0 + 0.1 * np.cos(3 * K * x) + 1e-4 * rng.uniform(-1, 1, len(x))
    assert finger_count(edge(x, y), prominence=1e-3) == 3
    # at zero prominence the noise is resolved (it is far above round-off)
    assert finger_count(edge(x, y)) > 3


def test_flat_front_with_round_off_noise(rng):
    x = irregular_x(rng)
    assert finger_count(edge(x, np.full_like(x, L0))) == 0
    noisy = L0 + 1e-12 * rng.standard_normal(len(x))
    assert finger_count(edge(x, noisy)) <= 1
    # a nearly flat cosine front with the same noise: one crest per wavelength
    nearly = L0 + 1e-6 * np.cos(K * x) + 1e-12 * rng.standard_normal(len(x))
    assert finger_count(edge(x, nearly)) == 1


def test_twin_crests_either_side_of_a_mirror_dip(rng):
    x = irregular_x(rng)
    base = L0 + 0.1 * np.cos(K * x)
    dip = np.exp(-((x / 0.3) ** 2))  # centred on the mirror x = 0
    shallow = edge(x, base - 0.01 * dip)
    deep = edge(x, base - 0.2 * dip)
    assert finger_count(shallow, prominence=0.02) == 1
    assert finger_count(shallow) == 2
    assert finger_count(deep, prominence=0.02) == 2


@pytest.mark.parametrize("m", [1, 2])
def test_overhanging_edge(m):
    s = np.linspace(0.0, W, 401)
    x = s + 0.7 * np.sin(2 * K * s) / K  # x folds back: the edge is not a graph
    pts = edge(x, L0 + 0.5 * np.cos(m * K * s))
    assert np.any(np.diff(pts[:, 0]) < 0)
    assert not EdgeCurve(pts, W).is_graph()
    assert finger_count(pts) == m
    assert finger_count(pts, prominence=0.1) == m


def test_periodic_prominences_by_hand():
    z = np.array([0.0, 3.0, 1.0, 3.0, 0.0, 2.0])
    # the first of the equal crests is the highest (prominence max - min); the second
    # keeps the col at z = 1 towards it
    np.testing.assert_allclose(periodic_prominences(z), [0, 3, 0, 2, 0, 2])
    assert periodic_prominences(np.array([1.0, 1.0, 1.0])).tolist() == [0, 0, 0]
    assert periodic_prominences(np.array([2.0])).tolist() == [0]


def test_prominences_agree_with_scipy_on_three_periods(rng):
    z = rng.standard_normal(97)  # no ties
    ours = periodic_prominences(z)
    n = len(z)
    tiled = np.tile(z, 3)
    peaks, _ = find_peaks(tiled)
    prom = peak_prominences(tiled, peaks)[0]
    middle = (peaks >= n) & (peaks < 2 * n)
    theirs = np.zeros(n)
    theirs[peaks[middle] - n] = prom[middle]
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-14)
