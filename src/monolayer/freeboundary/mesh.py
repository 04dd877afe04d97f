"""Meshing the half-cell below an edge curve, and element quality.

The domain is :math:`\\{0 < x < \\pi/k,\\ 0 < y < \\text{edge}\\}` with four named boundaries:
``bottom`` (mirror :math:`y = 0`), ``left`` (:math:`x = 0`), ``right`` (:math:`x = \\pi/k`) and
``edge`` (the free boundary). Netgen meshes an OCC geometry whose edge is a spline through the
edge points with end tangents normal to the mirrors; the mesh is graded from ``h_edge`` on the
free edge (the polarity boundary layer of width :math:`1/\\Lambda` lives there) to ``h_bulk``,
and curved to the element order (isoparametric). Each call returns a new mesh.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.curves import BoundaryCurve, mirror_line, signed_area
from monolayer.freeboundary.edge import EdgeCurve

#: Netgen gradings tried when meshing at the requested one fails.
GRADINGS = (0.2, 0.45)

#: The mesher of the last :func:`build_mesh` call: ``"occ"`` (curved, through splines) or
#: ``"polygon"`` (netgen.geom2d through the points, straight segments).
LAST_MESHER = {"name": "occ"}

__all__ = ["MeshSpec", "build_mesh", "triangle_quality", "default_edge_h", "default_mesh"]


def default_edge_h(Lambda: float, h_min: float = 0.01, h_max: float = 0.05) -> float:
    """Edge mesh size resolving the polarity layer: ``clip(0.25/Lambda, h_min, h_max)``."""
    if Lambda <= 0:
        return h_max
    return float(np.clip(0.25 / Lambda, h_min, h_max))


def default_mesh(
    Lambda: float,
    order: int = 2,
    *,
    h_edge: float | None = None,
    h_bulk: float | None = None,
    grading: float = 0.3,
    bulk_growth: float = 0.5,
) -> MeshSpec:
    """The mesh resolution of a run; the one place where default sizes are chosen.

    ``h_edge`` defaults to :func:`default_edge_h` (the polarity layer of width
    :math:`1/\\Lambda` needs a few elements), ``h_bulk`` to ``max(h_edge, min(0.1, 5 h_edge))``.

    Measured (validation/freeboundary_perturbation.py, Lambda = 1, beta = 0.1, k = 0.5): the
    error of L1 is set by the bulk size (the polarity decays over 1/Lambda, comparable to
    the layer at Lambda ~ 1): h_bulk = 0.25 gave 1% at t = 6, h_bulk = 0.1 gave 0.2%.
    """
    h = default_edge_h(Lambda) if h_edge is None else float(h_edge)
    hb = max(h, min(0.1, 5.0 * h)) if h_bulk is None else float(h_bulk)
    return MeshSpec(h_edge=h, h_bulk=hb, grading=grading, order=order, bulk_growth=bulk_growth)


@dataclass(frozen=True)
class MeshSpec:
    """Mesh resolution.

    Parameters
    ----------
    h_edge : float
        Element size on the free edge.
    h_bulk : float
        Largest element size in the bulk.
    grading : float
        Netgen grading (0 < grading <= 1; smaller grades more slowly).
    order : int
        Polynomial order of the fields and of the curved geometry (2 = P2).
    bulk_growth : float
        When remeshing a domain of mean height ``Lbar > 1``, the bulk size is
        ``h_bulk * Lbar**bulk_growth`` (at most ``h_bulk_max``): the fields far from the
        edge vary on the scale of the layer, which grows. 0 keeps ``h_bulk`` fixed.
    h_bulk_max : float, optional
        Cap of the grown bulk size (default ``max(0.5, h_bulk)``).
    """

    h_edge: float = 0.05
    h_bulk: float = 0.25
    grading: float = 0.3
    order: int = 2
    bulk_growth: float = 0.5
    h_bulk_max: float | None = None

    def __post_init__(self) -> None:
        if not (self.h_edge > 0 and self.h_bulk > 0):
            raise ValueError("mesh sizes h_edge and h_bulk must be > 0")
        if self.h_bulk < self.h_edge:
            raise ValueError(f"h_bulk ({self.h_bulk}) must be >= h_edge ({self.h_edge})")
        if not (0 < self.grading <= 1):
            raise ValueError(f"grading must be in (0, 1], got {self.grading}")
        if int(self.order) != self.order or not (1 <= self.order <= 5):
            raise ValueError(f"element order must be an integer 1..5, got {self.order}")

        if self.bulk_growth < 0:
            raise ValueError(f"bulk_growth must be >= 0, got {self.bulk_growth}")
        if self.h_bulk_max is not None and self.h_bulk_max < self.h_bulk:
            raise ValueError(f"h_bulk_max ({self.h_bulk_max}) must be >= h_bulk ({self.h_bulk})")

    def refined(self, factor: float) -> MeshSpec:
        """Both sizes divided by ``factor``."""
        from dataclasses import replace

        return replace(
            self,
            h_edge=self.h_edge / factor,
            h_bulk=self.h_bulk / factor,
            h_bulk_max=None if self.h_bulk_max is None else self.h_bulk_max / factor,
        )

    def bulk_size(self, mean_height: float = 1.0) -> float:
        """Bulk element size for a domain of mean height ``mean_height``."""
        grow = max(1.0, float(mean_height)) ** self.bulk_growth
        cap = max(0.5, self.h_bulk) if self.h_bulk_max is None else self.h_bulk_max
        return min(cap, self.h_bulk * grow) if grow > 1 else self.h_bulk


#: Largest change of the domain's area, relative, when the straight OCC mesh is curved onto
#: its splines (well-resolved edges change it by far less than 1e-4).
CURVING_TOLERANCE = 2e-3


def build_mesh(  # noqa: ANN201 - an ngsolve.Mesh
    edge: EdgeCurve,
    spec: MeshSpec,
    holes: Sequence[BoundaryCurve] = (),
    islands: Sequence[BoundaryCurve] = (),
    _flipped: bool = False,
    pieces: Sequence[EdgeCurve] = (),
    polygon_first: bool = False,
):
    """Mesh the region below ``edge`` (minus ``holes``, plus ``islands``); a curved mesh.

    The edge spline interpolates ``edge.points`` (resampled to about ``h_edge/2`` spacing
    when coarser), with end tangents normal to the mirrors so the edge meets them at right
    angles. Each hole (a closed curve, or one cut by a mirror: both ends on ``x = 0``, on
    ``x = pi/k`` or on ``y = 0``, closed along the mirror) is cut out; its edge is the
    boundary ``holeN``. Each island (a closed curve: a piece of tissue that pinched off) is
    a face of its own, its edge the boundary ``islandN``. After the sheet split at its
    midline, ``edge`` and each of ``pieces`` (edges ending on ``y = 0``) bound a face of
    their own, closed along the mirror lines; the pieces' edges are ``pieceN``.

    OCC meshing is tried at the gradings ``spec.grading`` and :data:`GRADINGS`, then
    ``netgen.geom2d`` on the polygon through the points (straight boundary segments; not for
    holes cut by a mirror). With ``polygon_first`` the polygon is tried first: where OCC
    failed on the last remesh it fails again on the next, similar domain, at about 5 s a
    grading on the Fig. 0 run's domains with holes. :data:`LAST_MESHER` says which made
    the mesh.
    """
    import ngsolve as ngs
    from netgen.occ import Face, OCCGeometry, Wire

    W = edge.width
    curves: dict[str, NDArray[np.float64]] = {}
    faces = []
    sheet_points = []
    hole_polygons: dict[str, NDArray[np.float64]] = {}
    hole_curves: dict[str, BoundaryCurve] = {}
    closed_holes: set[str] = set()
    occ_ok = True
    for number, sheet in enumerate((edge, *pieces)):
        pts = sheet.points
        if np.max(np.linalg.norm(np.diff(pts, axis=0), axis=1)) > spec.h_edge:
            pts = sheet.resampled(spacing=0.5 * spec.h_edge).points
        sheet = EdgeCurve(pts, W, sheet.ends)
        curves["edge" if number == 0 else f"piece{number}"] = pts
        sheet_points.append(sheet)
        faces.append(Face(Wire(_sheet_wire(sheet))))
    for number, hole in enumerate(holes, start=1):
        if np.max(hole.segments()) > spec.h_edge:
            hole = hole.resampled(spacing=0.5 * spec.h_edge)
        curves[f"hole{number}"] = hole.points
        hole_polygons[f"hole{number}"] = hole.polygon()
        hole_curves[f"hole{number}"] = hole
        if hole.closed:
            closed_holes.add(f"hole{number}")
            cutout = Face(Wire([occ_spline(hole)]))
        else:  # closed along its mirror line (through the corner for a corner hole)
            path = occ_points(hole.polygon()[len(hole.points) - 1 :])
            path.append(occ_points(hole.points[:1])[0])
            closing = [_segment(a, b) for a, b in zip(path[:-1], path[1:], strict=True)]
            spline = _spline_in_wedge(hole)
            if spline is None:  # (the OCC edge would leave the wedge: mesh the polygon)
                occ_ok = False
                spline = occ_spline(hole)
            cutout = Face(Wire([spline, *closing]))
        owner = _owner(sheet_points, hole.points[len(hole.points) // 2])
        faces[owner] = faces[owner] - cutout
    tol = 1e-9 * max(1.0, W)
    named = bool(holes) or bool(pieces)
    for face in faces:
        # Names given before building the face are lost (NOTES.md): name edges by position.
        for e in face.edges:
            c = e.center
            if abs(c.y) < tol and abs(e.start.y) < tol and abs(e.end.y) < tol:
                e.name = "bottom"
            elif abs(e.start.x) < tol and abs(e.end.x) < tol and abs(c.x) < tol:
                e.name = "left"
            elif abs(e.start.x - W) < tol and abs(e.end.x - W) < tol and abs(c.x - W) < tol:
                e.name = "right"
            else:
                e.name = _nearest(curves, e) if named else "edge"
                e.maxh = spec.h_edge
    for number, island in enumerate(islands, start=1):
        if np.max(island.segments()) > spec.h_edge:
            island = island.resampled(spacing=0.5 * spec.h_edge)
        curves[f"island{number}"] = island.points
        piece = Face(Wire([occ_spline(island)]))
        for e in piece.edges:
            e.name = f"island{number}"
            e.maxh = spec.h_edge
        faces.append(piece)
    if len(faces) > 1:
        from netgen.occ import Glue

        geo = OCCGeometry(Glue(faces), dim=2)
    else:
        geo = OCCGeometry(faces[0], dim=2)
    sheets_area = sum(abs(signed_area(e.tissue_polygon())) for e in sheet_points)
    if len(sheet_points) == 1 and edge.is_graph() and edge.spans:
        mean_height = float(np.trapezoid(edge.y, edge.x)) / W
    else:
        mean_height = sheets_area / W if len(sheet_points) > 1 else float(edge.y.mean())
    expected = sheets_area
    for name, hole_points in curves.items():
        if name.startswith(("hole", "island")):
            sign = 1.0 if name.startswith("island") else -1.0
            expected += sign * abs(signed_area(hole_polygons.get(name, hole_points)))
    loops = {k: curves[k] for k in curves if k.startswith("island") or k in closed_holes}
    centres = {k: _flux_centre(c) for k, c in hole_curves.items()}
    cut_holes = {k: c for k, c in hole_curves.items() if k not in closed_holes}
    if polygon_first or not occ_ok:
        mesh = _polygon_mesh(sheet_points, loops, spec, mean_height, cut_holes)
        area = float(ngs.Integrate(ngs.CoefficientFunction(1.0), mesh)) if mesh.ne else 0.0
        if mesh.ne and abs(area - expected) <= 1e-3 * expected:
            return _finish(mesh, curves, sheet_points, spec, "polygon", holes, islands, centres)
    # netgen reports "Problem in Surface mesh generation / NOT ALL FACES HAVE BEEN MESHED" on
    # stdout only and returns a partial mesh; the field solve on it then gives NaN velocities
    # (seen as "remeshing failed ...: non-finite edge velocity"). Say what happened instead.
    # Its advancing front can fail on one grading and not on another (the Fig. 0 run at
    # t = 86 failed at 0.3 and meshed at 0.2): the others of GRADINGS are tried in turn.
    for grading in (spec.grading, *(g for g in GRADINGS if g != spec.grading)):
        with _native_stdout_captured() as said:
            ngmesh = geo.GenerateMesh(maxh=spec.bulk_size(mean_height), grading=grading)
        mesh = ngs.Mesh(ngmesh)
        area = float(ngs.Integrate(ngs.CoefficientFunction(1.0), mesh)) if mesh.ne else 0.0
        if mesh.ne and abs(area - expected) <= 1e-3 * expected:
            break
    mesher = "occ"
    if not (mesh.ne and abs(area - expected) <= 1e-3 * expected):
        # the last resort: netgen's own 2D mesher on the polygon through the points (the
        # Fig. 0 run at t = 86: OCC meshing covered twice the area at every grading, the
        # polygon meshed in 0.4 s); straight boundary segments h_edge/2 long or shorter
        mesh = _polygon_mesh(sheet_points, loops, spec, mean_height, cut_holes)
        area = float(ngs.Integrate(ngs.CoefficientFunction(1.0), mesh)) if mesh.ne else 0.0
        mesher = "polygon"
    if not (mesh.ne and abs(area - expected) <= 1e-3 * expected):
        told = " ".join(line.strip() for line in said() if line.strip())
        raise RuntimeError(
            f"netgen did not mesh the whole domain ({mesh.ne} elements, area {area:.6g} "
            f"of {expected:.6g}; edge spline through {len(curves['edge'])} points)"
            + (f"; netgen: {told[:200]}" if told else "")
        )
    if mesher == "polygon":
        return _finish(mesh, curves, sheet_points, spec, "polygon", holes, islands, centres)
    names = set(mesh.GetBoundaries())
    mirrors = {"bottom", "left", "right"}
    if not (names - mirrors == set(curves) and names & mirrors):
        raise RuntimeError(f"meshing lost boundary names: {sorted(names)}")
    if pieces:
        wrong = _wrong_sheet_normals(mesh, curves, sheet_points)
        if wrong:
            raise RuntimeError(f"the mesh's normal on {wrong} points into the tissue")
    if holes or islands:
        wrong = _wrong_normals(mesh, curves, centres)
        if wrong:
            # OCC orients a cut-out's boundary as it likes: build again with those curves
            # traversed the other way (the normal follows the segments' orientation)
            if _flipped:
                raise RuntimeError(f"the mesh's normal on {wrong} points into the tissue")
            holes = [_reverse(h) if f"hole{i}" in wrong else h for i, h in enumerate(holes, 1)]
            islands = [
                _reverse(c) if f"island{i}" in wrong else c for i, c in enumerate(islands, 1)
            ]
            return build_mesh(edge, spec, holes, islands, _flipped=True, pieces=pieces)
    mesh.Curve(int(spec.order))
    curved = float(ngs.Integrate(ngs.CoefficientFunction(1.0), mesh))
    if abs(curved - area) > CURVING_TOLERANCE * expected:
        # the curved elements follow the OCC splines, which can swing far off the points
        # where an edge turns sharply (a hole whose edge was just joined round an island:
        # the curved mesh 2 % larger than the straight one): mesh the polygon instead
        polygon = _polygon_mesh(sheet_points, loops, spec, mean_height, cut_holes)
        p_area = float(ngs.Integrate(ngs.CoefficientFunction(1.0), polygon)) if polygon.ne else 0.0
        if polygon.ne and abs(p_area - expected) <= 1e-3 * expected:
            return _finish(polygon, curves, sheet_points, spec, "polygon", holes, islands, centres)
    LAST_MESHER["name"] = "occ"
    return mesh


def _finish(mesh, curves, sheets, spec, mesher, holes, islands, centres=None):  # noqa: ANN001, ANN202, PLR0913
    """Checks of a polygon mesh (names, outward normals: the polygons are oriented by
    construction), curved to the order (a no-op on straight segments)."""
    names = set(mesh.GetBoundaries())
    mirrors = {"bottom", "left", "right"}
    if not (names - mirrors == set(curves) and names & mirrors):
        raise RuntimeError(f"meshing lost boundary names: {sorted(names)}")
    wrong = _wrong_sheet_normals(mesh, curves, sheets) if len(sheets) > 1 else []
    wrong += _wrong_normals(mesh, curves, centres) if (holes or islands) else []
    if wrong:
        raise RuntimeError(f"the polygon mesh's normal on {wrong} points into the tissue")
    mesh.Curve(int(spec.order))
    LAST_MESHER["name"] = mesher
    return mesh


def _sheet_wire(edge: EdgeCurve) -> list:
    """OCC edges round the tissue below ``edge``, counterclockwise: the mirror segments
    from the first corner, the spline through the points from the last to the first
    (leaving and meeting its mirror lines at right angles), the segment down from the
    first point."""
    from netgen.occ import SplineInterpolation, gp_Vec

    top = occ_points(edge.points[::-1])
    first, last = edge.ends
    leave = gp_Vec(-1, 0, 0) if last == "right" else gp_Vec(0, 1, 0)
    arrive = gp_Vec(-1, 0, 0) if first == "left" else gp_Vec(0, -1, 0)
    spline = SplineInterpolation(top, tangents={0: leave, len(top) - 1: arrive})
    corners = occ_points(edge.tissue_polygon()[len(edge.points) :][::-1])
    path = [top[-1], *corners, top[0]]
    segments = [_segment(a, b) for a, b in zip(path[:-1], path[1:], strict=True)]
    # (from the first corner round: netgen's mesh of the whole strip depends on it)
    return [*segments[1:], spline, *segments[:1]]


def _segment(a, b):  # noqa: ANN001, ANN202 - OCC points and edge
    from netgen.occ import Segment

    return Segment(a, b)


def _owner(sheets: Sequence[EdgeCurve], point: NDArray[np.float64]) -> int:
    """Index of the sheet whose tissue contains ``point`` (the first if none)."""
    from matplotlib.path import Path

    for n, sheet in enumerate(sheets):
        if Path(sheet.tissue_polygon()).contains_point(point):
            return n
    return 0


def _wrong_sheet_normals(
    mesh,  # noqa: ANN001
    curves: dict[str, NDArray[np.float64]],
    sheets: Sequence[EdgeCurve],
) -> list[str]:
    """The pieces of the sheet whose NGSolve normal is not outward: along an edge with the
    tissue on its right, :math:`\\int n\\,ds` is the chord rotated by +90 degrees."""
    import ngsolve as ngs

    n = ngs.specialcf.normal(2)
    wrong = []
    names = ("edge", *(f"piece{i}" for i in range(1, len(sheets))))
    for name, sheet in zip(names, sheets, strict=True):
        chord = sheet.points[-1] - sheet.points[0]
        expect = np.array([-chord[1], chord[0]])
        got = np.array([ngs.Integrate(n[c] * ngs.ds(name), mesh) for c in (0, 1)])
        if float(got @ expect) < 0:
            wrong.append(name)
    return wrong


def _reverse(curve: BoundaryCurve) -> BoundaryCurve:
    mirrors = None if curve.mirrors is None else (curve.mirrors[1], curve.mirrors[0])
    return BoundaryCurve(curve.points[::-1], mirrors)


def _polygon_mesh(
    sheets: Sequence[EdgeCurve],
    loops: Mapping[str, NDArray[np.float64]] | Sequence[NDArray[np.float64]],
    spec: MeshSpec,
    mean_height: float,
    cut_holes: Mapping[str, BoundaryCurve] | None = None,
):  # noqa: ANN202 - an ngsolve.Mesh
    """The tissue below the polylines ``sheets`` (minus the closed holes among ``loops``,
    clockwise; plus the islands, counterclockwise; minus ``cut_holes``, holes cut by mirror
    lines, spliced into the polygon of the sheet they lie in) by :mod:`netgen.geom2d`:
    straight boundary segments, the same names as :func:`build_mesh`. ``loops`` maps
    boundary names to points (a plain sequence is numbered ``hole1``, ``island1``, ...
    by orientation)."""
    import ngsolve as ngs
    from netgen.geom2d import SplineGeometry

    geo = SplineGeometry()
    width = sheets[0].width
    tol = 1e-9 * max(1.0, width)
    if not isinstance(loops, Mapping):
        holes_only = [h for h in loops if signed_area(h) < 0]
        islands = [h for h in loops if signed_area(h) > 0]  # (counterclockwise: islands)
        loops = {f"hole{i}": h for i, h in enumerate(holes_only, start=1)}
        loops.update({f"island{i}": h for i, h in enumerate(islands, start=1)})

    def polygon(corners: NDArray[np.float64], names: Sequence[str]) -> None:
        """Boundary segments with the tissue on their left (netgen's domain 1)."""
        ids = [geo.AppendPoint(float(px), float(py)) for px, py in corners]
        for i, name in enumerate(names):
            free = name not in ("bottom", "left", "right")
            geo.Append(
                ["line", ids[i], ids[(i + 1) % len(ids)]],
                bc=name,
                leftdomain=1,
                rightdomain=0,
                maxh=spec.h_edge if free else 1e9,
            )

    def mirror_name(a: NDArray[np.float64], b: NDArray[np.float64], free: str) -> str:
        if abs(a[1]) < tol and abs(b[1]) < tol:
            return "bottom"
        if abs(a[0]) < tol and abs(b[0]) < tol:
            return "left"
        if abs(a[0] - width) < tol and abs(b[0] - width) < tol:
            return "right"
        return free

    owners: dict[int, list[tuple[str, BoundaryCurve]]] = {}
    for name, hole in (cut_holes or {}).items():
        owners.setdefault(_owner(sheets, hole.points[len(hole.points) // 2]), []).append(
            (name, hole)
        )
    for number, sheet in enumerate(sheets):
        name = "edge" if number == 0 else f"piece{number}"
        corners = sheet.tissue_polygon()[::-1]  # counterclockwise
        m = len(corners)
        names = [mirror_name(corners[i], corners[(i + 1) % m], name) for i in range(m)]
        for hole_name, hole in owners.get(number, []):
            corners, names = _splice_cut_hole(corners, names, hole, hole_name)
        polygon(corners, names)
    for name, loop in loops.items():  # holes clockwise, islands counterclockwise: tissue left
        polygon(loop, [name] * len(loop))
    with _native_stdout_captured():
        ngmesh = geo.GenerateMesh(maxh=spec.bulk_size(mean_height), grading=spec.grading)
    return ngs.Mesh(ngmesh)


def _splice_cut_hole(
    corners: NDArray[np.float64], names: list[str], hole: BoundaryCurve, name: str
) -> tuple[NDArray[np.float64], list[str]]:
    """The counterclockwise tissue polygon ``corners`` (segment ``i`` from corner ``i`` to
    ``i + 1``, named ``names[i]``) with the hole cut by mirror lines taken out: the stretch
    of its mirror segments from the hole's first point to its last (round the corner for a
    corner hole) is replaced by the hole's edge (clockwise about the hole, so the tissue
    stays on the left)."""
    m = len(corners)
    seg = np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1)
    start = np.concatenate([[0.0], np.cumsum(seg)[:-1]])
    total = float(seg.sum())

    def locate(q: NDArray[np.float64]) -> tuple[int, float]:
        """The segment nearest ``q`` and the arclength of ``q``'s projection on it."""
        a, b = corners, np.roll(corners, -1, axis=0)
        ab = b - a
        f = np.clip(np.einsum("ij,ij->i", q - a, ab) / np.maximum(seg**2, 1e-300), 0.0, 1.0)
        d = np.linalg.norm(a + f[:, None] * ab - q, axis=1)
        i = int(np.argmin(d))
        return i, float(start[i] + f[i] * seg[i])

    (i0, s0), (i1, s1) = locate(hole.points[0]), locate(hole.points[-1])
    span = (s1 - s0) % total
    # the corners strictly inside the stretch from s0 to s1 (counterclockwise) are dropped
    keep = [k for k in range(m) if not (0.0 < (start[k] - s0) % total < span)]
    # from the hole's last point round the corners kept to its first, then along its edge
    order = sorted(keep, key=lambda k: (start[k] - s1) % total)
    pts = [hole.points[-1]]
    labels = [names[i1]]
    for k in order:
        pts.append(corners[k])
        labels.append(names[k])
    labels[-1] = names[i0]  # the segment from the last corner kept to the hole's first point
    for q in hole.points[:-1]:
        pts.append(q)
        labels.append(name)
    return np.array(pts), labels


def _nearest(curves: dict[str, NDArray[np.float64]], e) -> str:  # noqa: ANN001 - an OCC edge
    """The curve an OCC edge was made from: the one nearest its end points."""
    ends = [np.array([p.x, p.y]) for p in (e.start, e.end)]
    return min(
        curves,
        key=lambda k: sum(float(np.min(np.linalg.norm(curves[k] - p, axis=1))) for p in ends),
    )


def _flux_centre(curve: BoundaryCurve) -> NDArray[np.float64]:
    """A point :math:`c` with :math:`(x - c)\\cdot n = 0` on the curve's mirror lines (their
    corner, or the mean of the points projected onto the one line; the mean if closed), so
    that :math:`\\int (x - c)\\cdot n\\,ds` over the free edge alone is :math:`\\pm 2A`."""
    polygon = curve.polygon()
    if curve.closed:
        return curve.points.mean(axis=0)
    if len(polygon) > len(curve.points):
        return polygon[-1]
    n, c = mirror_line(curve.mirrors[0], 0)  # type: ignore[index]
    q = curve.points.mean(axis=0)
    return q - (float(q @ n) - c) * n


def _wrong_normals(  # noqa: ANN001
    mesh, curves: dict[str, NDArray[np.float64]], centres: Mapping | None = None
) -> list[str]:
    """The holes and islands whose NGSolve boundary normal is not the tissue's outward
    normal (into a hole, out of an island): :math:`\\oint (x - c)\\cdot n\\,ds = \\pm 2A`
    (``centres`` by name; the mean of the points otherwise)."""
    import ngsolve as ngs

    n = ngs.specialcf.normal(2)
    wrong = []
    for name, pts in curves.items():
        if not name.startswith(("hole", "island")):
            continue
        centre = (centres or {}).get(name, pts.mean(axis=0))
        cx, cy = (float(v) for v in centre)
        flux = ngs.Integrate((n[0] * (ngs.x - cx) + n[1] * (ngs.y - cy)) * ngs.ds(name), mesh)
        if not (flux > 0 if name.startswith("island") else flux < 0):
            wrong.append(name)
    return wrong


def occ_points(points: NDArray[np.float64]):  # noqa: ANN201
    """OCC points of an (N, 2) array."""
    from netgen.occ import gp_Pnt

    return [gp_Pnt(float(x), float(y), 0.0) for x, y in points]


def occ_spline(curve: BoundaryCurve, reverse: bool = False):  # noqa: ANN202 - an OCC edge
    """OCC spline through the curve's points, meeting its mirror lines at right angles."""
    from netgen.occ import SplineInterpolation, gp_Vec

    pts = curve.points[::-1] if reverse else curve.points
    if curve.closed:
        return SplineInterpolation(occ_points(pts), periodic=True)
    (n0, _), (n1, _) = (mirror_line(m, end) for end, m in enumerate(curve.mirrors))  # type: ignore[arg-type]
    # the curve leaves its first mirror line along the line's inward normal and meets the
    # last one along its outward normal (at right angles); reversed, the other way round
    sign = -1.0 if reverse else 1.0
    t0 = gp_Vec(sign * float(n0[0]), sign * float(n0[1]), 0.0)
    t1 = gp_Vec(-sign * float(n1[0]), -sign * float(n1[1]), 0.0)
    first, last = (t1, t0) if reverse else (t0, t1)
    return SplineInterpolation(occ_points(pts), tangents={0: first, len(pts) - 1: last})


def _spline_in_wedge(curve: BoundaryCurve, samples: int = 2000):  # noqa: ANN202 - OCC edge
    """:func:`occ_spline` of a curve cut by mirror lines, or ``None`` where it leaves the
    wedge between them: the interpolating spline can swing across a mirror line near an
    end (a corner hole whose wall meets the midline steeply: 0.09 below y = 0; netgen then
    cut the hole's edge in pieces). The spline through the points the other way did not,
    but its boundary normal pointed into the tissue whichever way the hole was traversed;
    the polygon mesher is used instead."""
    (n0, c0), (n1, c1) = (mirror_line(m, end) for end, m in enumerate(curve.mirrors))  # type: ignore[arg-type]
    scale = max(1.0, float(np.max(np.abs(curve.points))))
    spline = occ_spline(curve)
    a, b = spline.parameter_interval
    q = np.array([[v.x, v.y] for v in map(spline.Value, np.linspace(a, b, samples))])
    if min(float(np.min(q @ n0 - c0)), float(np.min(q @ n1 - c1))) > -1e-9 * scale:
        return spline
    return None


@contextmanager
def _native_stdout_captured() -> Iterator[Callable[[], list[str]]]:
    """Capture what native code (netgen) prints on file descriptors 1 and 2 during the block.

    Netgen prints its meshing problems ("Problem in Surface mesh generation ... GIVING UP",
    "meshed area = ... maximal area = ...") on the process's stdout and stderr, where they
    interleave with the command's output; they are kept instead and reported in the error
    when the mesh is incomplete.
    """
    import tempfile

    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    lines: list[str] = []
    with tempfile.TemporaryFile(mode="w+b") as tmp:
        for fd in saved:
            os.dup2(tmp.fileno(), fd)
        try:
            yield lambda: lines
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            for fd, copy in saved.items():
                os.dup2(copy, fd)
                os.close(copy)
            tmp.seek(0)
            lines += tmp.read().decode(errors="replace").splitlines()


def triangle_quality(
    vertices: NDArray[np.float64], triangles: NDArray[np.int64], orientation: float = 1.0
) -> NDArray[np.float64]:
    """Shape quality :math:`q = 4\\sqrt3 A/(l_1^2+l_2^2+l_3^2)` of straight triangles.

    ``q = 1`` for an equilateral triangle, ``q -> 0`` for a degenerate one and ``q < 0`` for
    an inverted one (signed area times ``orientation``, the sign of the reference areas).
    """
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    ab, ac, bc = b - a, c - a, c - b
    area = 0.5 * (ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0]) * orientation
    s = (ab**2).sum(1) + (ac**2).sum(1) + (bc**2).sum(1)
    return 4.0 * np.sqrt(3.0) * area / s
