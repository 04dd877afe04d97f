"""The sheet split at its midline y = 0: pieces of tissue that end on the midline
(monolayer.freeboundary.topology.split_at_midline, rejoin_pieces; EdgeCurve.ends)."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer.freeboundary.contact import detect_contact
from monolayer.freeboundary.curves import signed_area
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.topology import (
    MergeOnContact,
    StripBoundary,
    merge_at_contact,
    strip_boundary_problem,
)
from monolayer.parameters import Parameters
from monolayer.radial import edge_speed


def _arc(centre: tuple[float, float], radius: float, a0: float, a1: float, n: int = 200):
    th = np.linspace(a0, a1, n)
    return np.column_stack([centre[0] + radius * np.cos(th), centre[1] + radius * np.sin(th)])


def test_edge_ends_on_the_midline_meet_it_at_right_angles() -> None:
    """A quarter circle from x = 0 to y = 0: resampling (mirror-extended across both lines)
    keeps the circle, the curvature is 1/R up to the ends, and the ends are read back."""
    R, W = 2.0, 5.0
    edge = EdgeCurve(_arc((0, 0), R, np.pi / 2, 0), W, ("left", "bottom"))
    assert np.allclose(edge.curvature(), 1 / R, rtol=1e-9)
    fine = edge.resampled(spacing=0.02)
    assert fine.ends == ("left", "bottom")
    assert np.allclose(np.hypot(*fine.points.T), R, atol=1e-6)
    assert EdgeCurve.between_mirrors(fine.points, W).ends == ("left", "bottom")
    right = EdgeCurve.between_mirrors(_arc((W, 0), 1.0, np.pi, np.pi / 2), W)
    assert right.ends == ("bottom", "right")
    with pytest.raises(ValueError, match="ends"):
        EdgeCurve(edge.points, W, ("bottom", "left"))


def test_pieces_at_the_midline_move_as_discs() -> None:
    """A quarter disc in the corner (0, 0), a half disc on the midline and a quarter disc in
    the corner (pi/k, 0) are whole discs by the mirror symmetry: the edge speed of each is
    radial.edge_speed of a disc of its radius (independent 1D theory)."""
    params = Parameters(Lambda=2.0, beta=1.0, alpha=-0.5, Ca=0.01)
    W = 8.0
    left = EdgeCurve(_arc((0, 0), 1.5, np.pi / 2, 0), W, ("left", "bottom"))
    middle = EdgeCurve(_arc((4.0, 0), 0.8, np.pi, 0), W, ("bottom", "bottom"))
    right = EdgeCurve(_arc((W, 0), 1.0, np.pi, np.pi / 2), W, ("bottom", "right"))
    d = Discretisation(left, params, MeshSpec(h_edge=0.05, h_bulk=0.2), pieces=(middle, right))
    d.rhs(np.zeros(d.size))
    for name, R in (("edge", 1.5), ("piece1", 0.8), ("piece2", 1.0)):
        un = d.motion.edge_values(d._un, name)
        expected = float(edge_speed(R, params.Lambda, params.beta, params.alpha, params.Ca))
        assert np.mean(un) == pytest.approx(expected, rel=2e-4), name
        assert np.ptp(un) < 3e-3 * abs(expected), name
    curve = d.edge_curve()
    assert [s.ends for s in curve.sheets] == [
        ("left", "bottom"),
        ("bottom", "bottom"),
        ("bottom", "right"),
    ]
    assert d.area() == pytest.approx(np.pi * (1.5**2 / 4 + 0.8**2 / 2 + 1.0 / 4), rel=1e-5)


def _sulcus_edge(depth: float = 0.97, x0: float = 2.0, width: float = 0.15) -> EdgeCurve:
    W = np.pi
    x = np.linspace(0, W, 801)
    return EdgeCurve(np.column_stack([x, 1.0 - depth * np.exp(-(((x - x0) / width) ** 2))]), W)


def test_a_sulcus_reaching_the_midline_splits_the_sheet() -> None:
    """The contact with y = 0 cuts the sheet in two pieces ending on the midline either
    side of the sulcus; only the thin tissue at its tip is lost; the state packs and
    unpacks; the new domain meshes with the pieces' areas."""
    edge = _sulcus_edge()
    contact = detect_contact(edge.points, edge.width, rel_distance=2.0, h=0.05)
    assert contact.kind == "mirror y=0"
    new, event = merge_at_contact(StripBoundary(edge), contact, 1.0, 0.01, clearance=0.05)
    assert event.kind == "sheet split at the midline"
    assert event.x == pytest.approx(2.0, abs=0.01)
    left, right = new.sheets
    assert left.ends == ("left", "bottom") and right.ends == ("bottom", "right")
    assert left.points[-1, 0] < 2.0 < right.points[0, 0]
    assert right.points[0, 0] - left.points[-1, 0] >= 0.05 - 1e-12
    before = abs(signed_area(edge.tissue_polygon()))
    assert 0 < before - new.piece_areas().sum() < 0.01 * 0.05 + 0.05 * 0.05
    assert strip_boundary_problem(new, 0.05) is None
    again = StripBoundary.unpack(new.points, edge.width)
    assert [s.ends for s in again.sheets] == [s.ends for s in new.sheets]
    assert np.allclose(again.pieces[0].points, right.points)
    d = Discretisation(new.edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.1), pieces=new.pieces)
    assert d.area() == pytest.approx(new.piece_areas().sum(), rel=1e-3)
    assert set(d.mesh.GetBoundaries()) == {"edge", "piece1", "left", "right", "bottom"}


def test_pieces_touching_across_the_gap_rejoin_round_a_hole_cut_by_the_midline() -> None:
    """Two pieces leaning over the gap between them merge where they touch; the gap below,
    closed by the midline, becomes a hole cut by it (the tissue is outside it)."""
    W = 4.0
    # left piece: flat at y = 1 to x = 1.5, overhanging to the right, down to (2, 0)
    s = np.linspace(0, 1, 120)
    hump = np.column_stack([1.5 + 0.49 * np.sin(np.pi * s), 1.0 - s])  # out to x = 1.99
    left = np.vstack([np.column_stack([np.linspace(0, 1.5, 60)[:-1], np.ones(59)]), hump])
    left[-1] = [1.5, 0.0]
    right = left[::-1] * [-1, 1] + [W, 0]  # its mirror image about x = 2
    A = EdgeCurve(left, W, ("left", "bottom"))
    B = EdgeCurve(right, W, ("bottom", "right"))
    boundary = StripBoundary(A, pieces=(B,))
    merge = MergeOnContact(merge_distance=2.0)
    out = merge._pieces_touching(boundary, 1.0, 0.05, 0.01)
    assert out is not None and not isinstance(out, str)
    new, event = out
    assert event.kind == "pieces rejoined round a hole cut by the midline"
    assert event.x == pytest.approx(2.0, abs=0.02)
    assert len(new.sheets) == 1 and new.edge.spans
    (hole,) = new.holes
    assert hole.points[0, 1] == 0 and hole.points[-1, 1] == 0
    assert abs(signed_area(hole.points)) == pytest.approx(event.detail["area"])
    d = Discretisation(new.edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.1), holes=new.holes)
    tissue = abs(signed_area(new.edge.tissue_polygon())) - abs(signed_area(hole.points))
    assert d.area() == pytest.approx(tissue, rel=1e-3)
    # the outward normal on the hole's edge points into the hole (towards x = 2)
    import ngsolve as ngs

    n = ngs.specialcf.normal(2)
    flux = ngs.Integrate((n[0] * (ngs.x - 2.0) + n[1] * ngs.y) * ngs.ds("hole1"), d.mesh)
    assert flux < 0


def test_a_retracting_sheet_splits_at_its_trough_and_goes_on() -> None:
    """alpha below alpha_c: the sheet dewets and its trough (x = pi/2) reaches the
    midline; the run goes on with two pieces, the tissue area continuous across the split."""
    from monolayer.freeboundary.simulation import Simulation

    sim = Simulation(
        Parameters(Lambda=1.0, beta=1.0, alpha=-3.0),
        k=1.0,
        amplitude=0.0,
        modes={2: 0.45},
        mesh=MeshSpec(h_edge=0.05, h_bulk=0.1),
        rtol=1e-4,
    )
    sim.add_stop_condition("contact", MergeOnContact(max_turn=None))
    res = sim.run(t_end=7.4)
    assert res.status == 0, res.message
    splits = [e for e in sim.state.events if e["kind"] == "sheet split at the midline"]
    assert splits and splits[0]["x"] == pytest.approx(np.pi / 2, abs=0.1)
    steps = res.steps
    after = steps.where(steps.n_pieces == 2, drop=True)
    before = steps.where(steps.n_pieces == 1, drop=True)
    assert len(after.t) >= 2 and np.isnan(after.L1).all()
    # the area lost at the split is the thin tissue at the trough (below the contact distance)
    jump = float(before.area[-1] - after.area[0])
    rate = float(-(after.area[1] - after.area[0]) / (after.t[1] - after.t[0]))
    assert abs(jump - rate * float(after.t[0] - before.t[-1])) < 0.01


def test_a_rupture_height_splits_the_sheet_where_it_is_that_thin() -> None:
    """With ``rupture_height`` the split comes where the edge is that close to the midline,
    whatever the mesh; without it, only within the merge distance (one local spacing)."""
    edge = _sulcus_edge(depth=0.96)  # the tip 0.04 above the midline
    boundary = StripBoundary(edge)
    args = (boundary, 1.0, 0.05, 0.01)
    assert MergeOnContact(max_turn=None)._sheet_contacts(*args) is None
    assert MergeOnContact(max_turn=None, rupture_height=0.03)._sheet_contacts(*args) is None
    new, event = MergeOnContact(max_turn=None, rupture_height=0.05)._sheet_contacts(*args)
    assert event.kind == "sheet split at the midline"
    assert event.x == pytest.approx(2.0, abs=0.005)
    assert [s.ends for s in new.sheets] == [("left", "bottom"), ("bottom", "right")]
    # the tissue below the rupture height at the tip is what goes
    lost = abs(signed_area(edge.tissue_polygon())) - new.piece_areas().sum()
    assert 0 < lost < 0.05 * (new.pieces[0].points[0, 0] - new.edge.points[-1, 0]) + 1e-3


def test_pieces_whose_ends_meet_on_the_midline_join_there() -> None:
    """Two pieces whose ends on y = 0 come within the contact distance: the gap closes at
    the midline, one edge from x = 0 to pi/k is left, its notch clear of the midline."""
    W = 4.0
    # walls at 45 degrees to the midline, 0.02 apart there (a closing V-shaped gap)
    s = np.linspace(0, 1, 151)
    flat_a = np.column_stack([np.linspace(0, 0.5, 50)[:-1], np.full(49, 1.0)])
    A = EdgeCurve(np.vstack([flat_a, np.column_stack([0.5 + s, 1 - s])]), W, ("left", "bottom"))
    flat_b = np.column_stack([np.linspace(2.52, W, 50)[1:], np.full(49, 1.0)])
    B = EdgeCurve(np.vstack([np.column_stack([1.52 + s, s]), flat_b]), W, ("bottom", "right"))
    out = MergeOnContact()._pieces_touching(StripBoundary(A, pieces=(B,)), 1.0, 0.05, 0.01)
    new, event = out
    assert event.kind == "gap closed at the midline"
    assert event.x == pytest.approx(1.51, abs=1e-9)
    assert len(new.sheets) == 1 and new.edge.spans
    assert np.min(new.edge.points[1:-1, 1]) > 0.02
    assert strip_boundary_problem(new, 0.05) is None
