"""Self-contact of the monolayer edge: closing sulci, touching fingers, mirror contact.

The free-boundary solver moves one open edge curve from the mirror :math:`x = 0` to the
mirror :math:`x = \\pi/k` and cannot change topology (no pinch-off, no merging). Long runs
through the secondary fingering of the paper (Sec. 4.3, Fig. 4e,f: tip splitting, Eden-like
structures, sulci) eventually bring two distant parts of the edge together; the mesh between
them then has one or two elements across and the run degrades into collapsing steps or a
failed remesh. :func:`detect_contact` finds the approach *before* that, and
:class:`ContactStop` stops a :class:`~monolayer.freeboundary.Simulation` with a diagnosis
such as ``edge self-contact at t = 12.3, (x, y) = (4.1, 2.7): sulcus closing``.

Criterion
---------
Two points of the edge, at arc positions :math:`s_1 < s_2` and distance :math:`d`, are in
*contact* when

.. math::

    d < d_c \\quad\\text{and}\\quad s_2 - s_1 > \\max(r\\,d,\\; m\\,\\Delta s),

with :math:`d_c` the contact distance (``contact_distance``, or ``rel_distance`` times the
local spacing :math:`\\Delta s` of the edge points), :math:`m` spacings (``min_separation``)
and the ratio :math:`r` (``arc_ratio``, default 3). On a smooth curve of curvature radius
:math:`R` the ratio arc/chord stays below :math:`\\pi/2` up to half a turn, so a round finger
tip (arc :math:`\\pi R` across a chord :math:`2R`) is never a contact, however thin the
finger, while the two walls of a narrow sulcus (arc about twice its depth across its width)
are. The mirrors are treated through the mirror images of the curve: a point at distance
:math:`d` from :math:`x = 0` (arc :math:`s` from the end on that mirror) is in contact when
:math:`d < d_c` and :math:`s > r\\,d`; every point closer than :math:`d_c` to :math:`y = 0`
is (the edge has no end there). Distances are exact segment-to-segment distances between
the polyline segments (candidates from a k-d tree, then vectorised).

Kinds of contact (the gap classified from the closest pair of points)
--------------------------------------------------------------------
``"self-intersection"``
    Two non-adjacent segments cross (the curve is already invalid).
``"mirror crossing"``
    A point lies beyond a side mirror (:math:`x < 0` or :math:`x > \\pi/k`) or below
    :math:`y = 0`.
``"sulcus closing"``
    The gap between the two points is outside the tissue and stays narrow below them: the
    walls of a sulcus (a deep, narrow inlet between fingers) meet.
``"fingers touching"``
    The gap is outside the tissue but opens up below the contact: two fingers bend towards
    each other and would enclose a pocket of empty space.
``"neck pinching"``
    The gap is inside the tissue: a finger's neck thins and would pinch off a droplet.
``"mirror x=0"``, ``"mirror x=pi/k"``, ``"mirror y=0"``
    The edge reaches a mirror line (an overhang curling back onto the side mirror, or a
    retracting tissue reaching its midline).
``"kink"``
    No contact, but the polyline turns by more than ``max_turn`` degrees at one point: a
    corner or node-scale spike the mesh does not resolve. Smooth edges of the paper runs
    turn by < 10 degrees per point; the node spikes that ended the Fig. 4e runs grew from
    ~3 to 35 degrees over two time units, then folded the edge (``docs/paper_runs.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

__all__ = [
    "ContactResult",
    "ContactStop",
    "detect_contact",
    "segment_intersections",
    "attach_contact_stop",
]

KINDS = (
    "none",
    "self-intersection",
    "mirror crossing",
    "sulcus closing",
    "fingers touching",
    "neck pinching",
    "mirror x=0",
    "mirror x=pi/k",
    "mirror y=0",
    "kink",
)


@dataclass(frozen=True)
class ContactResult:
    """The closest approach of non-neighbouring parts of an edge curve.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`; ``"none"`` when nothing is in contact.
    distance : float
        Distance of the closest non-neighbouring pair of edge points (or to the mirror), in
        the length unit of the points; ``inf`` when no pair lies within the search radius
        (a few contact distances). 0 for a self-intersection.
    x, y : float
        Location of the contact (midpoint of the closest pair; NaN when none).
    s1, s2 : float
        Arc positions of the two points from the end on ``x = 0`` (for a mirror contact
        ``s2`` is the arc position of the mirror image, NaN for ``y = 0``).
    threshold : float
        Contact distance :math:`d_c` used at that pair.
    n_intersections : int
        Number of crossing pairs of non-adjacent segments.
    max_turn : float
        Largest turning angle of the polyline between consecutive segments (degrees).
    """

    kind: str
    distance: float
    x: float = math.nan
    y: float = math.nan
    s1: float = math.nan
    s2: float = math.nan
    threshold: float = math.nan
    n_intersections: int = 0
    max_turn: float = math.nan

    @property
    def contact(self) -> bool:
        """Whether the edge is in contact (or already invalid)."""
        return self.kind != "none"

    def describe(self, t: float | None = None) -> str:
        """One-line diagnosis, e.g. ``edge self-contact at t = 3, (x, y) = (1, 2): ...``."""
        when = "" if t is None else f" at t = {t:.6g}"
        if not self.contact:
            return f"no edge self-contact{when} (closest approach {self.distance:.3g})"
        where = f"(x, y) = ({self.x:.4g}, {self.y:.4g})"
        detail = f"distance {self.distance:.3g} < {self.threshold:.3g}"
        if math.isfinite(self.s2):
            detail += f", arc positions {self.s1:.4g} and {self.s2:.4g}"
        elif math.isfinite(self.s1):
            detail += f", arc position {self.s1:.4g}"
        if self.kind == "self-intersection":
            detail = f"{self.n_intersections} crossing segment pair(s)"
        elif self.kind == "mirror crossing":
            detail = f"edge point beyond a mirror line, arc position {self.s1:.4g}"
        elif self.kind == "kink":
            detail = (
                f"the edge turns by {self.max_turn:.3g} degrees at one point, arc position "
                f"{self.s1:.4g}: unresolved corner or node-scale spike"
            )
        head = "unresolved edge" if self.kind == "kink" else "edge self-contact"
        return f"{head}{when}, {where}: {self.kind} ({detail})"

    def __repr__(self) -> str:
        return (
            f"ContactResult(kind={self.kind!r}, distance={self.distance:.4g}, "
            f"x={self.x:.4g}, y={self.y:.4g}, s1={self.s1:.4g}, s2={self.s2:.4g})"
        )


# --- geometry -------------------------------------------------------------------------------
def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _point_segment(
    p: NDArray[np.float64], a: NDArray[np.float64], b: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Distance of points ``p`` to segments ``ab`` and the parameter of the foot in [0, 1]."""
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    lam = np.einsum("ij,ij->i", p - a, ab) / np.where(den > 0, den, 1.0)
    lam = np.clip(lam, 0.0, 1.0)
    foot = a + lam[:, None] * ab
    return np.linalg.norm(p - foot, axis=1), lam


def _candidate_pairs(points: NDArray[np.float64], radius: float) -> NDArray[np.int64]:
    """Pairs ``i < j - 1`` of segments whose midpoints are closer than ``radius``."""
    mid = 0.5 * (points[:-1] + points[1:])
    pairs = cKDTree(mid).query_pairs(radius, output_type="ndarray")
    if pairs.size == 0:
        return np.zeros((0, 2), dtype=np.int64)
    pairs = np.sort(pairs, axis=1)
    return pairs[pairs[:, 1] - pairs[:, 0] > 1]


def segment_intersections(points: ArrayLike) -> NDArray[np.int64]:
    """Pairs ``(i, j)`` of non-adjacent polyline segments that cross (vectorised).

    Segment ``i`` joins points ``i`` and ``i + 1``. Touching end to end (adjacent segments)
    does not count; a proper crossing or a collinear overlap does.

    Parameters
    ----------
    points : (N, 2) array
        Ordered polyline.

    Returns
    -------
    (M, 2) int array
        Crossing segment pairs, ``i < j``.
    """
    p = np.asarray(points, dtype=float)
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    pairs = _candidate_pairs(p, float(seg.max()) * 1.0001 + 1e-300)
    if len(pairs) == 0:
        return pairs
    i, j = pairs[:, 0], pairs[:, 1]
    a, b, c, d = p[i], p[i + 1], p[j], p[j + 1]
    d1 = _cross(b - a, c - a)
    d2 = _cross(b - a, d - a)
    d3 = _cross(d - c, a - c)
    d4 = _cross(d - c, b - c)
    proper = (d1 * d2 < 0) & (d3 * d4 < 0)
    # collinear overlaps (both cross products of one segment vanish)
    scale = np.maximum(seg[i], seg[j]) ** 2 * 1e-12
    col = (np.abs(d1) <= scale) & (np.abs(d2) <= scale)
    if np.any(col):
        dist_c, _ = _point_segment(c, a, b)
        dist_d, _ = _point_segment(d, a, b)
        col &= (dist_c <= 1e-9 * seg[i]) | (dist_d <= 1e-9 * seg[i])
    return pairs[proper | col]


def _inside_tissue(points: NDArray[np.float64], q: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether points ``q`` lie inside the tissue (edge closed along the mirrors and y = 0)."""
    poly = np.vstack([points, [[points[-1, 0], 0.0], [points[0, 0], 0.0]]])
    a, b = poly, np.roll(poly, -1, axis=0)
    inside = np.zeros(len(q), dtype=bool)
    for qi in range(len(q)):
        x, y = q[qi]
        straddle = (a[:, 1] > y) != (b[:, 1] > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = a[:, 0] + (y - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
        inside[qi] = bool(np.count_nonzero(straddle & (xc > x)) % 2)
    return inside


def _classify_gap(
    points: NDArray[np.float64],
    i: int,
    j: int,
    p1: NDArray[np.float64],
    p2: NDArray[np.float64],
    d: float,
    width_factor: float,
) -> str:
    mid = 0.5 * (p1 + p2)
    if d > 0:
        # probe a little on the gap side to avoid sitting on the edge itself
        inside = bool(_inside_tissue(points, mid[None, :])[0])
    else:
        inside = False
    if inside:
        return "neck pinching"
    # the empty gap: narrow all along below the contact (sulcus) or opening up (fingers)
    between = points[i + 1 : j + 1]
    below = between[between[:, 1] < mid[1]]
    if len(below) == 0:
        return "sulcus closing"
    gap_width = float(np.ptp(np.concatenate([below[:, 0], [p1[0], p2[0]]])))
    return "fingers touching" if gap_width > width_factor * max(d, 1e-300) else "sulcus closing"


def detect_contact(
    points: ArrayLike,
    width: float | None = None,
    *,
    contact_distance: float | None = None,
    rel_distance: float = 2.0,
    h: float | None = None,
    arc_ratio: float = 3.0,
    min_separation: float = 4.0,
    gap_width_factor: float = 4.0,
    max_turn: float | None = 45.0,
    ends: tuple[str, str] = ("left", "right"),
) -> ContactResult:
    """Closest approach of non-neighbouring parts of an edge and whether it is a contact.

    Parameters
    ----------
    points : (N, 2) array
        Ordered edge points from the mirror :math:`x = 0` to the mirror :math:`x = W`.
    width : float, optional
        :math:`W = \\pi/k` (default: the last point's ``x``).
    contact_distance : float, optional
        Absolute contact distance :math:`d_c`. Default: ``rel_distance`` times the local
        spacing (``h`` if given, e.g. the mesh's ``h_edge``; else the larger of the two
        segment lengths at the pair, taken at least as the median segment length).
    rel_distance : float
        :math:`d_c` in local spacings when ``contact_distance`` is not given.
    h : float, optional
        Local element size on the edge.
    arc_ratio, min_separation : float
        Non-neighbouring: arc separation above ``arc_ratio * d`` and above
        ``min_separation`` local spacings.
    gap_width_factor : float
        An outside gap wider than this times ``d`` below the contact is ``"fingers
        touching"``, else ``"sulcus closing"``.
    max_turn : float or None
        Report ``"kink"`` when there is no contact but the polyline turns by more than this
        (degrees) between two consecutive segments; ``None`` disables it.
    ends : (str, str)
        The mirror lines the first and last point lie on (:class:`EdgeCurve.ends
        <monolayer.freeboundary.edge.EdgeCurve>`): ``"left"`` or ``"bottom"``, ``"right"``
        or ``"bottom"`` (a piece of a sheet split at its midline). Near a mirror line an
        end lies on, the arc from that end counts as for the side mirrors; a mirror line
        with no end on it is reached by any point closer than :math:`d_c`.

    Returns
    -------
    ContactResult
    """
    p = np.asarray(points, dtype=float)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3:
        raise ValueError("points must be an (N, 2) array with N >= 3")
    if not np.all(np.isfinite(p)):
        raise ValueError("edge points are not finite")
    W = float(p[-1, 0]) if width is None else float(width)
    ends = (str(ends[0]), str(ends[1]))
    seg = np.linalg.norm(np.diff(p, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    dirs = np.diff(p, axis=0)
    ang = np.arctan2(dirs[:, 1], dirs[:, 0])
    turn = np.degrees(np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi))
    i_turn = int(np.argmax(turn)) if len(turn) else 0
    turn_max = float(turn[i_turn]) if len(turn) else 0.0
    spacing_floor = float(np.median(seg)) if h is None else float(h)

    def threshold(local: NDArray[np.float64]) -> NDArray[np.float64]:
        if contact_distance is not None:
            return np.full_like(local, float(contact_distance))
        return rel_distance * np.maximum(local, spacing_floor)

    # 1. invalid curves: crossing of the mirrors, self-intersection
    tol = 1e-9 * max(W, 1.0)
    out = (p[1:-1, 0] < -tol) | (p[1:-1, 0] > W + tol) | (p[1:-1, 1] <= 0.0)
    if np.any(out):
        q = int(np.flatnonzero(out)[0]) + 1
        return ContactResult(
            "mirror crossing", 0.0, float(p[q, 0]), float(p[q, 1]), float(s[q]), math.nan, 0.0
        )
    crossings = segment_intersections(p)
    if len(crossings):
        i, j = (int(v) for v in crossings[0])
        a, b, c, d = p[i], p[i + 1], p[j], p[j + 1]
        den = _cross(b - a, d - c)
        lam = float(_cross(c - a, d - c) / den) if den != 0 else 0.0
        x = a + lam * (b - a)
        return ContactResult(
            "self-intersection",
            0.0,
            float(x[0]),
            float(x[1]),
            float(s[i] + lam * seg[i]),
            math.nan,
            0.0,
            len(crossings),
        )

    # 2. approaching contact between segments (exact segment-segment distances)
    best: dict[str, Any] = {"score": math.inf, "distance": math.inf}
    d_search = (
        float(contact_distance)
        if contact_distance is not None
        else rel_distance * max(float(seg.max()), spacing_floor)
    )
    pairs = _candidate_pairs(p, 4.0 * d_search + float(seg.max()))
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        a, b, c, e = p[i], p[i + 1], p[j], p[j + 1]
        cands = [
            (_point_segment(a, c, e), "ij0"),
            (_point_segment(b, c, e), "ij1"),
            (_point_segment(c, a, b), "ji0"),
            (_point_segment(e, a, b), "ji1"),
        ]
        dist = np.stack([c_[0][0] for c_ in cands])
        lams = np.stack([c_[0][1] for c_ in cands])
        which = np.argmin(dist, axis=0)
        rows = np.arange(len(pairs))
        dmin = dist[which, rows]
        lam = lams[which, rows]
        # arc positions of the closest points on segment i (s_a) and segment j (s_b)
        s_a = np.where(which == 0, s[i], np.where(which == 1, s[i + 1], s[i] + lam * seg[i]))
        s_b = np.where(which >= 2, np.where(which == 2, s[j], s[j + 1]), s[j] + lam * seg[j])
        local = np.maximum(seg[i], seg[j])
        sep = s_b - s_a
        ok = (sep > arc_ratio * dmin) & (sep > min_separation * np.maximum(local, spacing_floor))
        if np.any(ok):
            thr = threshold(local)
            score = np.where(ok, dmin / thr, np.inf)
            m = int(np.argmin(score))
            pa = np.interp(s_a[m], s, p[:, 0]), np.interp(s_a[m], s, p[:, 1])
            pb = np.interp(s_b[m], s, p[:, 0]), np.interp(s_b[m], s, p[:, 1])
            best = {
                "score": float(score[m]),
                "distance": float(dmin[m]),
                "i": int(i[m]),
                "j": int(j[m]),
                "p1": np.array(pa),
                "p2": np.array(pb),
                "s1": float(s_a[m]),
                "s2": float(s_b[m]),
                "thr": float(thr[m]),
                "kind": "pair",
            }

    # 3. the mirror lines (through the mirror images: distance to the image is 2 d)
    local_pt = np.concatenate([[seg[0]], np.maximum(seg[:-1], seg[1:]), [seg[-1]]])
    thr_pt = threshold(local_pt)
    sep_floor = min_separation * np.maximum(local_pt, spacing_floor)
    no_end = np.full_like(s, np.inf)
    from_bottom = np.minimum(
        s if ends[0] == "bottom" else no_end, s[-1] - s if ends[1] == "bottom" else no_end
    )
    for kind, dist_m, arc_m in (
        ("mirror x=0", p[:, 0], s if ends[0] == "left" else no_end),
        ("mirror x=pi/k", W - p[:, 0], s[-1] - s if ends[1] == "right" else no_end),
        ("mirror y=0", p[:, 1], from_bottom),
    ):
        ok = (arc_m > arc_ratio * dist_m) & (arc_m > sep_floor)
        if not np.any(ok):
            continue
        score = np.where(ok, dist_m / thr_pt, np.inf)
        m = int(np.argmin(score))
        if score[m] < best["score"]:
            s2 = (
                math.nan
                if kind == "mirror y=0"
                else float(2 * s[-1] - s[m] if kind == "mirror x=pi/k" else -s[m])
            )
            best = {
                "score": float(score[m]),
                "distance": float(dist_m[m]),
                "p1": p[m],
                "s1": float(s[m]),
                "s2": s2,
                "thr": float(thr_pt[m]),
                "kind": kind,
            }

    if best["score"] >= 1.0:
        if max_turn is not None and turn_max > max_turn:
            q = i_turn + 1
            return ContactResult(
                "kink",
                best["distance"],
                float(p[q, 0]),
                float(p[q, 1]),
                float(s[q]),
                math.nan,
                math.nan,
                0,
                turn_max,
            )
        return ContactResult("none", best["distance"], max_turn=turn_max)
    if best["kind"] == "pair":
        kind = _classify_gap(
            p, best["i"], best["j"], best["p1"], best["p2"], best["distance"], gap_width_factor
        )
        loc = 0.5 * (best["p1"] + best["p2"])
    else:
        kind = best["kind"]
        loc = best["p1"]
    return ContactResult(
        kind,
        best["distance"],
        float(loc[0]),
        float(loc[1]),
        best["s1"],
        best["s2"],
        best["thr"],
        0,
        turn_max,
    )


# --- stop criterion for Simulation -----------------------------------------------------------
@dataclass
class ContactStop:
    """Stop criterion: ``sim.add_stop_condition("contact", ContactStop())``.

    Called after every accepted step (the solver's stop-condition protocol: a truthy return
    stops the run, a string is the message), it runs :func:`detect_contact` on the current
    edge points with ``h = sim.mesh_spec.h_edge`` and returns a diagnosis such as ``edge
    self-contact at t = 12.3, (x, y) = (4.1, 2.7): sulcus closing (...)``.

    Parameters
    ----------
    contact_distance : float, optional
        Absolute contact distance; default ``rel_distance * h_edge``.
    rel_distance : float
        Contact distance in edge element sizes.
    every : int
        Check every ``every`` accepted steps (1: every step).
    continue_on_contact : bool
        Record contacts in ``events`` (and ``last``) but never stop: for a user who wants
        to see how far the run goes.
    options : dict
        Further keyword arguments of :func:`detect_contact`.

    Attributes
    ----------
    events : list of (t, ContactResult)
        Contacts seen (with ``continue_on_contact``, each new kind once, then every change
        of kind).
    last : ContactResult or None
        Result of the last check.
    """

    contact_distance: float | None = None
    rel_distance: float = 2.0
    every: int = 1
    continue_on_contact: bool = False
    options: dict[str, Any] = field(default_factory=dict)
    events: list[tuple[float, ContactResult]] = field(default_factory=list)
    last: ContactResult | None = None

    def check(self, sim: Any) -> ContactResult:
        """Run the detection on the simulation's current edge."""
        pts = (
            sim.disc.edge_points() if getattr(sim, "disc", None) is not None else (sim.edge.points)
        )
        h = float(sim.mesh_spec.h_edge) if hasattr(sim, "mesh_spec") else None
        return detect_contact(
            pts,
            float(sim.width),
            contact_distance=self.contact_distance,
            rel_distance=self.rel_distance,
            h=h,
            **self.options,
        )

    def __call__(self, sim: Any) -> bool | str:
        if self.every > 1 and sim.n_steps % self.every:
            return False
        res = self.check(sim)
        self.last = res
        if not res.contact:
            return False
        msg = res.describe(float(sim.t))
        if not self.events or self.events[-1][1].kind != res.kind:
            self.events.append((float(sim.t), res))
        if self.continue_on_contact:
            return False
        return msg


def attach_contact_stop(sim: Any, **kwargs: Any) -> ContactStop:
    """Create a :class:`ContactStop` (``kwargs``) and add it to ``sim`` as ``"contact"``."""
    stop = ContactStop(**kwargs)
    sim.add_stop_condition("contact", stop)
    return stop
