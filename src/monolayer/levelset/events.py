"""Changes of topology of the tissue as typed events, found from the zero contour of
:math:`\\phi`.

A recorded state of a level-set run is turned into polygons (:func:`tissue_shape`): the
tissue :math:`\\{\\hat\\phi_h < 0\\}` of the P1 level set (the one whose zero level is
straight in every element, :class:`~monolayer.levelset.cutgeometry.CutGeometry`) is the
union of the negative part of every triangle of the background, a triangle or a
quadrilateral bounded by the straight zero segment. Its connected components are the
**pieces**. The **holes** are the connected components of the rest of the background
rectangle that reach no far side: they are enclosed by the tissue and the mirror lines, i.e.
by the tissue in the full (mirror-unfolded) plane. A piece that touches a mirror line along a
segment is joined there to its own mirror image.

Two states are compared by overlap (:func:`find_events`): a before-piece and an after-piece
are related when their intersection has positive area, and every connected component of
this bipartite relation is classified by its counts ``m`` (before) and ``n`` (after):

=================  =============================================================
``m, n``           event
=================  =============================================================
1, 0               :attr:`EventKind.PIECE_VANISHED`
0, 1               :attr:`EventKind.PIECE_APPEARED`
``m >= 2``         :attr:`EventKind.PIECES_MERGED`
``n >= 2``         :attr:`EventKind.PINCH_OFF`
=================  =============================================================

and the mirror lines a component touches before and after: a line touched before and not
after is :attr:`EventKind.PIECE_DETACHED` (the piece pinched off its mirror image), a line
touched after and not before is :attr:`EventKind.PIECES_MERGED` with that ``mirror`` (the
piece merged with its image). Holes are related in the same way:
:attr:`~EventKind.HOLE_CLOSED` (1, 0), :attr:`~EventKind.HOLE_OPENED` (0, 1),
:attr:`~EventKind.HOLES_MERGED` (``m >= 2``) and :attr:`~EventKind.HOLE_SPLIT`
(``n >= 2``).

The position of an event is where it happened, as far as the two states tell: for a
merger or a pinch-off the midpoint of the closest points of the two nearest pieces (before
or after), for a detachment from (or attachment to) a mirror line the point of the pieces
nearest to the line, projected onto it, and for a piece or hole that appears or vanishes its
centroid in the unfolded plane (the centroid with the coordinate normal to each mirror line
it touches set on that line). Areas are those of the P1 polygons (:math:`O(h^2)` from the
curved discrete domain). Features thinner than the mesh are resolved as the P1 level set
sees them.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.errors import GEOSException
from shapely.geometry import LineString, Polygon, box
from shapely.ops import nearest_points

from monolayer.levelset.background import BackgroundMesh

if TYPE_CHECKING:
    from monolayer.levelset.cutgeometry import CutGeometry

__all__ = [
    "EventKind",
    "TopologyEvent",
    "TissueShape",
    "tissue_shape",
    "shape_from_values",
    "find_events",
]

#: Lengths and distances below this fraction of the background's size are taken as zero.
TOLERANCE = 1e-9


class EventKind(enum.Enum):
    """Kinds of change of topology of the tissue between two recorded states."""

    #: A piece splits into two or more (the tissue breaks in the computational cell).
    PINCH_OFF = "pinch-off"
    #: Two or more pieces join, or a piece reaches a mirror line and joins its image.
    PIECES_MERGED = "pieces merged"
    #: A piece leaves a mirror line it touched: it separates from its mirror image.
    PIECE_DETACHED = "piece detached"
    #: A piece disappears (it shrank to nothing).
    PIECE_VANISHED = "piece vanished"
    #: A piece appears that overlaps none of the state before.
    PIECE_APPEARED = "piece appeared"
    #: A hole (a region of no tissue enclosed by tissue and mirror lines) opens.
    HOLE_OPENED = "hole opened"
    #: A hole closes.
    HOLE_CLOSED = "hole closed"
    #: Two or more holes join (the tissue between them broke).
    HOLES_MERGED = "holes merged"
    #: A hole is divided in two or more (tissue met across it).
    HOLE_SPLIT = "hole split"


@dataclass(frozen=True)
class TopologyEvent:
    """A change of topology between two recorded states.

    Attributes
    ----------
    kind : EventKind
    time : float
        Time of the first recorded state that shows the change (it happened in
        ``(time_before, time]``).
    position : tuple of float
        ``(x, y)`` where it happened (module docstring).
    areas_before, areas_after : tuple of float
        Areas of the pieces (or holes) involved, before and after, largest first (for a
        piece merging with its mirror image, the area of the piece in the cell).
    time_before : float
        Time of the recorded state before.
    mirror : str or None
        The mirror side of a detachment or of a merger with the mirror image.
    """

    kind: EventKind
    time: float
    position: tuple[float, float]
    areas_before: tuple[float, ...]
    areas_after: tuple[float, ...]
    time_before: float = float("nan")
    mirror: str | None = None

    def __str__(self) -> str:
        where = f" at the {self.mirror} mirror" if self.mirror else ""
        x, y = self.position
        return (
            f"{self.kind.value}{where} at t = {self.time:g} near ({x:.4g}, {y:.4g}): areas "
            f"{[round(a, 6) for a in self.areas_before]} -> "
            f"{[round(a, 6) for a in self.areas_after]}"
        )


@dataclass(frozen=True, eq=False)
class TissueShape:
    """Pieces and holes of a tissue on a background, as polygons.

    Attributes
    ----------
    background : BackgroundMesh
    pieces : tuple of shapely.Polygon
        Connected components of the tissue in the cell, largest first.
    holes : tuple of shapely.Polygon
        Components of the rest of the cell that reach no far side, largest first.
    mirrors : tuple of frozenset of str
        For every piece, the mirror sides it touches along a segment.
    hole_owner : tuple of int
        For every hole, the index of the piece it lies in (the piece sharing the longest
        stretch of its boundary).
    """

    background: BackgroundMesh
    pieces: tuple[Polygon, ...]
    holes: tuple[Polygon, ...]
    mirrors: tuple[frozenset[str], ...]
    hole_owner: tuple[int, ...]

    @property
    def holes_per_piece(self) -> tuple[int, ...]:
        """Number of holes of every piece."""
        return tuple(self.hole_owner.count(i) for i in range(len(self.pieces)))

    @property
    def area(self) -> float:
        """Total area of the pieces."""
        return float(sum(p.area for p in self.pieces))

    def __repr__(self) -> str:
        return (
            f"TissueShape({len(self.pieces)} piece(s), holes per piece "
            f"{list(self.holes_per_piece)}, area {self.area:.6g})"
        )


# --- polygons from the P1 level set ---------------------------------------------------------
_TRIANGLES: dict[int, tuple[object, NDArray, NDArray, NDArray, NDArray]] = {}


def _triangles(background: BackgroundMesh) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Vertices (nv, 2), triangles (ne, 3), edges (n_edges, 2) with the smaller vertex
    first, and the edge of every triangle side ``m -> m + 1`` (ne, 3); cached per mesh."""
    mesh = background.mesh
    cached = _TRIANGLES.get(id(mesh))
    if cached is not None and cached[0] is mesh:
        return cached[1:]  # type: ignore[return-value]
    import ngsolve as ngs

    vertices = np.array([v.point for v in mesh.vertices], dtype=float)
    tris = np.array([[v.nr for v in el.vertices] for el in mesh.Elements(ngs.VOL)], dtype=int)
    sides = np.stack([tris, np.roll(tris, -1, axis=1)], axis=-1).reshape(-1, 2)
    edges, inverse = np.unique(np.sort(sides, axis=1), axis=0, return_inverse=True)
    tri_edges = inverse.reshape(-1, 3)
    _TRIANGLES.clear()  # (one mesh at a time: runs do not alternate backgrounds)
    _TRIANGLES[id(mesh)] = (mesh, vertices, tris, edges, tri_edges)
    return vertices, tris, edges, tri_edges


def _negative_parts(background: BackgroundMesh, values: NDArray[np.float64]) -> list[Polygon]:
    """The part ``{phi_1 < 0}`` of every triangle, for the P1 vertex ``values``."""
    vertices, tris, edges, tri_edges = _triangles(background)
    neg = values < 0.0
    fa, fb = values[edges[:, 0]], values[edges[:, 1]]
    crossed = neg[edges[:, 0]] != neg[edges[:, 1]]
    s = np.zeros(len(edges))
    s[crossed] = fa[crossed] / (fa[crossed] - fb[crossed])
    X = (1 - s)[:, None] * vertices[edges[:, 0]] + s[:, None] * vertices[edges[:, 1]]
    count = neg[tris].sum(axis=1)
    polygons = []
    full = tris[count == 3]
    if len(full):
        polygons.append(shapely.polygons(vertices[full]))
    for k in (1, 2):
        sel = np.flatnonzero(count == k)
        if not len(sel):
            continue
        t, te, ng = tris[sel], tri_edges[sel], neg[tris[sel]]
        # the odd vertex (negative for k = 1, positive for k = 2), rotated to position 0
        odd = np.argmax(ng if k == 1 else ~ng, axis=1)
        rows = np.arange(len(sel))
        i0, i1, i2 = odd, (odd + 1) % 3, (odd + 2) % 3
        if k == 1:  # triangle: P_odd, X(odd, odd+1), X(odd+2, odd)
            ring = np.stack([vertices[t[rows, i0]], X[te[rows, i0]], X[te[rows, i2]]], axis=1)
        else:  # quadrilateral: P_{odd+1}, P_{odd+2}, X(odd+2, odd), X(odd, odd+1)
            ring = np.stack(
                [vertices[t[rows, i1]], vertices[t[rows, i2]], X[te[rows, i2]], X[te[rows, i0]]],
                axis=1,
            )
        polygons.append(shapely.polygons(ring))
    if not polygons:
        return []
    parts = np.concatenate(polygons)
    return list(parts[shapely.area(parts) > 0.0])


def _components(geometry: object) -> list[Polygon]:
    """The polygons of a (multi)polygon, largest first."""
    if geometry.is_empty:
        return []
    geoms = list(getattr(geometry, "geoms", [geometry]))
    polys = [g for g in geoms if isinstance(g, Polygon) and g.area > 0.0]
    return sorted(polys, key=lambda p: -p.area)


def _side_lines(background: BackgroundMesh) -> dict[str, LineString]:
    W, H = background.width, background.height
    return {
        "bottom": LineString([(0, 0), (W, 0)]),
        "right": LineString([(W, 0), (W, H)]),
        "top": LineString([(0, H), (W, H)]),
        "left": LineString([(0, 0), (0, H)]),
    }


def shape_from_values(background: BackgroundMesh, values: NDArray[np.float64]) -> TissueShape:
    """Pieces and holes of ``{phi_1 < 0}`` for the P1 level set with vertex ``values``.

    Parameters
    ----------
    background : BackgroundMesh
    values : ndarray, shape (n_vertices,)
        :math:`\\hat\\phi_h` at the vertices of ``background.mesh`` (in ngsolve's order).

    Returns
    -------
    TissueShape
    """
    values = np.asarray(values, dtype=float)
    W, H = background.width, background.height
    tol = TOLERANCE * max(W, H)
    parts = _negative_parts(background, values)
    if parts:
        try:
            tissue = shapely.coverage_union_all(parts)
        except GEOSException:
            tissue = None
        if tissue is None or not tissue.is_valid:  # (a coverage GEOS does not take as one)
            tissue = shapely.union_all(parts)
    else:
        tissue = Polygon()
    pieces = _components(tissue)
    lines = _side_lines(background)
    far = [lines[s] for s in background.far]
    holes = [
        v
        for v in _components(box(0.0, 0.0, W, H).difference(tissue))
        if all(v.distance(line) > tol for line in far)
    ]
    mirrors = tuple(
        frozenset(s for s in background.mirrors if _contact(p, lines[s]) > tol) for p in pieces
    )
    owners = []
    for hole in holes:
        ring = hole.buffer(tol)
        shared = [p.boundary.intersection(ring).length for p in pieces]
        owners.append(int(np.argmax(shared)) if shared else -1)
    return TissueShape(background, tuple(pieces), tuple(holes), mirrors, tuple(owners))


def tissue_shape(geometry: CutGeometry) -> TissueShape:
    """:func:`shape_from_values` of the P1 level set of a
    :class:`~monolayer.levelset.cutgeometry.CutGeometry`."""
    return shape_from_values(geometry.background, geometry.lset_p1.vec.FV().NumPy())


def _contact(piece: Polygon, line: LineString) -> float:
    """Length along which ``piece`` touches ``line``."""
    return float(piece.boundary.intersection(line).length)


# --- comparing two states -------------------------------------------------------------------
def _related(a: tuple[Polygon, ...], b: tuple[Polygon, ...], tol_area: float) -> list:
    """Connected components of the overlap relation: lists of (before indices, after
    indices)."""
    m = len(a)
    links = [
        (i, m + j)
        for i, p in enumerate(a)
        for j, q in enumerate(b)
        if p.intersects(q) and p.intersection(q).area > tol_area
    ]
    parent = list(range(m + len(b)))

    def root(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in links:
        parent[root(i)] = root(j)
    groups: dict[int, tuple[list[int], list[int]]] = {}
    for i in range(m + len(b)):
        before, after = groups.setdefault(root(i), ([], []))
        (before if i < m else after).append(i if i < m else i - m)
    return list(groups.values())


def _between(polys: list[Polygon]) -> tuple[float, float]:
    """Midpoint of the closest points of the two nearest of ``polys``."""
    best = None
    for i in range(len(polys)):
        for j in range(i + 1, len(polys)):
            d = polys[i].distance(polys[j])
            if best is None or d < best[0]:
                best = (d, i, j)
    assert best is not None
    p, q = nearest_points(polys[best[1]], polys[best[2]])
    return (0.5 * (p.x + q.x), 0.5 * (p.y + q.y))


def _unfolded_centroid(region: Polygon, background: BackgroundMesh) -> tuple[float, float]:
    """Centroid of a region, on every mirror line it touches (the unfolded centroid)."""
    c = region.centroid
    x, y = c.x, c.y
    tol = TOLERANCE * max(background.width, background.height)
    lines = _side_lines(background)
    touched = {s for s in background.mirrors if _contact(region, lines[s]) > tol}
    for side, value in (("left", 0.0), ("right", background.width)):
        if side in touched and not {"left", "right"} <= touched:
            x = value
    for side, value in (("bottom", 0.0), ("top", background.height)):
        if side in touched and not {"bottom", "top"} <= touched:
            y = value
    return (float(x), float(y))


def _on_mirror(polys: list[Polygon], side: str, background: BackgroundMesh) -> tuple:
    """The point of ``polys`` nearest to a mirror line, projected onto it."""
    line = _side_lines(background)[side]
    best = min(polys, key=lambda p: p.distance(line))
    p, q = nearest_points(best, line)
    return (float(q.x), float(q.y))


def _areas(polys: list[Polygon]) -> tuple[float, ...]:
    return tuple(sorted((float(p.area) for p in polys), reverse=True))


def find_events(
    before: TissueShape, after: TissueShape, t_before: float, t_after: float
) -> list[TopologyEvent]:
    """The changes of topology from the state ``before`` (at ``t_before``) to ``after``.

    Parameters
    ----------
    before, after : TissueShape
        Shapes of two recorded states on the same background (:func:`tissue_shape`).
    t_before, t_after : float
        Their times.

    Returns
    -------
    list of TopologyEvent
        Piece events first, then hole events (classification in the module docstring);
        empty when the topology did not change.
    """
    bg = after.background
    tol_area = TOLERANCE**2 * bg.width * bg.height
    events: list[TopologyEvent] = []

    def add(kind: EventKind, pos: tuple, a: list, b: list, mirror: str | None = None) -> None:
        events.append(
            TopologyEvent(
                kind,
                float(t_after),
                (float(pos[0]), float(pos[1])),
                _areas(a),
                _areas(b),
                float(t_before),
                mirror,
            )
        )

    for ib, ia in _related(before.pieces, after.pieces, tol_area):
        pb = [before.pieces[i] for i in ib]
        pa = [after.pieces[j] for j in ia]
        if not pa:
            add(EventKind.PIECE_VANISHED, _unfolded_centroid(pb[0], bg), pb, pa)
            continue
        if not pb:
            add(EventKind.PIECE_APPEARED, _unfolded_centroid(pa[0], bg), pb, pa)
            continue
        if len(pb) >= 2:
            add(EventKind.PIECES_MERGED, _between(pb), pb, pa)
        if len(pa) >= 2:
            add(EventKind.PINCH_OFF, _between(pa), pb, pa)
        sides_b = frozenset().union(*(before.mirrors[i] for i in ib))
        sides_a = frozenset().union(*(after.mirrors[j] for j in ia))
        for side in sorted(sides_b - sides_a):
            add(EventKind.PIECE_DETACHED, _on_mirror(pa, side, bg), pb, pa, side)
        for side in sorted(sides_a - sides_b):
            add(EventKind.PIECES_MERGED, _on_mirror(pb, side, bg), pb, pa, side)

    for ib, ia in _related(before.holes, after.holes, tol_area):
        hb = [before.holes[i] for i in ib]
        ha = [after.holes[j] for j in ia]
        if not ha:
            add(EventKind.HOLE_CLOSED, _unfolded_centroid(hb[0], bg), hb, ha)
        elif not hb:
            add(EventKind.HOLE_OPENED, _unfolded_centroid(ha[0], bg), hb, ha)
        else:
            if len(hb) >= 2:
                add(EventKind.HOLES_MERGED, _between(hb), hb, ha)
            if len(ha) >= 2:
                add(EventKind.HOLE_SPLIT, _between(ha), hb, ha)
    return events
