"""Mirror copies of the half cell and the six-node P2 sampling rule."""

from __future__ import annotations

import numpy as np

from monolayer.io.p2 import P2_EDGES, P2_POINTS, P2_SUBTRIANGLES, split_quadratic
from monolayer.plotting.mirror import mirror_image, mirror_images, mirrored_polyline

W = np.pi / 0.7


def test_copies_reflect_across_both_mirror_lines():
    x = np.array([0.0, 0.3 * W, W])
    assert np.allclose(mirror_image(x, W, 0), x)
    assert np.allclose(mirror_image(x, W, -1), -x)  # across x = 0
    assert np.allclose(mirror_image(x, W, 1), 2 * W - x)  # across x = W
    for j in range(-4, 4):
        lo, hi = sorted(mirror_image(x, W, j)[[0, -1]])
        assert np.isclose(lo, j * W) and np.isclose(hi, (j + 1) * W)
    assert len(mirror_images(x, W, range(-3, 3))) == 6


def test_mirrored_polyline_is_continuous_and_increasing():
    s = np.linspace(0.0, 1.0, 9)
    edge = np.column_stack([W * s, 1.0 + 0.1 * np.cos(np.pi * s)])
    line = mirrored_polyline(edge, W, range(-2, 3))
    assert line.shape == (5 * 9, 2)
    assert np.all(np.diff(line[:, 0]) >= -1e-12)
    joins = np.arange(9, 5 * 9, 9)
    assert np.allclose(line[joins], line[joins - 1])  # images meet on the mirror lines


def test_p2_rule_midpoints_and_subtriangles():
    for m, (a, b) in enumerate(P2_EDGES):
        assert np.allclose(P2_POINTS[3 + m], (P2_POINTS[a] + P2_POINTS[b]) / 2)

    def area(tri):
        (x0, y0), (x1, y1), (x2, y2) = P2_POINTS[list(tri)]
        return 0.5 * ((x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0))

    parent = area((0, 1, 2))
    assert parent > 0  # counter-clockwise, like VTK's triangle6
    sub = [area(t) for t in P2_SUBTRIANGLES]
    assert np.allclose(sub, parent / 4)  # same orientation, the parent split into four
    quads = np.arange(12).reshape(2, 6)
    lin = split_quadratic(quads)
    assert lin.shape == (8, 3) and set(lin.ravel()) == set(range(12))
    assert split_quadratic(lin) is not None and split_quadratic(lin).shape == (8, 3)


def test_holes_are_mirrored_apart_from_the_edge() -> None:
    """Edge points, then a hole's (after a row of NaN): the edge's images form one line,
    every image of the hole is a closed loop of its own."""
    import numpy as np

    from monolayer.plotting.mirror import mirrored_polyline

    width = np.pi
    x = np.linspace(0.0, width, 11)
    edge = np.column_stack([x, 2.0 + 0 * x])
    th = np.linspace(0.0, 2 * np.pi, 8, endpoint=False)
    hole = np.column_stack([1.0 + 0.2 * np.cos(th), 1.0 + 0.2 * np.sin(th)])
    out = mirrored_polyline(np.vstack([edge, [[np.nan, np.nan]], hole]), width, range(-1, 2))
    pieces = np.split(out, np.flatnonzero(np.isnan(out[:, 0])))
    assert len(pieces) == 4  # the edge's three images in one line, three hole loops
    assert np.allclose(pieces[0][:, 1], 2.0) and len(pieces[0]) == 33
    for loop in pieces[1:]:
        loop = loop[1:]  # (the NaN row)
        assert len(loop) == 9 and np.allclose(loop[0], loop[-1])
        centre = loop[:-1].mean(axis=0)
        assert np.allclose(np.linalg.norm(loop - centre, axis=1), 0.2)
