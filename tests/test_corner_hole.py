"""Corner holes: cell-free holes cut by two mirror lines, a side mirror and the midline
(monolayer.freeboundary.topology: hole_mirrors, is_corner_hole, merge_at_contact; the meshes
of monolayer.freeboundary.mesh). A piece of the sheet that ends on the midline and whose wall
reaches the side mirror x = 0 (or pi/k) encloses the empty corner below it."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer.freeboundary.curves import BoundaryCurve, signed_area
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.topology import (
    MergeOnContact,
    StripBoundary,
    TopologyEvent,
    hole_mirrors,
    is_corner_hole,
    open_cut_hole,
    strip_boundary_problem,
)
from monolayer.parameters import Parameters
from monolayer.radial import ring_radii, ring_speeds

PARAMS = Parameters(Lambda=2.0, beta=1.0, alpha=-0.5, Ca=0.01)
W, R_IN, R_OUT = 6.0, 0.8, 2.0


def _arc(radius: float, n: int = 200) -> np.ndarray:
    th = np.linspace(np.pi / 2, 0.0, n)  # from x = 0 down to y = 0
    return np.column_stack([radius * np.cos(th), radius * np.sin(th)])


def _quarter_ring() -> StripBoundary:
    """A quarter of a ring centred on the corner (0, 0): by the two mirror symmetries the
    whole ring of radii R_IN < R_OUT (independent 1D theory: monolayer.radial)."""
    edge = EdgeCurve(_arc(R_OUT), W, ("left", "bottom"))
    pts = _arc(R_IN)
    return StripBoundary(edge, (BoundaryCurve(pts, hole_mirrors(pts, W)),))


def test_corner_hole_is_read_off_its_ends_and_closed_round_the_corner() -> None:
    boundary = _quarter_ring()
    (hole,) = boundary.holes
    assert is_corner_hole(hole)
    assert hole.mirrors == ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))  # x = 0 first (clockwise)
    assert np.allclose(hole.polygon()[-1], [0.0, 0.0])
    assert boundary.hole_areas()[0] == pytest.approx(np.pi * R_IN**2 / 4, rel=1e-4)
    assert strip_boundary_problem(boundary, 0.05) is None
    again = StripBoundary.unpack(boundary.points, W)  # (not read as a piece of the sheet)
    assert not again.pieces and len(again.holes) == 1
    assert np.allclose(again.holes[0].points, hole.points)
    assert again.holes[0].mirrors == hole.mirrors


@pytest.mark.parametrize("polygon_first", [False, True])
def test_quarter_ring_edges_move_as_the_ring_theory_says(polygon_first: bool) -> None:
    """Both meshers (OCC splines; the polygon with the hole spliced into the sheet's
    boundary): the domain's area, and the edge speeds of the outer edge and of the corner
    hole's edge against radial.ring_speeds (measured 5e-5 and 1.4e-4 rel. at h_edge 0.05)."""
    boundary = _quarter_ring()
    d = Discretisation(
        boundary.edge,
        PARAMS,
        MeshSpec(h_edge=0.05, h_bulk=0.2),
        holes=boundary.holes,
        polygon_first=polygon_first,
    )
    assert d.mesher == ("polygon" if polygon_first else "occ")
    assert d.area() == pytest.approx(np.pi * (R_OUT**2 - R_IN**2) / 4, rel=2e-5)
    d.rhs(np.zeros(d.size))
    dR_in, dR_out = ring_speeds(R_IN, R_OUT, PARAMS.Lambda, PARAMS.beta, PARAMS.alpha, PARAMS.Ca)
    outer = d.motion.edge_values(d._un, "edge")
    hole = -d.motion.edge_values(d._un, "hole1")  # (n points into the hole: dR/dt = -u.n)
    assert np.mean(outer) == pytest.approx(float(dR_out), rel=5e-4)
    assert np.mean(hole) == pytest.approx(float(dR_in), rel=5e-4)
    assert np.ptp(outer) < 2e-3 * abs(float(dR_out))
    assert np.ptp(hole) < 2e-3 * abs(float(dR_in))


def test_corner_hole_follows_ring_radii_in_time() -> None:
    """The run moves the hole's ends along both mirrors: its radius and the outer radius
    at t = 2 agree with radial.ring_radii (measured 2.3e-5 and 7e-6 rel.)."""
    from monolayer.freeboundary.simulation import Simulation

    sim = Simulation(
        PARAMS, k=np.pi / W, amplitude=0.0, mesh=MeshSpec(h_edge=0.05, h_bulk=0.2), rtol=1e-5
    )
    sim.initial_edge = _quarter_ring()
    sim.add_stop_condition("contact", MergeOnContact())
    res = sim.run(t_end=2.0)
    assert res.status == 0, res.message
    curve = sim._disc.edge_curve()
    (hole,) = curve.holes
    assert is_corner_hole(hole)
    r_hole = np.hypot(*hole.points.T)
    r_edge = np.hypot(*curve.edge.points.T)
    theory = ring_radii(
        np.array([2.0]), R_IN, R_OUT, PARAMS.Lambda, PARAMS.beta, PARAMS.alpha, PARAMS.Ca
    )
    assert np.mean(r_hole) == pytest.approx(float(theory.R_in[0]), rel=1e-4)
    assert np.mean(r_edge) == pytest.approx(float(theory.R_out[0]), rel=1e-4)
    assert np.ptp(r_hole) < 1e-3 * R_IN
    assert float(res.steps.n_holes[-1]) == 1
    assert float(res.steps.hole_area[-1]) == pytest.approx(
        np.pi * float(theory.R_in[0]) ** 2 / 4, rel=1e-3
    )


def _overhanging_piece(at_end: bool) -> EdgeCurve:
    """A piece ending on the midline at x = 1 whose wall leans over the empty corner and
    comes within 0.015 of the mirror x = 0 at y = 1.5 (meeting y = 0 at right angles), then
    a flat top at y = 3 to x = pi/k; or its mirror image about x = W/2."""
    width = 4.0
    s = np.linspace(0, 1, 300)
    wall = np.column_stack([1.0 - 0.985 * np.sin(np.pi * s) ** 2, 3 * s])
    top = np.column_stack([np.linspace(1, width, 120)[1:], np.full(119, 3.0)])
    points = np.vstack([wall, top])
    if at_end:
        return EdgeCurve(points[::-1] * [-1, 1] + [width, 0], width, ("left", "bottom"))
    return EdgeCurve(points, width, ("bottom", "right"))


@pytest.mark.parametrize("at_end", [False, True])
def test_a_piece_reaching_a_side_mirror_encloses_a_corner_hole(at_end: bool) -> None:
    piece = _overhanging_piece(at_end)
    boundary = StripBoundary(piece)
    before = abs(signed_area(piece.tissue_polygon()))
    out = MergeOnContact(merge_distance=2.0)._sheet_contacts(boundary, 1.0, 0.05, 0.01)
    assert out is not None and not isinstance(out, str), out
    new, event = out
    side = "pi/k" if at_end else "0"
    assert event.kind == f"corner hole cut by the mirrors x = {side} and y = 0"
    assert event.y == pytest.approx(1.495, abs=0.01)
    assert new.edge.spans  # the piece now reaches the side mirror: one edge from 0 to pi/k
    (hole,) = new.holes
    assert is_corner_hole(hole)
    corner = [4.0, 0.0] if at_end else [0.0, 0.0]
    assert np.allclose(hole.polygon()[-1], corner)
    # the tissue is what it was (the wall's tip zipped to its image adds a sliver), the
    # hole the empty corner below the wall
    tissue = abs(signed_area(new.edge.tissue_polygon())) - new.hole_areas()[0]
    assert tissue == pytest.approx(before, rel=2e-3)
    assert new.hole_areas()[0] == pytest.approx(event.detail["area"])
    assert strip_boundary_problem(new, 0.05) is None
    again = StripBoundary.unpack(new.points, 4.0)
    assert [s.ends for s in again.sheets] == [("left", "right")] and len(again.holes) == 1
    d = Discretisation(new.edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(tissue, rel=1e-6)
    assert {"edge", "hole1", "left", "right", "bottom"} <= set(d.mesh.GetBoundaries())


def test_a_small_corner_fills_with_tissue() -> None:
    """Below the area floor the corner cut off becomes tissue: no hole is left."""
    piece = _overhanging_piece(False)
    out = MergeOnContact(merge_distance=2.0, hole_area_min=1.0)._sheet_contacts(
        StripBoundary(piece), 1.0, 0.05, 1.0
    )
    new, event = out
    assert event.kind == "corner filled at the mirror x = 0"
    assert not new.holes and new.edge.spans


def test_a_hole_cut_by_the_midline_unpacks_as_a_hole() -> None:
    """A hole cut by the midline has both ends on y = 0 and the orientation of a piece of
    the sheet that ends there: it is told apart by lying inside the tissue of a piece."""
    edge = EdgeCurve.cosine(1.0, 0.0, mean=2.0)
    s = np.linspace(0, np.pi, 60)
    pts = np.column_stack([1.5 + 0.3 * np.cos(s[::-1]), 0.5 * np.sin(s[::-1])])
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    b = StripBoundary(edge, (hole,))
    again = StripBoundary.unpack(b.points, np.pi)
    assert not again.pieces and len(again.holes) == 1
    assert again.hole_areas()[0] == pytest.approx(np.pi * 0.3 * 0.5 / 2, rel=1e-3)


def _ellipse(cx: float, cy: float, a: float, b: float, n: int = 160) -> np.ndarray:
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([cx + a * np.cos(th), cy + b * np.sin(th)])


def test_a_closed_hole_reaching_a_mirror_is_cut_by_it() -> None:
    """A hole 0.01 from x = 0 meets its mirror image: it becomes a hole cut by x = 0
    (both ends on the mirror); the thin tissue between it and the mirror goes."""
    from monolayer.freeboundary.topology import hole_mirror_contact

    edge = EdgeCurve.cosine(1.0, 0.0, mean=2.0)
    hole = BoundaryCurve(_ellipse(0.41, 1.0, 0.4, 0.3), None)
    boundary = StripBoundary(edge, (hole,))
    assert hole_mirror_contact(hole, np.pi, 2.0)[0] == "x = 0"
    out = MergeOnContact(merge_distance=2.0)._holes_at_mirrors(boundary, 1.0, 0.05, 1e-3)
    new, event = out
    assert event.kind == "hole cut by the mirror x = 0"
    (cut,) = new.holes
    assert cut.mirrors == ((1.0, 0.0, 0.0), (1.0, 0.0, 0.0)) and not is_corner_hole(cut)
    # the thin tissue between the hole and the mirror tore: the hole gained that sliver
    assert 0 < new.hole_areas()[0] - np.pi * 0.4 * 0.3 < 0.01 * 0.3
    assert strip_boundary_problem(new, 0.05) is None
    d = Discretisation(edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(2 * np.pi - new.hole_areas()[0], rel=1e-4)


def test_a_corner_hole_reaching_its_side_mirror_splits_in_two() -> None:
    """A corner hole whose wall comes back to x = 0 half way up: the tissue there meets its
    image across the thin neck of the hole, and a hole cut by x = 0 (above) and a corner
    hole (below) are left."""
    # an upper lobe (a circle on x = 0), a neck 0.01 from the mirror from y = 1.6 down to
    # 1.2, a lower lobe round the corner (a quarter circle to (1.2, 0))
    th = np.linspace(np.pi / 2, -np.pi / 2, 200)
    upper = np.column_stack([0.01 + 0.6 * np.cos(th), 2.2 + 0.6 * np.sin(th)])
    neck = np.column_stack([np.full(19, 0.01), np.linspace(1.58, 1.22, 19)])
    th = np.linspace(np.arcsin(1.0) - 0.01 / 1.2, 0.0, 200)
    lower = np.column_stack([1.2 * np.cos(th), 1.2 * np.sin(th)])
    pts = np.vstack([[[0.0, 2.8]], upper, neck, lower])
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    assert is_corner_hole(hole)
    edge = EdgeCurve.cosine(1.0, 0.0, mean=3.5)
    boundary = StripBoundary(edge, (hole,))
    before = boundary.hole_areas()[0]
    new, event = MergeOnContact(merge_distance=2.0)._holes_at_mirrors(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "hole split at the mirror x = 0"
    assert 1.19 < event.y < 1.6
    assert sorted(is_corner_hole(h) for h in new.holes) == [False, True]
    # the neck's sliver (0.01 x 0.4) became tissue
    assert 0 < before - new.hole_areas().sum() < 2 * 0.01 * 0.4
    assert strip_boundary_problem(new, 0.05) is None
    again = StripBoundary.unpack(new.points, np.pi)
    assert len(again.holes) == 2 and not again.pieces
    d = Discretisation(edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(3.5 * np.pi - new.hole_areas().sum(), rel=1e-4)


def test_a_hole_cut_by_a_mirror_opens_to_the_outside_at_the_mirror() -> None:
    """A hole cut by x = 0 whose top comes within 0.02 of the edge's start on the mirror:
    the bridge of tissue there tears, the edge runs down into the hole and round it; the
    tissue is what it was less the bridge."""
    edge = EdgeCurve.cosine(1.0, 0.0, mean=2.0)
    th = np.linspace(np.pi / 2, -np.pi / 2, 120)
    pts = np.column_stack([0.5 * np.cos(th), 1.5 + 0.48 * np.sin(th)])
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    boundary = StripBoundary(edge, (hole,))
    tissue = abs(signed_area(edge.tissue_polygon())) - boundary.hole_areas()[0]
    out = MergeOnContact()._reaching_sheets(boundary, 1.0, 0.05, 1e-3)
    new, event = out
    assert event.kind == "hole opened to the outside"
    assert not new.holes and new.edge.ends == ("left", "right")
    assert new.edge.points[0, 1] == pytest.approx(1.02, abs=1e-9)  # the hole's lower end
    left = abs(signed_area(new.edge.tissue_polygon()))
    assert 0 < tissue - left < 0.05 * 0.1
    assert strip_boundary_problem(new, 0.05) is None
    # a hole whose top comes near the edge away from the mirror would cut off a piece of
    # tissue at the mirror: not handled, said so
    x = 1.5 * np.cos(th)
    bump = np.where(th > 0, 0.53 * np.exp(-(((x - 1.0) / 0.2) ** 2)), 0.0)
    pts = np.column_stack([x, 1.0 + 0.6 * np.sin(th) + bump])
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    boundary = StripBoundary(edge, (hole,))
    out = open_cut_hole(boundary, 0, 1.0, 0.05, 1e-3)
    assert isinstance(out, str) and "island at a mirror line, not handled" in out
    # the run goes on meanwhile (it stops only if the tissue between them gets thinner
    # than the solver takes)
    assert MergeOnContact()._reaching_sheets(boundary, 1.0, 0.05, 1e-3) is None


def test_a_closed_hole_meeting_a_hole_cut_by_a_mirror_merges_into_it() -> None:
    edge = EdgeCurve.cosine(1.0, 0.0, mean=3.0)
    th = np.linspace(np.pi / 2, -np.pi / 2, 120)
    pts = np.column_stack([0.5 * np.cos(th), 1.5 + 0.5 * np.sin(th)])
    cut = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    closed = BoundaryCurve(_ellipse(0.82, 1.5, 0.3, 0.3, 100), None)  # 0.02 from the cut one
    boundary = StripBoundary(edge, (cut, closed))
    before = boundary.hole_areas().sum()
    new, event = MergeOnContact()._holes_meeting(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "holes merged"
    (merged,) = new.holes
    assert merged.mirrors == cut.mirrors
    assert 0 < new.hole_areas()[0] - before < 0.05 * 0.3  # the bridge between them went
    assert strip_boundary_problem(new, 0.05) is None
    d = Discretisation(edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(3 * np.pi - new.hole_areas()[0], rel=1e-4)


def test_an_island_reaching_the_midline_becomes_a_piece_of_the_sheet() -> None:
    """An island 0.01 above y = 0 between two quarter discs in the corners meets its mirror
    image: a piece ending on the midline at both ends, in the order of x."""
    width = 4.0
    left = EdgeCurve(_arc(0.8), width, ("left", "bottom"))
    right = EdgeCurve(_arc(0.8)[::-1] * [-1, 1] + [width, 0], width, ("bottom", "right"))
    island = BoundaryCurve(_ellipse(2.0, 0.41, 0.5, 0.4, 200), None)
    boundary = StripBoundary(left, islands=(island,), pieces=(right,))
    new, event = MergeOnContact()._islands_at_midline(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "island reached the midline"
    assert event.x == pytest.approx(2.0, abs=0.02)
    assert not new.islands
    assert [s.ends for s in new.sheets] == [
        ("left", "bottom"),
        ("bottom", "bottom"),
        ("bottom", "right"),
    ]
    # the island's area and the thin gap below it, now tissue
    added = new.piece_areas()[1] - np.pi * 0.5 * 0.4
    assert 0 < added < 0.02 * 0.5
    assert strip_boundary_problem(new, 0.05) is None
    # (the polygon mesh: the OCC spline rounds the piece's corners on the midline, where
    # the flat bottom of the island was cut, and adds 0.2 % of area)
    d = Discretisation(
        new.edge,
        Parameters(2.0, 1.0, -1.0),
        MeshSpec(0.05, 0.2),
        pieces=new.pieces,
        polygon_first=True,
    )
    assert d.area() == pytest.approx(new.piece_areas().sum(), rel=1e-9)


def test_an_island_touching_the_edge_of_its_hole_joins_the_tissue() -> None:
    """An island 0.01 from the wall of the hole it lies in: the hole's edge then runs round
    the island; the tissue gains the island and the gap between them."""
    edge = EdgeCurve.cosine(1.0, 0.0, mean=3.5)
    hole = BoundaryCurve(_ellipse(1.5, 2.0, 1.0, 1.0, 300), None)
    island = BoundaryCurve(_ellipse(1.5, 1.31, 0.3, 0.3, 120), None)
    boundary = StripBoundary(edge, (hole,), (island,))
    new, event = MergeOnContact()._islands_in_holes(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "island joined a hole's wall"
    assert event.y == pytest.approx(1.005, abs=0.01)
    assert not new.islands and len(new.holes) == 1
    removed = np.pi * (1.0 - 0.3**2) - new.hole_areas()[0]  # the gap filled
    assert 0 < removed < 0.05 * 0.2
    assert strip_boundary_problem(new, 0.05) is None
    d = Discretisation(edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(3.5 * np.pi - new.hole_areas()[0], rel=1e-4)


def test_two_islands_that_touch_merge() -> None:
    width = 4.0
    left = EdgeCurve(_arc(0.8), width, ("left", "bottom"))
    right = EdgeCurve(_arc(0.8)[::-1] * [-1, 1] + [width, 0], width, ("bottom", "right"))
    a = BoundaryCurve(_ellipse(1.69, 1.0, 0.3, 0.3, 120), None)
    b = BoundaryCurve(_ellipse(2.3, 1.0, 0.3, 0.3, 120), None)  # 0.01 apart
    boundary = StripBoundary(left, islands=(a, b), pieces=(right,))
    new, event = MergeOnContact()._islands_in_holes(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "islands merged"
    (merged,) = new.islands
    assert 0 < new.island_areas()[0] - 2 * np.pi * 0.09 < 0.05 * 0.2  # the gap filled
    assert strip_boundary_problem(new, 0.05) is None
    d = Discretisation(
        new.edge, PARAMS, MeshSpec(0.05, 0.2), islands=new.islands, pieces=new.pieces
    )
    assert d.area() == pytest.approx(new.piece_areas().sum() + new.island_areas()[0], rel=1e-4)


def test_a_hole_cut_by_a_mirror_whose_walls_meet_splits() -> None:
    """A hole cut by x = 0: a channel from the mirror to a round lobe, pinched to 0.012 at
    x = 0.5. Its walls meet there: the lobe becomes a closed hole, the channel's stretch
    next to the mirror stays a hole cut by it, a bridge of tissue between them."""
    x = np.linspace(0.0, 1.0, 101)
    w = 0.006 + 0.2 * (x - 0.5) ** 2
    th = np.linspace(np.pi / 2, -np.pi / 2, 120)[1:-1]
    lobe = np.column_stack([1.0 + 0.3 * np.cos(th), 1.5 + (w[-1] + 0.3) * np.sin(th)])
    pts = np.vstack(
        [np.column_stack([x, 1.5 + w]), lobe, np.column_stack([x[::-1], 1.5 - w[::-1]])]
    )
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    edge = EdgeCurve.cosine(1.0, 0.0, mean=3.0)
    boundary = StripBoundary(edge, (hole,))
    before = boundary.hole_areas()[0]
    new, event = MergeOnContact(merge_distance=2.0)._hole_walls(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "hole split in 2"
    assert event.x == pytest.approx(0.5, abs=0.05)
    cut, closed = new.holes
    assert not cut.closed and cut.mirrors == hole.mirrors and closed.closed
    assert np.max(cut.points[:, 0]) < 0.5 < np.min(closed.points[:, 0])
    # the channel zipped where narrower than the contact distance (0.02, over 0.28)
    assert 0 < before - new.hole_areas().sum() < 0.3 * 0.02
    assert strip_boundary_problem(new, 0.05) is None
    d = Discretisation(edge, PARAMS, MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(3 * np.pi - new.hole_areas().sum(), rel=1e-4)


class _Sim:
    """The part of a simulation that MergeOnContact uses."""

    def __init__(self, boundary: StripBoundary, h_edge: float) -> None:
        from types import SimpleNamespace

        self.mesh_spec = SimpleNamespace(h_edge=h_edge)
        self.disc = SimpleNamespace(edge_curve=lambda: boundary)
        self.t = 1.0
        self.changes: list = []

    def change_topology(self, new, event, earlier=()):  # noqa: ANN001, ANN201
        self.changes.append((new, [*earlier, event]))


def test_a_change_that_leaves_a_wall_thinner_than_the_mesh_is_followed_in_the_same_step() -> None:
    """A piece ending on the midline whose thin finger (0.01 thick, 0.3 long) reaches the
    mirror x = 0: the corner hole it encloses lies behind a wall thinner than the solver
    takes (0.5 h_edge), so in the same step the hole opens to the outside through it."""
    W = 4.0
    up = np.linspace(0, 2.995, 120)
    finger = np.linspace(1.0, 0.705, 30)
    th = np.linspace(-np.pi / 2, -3 * np.pi / 2, 9)[1:-1]
    tip = np.column_stack([0.705 + 0.005 * np.cos(th), 3.0 + 0.005 * np.sin(th)])
    pts = np.vstack(
        [
            np.column_stack([np.ones_like(up), up]),
            np.column_stack([finger[1:], np.full(29, 2.995)]),
            tip,
            np.column_stack([finger[::-1], np.full(30, 3.005)]),
            np.column_stack([np.ones(20), np.linspace(3.005, 3.5, 21)[1:]]),
            np.column_stack([np.linspace(1.0, W, 120)[1:], np.full(119, 3.5)]),
        ]
    )
    pts[:, 0] -= 0.7  # the finger's tip 0.0 to 0.005 from the mirror, its root at x = 0.3
    pts[: len(up), 0] = 0.3
    piece = EdgeCurve(
        pts[np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]], W, ("bottom", "right")
    )
    sim = _Sim(StripBoundary(piece), 0.05)
    assert MergeOnContact(merge_distance=2.0)(sim) is False
    ((new, events),) = sim.changes
    assert [e["kind"] for e in events] == [
        "corner hole cut by the mirrors x = 0 and y = 0",
        "hole opened to the outside",
    ]
    assert not new.holes and new.edge.ends == ("bottom", "right")
    assert strip_boundary_problem(new, 0.05) is None


def test_a_hole_cut_by_the_midline_reaching_the_edge_splits_the_sheet() -> None:
    """A hole cut by the midline whose top comes within 0.02 of the edge: the sheet is cut
    through there, into a piece either side, each ending on the midline at the hole."""
    edge = EdgeCurve.cosine(1.0, 0.0, mean=2.0)
    th = np.linspace(np.pi, 0.0, 200)
    pts = np.column_stack([1.5 + 0.5 * np.cos(th), 1.98 * np.sin(th)])
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    boundary = StripBoundary(edge, (hole,))
    tissue = abs(signed_area(edge.tissue_polygon())) - boundary.hole_areas()[0]
    new, event = MergeOnContact()._reaching_sheets(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "sheet split through a hole cut by the midline"
    assert event.x == pytest.approx(1.5, abs=0.01)
    assert not new.holes
    assert [s.ends for s in new.sheets] == [("left", "bottom"), ("bottom", "right")]
    assert new.sheets[0].points[-1, 0] == pytest.approx(1.0, abs=1e-6)
    assert new.sheets[1].points[0, 0] == pytest.approx(2.0, abs=1e-6)
    assert 0 < tissue - new.piece_areas().sum() < 0.1 * 0.05  # the thin tissue above it
    assert strip_boundary_problem(new, 0.05) is None


def test_a_pointed_hole_reaching_the_midline_leaves_ends_apart() -> None:
    """A teardrop hole whose tip comes within 0.005 of y = 0: cut by the midline, its ends
    there more than 0.5 h_edge apart (widened while the walls stay low: no cusp of tissue
    between them at the tip)."""
    s = np.linspace(0, 2 * np.pi, 240, endpoint=False)
    # a teardrop with its point at the bottom (s = 0), 0.005 above the midline
    x = 2.0 + 0.3 * np.sin(s) * np.sin(s / 2) ** 2
    hole = BoundaryCurve(np.column_stack([x, 0.005 + 0.5 * (1 - np.cos(s))]), None)
    edge = EdgeCurve.cosine(1.0, 0.0, mean=3.0)
    boundary = StripBoundary(edge, (hole,))
    new, event = MergeOnContact()._holes_at_mirrors(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "hole cut by the mirror y = 0"
    (cut,) = new.holes
    assert abs(cut.points[0, 0] - cut.points[-1, 0]) > 0.5 * 0.05
    assert strip_boundary_problem(new, 0.05) is None
    d = Discretisation(edge, PARAMS, MeshSpec(0.05, 0.2), holes=new.holes)
    assert d.area() == pytest.approx(3 * np.pi - new.hole_areas()[0], rel=1e-3)


def test_a_hole_whose_mouth_on_the_midline_closes_is_a_closed_hole_again() -> None:
    """A teardrop hole cut by the midline whose two ends there are 8e-4 apart: the tissue
    either side of its mouth meets its mirror image and the hole is closed again, clear
    of the midline."""
    s = np.linspace(0.02, 2 * np.pi - 0.02, 240)
    x = 2.0 + 0.3 * np.sin(s) * np.sin(s / 2) ** 2
    pts = np.column_stack([x, 0.5 * (1 - np.cos(s))])
    pts[[0, -1], 1] = 0.0
    hole = BoundaryCurve(pts, hole_mirrors(pts, np.pi))
    assert hole.mirrors == ((0.0, 1.0, 0.0), (0.0, 1.0, 0.0))
    assert abs(pts[0, 0] - pts[-1, 0]) < 1e-3
    boundary = StripBoundary(EdgeCurve.cosine(1.0, 0.0, mean=3.0), (hole,))
    new, event = MergeOnContact()._hole_walls(boundary, 1.0, 0.05, 1e-3)
    assert event.kind == "hole closed off the mirror"
    (closed,) = new.holes
    assert closed.closed and np.min(closed.points[:, 1]) > 0.02
    assert strip_boundary_problem(new, 0.05) is None
    assert MergeOnContact()._holes_at_mirrors(new, 1.0, 0.05, 1e-3) is None


def _finger_towards_the_mirror(gap: float, r: float = 0.06, W: float = 4.0) -> EdgeCurve:
    """A piece ending on the midline, its wall at x = 1 with a finger of half-thickness
    ``r`` along y = 3 whose round tip is ``gap`` from the mirror x = 0."""
    xc = gap + r  # the tip's centre
    n = int(round((1.0 - xc) / 0.01))
    wall = np.linspace(1.0, xc, n + 1)
    th = np.linspace(-np.pi / 2, -3 * np.pi / 2, 21)[1:-1]
    pts = np.vstack(
        [
            np.column_stack([np.ones(120), np.linspace(0.0, 3.0 - r, 120)]),
            np.column_stack([wall[1:], np.full(n, 3.0 - r)]),
            np.column_stack([xc + r * np.cos(th), 3.0 + r * np.sin(th)]),
            np.column_stack([wall[::-1], np.full(n + 1, 3.0 + r)]),
            np.column_stack([np.ones(20), np.linspace(3.0 + r, 3.5, 21)[1:]]),
            np.column_stack([np.linspace(1.0, W, 120)[1:], np.full(119, 3.5)]),
        ]
    )
    keep = np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]
    return EdgeCurve(pts[keep], W, ("bottom", "right"))


class _CrossingMesher(_Sim):
    """Refuses to mesh the first new domain: its curved edge "crossed a mirror line"."""

    def change_topology(self, new, event, earlier=()):  # noqa: ANN001, ANN201
        self.changes.append((new, [*earlier, event]))
        if len(self.changes) == 1:
            from monolayer.freeboundary.remeshing import EdgeProblem

            return EdgeProblem(
                "meshing the new domain failed: the edge crossed a mirror line", "mirror"
            )
        return None


def test_a_finger_tip_closer_to_a_mirror_than_the_new_mesh_resolves_meets_it() -> None:
    """A finger tip 0.06 = 1.2 h_edge from x = 0 (the finger 0.12 thick): no contact at the
    local spacings of the edge, but the change made when the new mesh cannot be built (its
    curved edge crossed the mirror) looks for contacts within UNMESHABLE_DISTANCE h_edge
    and finds the tip's."""
    from monolayer.freeboundary.topology import UNMESHABLE_DISTANCE

    h = 0.05
    boundary = StripBoundary(_finger_towards_the_mirror(gap=0.06))
    merge = MergeOnContact(max_turn=None)  # (the finger's square root is not the point)
    assert merge._sheet_contacts(boundary, 1.0, h, 1e-3) is None
    assert UNMESHABLE_DISTANCE * h > 0.06
    new, event = merge._near_contact(boundary, 1.0, h, 1e-3)
    assert event.kind == "corner hole cut by the mirrors x = 0 and y = 0"
    assert event.x == 0.0 and event.y == pytest.approx(3.0, abs=0.01)
    assert merge._contact_distance is None  # (restored)
    # a domain whose mesh fails that way: the tip's change follows in the same step
    assert merge._first_change(boundary, 1.0, h, 1e-3) is None  # (nothing at the spacings)
    sim = _CrossingMesher(boundary, h)
    sealed = TopologyEvent(t=1.0, kind="sulcus sealed", x=2.0, y=3.5)  # (as if just made)
    assert merge._apply(sim, boundary, [sealed]) is False
    (_, tried), (_, made) = sim.changes
    assert [e["kind"] for e in tried] == ["sulcus sealed"]
    assert [e["kind"] for e in made] == ["sulcus sealed", event.kind]


def test_a_meshing_failure_is_resolved_by_its_kind_not_its_wording() -> None:
    """The diagnoses carry a kind (remeshing.EdgeProblem): the mirror and self crossings a
    near contact resolves are told by it, through the rebuild's InvalidEdgeError and the
    message change_topology returns; a bare message with the same words is not acted on."""
    from monolayer.freeboundary.edge import EdgeCurve
    from monolayer.freeboundary.remeshing import (
        EdgeProblem,
        InvalidEdgeError,
        edge_problem,
        problem_kind,
        rebuild,
    )
    from monolayer.freeboundary.topology import _unmeshable, strip_boundary_problem

    crossing = EdgeCurve(np.array([[0.0, 1.0], [-0.2, 1.5], [1.0, 1.2], [2.0, 1.0]]), 2.0)
    problem = edge_problem(crossing)
    assert problem.kind == "mirror" and "crossed a mirror line" in problem
    assert strip_boundary_problem(StripBoundary(crossing), 0.1).kind == "mirror"
    assert problem.prefixed("piece1: ").kind == "mirror"
    with pytest.raises(InvalidEdgeError) as info:
        rebuild(
            EdgeCurve.cosine(1.0, 0.1),
            0.1,
            build=lambda curve: curve,
            edge_of=lambda built: built,
            problem=lambda curve: EdgeProblem("the curved edge went across x = 0", "mirror"),
        )
    assert problem_kind(info.value) == "mirror"
    assert _unmeshable(EdgeProblem(f"meshing the new domain failed: {info.value}", "mirror"))
    assert _unmeshable(EdgeProblem("hole1 intersects itself", "self"))
    assert not _unmeshable("the edge crossed a mirror line")  # (words alone)
    assert not _unmeshable(EdgeProblem("hole1 touches the outer edge", "outer"))
    with pytest.raises(ValueError, match="kind must be one of"):
        EdgeProblem("?", "sideways")
