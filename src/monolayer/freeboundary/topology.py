"""Changes of topology of the strip's monolayer: troughs that pinch off, sulci that close.

Where two non-neighbouring parts of the edge come within the merge distance
:math:`\\delta`, the cell sheet merges there: the edge is cut at the two points and
reconnected through their midpoint, and the loop cut out becomes the edge of a cell-free
*hole* (a new interior free boundary, with :math:`p = n` and the traction condition on it,
:math:`n` pointing into the hole). A trough that pinches against its mirror image at
:math:`x = 0` (or :math:`x = \\pi/k`) leaves a *hole cut by that mirror*: an open curve with
both ends on the mirror line, meeting it at right angles. The fields are quasi-static, so
only the geometry carries over; the new domain is meshed anew.

:class:`StripBoundary` is the state of such a domain: the outer edge (an
:class:`~monolayer.freeboundary.edge.EdgeCurve` from :math:`x = 0` to :math:`\\pi/k`) and the
holes (:class:`~monolayer.freeboundary.curves.BoundaryCurve`, closed or cut by a mirror,
clockwise). A hole whose area falls below a threshold closes (the sheet heals over it) and
is removed. Both are recorded as topology events.

A neck that thins until its walls meet (the loop cut out encloses tissue) pinches off an
*island*: a closed piece of tissue with its own free edge (counterclockwise), which evolves
under the same equations (friction holds it, :math:`\beta > 0`) and vanishes below the area
threshold.

A sulcus that reaches the midline :math:`y = 0` meets its mirror image there and cuts the
sheet through (:func:`split_at_midline`): the edge on either side drops to the midline and
bounds a *piece* of tissue of its own, an :class:`~monolayer.freeboundary.edge.EdgeCurve`
that ends on :math:`y = 0` (``ends``). Pieces evolve under the same equations (the midline
is a mirror line of each) and vanish below the area threshold; two neighbouring pieces whose
edges touch across the gap between them rejoin (:func:`rejoin_pieces`), the gap below the
contact left as a hole cut by the midline.

Two closed holes that meet merge into one (:func:`merge_holes`).

A piece that ends on the midline and whose wall reaches a side mirror above the empty corner
encloses a *corner hole*: cut by two mirror lines, the side mirror and the midline, closed
round the corner they meet at (:meth:`~monolayer.freeboundary.curves.BoundaryCurve.polygon`).
A hole that reaches a mirror line is cut by it (:func:`hole_at_mirror`).

Where the ends of two pieces on the midline meet instead, the gap between them closes there
and the pieces join (:func:`close_gap_at_midline`).

An island that touches the edge of a hole joins the tissue there (:func:`island_joins_hole`).

Two islands that touch merge (:func:`merge_islands`).

Not handled (the run stops with a diagnosis): two holes cut by mirrors that meet; a hole cut
by a mirror that reaches the edge and would cut off a piece of tissue at the mirror; a hole
cut by one mirror line that reaches another; an island at a side mirror (one reaching the
midline becomes a piece of the sheet).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from monolayer.freeboundary.curves import BoundaryCurve, _onto_line, loop_crossings, signed_area
from monolayer.freeboundary.edge import EdgeCurve
from monolayer.freeboundary.remeshing import EdgeProblem, problem_kind

__all__ = [
    "MergeOnContact",
    "StripBoundary",
    "TopologyEvent",
    "close_gap_at_midline",
    "hole_at_mirror",
    "hole_mirror_contact",
    "hole_mirrors",
    "is_corner_hole",
    "island_at_midline",
    "island_joins_hole",
    "merge_at_contact",
    "merge_holes",
    "merge_islands",
    "open_cut_hole",
    "rejoin_pieces",
    "signed_area",
    "split_at_midline",
    "split_cut_hole",
    "strip_boundary_problem",
]


def hole_mirrors(points: NDArray[np.float64], width: float) -> tuple[Any, Any] | None:
    """The mirror lines of a hole's edge at its first and last point: ``x = 0``, ``x =
    width`` or ``y = 0`` if both ends lie on it (a hole cut by that mirror), one side
    mirror and the midline if the ends lie on those (a *corner hole*, cut by two mirror
    lines round the corner they meet at), ``None`` for a closed hole."""
    tol = 1e-7 * max(1.0, width)
    lines = {
        "left": (1.0, 0.0, 0.0),  # x > 0 is inside
        "right": (-1.0, 0.0, -float(width)),  # x < width is inside
        "bottom": (0.0, 1.0, 0.0),  # y > 0 is inside (the midline)
    }

    def on(p: NDArray[np.float64]) -> list[str]:
        x, y = float(p[0]), float(p[1])
        found = [n for n, ok in (("left", abs(x) < tol), ("right", abs(x - width) < tol)) if ok]
        return [*found, "bottom"] if abs(y) < tol else found

    first, last = on(points[0]), on(points[-1])
    for name in ("left", "right", "bottom"):  # both ends on one line
        if name in first and name in last:
            return (lines[name], lines[name])
    if first and last:  # a side mirror at one end, the midline at the other
        return (lines[first[0]], lines[last[0]])
    return None


def is_corner_hole(hole: BoundaryCurve) -> bool:
    """Whether the hole is cut by two mirror lines (a side mirror and the midline)."""
    return len(hole.polygon()) > len(hole.points)


def _clockwise(curve: BoundaryCurve) -> BoundaryCurve:
    """The hole's edge traversed clockwise (its polygon closed along the mirrors if cut)."""
    if signed_area(curve.polygon()) > 0:
        mirrors = None if curve.mirrors is None else (curve.mirrors[1], curve.mirrors[0])
        return BoundaryCurve(curve.points[::-1], mirrors)
    return curve


@dataclass(frozen=True, eq=False)
class StripBoundary:
    """The free edges of a strip domain: the ``edge``, the ``holes`` (clockwise) and the
    ``islands`` (closed, counterclockwise: pieces of tissue that pinched off).

    After the sheet has split at its midline :math:`y = 0`, the ``edge`` is the edge of the
    piece of tissue nearest :math:`x = 0` and ``pieces`` those of the others, in the order
    of :math:`x` (each an :class:`~monolayer.freeboundary.edge.EdgeCurve` with at least one
    end on :math:`y = 0`)."""

    edge: EdgeCurve
    holes: tuple[BoundaryCurve, ...] = ()
    islands: tuple[BoundaryCurve, ...] = ()
    pieces: tuple[EdgeCurve, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "holes", tuple(_clockwise(h) for h in self.holes))
        ccw = tuple(_clockwise(i) for i in self.islands)
        object.__setattr__(self, "islands", tuple(BoundaryCurve(i.points[::-1], None) for i in ccw))
        sheets = sorted((self.edge, *self.pieces), key=lambda e: float(e.points[0, 0]))
        object.__setattr__(self, "edge", sheets[0])
        object.__setattr__(self, "pieces", tuple(sheets[1:]))

    @property
    def sheets(self) -> tuple[EdgeCurve, ...]:
        """The edges of the pieces of the sheet: ``edge`` and ``pieces``."""
        return (self.edge, *self.pieces)

    @property
    def piece_names(self) -> tuple[str, ...]:
        """Boundary names of the further pieces' edges in the mesh."""
        return tuple(f"piece{i + 1}" for i in range(len(self.pieces)))

    @property
    def sheet_names(self) -> tuple[str, ...]:
        return ("edge", *self.piece_names)

    def piece_areas(self) -> NDArray[np.float64]:
        """Areas below the edge of every piece of the sheet (holes not subtracted)."""
        return np.array([abs(signed_area(e.tissue_polygon())) for e in self.sheets])

    def with_sheets(self, sheets: tuple[EdgeCurve, ...], **changes: Any) -> StripBoundary:
        """The same holes and islands (unless changed) with the pieces ``sheets``."""
        holes = changes.get("holes", self.holes)
        islands = changes.get("islands", self.islands)
        return StripBoundary(sheets[0], holes, islands, tuple(sheets[1:]))

    @property
    def width(self) -> float:
        return self.edge.width

    @property
    def names(self) -> tuple[str, ...]:
        """Boundary names of the holes in the mesh."""
        return tuple(f"hole{i + 1}" for i in range(len(self.holes)))

    @property
    def island_names(self) -> tuple[str, ...]:
        """Boundary names of the islands in the mesh."""
        return tuple(f"island{i + 1}" for i in range(len(self.islands)))

    def items(self) -> Iterator[tuple[str, EdgeCurve | BoundaryCurve]]:
        yield "edge", self.edge
        yield from zip(self.piece_names, self.pieces, strict=True)
        yield from zip(self.names, self.holes, strict=True)
        yield from zip(self.island_names, self.islands, strict=True)

    @property
    def points(self) -> NDArray[np.float64]:
        """The edge's points, then each further piece's, hole's and island's, separated by
        rows of NaN (a piece has an end on y = 0, a hole is clockwise, an island
        counterclockwise)."""
        rows = [self.edge.points]
        for h in (*self.pieces, *self.holes, *self.islands):
            rows += [np.full((1, 2), np.nan), h.points]
        return np.vstack(rows)

    @classmethod
    def unpack(cls, packed: NDArray[np.float64], width: float) -> StripBoundary:
        """The inverse of :attr:`points`."""
        from matplotlib.path import Path

        arr = np.asarray(packed, dtype=float)
        gaps = np.flatnonzero(np.isnan(arr[:, 0]))
        chunks = [p[1:] if i else p for i, p in enumerate(np.split(arr, gaps))]
        tol = 1e-9 * max(1.0, width)

        def ends_on_midline(p: NDArray[np.float64]) -> bool:
            return abs(float(p[0, 1])) <= tol or abs(float(p[-1, 1])) <= tol

        # A piece of the sheet has an end on y = 0, and so have a hole cut by the midline and
        # a corner hole, with the same orientation: a hole lies inside the tissue polygon of
        # the piece it was cut from (the middle of its edge strictly inside a larger one).
        edge = EdgeCurve.between_mirrors(chunks[0], width)
        ending = [p for p in chunks[1:] if ends_on_midline(p)]
        polygons = [edge.tissue_polygon()]
        polygons += [EdgeCurve.between_mirrors(p, width).tissue_polygon() for p in ending]
        areas = [abs(signed_area(q)) for q in polygons]
        hole_ids = set()
        for n, p in enumerate(ending, start=1):
            middle = p[len(p) // 2]
            if any(
                m != n and areas[m] > areas[n] and Path(q).contains_point(middle)
                for m, q in enumerate(polygons)
            ):
                hole_ids.add(id(p))
        pieces, holes, islands = [], [], []
        for p in chunks[1:]:  # (in the packed order: the names hole1, hole2, ... stay)
            if ends_on_midline(p) and id(p) not in hole_ids:
                pieces.append(p)
                continue
            curve = BoundaryCurve(p, hole_mirrors(p, width))
            is_island = curve.closed and signed_area(p) > 0
            (islands if is_island else holes).append(curve)
        sheets = tuple(EdgeCurve.between_mirrors(p, width) for p in pieces)
        return cls(edge, tuple(holes), tuple(islands), sheets)

    def hole_areas(self) -> NDArray[np.float64]:
        """Areas of the holes (a hole cut by mirrors closed along them)."""
        return np.array([abs(signed_area(h.polygon())) for h in self.holes])

    def island_areas(self) -> NDArray[np.float64]:
        return np.array([abs(signed_area(i.points)) for i in self.islands])

    def resampled(self, **kwargs: Any) -> StripBoundary:
        return StripBoundary(
            self.edge.resampled(**kwargs),
            tuple(h.resampled(**kwargs) for h in self.holes),
            tuple(i.resampled(**kwargs) for i in self.islands),
            tuple(e.resampled(**kwargs) for e in self.pieces),
        )

    def without(self, index: int) -> StripBoundary:
        """Without hole ``index``."""
        kept = self.holes[:index] + self.holes[index + 1 :]
        return StripBoundary(self.edge, kept, self.islands, self.pieces)

    def without_island(self, index: int) -> StripBoundary:
        kept = self.islands[:index] + self.islands[index + 1 :]
        return StripBoundary(self.edge, self.holes, kept, self.pieces)

    def without_piece(self, index: int) -> StripBoundary:
        """Without piece ``index`` of :attr:`sheets` (and the holes inside it)."""
        from matplotlib.path import Path

        sheets = self.sheets
        gone = Path(sheets[index].tissue_polygon())
        holes = tuple(h for h in self.holes if not gone.contains_point(h.points.mean(axis=0)))
        return self.with_sheets(sheets[:index] + sheets[index + 1 :], holes=holes)

    def is_graph(self) -> bool:  # (for the strip's mesh-size heuristics)
        return self.edge.is_graph()

    def __repr__(self) -> str:
        pieces = f", {len(self.pieces)} further piece(s)" if self.pieces else ""
        return (
            f"StripBoundary({self.edge!r}, {len(self.holes)} hole(s), "
            f"{len(self.islands)} island(s){pieces})"
        )


@dataclass
class TopologyEvent:
    """A change of topology: ``kind`` at time ``t`` and position ``(x, y)``."""

    t: float
    kind: str
    x: float
    y: float
    detail: dict[str, float] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {"t": self.t, "kind": self.kind, "x": self.x, "y": self.y, **self.detail}

    def describe(self) -> str:
        return f"{self.kind} at t = {self.t:.6g}, (x, y) = ({self.x:.4g}, {self.y:.4g})"


def _index_at(points: NDArray[np.float64], s: float) -> int:
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    return int(np.argmin(np.abs(arc - s)))


def _in_tissue(boundary: StripBoundary, q: NDArray[np.float64]) -> bool:
    """Whether ``q`` lies in the tissue (below the edge, inside the cell, outside holes)."""
    from matplotlib.path import Path

    if any(Path(i.points).contains_point(q) for i in boundary.islands):
        return True
    if not any(Path(e.tissue_polygon()).contains_point(q) for e in boundary.sheets):
        return False
    return not any(Path(h.polygon()).contains_point(q) for h in boundary.holes)


def _closest_pair(points: NDArray[np.float64], i: int, j: int, reach: int = 8) -> tuple[int, int]:
    """Refine a contact pair to the closest pair of points nearby."""
    lo_i, hi_i = max(0, i - reach), min(len(points), i + reach + 1)
    lo_j, hi_j = max(0, j - reach), min(len(points), j + reach + 1)
    a = points[lo_i:hi_i]
    b = points[lo_j:hi_j]
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    k, m = np.unravel_index(int(np.argmin(d)), d.shape)
    ii, jj = lo_i + int(k), lo_j + int(m)
    return (ii, jj) if ii < jj else (jj, ii)


def _clear(loop: NDArray[np.float64], other: NDArray[np.float64], gap: float) -> NDArray:
    """``loop`` without its points closer than ``gap`` to the points ``other`` (a bridge of
    tissue at least ``gap`` wide between a new free edge and the one it came from)."""
    if gap <= 0 or not len(loop):
        return loop
    keep = cKDTree(np.atleast_2d(other)).query(loop)[0] >= gap
    if np.all(keep):
        return loop
    # the longest run of kept points, cyclically (the loop minus one cap around the point)
    idx = np.flatnonzero(~keep)
    start = int(idx[-1]) + 1
    order = np.roll(np.arange(len(loop)), -start)
    kept = order[keep[order]]
    return loop[kept]


def merge_at_contact(
    boundary: StripBoundary,
    contact: Any,
    t: float,
    area_floor: float = 0.0,
    clearance: float = 0.0,
    piece: int = 0,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after merging at a contact of the outer edge, or why it cannot be done.

    The walls in contact are zipped: the stretch along which they stay within the contact
    distance of each other (or of the mirror) becomes tissue; the outer edge is reconnected
    at the stretch's mouth and the loop beyond its far end is the edge of a new hole, unless
    its area is below ``area_floor``: then the slot is sealed and no hole is left.

    Parameters
    ----------
    boundary : StripBoundary
        The current free edges.
    contact : ContactResult
        From :func:`~monolayer.freeboundary.contact.detect_contact` on the outer edge:
        ``"sulcus closing"``, ``"fingers touching"`` (two parts of the edge, the gap outside
        the tissue) enclose a hole; ``"mirror x=0"``, ``"mirror x=pi/k"`` (the edge meets its
        mirror image) leave a hole cut by the mirror. A loop that encloses tissue (an island,
        ``"neck pinching"``) is not handled.
    t : float
        Time of the event.
    area_floor : float
        Smallest hole kept.
    clearance : float
        The new hole or island keeps at least this distance from the reconnected edge (its
        points nearer the reconnection become tissue, or empty space for an island).
    piece : int
        Which edge of :attr:`StripBoundary.sheets` the contact is on (0: ``edge``).
    """
    index = piece
    edge = boundary.sheets[index]
    P = edge.points
    W = edge.width
    kind = contact.kind

    def replaced(
        points: NDArray[np.float64], ends: tuple[str, str] | None = None, **changes: Any
    ) -> StripBoundary:
        sheets = list(boundary.sheets)
        sheets[index] = EdgeCurve(points, W, edge.ends if ends is None else ends)
        return boundary.with_sheets(tuple(sheets), **changes)

    if kind == "mirror y=0":
        return split_at_midline(boundary, index, contact, t, area_floor, clearance)
    reach = float(contact.threshold) if np.isfinite(contact.threshold) else 0.0
    if kind in ("sulcus closing", "fingers touching", "neck pinching"):
        i, j = _closest_pair(P, _index_at(P, contact.s1), _index_at(P, contact.s2))
        # zip the stretch of the walls in contact: it becomes tissue; the outer edge is
        # reconnected at its mouth (i, j), the loop closed at its far end (a, b)
        a, b = i, j
        while b - a > 4 and np.linalg.norm(P[a + 1] - P[b - 1]) < reach:
            a, b = a + 1, b - 1
        while i > 0 and j < len(P) - 1 and np.linalg.norm(P[i - 1] - P[j + 1]) < reach:
            i, j = i - 1, j + 1
        mid = 0.5 * (P[i] + P[j])
        outer = np.vstack([P[:i], mid[None, :], P[j + 1 :]])
        loop = _clear(np.vstack([P[a + 1 : b], 0.5 * (P[a] + P[b])[None, :]]), outer, clearance)
        detail = {"distance": float(np.linalg.norm(P[i] - P[j])), "area": 0.0}
        if len(loop) < 3 or abs(signed_area(loop)) < area_floor:
            detail["area"] = abs(signed_area(loop)) if len(loop) >= 3 else 0.0
            event = TopologyEvent(t, "sulcus sealed", float(mid[0]), float(mid[1]), detail)
            return replaced(outer), event
        probe = _interior_point(loop)
        if probe is None:
            return f"{kind}: the loop cut off is degenerate"
        detail["area"] = abs(signed_area(loop))
        piece = BoundaryCurve(loop, None)
        cut = BoundaryCurve(loop, None)
        if _in_tissue(boundary, probe):  # a neck pinched: the finger beyond is an island
            new = replaced(outer, islands=(*boundary.islands, cut))
            return new, TopologyEvent(t, "island pinched off", float(mid[0]), float(mid[1]), detail)
        new = replaced(outer, holes=(*boundary.holes, cut))
        return new, TopologyEvent(t, "hole enclosed", float(mid[0]), float(mid[1]), detail)
    if kind in ("mirror x=0", "mirror x=pi/k"):
        at_end = kind == "mirror x=pi/k"
        # a piece of the sheet whose edge starts (ends) on the midline and reaches the side
        # mirror: the part of the edge cut off runs from the midline to the mirror, and the
        # empty space below it, round the corner (0, 0) (or (pi/k, 0)), is a corner hole
        round_corner = edge.ends[1 if at_end else 0] == "bottom"
        ends = (edge.ends[0], "right") if at_end else ("left", edge.ends[1])
        Q = P[::-1] if at_end else P
        xm = W if at_end else 0.0
        s1 = float(contact.s1)
        i = _index_at(Q, edge.length() - s1 if at_end else s1)
        lo, hi = max(1, i - 8), min(len(Q) - 1, i + 9)
        i = lo + int(np.argmin(np.abs(Q[lo:hi, 0] - xm)))  # nearest the mirror around it
        # zip the stretch of the wall in contact with its image (it becomes tissue): the
        # hole ends at its start a, the outer edge starts at its end i
        a = i
        while a - 1 > 0 and abs(Q[a - 1, 0] - xm) < 0.5 * reach:
            a -= 1
        while i + 1 < len(Q) - 1 and abs(Q[i + 1, 0] - xm) < 0.5 * reach:
            i += 1
        cut, end = Q[i].copy(), Q[a].copy()
        cut[0] = end[0] = xm
        piece = np.vstack([Q[:a], end[None, :]])
        if clearance > 0:  # keep the hole's end a clearance below the edge's new end
            far = np.linalg.norm(piece - cut, axis=1) >= clearance
            piece = piece[: int(np.flatnonzero(far)[-1]) + 1] if np.any(far) else piece[:0]
            if len(piece):
                piece = np.vstack([piece, [[xm, piece[-1, 1]]]])
        rest = np.vstack([cut[None, :], Q[i + 1 :]])
        outer = rest[::-1] if at_end else rest
        side = "pi/k" if at_end else "0"
        hole = None
        if len(piece) >= 3:
            hole = BoundaryCurve(piece, hole_mirrors(piece, W))
            if round_corner and not is_corner_hole(hole):
                return f"{kind}: the part cut off does not end on the midline and the mirror"
        area = abs(signed_area(hole.polygon())) if hole is not None else 0.0
        detail = {"distance": float(abs(Q[i, 0] - xm)), "area": area}
        if hole is None or area < area_floor:
            sealed = "corner filled" if round_corner else "trough sealed"
            where = (xm, float(cut[1]))
            event = TopologyEvent(t, f"{sealed} at the mirror x = {side}", *where, detail)
            return replaced(outer, ends), event
        probe = _interior_point(hole.polygon())
        if probe is None or _in_tissue(boundary, probe):
            return f"{kind}: the part cut off is tissue (an island at the mirror), not handled"
        what = (
            "corner hole cut by the mirrors x = {} and y = 0"
            if round_corner
            else ("hole cut by the mirror x = {}")
        )
        event = TopologyEvent(t, what.format(side), xm, float(cut[1]), detail)
        return replaced(outer, ends, holes=(*boundary.holes, hole)), event
    return f"{kind}: no topology change is defined for this contact"


def split_at_midline(
    boundary: StripBoundary,
    piece: int,
    contact: Any,
    t: float,
    area_floor: float = 0.0,
    clearance: float = 0.0,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after a sulcus of sheet ``piece`` reached the midline :math:`y = 0`.

    The sheet is mirror symmetric about :math:`y = 0`: a sulcus whose tip comes within the
    contact distance of the midline meets its mirror image there and cuts the sheet through.
    The stretch of the edge within half the contact distance of :math:`y = 0` (the thin
    tissue left between the tip and its image) is removed, widened where the edge stays
    below ``2 clearance`` until its ends are ``clearance`` apart (a broad trough); the edge
    on either side drops to the midline at right angles and becomes the edge of a piece of
    its own, ending on :math:`y = 0`. A piece smaller than ``area_floor`` vanishes. The
    holes and islands stay where they are.
    """
    sheets = list(boundary.sheets)
    edge = sheets[piece]
    P, W = edge.points, edge.width
    reach = float(contact.threshold) if np.isfinite(contact.threshold) else 0.0
    i = _index_at(P, float(contact.s1))
    lo, hi = max(1, i - 8), min(len(P) - 1, i + 9)
    i = lo + int(np.argmin(P[lo:hi, 1]))  # the point nearest the midline around it
    a = b = i
    while a - 1 > 0 and P[a - 1, 1] < 0.5 * reach:
        a -= 1
    while b + 1 < len(P) - 1 and P[b + 1, 1] < 0.5 * reach:
        b += 1
    while P[b, 0] - P[a, 0] < clearance:  # the ends a clearance apart, where still low
        down_a = P[a - 1, 1] if a - 1 > 0 else np.inf
        down_b = P[b + 1, 1] if b + 1 < len(P) - 1 else np.inf
        if min(down_a, down_b) >= 2.0 * clearance:
            break
        if down_a <= down_b:
            a -= 1
        else:
            b += 1
    left = np.vstack([P[:a], [[P[a, 0], 0.0]]])
    right = np.vstack([[[P[b, 0], 0.0]], P[b + 1 :]])
    where = P[i]
    new: list[EdgeCurve] = []
    kept_area = 0.0
    gone = []
    for part, ends in ((left, (edge.ends[0], "bottom")), (right, ("bottom", edge.ends[1]))):
        if len(part) < 3:
            gone.append(0.0)
            continue
        curve = EdgeCurve(part, W, ends)  # type: ignore[arg-type]
        area = abs(signed_area(curve.tissue_polygon()))
        if area < area_floor:
            gone.append(area)
            continue
        new.append(curve)
        kept_area += area
    sheets[piece : piece + 1] = new
    detail = {"distance": float(P[i, 1]), "area": kept_area, "vanished": float(sum(gone))}
    if not sheets:
        return "the sheet split at the midline and no piece is left"
    out = boundary.with_sheets(tuple(sheets))
    return out, TopologyEvent(t, "sheet split at the midline", float(where[0]), 0.0, detail)


def rejoin_pieces(
    boundary: StripBoundary,
    first: int,
    i: int,
    j: int,
    t: float,
    reach: float,
    area_floor: float = 0.0,
    clearance: float = 0.0,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after the sheets ``first`` and ``first + 1`` touched across the gap
    between them (point ``i`` of the one, ``j`` of the other, closer than ``reach``).

    They merge there: the walls are zipped where they stay within ``reach`` of each other,
    the edge runs across the mouth, and the gap below, closed by the midline, is left as a
    hole cut by the midline (its top at least ``clearance`` below the new edge), or sealed
    if smaller than ``area_floor``."""
    sheets = list(boundary.sheets)
    A, B = sheets[first], sheets[first + 1]
    if A.ends[1] != "bottom" or B.ends[0] != "bottom":
        return "the pieces that touch do not face each other across the midline"
    P, Q, W = A.points, B.points, A.width
    a, b = i, j  # zip down the walls (A's towards its end, B's towards its start)
    while a + 1 < len(P) - 1 and b - 1 > 0 and np.linalg.norm(P[a + 1] - Q[b - 1]) < reach:
        a, b = a + 1, b - 1
    while i > 0 and j < len(Q) - 1 and np.linalg.norm(P[i - 1] - Q[j + 1]) < reach:
        i, j = i - 1, j + 1
    mid = 0.5 * (P[i] + Q[j])
    joined = np.vstack([P[:i], mid[None, :], Q[j + 1 :]])
    # the gap: up B's wall from the midline, across, down A's wall to the midline
    up, down = Q[:b], P[a + 1 :]
    if clearance > 0:
        up = up[: _first_near(up, mid, clearance)]
        down = down[::-1][: _first_near(down[::-1], mid, clearance)][::-1]
    gap = np.zeros((0, 2))
    if len(up) and len(down):
        gap = np.vstack([up, 0.5 * (up[-1] + down[0])[None, :], down])
    area = abs(signed_area(gap)) if len(gap) >= 3 else 0.0
    detail = {"distance": float(np.linalg.norm(P[i] - Q[j])), "area": area}
    sheets[first : first + 2] = [EdgeCurve(joined, W, (A.ends[0], B.ends[1]))]
    holes = boundary.holes
    kind = "pieces rejoined"
    if len(gap) >= 3 and area >= area_floor:
        holes = (*holes, BoundaryCurve(gap, hole_mirrors(gap, W)))
        kind = "pieces rejoined round a hole cut by the midline"
    out = boundary.with_sheets(tuple(sheets), holes=holes)
    return out, TopologyEvent(t, kind, float(mid[0]), float(mid[1]), detail)


def close_gap_at_midline(
    boundary: StripBoundary, first: int, t: float, clearance: float
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after the gap between sheets ``first`` and ``first + 1`` closed at the
    midline: their ends on :math:`y = 0` met, the pieces join there, and the gap above is
    left as a sulcus of the joined edge. The points of both edges within ``clearance`` of
    the meeting point are dropped and the edge runs across between the last ones kept (the
    tissue below becomes one), so the sulcus's tip stays clear of the midline."""
    sheets = list(boundary.sheets)
    A, B = sheets[first], sheets[first + 1]
    if A.ends[1] != "bottom" or B.ends[0] != "bottom":
        return "the pieces do not meet on the midline"
    P, Q, W = A.points, B.points, A.width
    where = 0.5 * (P[-1] + Q[0])
    keep_a = np.linalg.norm(P - where, axis=1) >= clearance
    keep_b = np.linalg.norm(Q - where, axis=1) >= clearance
    last_a = len(P) - 1 - int(np.argmax(keep_a[::-1]))  # the last point of A kept
    first_b = int(np.argmax(keep_b))
    if not (keep_a[last_a] and keep_b[first_b]) or last_a < 2 or first_b > len(Q) - 3:
        return "the pieces are too small to join at the midline"
    bridge = 0.5 * (P[last_a] + Q[first_b])
    joined = np.vstack([P[: last_a + 1], bridge[None, :], Q[first_b:]])
    sheets[first : first + 2] = [EdgeCurve(joined, W, (A.ends[0], B.ends[1]))]
    detail = {"distance": float(Q[0, 0] - P[-1, 0]), "area": 0.0}
    event = TopologyEvent(t, "gap closed at the midline", float(where[0]), 0.0, detail)
    return boundary.with_sheets(tuple(sheets)), event


def _leading(flags: NDArray[np.bool_]) -> int:
    """The length of the leading run of ``True`` in ``flags``."""
    return int(np.argmin(flags)) if not np.all(flags) else len(flags)


def _first_near(points: NDArray[np.float64], q: NDArray[np.float64], distance: float) -> int:
    """Index of the first of ``points`` closer than ``distance`` to ``q`` (``len`` if none)."""
    near = np.flatnonzero(np.linalg.norm(points - q, axis=1) < distance)
    return int(near[0]) if len(near) else len(points)


def closed_contact(
    points: NDArray[np.float64], reach_spacings: float, arc_ratio: float = 3.0
) -> tuple[int, int, float] | None:
    """The closest pair ``(i, j, d)`` of non-neighbouring points of a closed curve closer
    than ``reach_spacings`` local spacings (periodic arc separation above ``arc_ratio d``
    and four spacings), or ``None``."""
    return _closest_contact(points, reach_spacings, arc_ratio, periodic=True)


def _closest_contact(
    points: NDArray[np.float64], reach_spacings: float, arc_ratio: float, periodic: bool
) -> tuple[int, int, float] | None:
    """:func:`closed_contact` (``periodic``) or :func:`open_contact`."""
    P = np.asarray(points, dtype=float)
    seg = np.linalg.norm(np.diff(np.vstack([P, P[:1]]) if periodic else P, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg[:-1] if periodic else seg)])
    spacing = float(np.median(seg))
    pairs = cKDTree(P).query_pairs(reach_spacings * spacing, output_type="ndarray")
    if not len(pairs):
        return None
    i, j = pairs.min(axis=1), pairs.max(axis=1)
    d = np.linalg.norm(P[i] - P[j], axis=1)
    apart = s[j] - s[i]
    if periodic:
        apart = np.minimum(apart, float(seg.sum()) - apart)
    ok = apart > np.maximum(arc_ratio * d, 4.0 * spacing)
    if not np.any(ok):
        return None
    k = int(np.flatnonzero(ok)[np.argmin(d[ok])])
    return int(i[k]), int(j[k]), float(d[k])


def close_off_cut_hole(
    boundary: StripBoundary, index: int, t: float, h_edge: float
) -> tuple[StripBoundary, TopologyEvent] | None:
    """The domain after the mouth of hole ``index`` on its mirror line closed, or ``None``
    if it is open: a hole cut by one line whose two ends on it came closer than
    ``h_edge/2`` (the tissue either side of the mouth meets its mirror image) is a closed
    hole again, its points within ``h_edge`` of the mouth dropped (so that it does not reach
    the line at once). On the Fig. 0 run at t = 143.6 the gap left between two pieces that
    rejoined had its ends 8e-4 apart on the midline and its walls crossed in every step."""
    hole = boundary.holes[index]
    if hole.closed or hole.mirrors[0] != hole.mirrors[1]:  # type: ignore[index]
        return None
    P = hole.points
    gap = float(np.linalg.norm(P[0] - P[-1]))
    if gap >= 0.5 * h_edge:
        return None
    mouth = 0.5 * (P[0] + P[-1])
    loop = P[np.linalg.norm(P - mouth, axis=1) >= h_edge]
    if len(loop) < 6 or loop_crossings(loop):
        return None
    closed = BoundaryCurve(loop, None)
    holes = boundary.holes[:index] + (closed,) + boundary.holes[index + 1 :]
    detail = {"distance": gap, "area": abs(signed_area(loop))}
    event = TopologyEvent(t, "hole closed off the mirror", float(mouth[0]), float(mouth[1]), detail)
    return boundary.with_sheets(boundary.sheets, holes=holes), event


def open_contact(
    points: NDArray[np.float64], reach_spacings: float, arc_ratio: float = 3.0
) -> tuple[int, int, float] | None:
    """:func:`closed_contact` of an open curve (the arc separation along it)."""
    return _closest_contact(points, reach_spacings, arc_ratio, periodic=False)


def split_cut_hole(
    boundary: StripBoundary,
    index: int,
    t: float,
    reach_spacings: float,
    area_floor: float = 0.0,
    clearance: float = 0.0,
) -> tuple[StripBoundary, TopologyEvent] | None:
    """The domain after the walls of hole ``index`` (cut by mirror lines) met, or ``None``
    if they do not: the tissue bridges the hole there, the stretch of the walls in contact
    is zipped, and the hole splits into the loop beyond the contact (a closed hole) and the
    rest (still cut by the same lines), kept ``clearance`` apart; a part below
    ``area_floor`` is sealed."""
    hole = boundary.holes[index]
    P = hole.points
    found = open_contact(P, reach_spacings)
    if found is None:
        return None
    i, j, d = found
    reach = reach_spacings * float(np.median(hole.segments()))
    a, b = i, j  # zip towards the inside of the arc i..j
    while b - a > 4 and np.linalg.norm(P[a + 1] - P[b - 1]) < reach:
        a, b = a + 1, b - 1
    c, e = i, j  # and outwards
    while c > 1 and e < len(P) - 2 and np.linalg.norm(P[c - 1] - P[e + 1]) < reach:
        c, e = c - 1, e + 1
    where = 0.5 * (P[i] + P[j])
    loop = np.vstack([P[a + 1 : b], 0.5 * (P[a] + P[b])[None, :]])
    # the rest runs straight across the mouth of the zipped stretch, its points within
    # the clearance of the contact dropped (no spike at the mouth: resampled, a spike
    # swings towards the loop, 0.014 from it on the Fig. 0 run at t = 206.6)
    head, tail = P[:c], P[e + 1 :]
    head = head[: len(head) - _leading(np.linalg.norm(head[::-1] - where, axis=1) < clearance)]
    tail = tail[_leading(np.linalg.norm(tail - where, axis=1) < clearance) :]
    if len(head) < 2 or len(tail) < 2:
        return None  # (the contact is next to an end of the hole: left to the mirror checks)
    rest = np.vstack([head, tail])
    if clearance > 0 and len(loop) >= 3:  # a bridge of tissue between the two
        loop = _clear(loop, np.vstack([rest, where[None, :]]), clearance)
    kept = []
    if len(loop) >= 3 and abs(signed_area(loop)) >= area_floor:
        kept.append(BoundaryCurve(loop, None))
    rest_curve = BoundaryCurve(rest, hole.mirrors)
    if abs(signed_area(rest_curve.polygon())) >= area_floor:
        kept.insert(0, rest_curve)
    holes = boundary.holes[:index] + tuple(kept) + boundary.holes[index + 1 :]
    area = float(sum(abs(signed_area(c.polygon())) for c in kept))
    kind = f"hole split in {len(kept)}" if len(kept) > 1 else "hole pinched"
    event = TopologyEvent(t, kind, float(where[0]), float(where[1]), {"distance": d, "area": area})
    return boundary.with_sheets(boundary.sheets, holes=holes), event


def split_closed(
    points: NDArray[np.float64], i: int, j: int, reach: float, clearance: float = 0.0
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Zip a closed curve whose points ``i < j`` touch: the two loops left (each closed
    through the midpoint of the last pair in contact on its side) and the contact point."""
    P = np.asarray(points, dtype=float)
    n = len(P)
    a, b = i, j  # zip towards the inside of the arc i..j
    while b - a > 4 and np.linalg.norm(P[a + 1] - P[b - 1]) < reach:
        a, b = a + 1, b - 1
    c, e = i, j  # and towards the inside of the arc j..i (wrapping)
    while (c - e) % n > 4 and np.linalg.norm(P[(c - 1) % n] - P[(e + 1) % n]) < reach:
        c, e = (c - 1) % n, (e + 1) % n
    first = np.vstack([P[a + 1 : b], 0.5 * (P[a] + P[b])[None, :]])
    idx = [(e + 1 + m) % n for m in range((c - e - 1) % n)]
    second = np.vstack([P[idx], 0.5 * (P[c] + P[e])[None, :]]) if idx else np.zeros((0, 2))
    where = 0.5 * (P[i] + P[j])
    if len(first) and len(second):  # keep the two apart by a bridge of tissue
        first = _clear(first, np.vstack([second, where[None, :]]), 0.5 * clearance)
        second = _clear(second, np.vstack([first, where[None, :]]), 0.5 * clearance)
    return first, second, where


def _mirror_lines(width: float) -> dict[str, tuple[float, float, float]]:
    """The mirror lines :math:`p\\cdot n = c` of the half-cell, the inside :math:`p\\cdot n > c`."""
    return {
        "x = 0": (1.0, 0.0, 0.0),
        "x = pi/k": (-1.0, 0.0, -float(width)),
        "y = 0": (0.0, 1.0, 0.0),
    }


def hole_mirror_contact(
    hole: BoundaryCurve, width: float, reach_spacings: float, arc_ratio: float = 3.0
) -> tuple[str, int, float] | None:
    """Where a hole's edge comes within ``reach_spacings`` spacings of a mirror line away
    from its own ends on that line (the arc to such an end above ``arc_ratio`` times the
    distance and four spacings): ``(line, index, distance)`` of the closest such point, or
    ``None``."""
    P = hole.points
    seg = hole.segments()
    spacing = float(np.median(seg))
    reach = reach_spacings * spacing
    s = np.concatenate([[0.0], np.cumsum(seg[: len(P) - 1])])
    best: tuple[str, int, float] | None = None
    for name, line in _mirror_lines(width).items():
        n, c = np.array(line[:2]), line[2]
        d = P @ n - c
        arc = np.full(len(P), np.inf)
        if not hole.closed:
            for end, m in enumerate(hole.mirrors):  # type: ignore[union-attr]
                if m == line:
                    arc = np.minimum(arc, s if end == 0 else s[-1] - s)
        ok = (d < reach) & (arc > np.maximum(arc_ratio * d, 4.0 * spacing))
        if not np.any(ok):
            continue
        i = int(np.flatnonzero(ok)[np.argmin(d[ok])])
        if best is None or d[i] < best[2]:
            best = (name, i, float(d[i]))
    return best


def hole_at_mirror(
    boundary: StripBoundary,
    index: int,
    line_name: str,
    i: int,
    reach: float,
    t: float,
    area_floor: float = 0.0,
    clearance: float = 0.0,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after hole ``index`` reached the mirror line ``line_name`` at its point
    ``i`` (closer than ``reach``).

    A closed hole meets its mirror image: the thin tissue between them tears, the stretch
    of its wall within ``reach/2`` of the line goes, and the hole is cut by the line (both
    ends on it, meeting it at right angles). A hole cut by that line already (or a corner
    hole reaching one of its two lines) whose wall comes back to the line: the thin part of
    the hole between the wall and the line closes, the tissue either side meeting its
    mirror image there, and the hole splits in two, each cut by the lines at its ends (their
    ends on the line ``2 clearance`` apart, a bridge of tissue between them: further apart
    than the distance at which two holes merge). A part below
    ``area_floor`` is sealed. A hole cut by one line reaching another (it would
    cut a piece of tissue off in the corner) is not handled."""
    hole = boundary.holes[index]
    line = _mirror_lines(boundary.width)[line_name]
    n, c = np.array(line[:2]), line[2]
    P = hole.points
    d = P @ n - c
    m = len(P)

    def onto(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return _onto_line(q, n, c)

    parts: list[BoundaryCurve] = []
    if hole.closed:
        a = b = i
        while (b - a) < m - 3 and d[(a - 1) % m] < 0.5 * reach:
            a -= 1
        while (b - a) < m - 3 and d[(b + 1) % m] < 0.5 * reach:
            b += 1
        # the ends a clearance apart, widened where the wall stays low: a pointed hole
        # whose tip reached the line left ends 0.001 apart and a cusp of tissue between
        # its walls (the Fig. 0 run at t = 142.5: the step size collapsed)
        while (b - a) < m - 4 and np.linalg.norm(
            onto(P[(a - 1) % m]) - onto(P[(b + 1) % m])
        ) < clearance:
            if min(d[(a - 1) % m], d[(b + 1) % m]) >= 2.0 * clearance:
                break
            if d[(a - 1) % m] <= d[(b + 1) % m]:
                a -= 1
            else:
                b += 1
        rest = P[[(b + 1 + k) % m for k in range(m - (b - a + 1))]]
        if len(rest) >= 1:
            pts = np.vstack([onto(rest[0])[None, :], rest, onto(rest[-1])[None, :]])
            parts.append(BoundaryCurve(pts, (line, line)))
        kind = f"hole cut by the mirror {line_name}"
    else:
        if line not in hole.mirrors:  # type: ignore[operator]
            return _hole_round_corner(boundary, index, line_name, i, reach, t, area_floor)
        a = b = i
        while a - 1 > 0 and d[a - 1] < 0.5 * reach:
            a -= 1
        while b + 1 < m - 1 and d[b + 1] < 0.5 * reach:
            b += 1
        first, last = P[:a], P[b + 1 :]
        contact = onto(P[i])
        near_first = np.linalg.norm(first - contact, axis=1) < clearance
        near_last = np.linalg.norm(last - contact, axis=1) < clearance
        first = first[: len(first) - _leading(near_first[::-1])]
        last = last[_leading(near_last) :]
        if len(first) >= 2:
            pts = np.vstack([first, onto(first[-1])[None, :]])
            parts.append(BoundaryCurve(pts, (hole.mirrors[0], line)))  # type: ignore[index]
        if len(last) >= 2:
            pts = np.vstack([onto(last[0])[None, :], last])
            parts.append(BoundaryCurve(pts, (line, hole.mirrors[1])))  # type: ignore[index]
        kind = f"hole split at the mirror {line_name}"
    kept = [h for h in parts if len(h.points) >= 3 and abs(signed_area(h.polygon())) >= area_floor]
    if not kept:
        kind = f"hole sealed at the mirror {line_name}"
    where = onto(P[i])
    detail = {
        "distance": float(d[i]),
        "area": float(sum(abs(signed_area(h.polygon())) for h in kept)),
    }
    holes = boundary.holes[:index] + tuple(kept) + boundary.holes[index + 1 :]
    event = TopologyEvent(t, kind, float(where[0]), float(where[1]), detail)
    return boundary.with_sheets(boundary.sheets, holes=holes), event


def island_at_midline(
    boundary: StripBoundary, index: int, i: int, reach: float, t: float, area_floor: float = 0.0
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after island ``index`` reached the midline :math:`y = 0` at its point
    ``i`` (closer than ``reach``): it meets its mirror image there and becomes a piece of
    the sheet ending on the midline at both ends (the stretch of its edge within
    ``reach/2`` of the midline goes: the thin gap between it and its image closes). Below
    ``area_floor`` it vanishes."""
    island = boundary.islands[index]
    P = island.points  # counterclockwise
    m = len(P)
    a = b = i
    while (b - a) < m - 3 and P[(a - 1) % m, 1] < 0.5 * reach:
        a -= 1
    while (b - a) < m - 3 and P[(b + 1) % m, 1] < 0.5 * reach:
        b += 1
    # counterclockwise from just after the contact: up the right side, over, down the left
    rest = P[[(b + 1 + k) % m for k in range(m - (b - a + 1))]][::-1]
    if len(rest) < 3 or np.any(rest[:, 1] <= 0):
        return "the island reached the midline along more than one stretch (not handled)"
    pts = np.vstack([[[rest[0, 0], 0.0]], rest, [[rest[-1, 0], 0.0]]])
    if not pts[0, 0] < pts[-1, 0]:
        return "the island reached the midline where it overhangs (not handled)"
    piece = EdgeCurve(pts, boundary.width, ("bottom", "bottom"))
    area = abs(signed_area(piece.tissue_polygon()))
    islands = boundary.islands[:index] + boundary.islands[index + 1 :]
    detail = {"distance": float(P[i, 1]), "area": area}
    where = (float(P[i, 0]), 0.0)
    if area < area_floor:
        event = TopologyEvent(t, "island vanished", *where, detail)
        return boundary.with_sheets(boundary.sheets, islands=islands), event
    event = TopologyEvent(t, "island reached the midline", *where, detail)
    return boundary.with_sheets((*boundary.sheets, piece), islands=islands), event


def _hole_round_corner(
    boundary: StripBoundary,
    index: int,
    line_name: str,
    i: int,
    reach: float,
    t: float,
    area_floor: float,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """:func:`hole_at_mirror` of a hole cut by one mirror line that reaches another next
    to the corner they meet at: the thin tissue between the hole and the second line tears
    (the stretch of the hole's edge within ``reach/2`` of it goes), and the hole becomes a
    corner hole. The part of its old edge between the contact and its end nearer the corner
    bounded, with the two lines, a sliver of tissue in the corner, now cut off: below
    ``area_floor`` it goes (it becomes part of the hole); a larger piece cut off is not
    handled."""
    hole = boundary.holes[index]
    line = _mirror_lines(boundary.width)[line_name]
    n, c = np.array(line[:2]), line[2]
    P = hole.points
    d = P @ n - c
    a = b = i
    while a - 1 > 0 and d[a - 1] < 0.5 * reach:
        a -= 1
    while b + 1 < len(P) - 1 and d[b + 1] < 0.5 * reach:
        b += 1

    def onto(q: NDArray[np.float64]) -> NDArray[np.float64]:
        return _onto_line(q, n, c)

    first, last = P[:a], P[b + 1 :]
    parts = []
    if len(first) >= 2:
        pts = np.vstack([first, onto(first[-1])[None, :]])
        parts.append(BoundaryCurve(pts, (hole.mirrors[0], line)))  # type: ignore[index]
    if len(last) >= 2:
        pts = np.vstack([onto(last[0])[None, :], last])
        parts.append(BoundaryCurve(pts, (line, hole.mirrors[1])))  # type: ignore[index]
    if not parts:
        return f"a hole cut by a mirror reached the mirror {line_name}: nothing left of it"
    areas = [abs(signed_area(p.polygon())) for p in parts]
    k = int(np.argmax(areas))
    corner = parts[k]
    sliver = sum(areas) - areas[k]
    if sliver >= area_floor:
        return (
            f"a hole cut by a mirror reached the mirror {line_name}: it would cut off "
            f"{sliver:.3g} of tissue in the corner (not handled)"
        )
    where = onto(P[i])
    detail = {"distance": float(d[i]), "area": areas[k], "cut_off": float(sliver)}
    holes = boundary.holes[:index] + (corner,) + boundary.holes[index + 1 :]
    kind = f"hole reached the mirror {line_name} at the corner"
    event = TopologyEvent(t, kind, float(where[0]), float(where[1]), detail)
    return boundary.with_sheets(boundary.sheets, holes=holes), event


def _end_name(line: Any, width: float) -> str:
    """The name of a sheet edge's end (``left``, ``right``, ``bottom``) on a mirror line."""
    lines = _mirror_lines(width).values()
    names = {v: k for k, v in zip(("left", "right", "bottom"), lines, strict=True)}
    return names.get(tuple(line), "")  # type: ignore[arg-type]


def open_cut_hole(
    boundary: StripBoundary,
    index: int,
    t: float,
    clearance: float,
    area_floor: float,
    piece: int = 0,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after hole ``index``, cut by mirror lines, broke through to the edge of
    sheet ``piece``: the thin tissue between them is gone.

    The tissue between the stretch of the edge from its start (or end) to the contact, the
    stretch of the hole's edge from its end on the same mirror line to the contact, and
    that line is cut off from the rest: below ``area_floor`` it goes, and the edge then runs
    from the hole's other end along the hole's edge (backwards) to the contact and on along
    the sheet's edge (``hole opened to the outside``); a larger piece cut off at the mirror
    (an island at a mirror line) is not handled. The points within ``clearance`` of the
    contact are dropped from both."""
    hole, sheet = boundary.holes[index], boundary.sheets[piece]
    E, H, W = sheet.points, hole.points, boundary.width
    d, nearest = cKDTree(H).query(E)
    e = int(np.argmin(d))
    m = int(nearest[e])
    where = 0.5 * (E[e] + H[m])
    far_e = np.linalg.norm(E - where, axis=1) >= clearance
    far_h = np.linalg.norm(H - where, axis=1) >= clearance
    # the two sides: the edge's start with the hole's first end, its end with the hole's last
    sides = []
    start_line = _end_name(hole.mirrors[0], W)  # type: ignore[index]
    end_line = _end_name(hole.mirrors[1], W)  # type: ignore[index]
    if start_line == sheet.ends[0]:
        cut_off = np.vstack([E[: e + 1][far_e[: e + 1]], H[: m + 1][far_h[: m + 1]][::-1]])
        keep_h = H[m:][far_h[m:]]
        keep_e = E[e:][far_e[e:]]
        if len(keep_h) and len(keep_e):
            new = np.vstack([keep_h[::-1], keep_e])
            sides.append((cut_off, new, (end_line, sheet.ends[1])))
    if end_line == sheet.ends[1]:
        cut_off = np.vstack([E[e:][far_e[e:]], H[m:][far_h[m:]][::-1]])
        keep_h = H[: m + 1][far_h[: m + 1]]
        keep_e = E[: e + 1][far_e[: e + 1]]
        if len(keep_h) and len(keep_e):
            new = np.vstack([keep_e, keep_h[::-1]])
            sides.append((cut_off, new, (sheet.ends[0], start_line)))
    small = [sd for sd in sides if len(sd[0]) < 3 or abs(signed_area(sd[0])) < area_floor]
    if not small and start_line == end_line == "bottom":
        return _split_through_hole(boundary, index, piece, e, m, where, far_e, far_h, d[e], t)
    if not sides:
        return "a hole cut by a mirror reached the edge away from the mirror (not handled)"
    area, cut_off, new, ends = min(
        (abs(signed_area(c)) if len(c) >= 3 else 0.0, c, n, en) for c, n, en in sides
    )
    if area >= area_floor:
        return (
            f"a hole cut by a mirror reached the edge: it would cut off {area:.3g} of tissue at "
            "the mirror (an island at a mirror line, not handled)"
        )
    if ends[0] not in ("left", "bottom") or ends[1] not in ("right", "bottom") or len(new) < 3:
        return "a hole cut by a mirror reached the edge (the edge left is not handled)"
    sheets = list(boundary.sheets)
    sheets[piece] = EdgeCurve(new, W, ends)  # type: ignore[arg-type]
    holes = boundary.holes[:index] + boundary.holes[index + 1 :]
    detail = {"distance": float(d[e]), "area": abs(signed_area(hole.polygon())), "cut_off": area}
    event = TopologyEvent(t, "hole opened to the outside", float(where[0]), float(where[1]), detail)
    return boundary.with_sheets(tuple(sheets), holes=holes), event


def _split_through_hole(
    boundary: StripBoundary,
    index: int,
    piece: int,
    e: int,
    m: int,
    where: NDArray[np.float64],
    far_e: NDArray[np.bool_],
    far_h: NDArray[np.bool_],
    distance: float,
    t: float,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """:func:`open_cut_hole` of a hole cut by the midline that broke through to the edge
    of the sheet above it: the sheet is cut through there. The edge to the contact and the
    hole's wall down to the midline on that side bound one piece, the hole's other wall and
    the rest of the edge the other (points within the clearance of the contact dropped:
    ``far_e``, ``far_h``)."""
    hole, sheet = boundary.holes[index], boundary.sheets[piece]
    E, H, W = sheet.points, hole.points, boundary.width
    # the hole runs clockwise between its ends on y = 0; the one at its start is the
    # nearer x = 0 when its polygon is clockwise
    start_left = float(H[0, 0]) < float(H[-1, 0])
    left_wall, right_wall = (H[: m + 1], H[m:]) if start_left else (H[m:][::-1], H[: m + 1][::-1])
    left_wall = left_wall[far_h[: m + 1] if start_left else far_h[m:][::-1]]
    right_wall = right_wall[far_h[m:] if start_left else far_h[: m + 1][::-1]]
    head, tail = E[: e + 1][far_e[: e + 1]], E[e:][far_e[e:]]
    if min(len(left_wall), len(right_wall), len(head), len(tail)) < 2:
        return "a hole cut by the midline reached the edge next to its end (not handled)"
    left = np.vstack([head, left_wall[::-1]])
    right = np.vstack([right_wall[::-1], tail])
    try:
        pieces = (
            EdgeCurve(left, W, (sheet.ends[0], "bottom")),
            EdgeCurve(right, W, ("bottom", sheet.ends[1])),
        )
    except ValueError as exc:
        return f"splitting the sheet through a hole cut by the midline failed: {exc}"
    if any(p.self_intersects() for p in pieces):
        return "splitting the sheet through a hole cut by the midline made an edge cross itself"
    sheets = list(boundary.sheets)
    sheets[piece : piece + 1] = pieces
    holes = boundary.holes[:index] + boundary.holes[index + 1 :]
    detail = {"distance": float(distance), "area": abs(signed_area(hole.polygon()))}
    kind = "sheet split through a hole cut by the midline"
    event = TopologyEvent(t, kind, float(where[0]), float(where[1]), detail)
    return boundary.with_sheets(tuple(sheets), holes=holes), event


def open_hole(
    boundary: StripBoundary,
    index: int,
    t: float,
    clearance: float,
    island: bool = False,
    piece: int = 0,
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after hole ``index`` broke through to the outside: the thin tissue between
    it and the edge is gone, and the edge runs into the hole and round it (counterclockwise,
    the tissue on its right as along the edge) and back out. With ``island``: island
    ``index`` rejoins the tissue, the gap between them filled, and the edge runs round the
    island (clockwise). Both traverse the stored loop backwards. ``piece`` is the edge of
    :attr:`StripBoundary.sheets` it reached."""
    hole = boundary.islands[index] if island else boundary.holes[index]
    if not hole.closed:
        return "a hole cut by a mirror reached the edge (not handled)"
    sheet = boundary.sheets[piece]
    E, H = sheet.points, hole.points
    d, k = cKDTree(H).query(E)
    e = int(np.argmin(d))
    m = int(k[e])
    where = 0.5 * (E[e] + H[m])
    near_e = np.linalg.norm(E - where, axis=1) < clearance
    near_h = np.linalg.norm(H - where, axis=1) < clearance
    left = np.flatnonzero(~near_e[: e + 1])
    right = np.flatnonzero(~near_e[e:]) + e
    if not (len(left) and len(right)):
        return "the hole reached the edge next to a mirror (not handled)"
    # the hole counterclockwise from just after the gap round to just before it
    ring = np.roll(H[::-1], -(len(H) - 1 - m), axis=0)  # starts at the contact point
    ring = ring[~np.roll(near_h[::-1], -(len(H) - 1 - m))]
    if len(ring) < 3:
        return "the hole is too small to open"
    edge = np.vstack([E[: left[-1] + 1], ring, E[right[0] :]])
    detail = {"distance": float(d[e]), "area": abs(signed_area(H))}
    kind = "island rejoined the tissue" if island else "hole opened to the outside"
    event = TopologyEvent(t, kind, float(where[0]), float(where[1]), detail)
    sheets = list(boundary.sheets)
    sheets[piece] = EdgeCurve(edge, boundary.width, sheet.ends)
    if island:
        islands = boundary.islands[:index] + boundary.islands[index + 1 :]
        return boundary.with_sheets(tuple(sheets), islands=islands), event
    holes = boundary.holes[:index] + boundary.holes[index + 1 :]
    return boundary.with_sheets(tuple(sheets), holes=holes), event


def merge_holes(
    boundary: StripBoundary, a: int, b: int, t: float, clearance: float
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after the holes ``a`` and ``b`` met: the tissue bridge between them goes
    and one hole is left, its edge running round both (clockwise: round ``a`` from just
    after the gap to just before it, then round ``b`` the same way); the points of both
    within ``clearance`` of the contact are dropped. Where one of them is cut by mirror
    lines the other's loop is spliced into its edge at the gap (the merged hole is cut by
    the same lines); two holes cut by mirrors are not merged (the tissue between them and
    the mirror would be cut off)."""
    A, B = boundary.holes[a], boundary.holes[b]
    if not (A.closed or B.closed):
        return "two holes cut by mirrors met (not handled)"
    if not A.closed:
        return _merge_into_cut_hole(boundary, a, b, t, clearance)
    if not B.closed:
        return _merge_into_cut_hole(boundary, b, a, t, clearance)
    P, Q = A.points, B.points
    d, k = cKDTree(Q).query(P)
    i = int(np.argmin(d))
    j = int(k[i])
    where = 0.5 * (P[i] + Q[j])

    def round_from_gap(loop: NDArray[np.float64], m: int) -> NDArray[np.float64]:
        """``loop`` from just after the contact point ``m`` round to just before it."""
        ring = np.roll(loop, -m, axis=0)
        keep = np.linalg.norm(ring - where, axis=1) >= clearance
        keep[0] = False
        if not np.any(keep):
            return ring[:0]
        first = int(np.argmax(keep))
        last = len(ring) - 1 - int(np.argmax(keep[::-1]))
        return ring[first : last + 1]

    merged = np.vstack([round_from_gap(P, i), round_from_gap(Q, j)])
    if len(merged) < 3:
        return "the holes are too small to merge"
    hole = BoundaryCurve(merged, None)
    holes = [h for n, h in enumerate(boundary.holes) if n not in (a, b)]
    detail = {"distance": float(d[i]), "area": abs(signed_area(merged))}
    event = TopologyEvent(t, "holes merged", float(where[0]), float(where[1]), detail)
    return boundary.with_sheets(boundary.sheets, holes=(*holes, hole)), event


def _merge_into_cut_hole(
    boundary: StripBoundary, cut: int, closed: int, t: float, clearance: float
) -> tuple[StripBoundary, TopologyEvent] | str:
    """:func:`merge_holes` of the hole ``cut`` (cut by mirror lines) and the closed hole
    ``closed``: the cut hole's edge to just before the gap, round the closed one from just
    after the gap to just before it, and on along the cut hole's edge."""
    A, B = boundary.holes[cut], boundary.holes[closed]
    P, Q = A.points, B.points
    d, k = cKDTree(Q).query(P)
    i = int(np.argmin(d))
    j = int(k[i])
    where = 0.5 * (P[i] + Q[j])
    far_p = np.linalg.norm(P - where, axis=1) >= clearance
    head, tail = P[:i][far_p[:i]], P[i:][far_p[i:]]
    ring = _ring_from(Q, j, where, clearance)
    if len(head) < 1 or len(tail) < 1 or len(ring) < 3:
        return "the hole cut by a mirror met another next to its end (not handled)"
    merged = BoundaryCurve(np.vstack([head, ring, tail]), A.mirrors)
    if merged.self_intersects():
        return "merging a hole into a hole cut by a mirror made its edge cross itself"
    holes = [h for n, h in enumerate(boundary.holes) if n not in (cut, closed)]
    detail = {"distance": float(d[i]), "area": abs(signed_area(merged.polygon()))}
    event = TopologyEvent(t, "holes merged", float(where[0]), float(where[1]), detail)
    return boundary.with_sheets(boundary.sheets, holes=(*holes, merged)), event


def _ring_from(
    loop: NDArray[np.float64], m: int, where: NDArray[np.float64], clearance: float
) -> NDArray[np.float64]:
    """The closed curve ``loop`` from its point ``m`` round, without its points within
    ``clearance`` of ``where`` (from just after a contact to just before it)."""
    ring = np.roll(loop, -m, axis=0)
    return ring[np.linalg.norm(ring - where, axis=1) >= clearance]


def merge_islands(
    boundary: StripBoundary, a: int, b: int, t: float, clearance: float
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after islands ``a`` and ``b`` touched: the gap between them fills and one
    island is left, its edge running round both (counterclockwise: round ``a`` from just
    after the gap to just before it, then round ``b``); the points of both within
    ``clearance`` of the contact are dropped."""
    P, Q = boundary.islands[a].points, boundary.islands[b].points
    d, k = cKDTree(Q).query(P)
    i = int(np.argmin(d))
    j = int(k[i])
    where = 0.5 * (P[i] + Q[j])
    merged = np.vstack([_ring_from(P, i, where, clearance), _ring_from(Q, j, where, clearance)])
    if len(merged) < 6 or loop_crossings(merged):
        return "the islands that touch could not be merged"
    islands = [c for n, c in enumerate(boundary.islands) if n not in (a, b)]
    detail = {"distance": float(d[i]), "area": abs(signed_area(merged))}
    event = TopologyEvent(t, "islands merged", float(where[0]), float(where[1]), detail)
    joined = BoundaryCurve(merged, None)
    return boundary.with_sheets(boundary.sheets, islands=(*islands, joined)), event


def island_joins_hole(
    boundary: StripBoundary, island: int, hole: int, t: float, clearance: float
) -> tuple[StripBoundary, TopologyEvent] | str:
    """The domain after island ``island`` touched the edge of hole ``hole`` (it lies in
    the hole): the island joins the tissue there, the gap between them filled, and the
    hole's edge runs round the island (counterclockwise about it, the hole on its right as
    along the rest of the hole's edge). The points of both within ``clearance`` of the
    contact are dropped."""
    H, I = boundary.holes[hole], boundary.islands[island]
    P, Q = H.points, I.points
    d, k = cKDTree(Q).query(P)
    i = int(np.argmin(d))
    j = int(k[i])
    where = 0.5 * (P[i] + Q[j])
    ring = _ring_from(Q, j, where, clearance)
    far_p = np.linalg.norm(P - where, axis=1) >= clearance
    if H.closed:
        rolled = np.roll(P, -i, axis=0)
        around = rolled[np.roll(far_p, -i)]
        points = np.vstack([around, ring])
    else:
        head, tail = P[:i][far_p[:i]], P[i:][far_p[i:]]
        if not (len(head) and len(tail)):
            return "an island touched a hole cut by a mirror next to its end (not handled)"
        points = np.vstack([head, ring, tail])
    if len(ring) < 3 or len(points) < 6:
        return "the island and the hole are too small to join"
    joined = BoundaryCurve(points, H.mirrors)
    if loop_crossings(joined.polygon()):
        return "joining the island to the hole made the hole's edge cross itself"
    holes = boundary.holes[:hole] + (joined,) + boundary.holes[hole + 1 :]
    islands = boundary.islands[:island] + boundary.islands[island + 1 :]
    detail = {"distance": float(d[i]), "area": abs(signed_area(I.points))}
    event = TopologyEvent(
        t, "island joined a hole's wall", float(where[0]), float(where[1]), detail
    )
    return boundary.with_sheets(boundary.sheets, holes=holes, islands=islands), event


def _interior_point(loop: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """A point inside the polygon ``loop`` (closed implicitly), or ``None`` if degenerate."""
    from matplotlib.path import Path

    path = Path(loop)
    c = loop.mean(axis=0)
    if path.contains_point(c):
        return c
    # a point just inside the polygon next to the middle of its longest chord
    lo, hi = loop.min(axis=0), loop.max(axis=0)
    for fy in np.linspace(0.1, 0.9, 17):
        y = lo[1] + fy * (hi[1] - lo[1])
        xs = np.linspace(lo[0], hi[0], 201)
        inside = [x for x in xs if path.contains_point((x, y))]
        if inside:
            return np.array([float(np.median(inside)), y])
    return None


def strip_boundary_problem(boundary: StripBoundary, h_edge: float) -> str | None:
    """Why the solver cannot go on with these edges (holes included), or ``None``."""
    from monolayer.freeboundary.remeshing import edge_problem

    for name, sheet in zip(boundary.sheet_names, boundary.sheets, strict=True):
        problem = edge_problem(sheet)
        if problem is not None:
            return problem if name == "edge" else problem.prefixed(f"{name}: ")
    sheets = np.vstack([e.points for e in boundary.sheets])
    names = boundary.sheet_names
    for n, (a, b) in enumerate(zip(boundary.sheets[:-1], boundary.sheets[1:], strict=True)):
        d, _ = cKDTree(a.points).query(b.points)
        if np.min(d) < 0.5 * h_edge:
            return f"{names[n]} touches {names[n + 1]} (the pieces of the sheet were not rejoined)"
    for name, h in list(boundary.items())[len(boundary.sheets) :]:
        if loop_crossings(h.polygon()):  # (a cut hole closed along its mirror lines)
            return EdgeProblem(f"{name} intersects itself", "self")
        if (
            not h.in_wedge()
            or np.any(h.points[:, 0] < -1e-9)
            or np.any(h.points[:, 0] > boundary.width + 1e-9)
        ):
            return EdgeProblem(f"{name} crossed a mirror line", "mirror")
        inner = h.points if h.closed else h.points[1:-1]
        if np.min(inner[:, 1]) <= 0:
            return f"{name} reached the midline y = 0"
        d, _ = cKDTree(sheets).query(h.points)
        if np.min(d) < 0.5 * h_edge:
            return EdgeProblem(
                f"{name} touches the outer edge (a hole opening to the outside is not handled)",
                "outer",
            )
    others = [sheets, *(h.points for h in boundary.holes)]
    for k, island in enumerate(boundary.islands, start=1):
        if island.self_intersects():
            return EdgeProblem(f"island{k} intersects itself", "self")
        if np.any(island.points[:, 0] < 0) or np.any(island.points[:, 0] > boundary.width):
            return f"island{k} reached a mirror line (not handled)"
        if np.min(island.points[:, 1]) <= 0:
            return f"island{k} reached the midline y = 0"
        for other in [*others, *(i.points for i in boundary.islands[k:])]:
            d, _ = cKDTree(other).query(island.points)
            if np.min(d) < 0.5 * h_edge:
                return f"island{k} touches another edge (merging an island back is not handled)"
    for a in range(len(boundary.holes)):
        for b in range(a + 1, len(boundary.holes)):
            d, _ = cKDTree(boundary.holes[a].points).query(boundary.holes[b].points)
            if np.min(d) < 0.5 * h_edge:
                return f"hole{a + 1} touches hole{b + 1} (they were not merged)"
    return None


def _refused(boundary: StripBoundary, h_edge: float) -> str | None:
    """Why the solver would refuse the domain: :func:`strip_boundary_problem` of its edges
    as they are and as the remeshing resamples them (closer walls can come closer)."""
    from monolayer.freeboundary.remeshing import MAX_TURN, REFINE, SPACINGS

    problem = strip_boundary_problem(boundary, h_edge)
    if problem is not None:
        return problem
    try:
        fine = boundary.resampled(spacing=SPACINGS[0] * h_edge, max_turn=MAX_TURN, refine=REFINE)
    except ValueError as exc:
        return EdgeProblem(str(exc))
    return strip_boundary_problem(fine, h_edge)


def hole_area_floor(h_edge: float) -> float:
    """A hole smaller than this closes (removed): four edge elements square."""
    return (2.0 * h_edge) ** 2


#: A closed hole or an island opens to the outside (rejoins the tissue) within this many
#: h_edge of the edge: below the h_edge of tissue a new hole keeps from the edge it was cut
#: from, so a hole just enclosed does not open again at the next step (on the Fig. 0 run a
#: sulcus at x = 4.7 enclosed, split and reopened holes every 0.2-0.4 time units at 1.0).
OPEN_DISTANCE = 0.75

#: Changes that follow from a change in the same step, at most (a domain the solver refuses).
CASCADE = 6

#: Contact distance, in ``h_edge``, of the contacts looked for when the mesh of the current
#: edge cannot be rebuilt (:meth:`MergeOnContact.resolve_unmeshable`): parts of the edge
#: that the contact distance of a compressed edge (local spacings) still keeps apart, but
#: that the edge resampled at ``h_edge/2`` for the new mesh brings across each other or a
#: mirror (the Fig. 0 run at t = 212.05: a finger tip 0.03 from x = 0, spacings 0.002-0.003
#: at the tip).
UNMESHABLE_DISTANCE = 2.0


def _unmeshable(problem: str) -> bool:
    """Whether a refusal or meshing failure is an edge that crossed a mirror or itself (what
    a contact within :data:`UNMESHABLE_DISTANCE` resolves): by its kind, not its wording."""
    return problem_kind(problem) in ("mirror", "self")


#: Contacts of the outer edge that a merge resolves.
MERGEABLE = (
    "sulcus closing",
    "fingers touching",
    "neck pinching",
    "mirror x=0",
    "mirror x=pi/k",
    "mirror y=0",
)


@dataclass
class MergeOnContact:
    """Stop condition of a strip run that changes the topology instead of stopping.

    After every accepted step, the first of these that applies is made (one change per
    step, and up to :data:`CASCADE` that follow from it when the domain it leaves is one
    the solver refuses) and the run goes on in the new domain:

    1. a hole, island or piece of the sheet smaller than ``hole_area_min`` (default
       :func:`hole_area_floor`) closes or vanishes;
    2. a closed hole whose walls meet pinches or splits (:func:`split_closed`); a hole that
       reaches a mirror line is cut by it (:func:`hole_at_mirror`); an island that reaches
       the midline becomes a piece of the sheet (:func:`island_at_midline`); two holes
       within ``h_edge`` of each other merge (:func:`merge_holes`); an island touching a
       hole's edge joins the tissue there (:func:`island_joins_hole`), two islands that touch
       merge (:func:`merge_islands`);
    3. a hole or island within ``OPEN_DISTANCE h_edge`` of the edge of a piece of the sheet
       opens to the outside or rejoins the tissue (:func:`open_hole`);
    4. two pieces of the sheet that touch across the gap between them rejoin
       (:func:`rejoin_pieces`);
    5. a contact of a piece's edge with itself or a mirror
       (:func:`~monolayer.freeboundary.contact.detect_contact` with the contact distance
       :math:`\\delta` = ``merge_distance`` local edge spacings) is resolved by
       :func:`merge_at_contact` (a sulcus reaching the midline splits the sheet; with
       ``rupture_height > 0`` the sheet splits where its half-thickness at the midline, the
       height of its edge, falls below ``rupture_height`` instead, a length of the model
       independent of the mesh: a dewetting sheet thins towards the midline without
       reaching it in finite time, and a split at the merge distance would come at a time
       set by the mesh).

    A contact that cannot be resolved stops the run with its diagnosis (the last good state
    kept).

    Attributes
    ----------
    events : list of TopologyEvent
        The changes made (also in ``sim.state.events``).
    """

    merge_distance: float = 1.0
    max_turn: float | None = 45.0
    hole_area_min: float | None = None
    arc_ratio: float = 3.0
    rupture_height: float = 0.0
    events: list[TopologyEvent] = field(default_factory=list)
    last: Any = None
    _contact_distance: float | None = field(default=None, repr=False)

    def resolve_unmeshable(self, sim: Any) -> bool | str:
        """The change of topology of a contact within :data:`UNMESHABLE_DISTANCE` ``h_edge``
        (an absolute distance instead of local spacings): called when the current edge
        cannot be remeshed because, resampled, it crosses itself or a mirror line. Returns
        as :meth:`__call__` does."""
        with self._unmeshable_contacts(float(sim.mesh_spec.h_edge)):
            return self(sim)

    @contextmanager
    def _unmeshable_contacts(self, h: float) -> Iterator[None]:
        """Edge contacts within :data:`UNMESHABLE_DISTANCE` ``h`` for the block."""
        before = self._contact_distance
        self._contact_distance = UNMESHABLE_DISTANCE * h
        try:
            yield
        finally:
            self._contact_distance = before

    def _floor(self, h: float) -> float:
        """The area below which a hole, island or piece closes or vanishes."""
        return hole_area_floor(h) if self.hole_area_min is None else self.hole_area_min

    def __call__(self, sim: Any) -> bool | str:
        h = float(sim.mesh_spec.h_edge)
        curve = sim.disc.edge_curve()
        boundary = curve if isinstance(curve, StripBoundary) else StripBoundary(curve)
        floor = self._floor(h)
        t = float(sim.t)
        change = self._first_change(boundary, t, h, floor)
        if isinstance(change, str):
            return change + "; last good state kept"
        if change is None:
            return False
        new, event = change
        events = [event]
        # a change can leave a domain the solver refuses (a hole enclosed behind a wall
        # thinner than the mesh resolves: the Fig. 0 run's finger reaching x = 0 at
        # t = 204.9): the changes that follow from it are made in the same step
        for _ in range(CASCADE):
            refused = _refused(new, h)
            if refused is None:
                break
            follow = None
            if problem_kind(refused) == "outer":  # (closer once resampled: open it now)
                follow = self._reaching_sheets(new, t, h, floor, distance=2.0)
            elif _unmeshable(refused):
                # (an edge closer to a mirror or to itself than its resampling resolves)
                follow = self._near_contact(new, t, h, floor)
            if follow is None or isinstance(follow, str):
                follow = self._first_change(new, t, h, floor)
            if follow is None or isinstance(follow, str):
                break
            new, event = follow
            events.append(event)
        return self._apply(sim, new, events)

    def _first_change(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """The first change of the checks, in their order (or why none can be made)."""
        for check in (
            self._small,
            self._hole_walls,
            self._holes_at_mirrors,
            self._islands_at_midline,
            self._holes_meeting,
            self._islands_in_holes,
            self._reaching_sheets,
            self._pieces_touching,
            self._sheet_contacts,
        ):
            change = check(boundary, t, h, floor)
            if change is not None:
                return change
        return None

    def _small(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """A hole, island or piece of the sheet below the area floor goes."""
        for kind, areas, curves, without in (
            ("hole closed", boundary.hole_areas(), boundary.holes, boundary.without),
            ("island vanished", boundary.island_areas(), boundary.islands, boundary.without_island),
            ("piece vanished", boundary.piece_areas(), boundary.sheets, boundary.without_piece),
        ):
            if areas.size and float(areas.min()) < floor:
                i = int(np.argmin(areas))
                if kind == "piece vanished" and len(boundary.sheets) == 1:
                    return f"the tissue is gone (area {float(areas[i]):.3g}) at t = {t:.6g}"
                c = curves[i].points.mean(axis=0)
                event = TopologyEvent(t, kind, float(c[0]), float(c[1]), {"area": float(areas[i])})
                return without(i), event
        return None

    def _hole_walls(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | None:
        """A hole whose walls meet pinches (one loop left) or splits in two (a hole cut by
        mirrors: the loop cut off is a closed hole, :func:`split_cut_hole`)."""
        for k, hole in enumerate(boundary.holes):
            if not hole.closed:
                out = close_off_cut_hole(boundary, k, t, h)
                if out is not None:
                    return out
                # (a bridge 1.5 h_edge wide: wider than the distance at which holes merge)
                out = split_cut_hole(boundary, k, t, self.merge_distance, floor, 1.5 * h)
                if out is not None:
                    return out
                continue
            found = closed_contact(hole.points, self.merge_distance)
            if found is None:
                continue
            i, j, d = found
            spacing = float(np.median(hole.segments()))
            loops = split_closed(hole.points, i, j, self.merge_distance * spacing, h)
            kept = [BoundaryCurve(p, None) for p in loops[:2] if len(p) >= 3]
            kept = [c for c in kept if abs(signed_area(c.points)) >= floor]
            holes = boundary.holes[:k] + tuple(kept) + boundary.holes[k + 1 :]
            where = loops[2]
            event = TopologyEvent(
                t,
                f"hole split in {len(kept)}" if len(kept) > 1 else "hole pinched",
                float(where[0]),
                float(where[1]),
                {"distance": d, "area": float(sum(abs(signed_area(c.points)) for c in kept))},
            )
            return boundary.with_sheets(boundary.sheets, holes=holes), event
        return None

    def _holes_at_mirrors(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """A hole whose edge reaches a mirror line away from its ends on that line is cut
        by the line (:func:`hole_at_mirror`)."""
        for k, hole in enumerate(boundary.holes):
            found = hole_mirror_contact(hole, boundary.width, self.merge_distance, self.arc_ratio)
            if found is None:
                continue
            line, i, _ = found
            reach = self.merge_distance * float(np.median(hole.segments()))
            out = hole_at_mirror(boundary, k, line, i, reach, t, floor, clearance=h)
            return f"hole{k + 1} at t = {t:.6g}: {out}" if isinstance(out, str) else out
        return None

    def _islands_at_midline(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """An island whose edge reaches the midline becomes a piece of the sheet
        (:func:`island_at_midline`)."""
        for k, island in enumerate(boundary.islands):
            found = hole_mirror_contact(island, boundary.width, self.merge_distance)
            if found is None or found[0] != "y = 0":
                continue
            reach = self.merge_distance * float(np.median(island.segments()))
            out = island_at_midline(boundary, k, found[1], reach, t, floor)
            return f"island{k + 1} at t = {t:.6g}: {out}" if isinstance(out, str) else out
        return None

    def _holes_meeting(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """Two holes within ``h`` of each other merge (not two holes cut by mirrors)."""
        holes = boundary.holes
        for a in range(len(holes)):
            tree = cKDTree(holes[a].points)
            for b in range(a + 1, len(holes)):
                if float(np.min(tree.query(holes[b].points)[0])) < h:
                    out = merge_holes(boundary, a, b, t, clearance=h)
                    return (
                        f"hole{a + 1} and hole{b + 1} at t = {t:.6g}: {out}"
                        if isinstance(out, str)
                        else out
                    )
        return None

    def _islands_in_holes(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """An island within ``OPEN_DISTANCE h`` of a hole's edge joins the tissue there
        (:func:`island_joins_hole`); two islands within it of each other merge
        (:func:`merge_islands`)."""
        for k, island in enumerate(boundary.islands):
            tree = cKDTree(island.points)
            for n in range(k + 1, len(boundary.islands)):
                if float(np.min(tree.query(boundary.islands[n].points)[0])) < OPEN_DISTANCE * h:
                    out = merge_islands(boundary, k, n, t, clearance=h)
                    name = f"island{k + 1} and island{n + 1}"
                    return f"{name} at t = {t:.6g}: {out}" if isinstance(out, str) else out
            for n, hole in enumerate(boundary.holes):
                if float(np.min(tree.query(hole.points)[0])) < OPEN_DISTANCE * h:
                    out = island_joins_hole(boundary, k, n, t, clearance=h)
                    name = f"island{k + 1} and hole{n + 1}"
                    return f"{name} at t = {t:.6g}: {out}" if isinstance(out, str) else out
        return None

    def _reaching_sheets(
        self,
        boundary: StripBoundary,
        t: float,
        h: float,
        floor: float,
        distance: float = OPEN_DISTANCE,
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """A hole or island within ``OPEN_DISTANCE h`` of a piece's edge opens or rejoins
        (:func:`open_hole`; :func:`open_cut_hole` for a hole cut by mirror lines)."""
        trees = [cKDTree(e.points) for e in boundary.sheets]

        def nearest(points: NDArray[np.float64]) -> tuple[int, float]:
            gaps = [float(np.min(tree.query(points)[0])) for tree in trees]
            return int(np.argmin(gaps)), min(gaps)

        for island, curves in ((False, boundary.holes), (True, boundary.islands)):
            for k, c in enumerate(curves):
                piece, gap = nearest(c.points)
                if gap < distance * h:
                    if island or c.closed:
                        out = open_hole(boundary, k, t, clearance=h, island=island, piece=piece)
                    else:
                        out = open_cut_hole(boundary, k, t, h, floor, piece=piece)
                        if isinstance(out, str) and "not handled" in out:
                            continue  # (the run goes on while the tissue between them lasts)
                    name = f"island{k + 1}" if island else f"hole{k + 1}"
                    return f"{name} at t = {t:.6g}: {out}" if isinstance(out, str) else out
        return None

    def _pieces_touching(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """Neighbouring pieces of the sheet whose edges meet across the gap between them
        (the arc through the gap longer than ``arc_ratio`` times the distance) rejoin there;
        where instead their ends on the midline come within the contact distance, the gap
        closes at the midline (:func:`close_gap_at_midline`)."""
        sheets = boundary.sheets
        for n in range(len(sheets) - 1):
            A, B = sheets[n].points, sheets[n + 1].points
            spacing = float(np.median(np.linalg.norm(np.diff(np.vstack([A, B]), axis=0), axis=1)))
            # (at least 0.6 h_edge: the pieces are rejoined before they come closer than the
            # 0.5 h_edge at which strip_boundary_problem refuses the domain)
            reach = max(self.merge_distance * spacing, 0.6 * h)
            d, j = cKDTree(B).query(A, distance_upper_bound=reach)
            s_a = sheets[n].arclength()
            s_b = sheets[n + 1].arclength()
            i = np.flatnonzero(np.isfinite(d))
            if len(i):
                jj = j[i]
                through_gap = (s_a[-1] - s_a[i]) + float(B[0, 0] - A[-1, 0]) + s_b[jj]
                ok = through_gap > np.maximum(self.arc_ratio * d[i], 4.0 * spacing)
                if np.any(ok):
                    m = int(np.argmin(np.where(ok, d[i], np.inf)))
                    return rejoin_pieces(
                        boundary, n, int(i[m]), int(jj[m]), t, reach, floor, clearance=h
                    )
            ends_on_midline = sheets[n].ends[1] == "bottom" and sheets[n + 1].ends[0] == "bottom"
            if ends_on_midline and float(B[0, 0] - A[-1, 0]) < reach:
                return close_gap_at_midline(boundary, n, t, clearance=h)
        return None

    def _near_contact(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """:meth:`_sheet_contacts` within :data:`UNMESHABLE_DISTANCE` ``h_edge``."""
        with self._unmeshable_contacts(h):
            return self._sheet_contacts(boundary, t, h, floor)

    def _sheet_contacts(
        self, boundary: StripBoundary, t: float, h: float, floor: float
    ) -> tuple[StripBoundary, TopologyEvent] | str | None:
        """A contact of a piece's edge with itself or with a mirror line."""
        from monolayer.freeboundary.contact import detect_contact

        for k, sheet in enumerate(boundary.sheets):
            if self.rupture_height > 0:
                thin = self._thinnest(sheet)
                if thin is not None:
                    out = split_at_midline(boundary, k, thin, t, floor, clearance=h)
                    return f"{thin.describe(t)}: {out}" if isinstance(out, str) else out
            res = detect_contact(
                sheet.points,
                boundary.width,
                contact_distance=self._contact_distance,
                rel_distance=self.merge_distance,
                max_turn=self.max_turn,
                ends=sheet.ends,
            )
            if k == 0:
                self.last = res
            if not res.contact or (res.kind == "mirror y=0" and self.rupture_height > 0):
                continue
            where = "" if k == 0 else f" ({boundary.sheet_names[k]})"
            if res.kind not in MERGEABLE:
                return res.describe(t) + where
            out = merge_at_contact(boundary, res, t, area_floor=floor, clearance=h, piece=k)
            return f"{res.describe(t)}{where}: {out}" if isinstance(out, str) else out
        return None

    def _thinnest(self, sheet: EdgeCurve) -> Any:
        """The lowest point of ``sheet`` below ``rupture_height`` (away from its ends on the
        midline by ``arc_ratio`` times its height) as a midline contact, or ``None``."""
        from monolayer.freeboundary.contact import ContactResult

        P, s = sheet.points, sheet.arclength()
        arc = np.full(len(P), np.inf)
        if sheet.ends[0] == "bottom":
            arc = np.minimum(arc, s)
        if sheet.ends[1] == "bottom":
            arc = np.minimum(arc, s[-1] - s)
        low = (P[:, 1] < self.rupture_height) & (arc > self.arc_ratio * P[:, 1])
        low[[0, -1]] = False
        if not np.any(low):
            return None
        i = int(np.flatnonzero(low)[np.argmin(P[low, 1])])
        return ContactResult(
            "mirror y=0",
            float(P[i, 1]),
            float(P[i, 0]),
            float(P[i, 1]),
            float(s[i]),
            threshold=2.0 * self.rupture_height,
        )

    def _apply(self, sim: Any, new: StripBoundary, events: list[TopologyEvent]) -> bool | str:
        h, t = float(sim.mesh_spec.h_edge), float(sim.t)
        floor = self._floor(h)
        for _ in range(CASCADE):
            *first, last = events
            earlier = [e.to_dict() for e in first]
            failed = sim.change_topology(new, last.to_dict(), earlier=earlier)
            if failed is None:
                self.events.extend(events)
                return False
            if not _unmeshable(failed):
                break
            # the new mesh's curved edge (the spline through the resampled points) crossed
            # a mirror or itself where the polygon did not: a part of the edge closer to it
            # than the mesh resolves (the Fig. 0 run at t = 212.05: a finger tip 0.03 from
            # x = 0) meets it in the same step
            follow = self._near_contact(new, t, h, floor)
            if follow is None or isinstance(follow, str):
                break
            new, event = follow
            events = [*events, event]
        return failed + "; last good state kept"
