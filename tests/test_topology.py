"""Changes of topology of the strip (monolayer.freeboundary.topology) and holes in the mesh."""

from __future__ import annotations

import numpy as np
import pytest

from monolayer.freeboundary.contact import detect_contact
from monolayer.freeboundary.curves import BoundaryCurve
from monolayer.freeboundary.discretisation import Discretisation
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.mesh import MeshSpec
from monolayer.freeboundary.topology import (
    StripBoundary,
    hole_mirrors,
    merge_at_contact,
    signed_area,
)
from monolayer.parameters import Parameters
from monolayer.radial import ring_speeds

W = 2.0 * np.pi  # k = 0.5


def _line(a: np.ndarray, b: np.ndarray, step: float = 0.01) -> np.ndarray:
    n = max(2, int(np.ceil(np.linalg.norm(b - a) / step)) + 1)
    return np.linspace(a, b, n)[:-1]


def keyhole(neck: float = 0.04, radius: float = 0.8, x0: float = 3.0) -> np.ndarray:
    """A flat edge y = 3 with a cavity (a disc of ``radius`` centred at (x0, 3 - 0.3 -
    radius)) reached through a neck of width ``neck``: its walls are in contact."""
    c = np.array([x0, 3.0 - 0.3 - radius])
    half = 0.5 * neck
    a0 = np.arcsin(half / radius)
    top = c[1] + radius * np.cos(a0)
    # left to right with the tissue below: down the neck's left wall, counterclockwise
    # around the cavity, up the right wall
    angles = np.linspace(np.pi / 2 + a0, 2 * np.pi + np.pi / 2 - a0, 400)
    arc = np.column_stack([c[0] + radius * np.cos(angles), c[1] + radius * np.sin(angles)])
    pts = [
        _line(np.array([0.0, 3.0]), np.array([x0 - half, 3.0])),
        _line(np.array([x0 - half, 3.0]), np.array([x0 - half, top])),
        arc[:-1],
        _line(np.array([x0 + half, top]), np.array([x0 + half, 3.0])),
        _line(np.array([x0 + half, 3.0]), np.array([W, 3.0])),
        np.array([[W, 3.0]]),
    ]
    return np.vstack(pts)


def test_closing_neck_encloses_a_hole_of_the_cavity_area() -> None:
    edge = EdgeCurve(keyhole(), W)
    contact = detect_contact(edge.points, W, rel_distance=1.0, h=0.05)
    assert contact.kind in ("sulcus closing", "fingers touching")  # the gap is outside
    new, event = merge_at_contact(StripBoundary(edge), contact, t=1.0, area_floor=0.01)
    assert event.kind == "hole enclosed" and len(new.holes) == 1
    hole = new.holes[0]
    assert hole.closed and signed_area(hole.points) < 0  # clockwise
    # the cavity; the zipped neck (0.3 long, 0.04 wide) is tissue
    assert abs(signed_area(hole.points)) == pytest.approx(np.pi * 0.8**2, rel=2e-3)
    # the outer edge is flat again, and the walls were zipped up to the top of the neck
    assert np.allclose(new.edge.points[:, 1], 3.0, atol=0.02)
    assert event.y == pytest.approx(3.0, abs=0.02)


def test_tiny_pocket_is_sealed_without_a_hole() -> None:
    edge = EdgeCurve(keyhole(radius=0.03), W)
    contact = detect_contact(edge.points, W, rel_distance=1.0, h=0.05)
    new, event = merge_at_contact(StripBoundary(edge), contact, t=1.0, area_floor=0.01)
    assert event.kind == "sulcus sealed" and not new.holes


def test_trough_meeting_its_mirror_image_leaves_a_hole_cut_by_the_mirror() -> None:
    """The keyhole's right half at x = 0: the cavity is cut by the mirror."""
    pts = keyhole(x0=0.0)
    pts = pts[pts[:, 0] >= 0.02 - 1e-12]  # the right wall is 0.02 from the mirror
    pts = np.vstack([[0.0, pts[0, 1]], pts])
    # start on the mirror at the cavity's bottom: the edge from x = 0 around the cavity
    bottom = np.array([[0.0, 3.0 - 0.3 - 2 * 0.8]])
    right = pts[pts[:, 1] < 3.0 - 1e-9]
    right = right[np.argsort(np.arctan2(right[:, 1] - 1.9, right[:, 0]))]
    edge_pts = np.vstack(
        [
            bottom,
            right[right[:, 0] > 0],
            _line(np.array([0.02, 3.0]), np.array([W, 3.0])),
            [[W, 3.0]],
        ]
    )
    edge = EdgeCurve(edge_pts, W)
    contact = detect_contact(edge.points, W, rel_distance=1.0, h=0.05)
    assert contact.kind == "mirror x=0"
    new, event = merge_at_contact(StripBoundary(edge), contact, t=2.0, area_floor=0.01)
    assert event.kind == "hole cut by the mirror x = 0"
    hole = new.holes[0]
    assert hole.mirrors == hole_mirrors(hole.points, W) and hole.mirrors is not None
    assert abs(signed_area(hole.points)) == pytest.approx(0.5 * np.pi * 0.8**2, rel=2e-2)
    assert new.edge.points[0, 0] == 0.0 and new.edge.points[0, 1] == pytest.approx(3.0, abs=0.02)


def test_a_neck_that_pinches_leaves_an_island() -> None:
    """The keyhole upside down: a bulb of tissue hanging from a thin neck pinches off."""
    pts = keyhole()
    flipped = pts.copy()
    flipped[:, 1] = 6.0 - pts[:, 1]  # the cavity becomes a bulb above the line y = 3
    edge = EdgeCurve(flipped, W)
    contact = detect_contact(edge.points, W, rel_distance=1.0, h=0.05)
    assert contact.kind == "neck pinching"
    new, event = merge_at_contact(StripBoundary(edge), contact, t=1.0, area_floor=0.01)
    assert event.kind == "island pinched off" and not new.holes and len(new.islands) == 1
    assert signed_area(new.islands[0].points) == pytest.approx(np.pi * 0.8**2, rel=2e-3)
    again = StripBoundary.unpack(new.points, W)  # islands are told from holes by orientation
    assert len(again.islands) == 1 and not again.holes


def test_island_far_from_the_edge_moves_as_a_disc() -> None:
    """An island (a disc of tissue, its own free edge) far above the front: its edge speed is
    radial.edge_speed of a disc of that radius."""
    from monolayer.radial import edge_speed

    params = Parameters(Lambda=2.0, beta=1.0, alpha=-0.5, Ca=0.01)
    edge = EdgeCurve.cosine(0.25, 0.0, mean=2.0)
    th = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    island = BoundaryCurve(
        np.column_stack([2 * np.pi + 1.5 * np.cos(th), 6 + 1.5 * np.sin(th)]), None
    )
    d = Discretisation(edge, params, MeshSpec(h_edge=0.05, h_bulk=0.2), islands=(island,))
    d.rhs(np.zeros(d.size))
    un = d.motion.edge_values(d._un, "island1")  # u.n with the island's outward normal
    expected = float(edge_speed(1.5, params.Lambda, params.beta, params.alpha, params.Ca))
    assert np.mean(un) == pytest.approx(expected, rel=1e-4)
    assert np.ptp(un) < 1e-3 * abs(expected)


def test_boundary_with_holes_packs_and_unpacks() -> None:
    edge = EdgeCurve.cosine(0.5, 0.1, mean=3.0)
    th = np.linspace(0, 2 * np.pi, 40, endpoint=False)
    closed = BoundaryCurve(np.column_stack([3 + 0.5 * np.cos(th), 1.5 + 0.4 * np.sin(th)]), None)
    ph = np.linspace(-np.pi / 2, np.pi / 2, 30)
    cut_pts = np.column_stack([0.6 * np.cos(ph), 2.0 + 0.5 * np.sin(ph)])
    cut = BoundaryCurve(cut_pts, hole_mirrors(cut_pts, W))
    b = StripBoundary(edge, (closed, cut))
    again = StripBoundary.unpack(b.points, W)
    assert np.array_equal(again.edge.points, b.edge.points)
    assert [h.closed for h in again.holes] == [True, False]
    assert np.allclose(again.hole_areas(), [np.pi * 0.5 * 0.4, 0.5 * np.pi * 0.6 * 0.5], rtol=1e-2)


def test_hole_far_from_the_edge_moves_as_the_ring_theory_says() -> None:
    """An independent check of the hole's edge conditions: a circular hole deep in the tissue
    (distance to the edge and mirrors >> the screening length sqrt(2/beta) and 1/Lambda)
    sees quiescent tissue; its edge speed is that of a ring with R_out -> infinity."""
    params = Parameters(Lambda=2.0, beta=4.0, alpha=-0.5, Ca=0.02)
    width = np.pi / 0.25
    edge = EdgeCurve.cosine(0.25, 0.0, mean=16.0)
    th = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    hole = BoundaryCurve(np.column_stack([width / 2 + np.cos(th), 8 + np.sin(th)]), None)
    d = Discretisation(edge, params, MeshSpec(h_edge=0.05, h_bulk=0.3), holes=(hole,))
    d.rhs(np.zeros(d.size))
    un = d.motion.edge_values(d._un, "hole1")  # u.n, n into the hole: dR/dt = -u.n
    dR_in, _ = ring_speeds(1.0, 200.0, params.Lambda, params.beta, params.alpha, params.Ca)
    assert dR_in < 0  # the hole closes
    assert -un.mean() == pytest.approx(float(dR_in), rel=5e-4)  # measured 5e-5
    assert np.ptp(un) < 5e-3 * abs(dR_in)  # round: the far field is quiescent


def test_smoothing_fallback_damps_a_node_scale_zigzag_only() -> None:
    from monolayer.freeboundary.remeshing import largest_turn, smoothed

    x = np.linspace(0.0, W, 401)
    zigzag = 2e-3 * (-1.0) ** np.arange(x.size)  # node-scale, as on the Fig. 0 crests
    smooth_part = 1.0 + 0.1 * np.cos(0.5 * x)
    edge = EdgeCurve(np.column_stack([x, smooth_part + zigzag]), W)
    out = smoothed(edge, 1)
    assert np.array_equal(out.points[[0, -1]], edge.points[[0, -1]])
    # one pass removes the alternating part and leaves the smooth one to O(h^2)
    inner = slice(1, -1)
    assert np.max(np.abs(out.points[inner, 1] - smooth_part[inner])) < 1e-5
    assert largest_turn(out.points[2:-2])[0] < 0.1 * largest_turn(edge.points)[0]


def test_polygon_mesh_fallback_meshes_the_same_domain() -> None:
    """netgen.geom2d on the polygon (used when OCC meshing fails at every grading)."""
    import ngsolve as ngs

    from monolayer.freeboundary.mesh import _polygon_mesh

    edge = EdgeCurve.cosine(0.5, 0.2, mean=2.0).resampled(spacing=0.025)
    th = np.linspace(0, 2 * np.pi, 80, endpoint=False)
    hole = np.column_stack([3 + 0.4 * np.cos(th), 1.0 + 0.3 * np.sin(th)])[::-1]  # clockwise
    spec = MeshSpec(h_edge=0.05, h_bulk=0.2)
    mesh = _polygon_mesh([edge], [hole], spec, 2.0)
    polygon = np.vstack([edge.points, [[W, 0.0], [0.0, 0.0]]])
    expected = abs(signed_area(polygon)) - abs(signed_area(hole))
    assert ngs.Integrate(ngs.CoefficientFunction(1.0), mesh) == pytest.approx(expected, rel=1e-9)
    assert set(mesh.GetBoundaries()) == {"bottom", "right", "left", "edge", "hole1"}
    n = ngs.specialcf.normal(2)  # outward: into the hole on its edge
    flux = ngs.Integrate((n[0] * (ngs.x - 3) + n[1] * (ngs.y - 1)) * ngs.ds("hole1"), mesh)
    assert flux < 0


def test_rows_of_an_older_checkpoint_lack_the_new_diagnostics() -> None:
    """A run resumed from a checkpoint written before n_islands existed: NaN, not KeyError."""
    from monolayer.freeboundary.result import diagnostics_dataset

    old = {"t": 0.0, "dt": 0.1, "L1": 0.1, "n_holes": 0.0}
    new = {**old, "t": 1.0, "n_islands": 1.0}
    ds = diagnostics_dataset([old, new], {})
    assert np.isnan(ds.n_islands.values[0]) and ds.n_islands.values[1] == 1.0


def test_a_pinching_hole_splits_in_two() -> None:
    """A dumbbell hole whose waist walls touch: two holes, the waist tissue."""
    from monolayer.freeboundary.topology import closed_contact, split_closed

    t = np.linspace(0, 2 * np.pi, 800, endpoint=False)
    # two lobes joined by a waist 0.02 wide (at x = 0)
    x = 2.0 * np.cos(t)
    y = 0.6 * np.sin(t) * (0.01 / 0.6 + np.abs(np.cos(t)))
    pts = np.column_stack([x, y])
    found = closed_contact(pts, 2.0)
    assert found is not None
    i, j, d = found
    assert d < 0.05 and abs(pts[i, 0]) < 0.2 and abs(pts[j, 0]) < 0.2
    first, second, where = split_closed(
        pts, i, j, 2.0 * np.median(np.linalg.norm(np.diff(pts, axis=0), axis=1))
    )
    areas = sorted(abs(signed_area(p)) for p in (first, second))
    assert abs(where[0]) < 0.2
    assert areas[0] == pytest.approx(areas[1], rel=0.05)  # the two lobes
    total = abs(signed_area(pts))
    assert 0.9 * total < sum(areas) < total


def test_hole_next_to_the_edge_opens_to_the_outside() -> None:
    from monolayer.freeboundary.topology import open_hole

    edge = EdgeCurve.cosine(0.5, 0.0, mean=3.0).resampled(spacing=0.01)
    th = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    hole = BoundaryCurve(np.column_stack([3 + 0.5 * np.cos(th), 2.49 + 0.5 * np.sin(th)]), None)
    b = StripBoundary(edge, (hole,))
    new, event = open_hole(b, 0, t=1.0, clearance=0.05)
    assert event.kind == "hole opened to the outside" and not new.holes
    # the edge now dips round the hole: the tissue lost is the hole and the thin bridge
    tissue = lambda c: abs(signed_area(np.vstack([c.edge.points, [[W, 0], [0, 0]]])))  # noqa: E731
    lost = tissue(b) - tissue(new)
    assert lost == pytest.approx(np.pi * 0.25, rel=0.03)
    assert new.edge.points[0, 0] == 0.0 and new.edge.points[-1, 0] == pytest.approx(W)
    assert not new.edge.self_intersects()


def test_island_next_to_the_edge_rejoins_the_tissue() -> None:
    from monolayer.freeboundary.topology import open_hole

    edge = EdgeCurve.cosine(0.5, 0.0, mean=3.0).resampled(spacing=0.01)
    th = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    island = BoundaryCurve(np.column_stack([3 + 0.5 * np.cos(th), 3.51 + 0.5 * np.sin(th)]), None)
    b = StripBoundary(edge, (), (island,))
    new, event = open_hole(b, 0, t=1.0, clearance=0.05, island=True)
    assert event.kind == "island rejoined the tissue" and not new.islands
    # the tissue gained is the island and the thin gap
    tissue = lambda c: abs(signed_area(np.vstack([c.edge.points, [[W, 0], [0, 0]]])))  # noqa: E731
    assert tissue(new) - tissue(b) == pytest.approx(np.pi * 0.25, rel=0.03)
    assert not new.edge.self_intersects()


def test_two_holes_that_meet_merge_into_one() -> None:
    """Two clockwise circles 0.02 apart: one hole is left, running round both (clockwise,
    simple), with nearly their summed area; the mesh has one hole, normal into it."""
    from monolayer.freeboundary.topology import MergeOnContact

    edge = EdgeCurve.cosine(0.5, 0.0, mean=3.0)
    th = np.linspace(0, 2 * np.pi, 160, endpoint=False)
    circle = np.column_stack([np.cos(th), -np.sin(th)])  # clockwise
    a = BoundaryCurve(np.array([2.0, 1.5]) + 0.5 * circle, None)
    b = BoundaryCurve(np.array([3.02, 1.5]) + 0.5 * circle, None)
    boundary = StripBoundary(edge, (a, b))
    new, event = MergeOnContact()._holes_meeting(boundary, 1.0, 0.05, 0.01)
    assert event.kind == "holes merged"
    assert event.x == pytest.approx(2.51, abs=0.01)
    (hole,) = new.holes
    assert signed_area(hole.points) < 0 and not hole.self_intersects()
    total = 2 * np.pi * 0.25
    assert abs(signed_area(hole.points)) == pytest.approx(total, rel=0.01)
    d = Discretisation(new.edge, Parameters(2.0, 1.0, -1.0), MeshSpec(0.05, 0.2), holes=new.holes)
    tissue = abs(signed_area(np.vstack([edge.points, [[W, 0.0], [0.0, 0.0]]])))
    assert d.area() == pytest.approx(tissue - abs(signed_area(hole.points)), rel=1e-3)


def test_a_z_fold_thinner_than_the_mesh_is_cut_out_before_remeshing():
    """A Z-fold (the edge doubling back twice within 2 h_edge, 1e-5 thick: what a sulcus
    sealed at a corner left on the Fig. 4(d) run) is cut out, leaving the edge running
    forward; a sulcus narrower than the spacing (one reversal) and a zigzag as tall as the
    mesh are kept."""
    from monolayer.freeboundary.edge import EdgeCurve
    from monolayer.freeboundary.remeshing import (
        FOLD_LENGTH,
        FOLD_THICKNESS,
        largest_turn,
        unfold_points,
        unfolded,
    )

    h = 0.03125
    arc, thick = FOLD_LENGTH * h, FOLD_THICKNESS * h
    x = [0.0, 0.016, 0.033, 0.045, 0.057, 0.042, 0.026, 0.031, 0.037, 0.052, 0.068, 0.084]
    y = 1.0 - 1e-6 * np.arange(len(x))
    z_fold = np.column_stack([x, y])
    out = unfold_points(z_fold, arc, thick)
    assert np.all(np.diff(out[:, 0]) > 0)  # runs forward
    assert len(out) < len(z_fold) and np.array_equal(out[[0, -1]], z_fold[[0, -1]])
    edge = EdgeCurve(np.vstack([z_fold, [[0.5, 1.0], [1.0, 1.0]]]), 1.0)
    assert largest_turn(edge.points)[0] > np.radians(179)
    assert largest_turn(unfolded(edge, arc, thick).points)[0] < np.radians(90)
    sulcus = np.array([[0.0, 1.0], [0.3, 1.0], [0.5, 0.2], [0.5001, 0.2], [0.52, 1.0], [1.0, 1.0]])
    assert np.array_equal(unfold_points(sulcus, arc, thick), sulcus)
    tall = np.column_stack([x, 1.0 + 0.5 * h * (np.arange(len(x)) % 2)])  # (no reversal)
    zig = np.array([[0.0, 1.0], [0.02, 1.0], [0.06, 1.0], [0.02, 1.005], [0.06, 1.01], [0.1, 1.01]])
    assert np.array_equal(unfold_points(tall, arc, thick), tall)
    assert largest_turn(zig)[0] > np.radians(165)
    assert np.array_equal(unfold_points(zig, arc, thick), zig)  # (0.01 = 0.32 h thick)
    same = EdgeCurve.cosine(1.0, 0.1)
    assert unfolded(same, arc, thick) is same
