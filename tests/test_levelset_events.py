"""Changes of topology as typed events (``monolayer.levelset.events``): synthetic level sets
whose topology changes in a known way, and a run through a change of topology."""

from __future__ import annotations

import math

import numpy as np
import pytest

ngs = pytest.importorskip("ngsolve")
pytest.importorskip("shapely")
from monolayer.levelset import quadrant, strip  # noqa: E402
from monolayer.levelset.events import (  # noqa: E402
    EventKind,
    TopologyEvent,
    find_events,
    shape_from_values,
)

H = 0.05


@pytest.fixture(scope="module")
def quad():
    return quadrant(1.6, H)


@pytest.fixture(scope="module")
def cell():
    return strip(1.0, 2.0, H)  # [0, pi] x [0, 2]


def vertices(bg) -> np.ndarray:
    return np.array([v.point for v in bg.mesh.vertices], dtype=float)


def shape(bg, phi):
    xy = vertices(bg)
    return shape_from_values(bg, phi(xy[:, 0], xy[:, 1]))


def two_discs(R: float):
    c1, c2 = (0.4, 0.8), (0.8, 0.4)  # islands touching no mirror, 0.566 apart

    def phi(x, y):
        return np.minimum(np.hypot(x - c1[0], y - c1[1]), np.hypot(x - c2[0], y - c2[1])) - R

    return phi


def test_two_discs_merging_as_they_grow(quad) -> None:
    before, after = shape(quad, two_discs(0.25)), shape(quad, two_discs(0.32))
    assert len(before.pieces) == 2 and len(after.pieces) == 1
    assert before.mirrors == (frozenset(), frozenset())
    events = find_events(before, after, 1.0, 1.5)
    assert [e.kind for e in events] == [EventKind.PIECES_MERGED]
    e = events[0]
    assert isinstance(e, TopologyEvent) and e.time == 1.5 and e.time_before == 1.0
    # they meet half-way between the centres, on the line of symmetry
    assert math.dist(e.position, (0.6, 0.6)) < H
    assert len(e.areas_before) == 2 and len(e.areas_after) == 1
    # P1 polygons of discs: areas O(h^2) from pi R^2
    for a in e.areas_before:
        assert abs(a - math.pi * 0.25**2) < 0.01 * math.pi * 0.25**2
    assert e.areas_after[0] > sum(e.areas_before)
    # growing discs that stay apart change nothing
    assert find_events(shape(quad, two_discs(0.2)), before, 0.0, 1.0) == []


def ring(inner: float, outer: float = 0.8):
    def phi(x, y):
        r = np.hypot(x, y)
        return np.maximum(r - outer, inner - r) if inner > 0 else r - outer

    return phi


def test_ring_whose_hole_closes(quad) -> None:
    """A quarter ring about the origin: its hole is bounded by the tissue and both mirror
    lines (a hole of the full ring), and it closes at the centre."""
    before, after = shape(quad, ring(0.3)), shape(quad, ring(0.0))
    assert len(before.pieces) == len(after.pieces) == 1
    assert len(before.holes) == 1 and before.holes_per_piece == (1,)
    assert after.holes == () and after.holes_per_piece == (0,)
    events = find_events(before, after, 2.0, 2.2)
    assert [e.kind for e in events] == [EventKind.HOLE_CLOSED]
    e = events[0]
    assert e.position == (0.0, 0.0)  # the unfolded centroid of the quarter hole
    assert abs(e.areas_before[0] - math.pi * 0.3**2 / 4) < 0.01 * math.pi * 0.3**2 / 4
    assert e.areas_after == ()
    # and the reverse is a hole that opens
    assert [e.kind for e in find_events(after, before, 0, 1)] == [EventKind.HOLE_OPENED]


def test_hole_inside_a_piece_touching_no_mirror(quad) -> None:
    def phi(x, y):
        r = np.hypot(x - 0.7, y - 0.7)
        return np.maximum(r - 0.45, 0.15 - r)

    s = shape(quad, phi)
    assert len(s.pieces) == 1 and s.holes_per_piece == (1,)
    assert len(s.pieces[0].interiors) == 1  # a hole of the polygon itself
    hole = find_events(s, shape(quad, lambda x, y: np.hypot(x - 0.7, y - 0.7) - 0.45), 0, 1)
    assert [e.kind for e in hole] == [EventKind.HOLE_CLOSED]
    assert math.dist(hole[0].position, (0.7, 0.7)) < 0.01


def trough(depth: float, x0: float):
    def phi(x, y):
        return y - (1.0 - depth * np.exp(-(((x - x0) / 0.4) ** 2)))

    return phi


def test_strip_whose_trough_pinches_off_against_the_mirror(cell) -> None:
    """A trough in mid-cell that reaches the bottom mirror cuts the tissue in two."""
    x0 = 0.5 * cell.width
    before, after = shape(cell, trough(0.9, x0)), shape(cell, trough(1.2, x0))
    assert len(before.pieces) == 1 and len(after.pieces) == 2
    assert before.mirrors == (frozenset({"left", "right", "bottom"}),)
    events = find_events(before, after, 3.0, 3.1)
    assert [e.kind for e in events] == [EventKind.PINCH_OFF]
    e = events[0]
    assert abs(e.position[0] - x0) < H and 0.0 <= e.position[1] < H
    assert len(e.areas_after) == 2 and abs(e.areas_after[0] - e.areas_after[1]) < 1e-3
    assert [e.kind for e in find_events(after, before, 0, 1)] == [EventKind.PIECES_MERGED]


def test_trough_on_the_mirror_line_detaches_the_piece_from_its_image(cell) -> None:
    """A trough at x = 0 that reaches the bottom: in the cell the tissue stays one piece,
    but it leaves the mirror x = 0, i.e. it separates from its mirror image."""
    before, after = shape(cell, trough(0.9, 0.0)), shape(cell, trough(1.2, 0.0))
    assert len(before.pieces) == len(after.pieces) == 1
    events = find_events(before, after, 0.0, 1.0)
    assert [(e.kind, e.mirror) for e in events] == [(EventKind.PIECE_DETACHED, "left")]
    x, y = events[0].position
    assert x == 0.0 and 0.0 <= y < H
    back = find_events(after, before, 1.0, 2.0)
    assert [(e.kind, e.mirror) for e in back] == [(EventKind.PIECES_MERGED, "left")]


def test_piece_shrinking_to_nothing(quad) -> None:
    small = shape(quad, lambda x, y: np.hypot(x - 0.8, y - 0.8) - 0.2)
    gone = shape(quad, lambda x, y: np.hypot(x - 0.8, y - 0.8) + 0.1)
    assert gone.pieces == () and gone.area == 0.0
    events = find_events(small, gone, 4.0, 4.5)
    assert [e.kind for e in events] == [EventKind.PIECE_VANISHED]
    assert math.dist(events[0].position, (0.8, 0.8)) < 1e-3
    assert events[0].areas_after == ()
    assert abs(events[0].areas_before[0] - small.area) < 1e-15


def test_run_through_a_hole_that_heals() -> None:
    """A quarter disc with a hole off the mirrors, under edge tension: the hole shrinks and
    closes, and the run records one event, when the edge count drops from 2 to 1."""
    from monolayer import Parameters
    from monolayer.levelset.evolution import LevelSetEvolution

    ngs.SetNumThreads(1)
    centre, radius = (0.35, 0.3), 0.12
    r = ngs.sqrt(ngs.x**2 + ngs.y**2)
    rh = ngs.sqrt((ngs.x - centre[0]) ** 2 + (ngs.y - centre[1]) ** 2)
    phi = ngs.IfPos(r - 0.7 - (radius - rh), r - 0.7, radius - rh)
    run = LevelSetEvolution(Parameters(1.0, 1.0, -0.5, Ca=0.2), quadrant(1.0, H), phi)
    res = run.run(t_end=1.0, dt=0.1)
    assert res.status == 0 and list(res.tissue_pieces) == [1] * len(res.t)
    assert res.edge_pieces[0] == 2 and res.edge_pieces[-1] == 1
    closed = int(np.flatnonzero(res.edge_pieces == 1)[0])
    assert [e.kind for e in res.events] == [EventKind.HOLE_CLOSED]
    e = res.events[0]
    assert e.time == res.t[closed] and e.time_before == res.t[closed - 1]
    assert math.dist(e.position, centre) < radius  # where the hole was
    assert e.areas_before[0] < (2 * H) ** 2 < math.pi * radius**2  # it shrank first
    assert "1 topology event(s)" in repr(res)


def test_discs_on_the_mirrors_merge_and_enclose_a_hole(quad) -> None:
    """Half discs on the two mirror lines grow into one: the pieces merge and the corner
    between them, bounded by the tissue and both mirrors, becomes a hole."""

    def phi(R: float):
        return lambda x, y: np.minimum(np.hypot(x - 0.5, y), np.hypot(x, y - 0.5)) - R

    before, after = shape(quad, phi(0.3)), shape(quad, phi(0.4))
    assert set(before.mirrors) == {frozenset({"bottom"}), frozenset({"left"})}
    assert after.mirrors == (frozenset({"left", "bottom"}),) and after.holes_per_piece == (1,)
    events = find_events(before, after, 0.0, 1.0)
    assert [e.kind for e in events] == [EventKind.PIECES_MERGED, EventKind.HOLE_OPENED]
    merged, hole = events
    assert math.dist(merged.position, (0.25, 0.25)) < H and merged.mirror is None
    assert hole.position == (0.0, 0.0) and hole.areas_before == ()


def test_run_through_a_merger_of_two_growing_islands() -> None:
    """Half discs on the two mirror lines, 0.037 apart, grow into one (with the predictor
    redistanced): one record shows the merger and the hole it encloses at the corner."""
    from monolayer import Parameters
    from monolayer.levelset.evolution import LevelSetEvolution

    ngs.SetNumThreads(1)
    d1 = ngs.sqrt((ngs.x - 0.5) ** 2 + ngs.y**2)
    d2 = ngs.sqrt(ngs.x**2 + (ngs.y - 0.5) ** 2)
    phi = ngs.IfPos(d1 - d2, d2, d1) - 0.335
    run = LevelSetEvolution(
        Parameters(1.0, 0.5, 0.0), quadrant(1.2, H), phi, redistance_predictor=True
    )
    res = run.run(t_end=0.6, dt=0.2)
    assert res.status == 0 and res.tissue_pieces[0] == 2 and res.tissue_pieces[-1] == 1
    merged_at = res.t[int(np.flatnonzero(res.tissue_pieces == 1)[0])]
    assert [e.kind for e in res.events] == [EventKind.PIECES_MERGED, EventKind.HOLE_OPENED]
    merged, hole = res.events
    assert merged.time == hole.time == merged_at
    assert math.dist(merged.position, (0.25, 0.25)) < H  # half-way between the centres
    assert abs(sum(merged.areas_before) - merged.areas_after[0]) < 0.05 * merged.areas_after[0]
    assert hole.position == (0.0, 0.0) and hole.areas_after[0] > 0
