"""When the ALE mesh of a run is rebuilt, and how (from the current edge curve).

The mesh follows the edge by a harmonic extension of its displacement; elements distort as
the edge deforms. :func:`remesh_reason` says when a new mesh is needed (quality, edge spacing,
a sharpening corner), :func:`rebuild` makes it: a smooth curve through the current edge
points resampled with curvature grading (points at most ``MAX_TURN`` radians apart in turning,
spacing ``h_edge/2`` down to ``h_edge/8``), meshed anew, retried with other spacings when the
mesher fails, and checked so that a remesh never creates a crossing edge.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.edge import EdgeCurve

__all__ = [
    "EdgeProblem",
    "InvalidEdgeError",
    "PROBLEM_KINDS",
    "edge_problem",
    "largest_turn",
    "problem_kind",
    "remesh_reason",
    "rebuild",
    "smoothed",
]

#: Kinds of :class:`EdgeProblem`: an edge across a mirror line, an edge across itself (what
#: a contact of the edge with the mirror or with itself resolves), a hole at the outer edge
#: (it opens to the outside), anything else (the run stops with the diagnosis).
PROBLEM_KINDS = ("mirror", "self", "outer", "other")


class EdgeProblem(str):
    """Why the solver cannot go on with an edge: the text of the diagnosis (what a user
    reads), with its ``kind`` (:data:`PROBLEM_KINDS`, what the code resolving it reads).

    A ``str``, so it is shown, joined and stored as the diagnosis always was; the code acts
    on the kind and never on the wording.
    """

    kind: str

    def __new__(cls, text: str, kind: str = "other") -> EdgeProblem:
        if kind not in PROBLEM_KINDS:
            raise ValueError(f"kind must be one of {PROBLEM_KINDS}, got {kind!r}")
        problem = super().__new__(cls, text)
        problem.kind = kind
        return problem

    def prefixed(self, prefix: str) -> EdgeProblem:
        """The same problem, its text after ``prefix`` (e.g. the name of the edge)."""
        return EdgeProblem(prefix + str(self), self.kind)


class InvalidEdgeError(RuntimeError):
    """A rebuilt mesh, or the resampled edge it is built from, has an :class:`EdgeProblem`
    (``kind`` is the problem's)."""

    def __init__(self, context: str, problem: str) -> None:
        super().__init__(f"{context}: {problem}")
        self.kind = problem_kind(problem)


def problem_kind(problem: object) -> str:
    """The kind of a diagnosis (an :class:`EdgeProblem`, an :class:`InvalidEdgeError`, or a
    message that :meth:`~monolayer.freeboundary.meshed_run.MeshedRun.change_topology`
    returned); ``"other"`` for anything without one."""
    kind = getattr(problem, "kind", "other")
    return kind if kind in PROBLEM_KINDS else "other"


#: Remeshing grades the edge points by curvature: at most this turning (radians) between
#: neighbouring points, down to 1/REFINE of the spacing (EdgeCurve.resampled).
MAX_TURN = 0.1
REFINE = 4.0

#: Remesh when the edge turns by more than this (radians) at one point whose segments are
#: still longer than the finest graded spacing (a sharpening trough).
TURN_TRIGGER = 0.35

#: Edge-point spacings (in h_edge) tried in turn when the mesher fails.
SPACINGS = (0.5, 0.45, 0.55, 0.4)

#: Passes of the (1/4, 1/2, 1/4) filter tried last, when netgen fails at every spacing: a
#: node-scale zigzag of the edge (a kink of 10-25 degrees alternating from point to point)
#: makes OCC's interpolating spline overshoot into a face netgen cannot mesh. Measured on
#: the Fig. 0 run at t = 60: one pass moves the points by at most 0.045 h_edge, lowers the
#: largest turn from 14 to 11 degrees and the mesh is made.
SMOOTHING = (1, 2)

D = TypeVar("D")
C = TypeVar("C")


def turning_angles(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unsigned turning angle (radians) at every inner point of a polyline."""
    seg = np.diff(points, axis=0)
    a, b = seg[:-1], seg[1:]
    return np.abs(np.arctan2(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0], (a * b).sum(axis=1)))


def largest_turn(points: NDArray[np.float64]) -> tuple[float, float]:
    """Largest turning angle between consecutive segments and the shorter segment there."""
    length = np.linalg.norm(np.diff(points, axis=0), axis=1)
    turn = turning_angles(points)
    if not len(turn):
        return 0.0, 0.0
    i = int(np.argmax(turn))
    return float(turn[i]), float(min(length[i], length[i + 1]))


def edge_problem(curve: EdgeCurve) -> EdgeProblem | None:
    """Diagnosis of an edge the solver cannot continue with, or ``None``."""
    tol = 1e-9 * curve.width
    x = curve.x
    if np.any(x < -tol) or np.any(x > curve.width + tol):
        text = "the edge crossed a mirror line (a sulcus closing at the mirror)"
        return EdgeProblem(text, "mirror")
    if not curve.is_graph() and curve.self_intersects():
        return EdgeProblem("the edge intersects itself (fingers or a sulcus touching)", "self")
    return None


def remesh_reason(
    quality: float,
    fresh_quality: float,
    spacing: tuple[float, float],
    points: NDArray[np.float64] | Sequence[NDArray[np.float64]],
    h_edge: float,
    remesh_quality: float,
) -> str | None:
    """Why the current mesh should be rebuilt, or ``None``.

    Parameters
    ----------
    quality, fresh_quality : float
        Smallest element quality now and right after the last (re)mesh.
    spacing : (float, float)
        Smallest and largest edge segment.
    points : (N, 2) array or sequence of them
        Edge points (of every free edge; a closed one with its first point repeated).
    h_edge, remesh_quality : float
        Target edge spacing and quality threshold.
    """
    # never chase a threshold a fresh mesh does not meet: also require a real drop
    if quality < min(remesh_quality, 0.8 * fresh_quality):
        return f"quality {quality:.3f} < {remesh_quality}"
    smin, smax = spacing
    if smax > 2.0 * h_edge:
        return f"edge segment {smax:.3g} > 2 h_edge"
    if smin < 0.2 * h_edge:
        return f"edge segment {smin:.3g} < 0.2 h_edge"
    curves = [points] if isinstance(points, np.ndarray) else list(points)
    turn, seg = max((largest_turn(p) for p in curves), key=lambda ts: ts[0])
    finest = 0.5 * h_edge / REFINE  # the graded spacing's floor
    if turn > TURN_TRIGGER and seg > 1.5 * finest:
        return f"edge turns by {np.degrees(turn):.0f} degrees at one point"
    return None


def rebuild(
    current: C,
    h_edge: float,
    build: Callable[[C], D],
    edge_of: Callable[[D], C],
    problem: Callable[[C], str | None] = edge_problem,  # type: ignore[assignment]
) -> D:
    """A new discretisation from the current edge, trying the spacings :data:`SPACINGS`.

    ``build(curve)`` meshes and solves on a curve (it may raise); ``edge_of(new)`` is the
    edge of the new mesh (the mesher places its own boundary vertices on the spline: they
    are checked too; ``problem(curve)`` says what is wrong with an edge). The last failure
    is raised when every spacing fails. ``current`` is an :class:`EdgeCurve` or a
    :class:`~monolayer.freeboundary.curves.Boundary`.
    """
    attempts = [(factor, 0) for factor in SPACINGS] + [(SPACINGS[0], n) for n in SMOOTHING]
    failure: Exception = RuntimeError("no remeshing attempt")
    current = unfolded(current, FOLD_LENGTH * h_edge, FOLD_THICKNESS * h_edge)
    for attempt, (factor, passes) in enumerate(attempts):
        curve = current.resampled(spacing=factor * h_edge, max_turn=MAX_TURN, refine=REFINE)
        if passes:
            curve = smoothed(curve, passes)
            if curve is None:
                break
        try:
            wrong = problem(curve)
            if wrong is not None:
                raise InvalidEdgeError("the resampled edge is invalid", wrong)
            new = build(curve)
            wrong = problem(edge_of(new))
            if wrong is not None:
                raise InvalidEdgeError("the new mesh's edge is invalid", wrong)
            return new
        except Exception as exc:
            failure = exc
            if attempt == len(attempts) - 1:
                raise
    raise failure


#: A fold of the edge is cut out where it doubles back twice within this arc length (in
#: h_edge) and stays within FOLD_THICKNESS of the line it came in on: a Z of three
#: overlapping passes, far thinner than the mesh (the Fig. 4(d) run,
#: Lambda = 8, k = 0.1, at t = 113.02: a sulcus sealed at the corner of x = 0 left a Z
#: 0.03 long and 1e-5 thick, meshed into slivers of quality 7e-4, and the next remesh
#: failed with a non-finite velocity).
FOLD_LENGTH = 2.0
FOLD_THICKNESS = 0.1

#: A turn of more than this (radians) at a point is a reversal of the edge's direction.
FOLD_TURN = math.radians(150.0)


def unfold_points(
    points: NDArray[np.float64], max_arc: float, thickness: float
) -> NDArray[np.float64]:
    """``points`` with every Z-fold cut out: where the polyline reverses at point ``i``
    (turn > :data:`FOLD_TURN`) and reverses back at a point ``j`` within ``max_arc`` of arc
    length, all the points between within ``thickness`` of the line it came in on, the
    points from ``i`` to ``j`` are dropped, and so are the points after ``j``
    that lie behind point ``i - 1`` along the direction the edge had there; the edge then
    runs on from the first point ahead of it. A single reversal (the bottom of a sulcus
    narrower than the spacing) is kept. The end points are never dropped.
    """
    p = np.asarray(points, dtype=float)
    if len(p) < 5:
        return p
    seg = np.diff(p, axis=0)
    length = np.linalg.norm(seg, axis=1)
    reversals = np.flatnonzero(turning_angles(p) > FOLD_TURN) + 1  # point indices
    if len(reversals) < 2:
        return p
    arc = np.concatenate([[0.0], np.cumsum(length)])
    keep = np.ones(len(p), dtype=bool)
    r = 0
    while r < len(reversals) - 1:
        i, j = int(reversals[r]), int(reversals[r + 1])
        if arc[j] - arc[i] > max_arc or i < 2 or j > len(p) - 2:
            r += 1
            continue
        base = p[i - 1]
        ahead = seg[i - 2] / max(length[i - 2], 1e-300)  # the direction into the fold
        off = p[i : j + 1] - base
        if np.max(np.abs(off[:, 0] * ahead[1] - off[:, 1] * ahead[0])) > thickness:
            r += 1  # (not thin: a real shape at the mesh scale)
            continue
        k = j + 1
        while k < len(p) - 1 and np.dot(p[k] - base, ahead) <= 0.0:
            k += 1
        keep[i:k] = False
        r += 2
        while r < len(reversals) and reversals[r] < k:
            r += 1
    return p[keep]


def _on_sheets(curve: C, change: Callable[[EdgeCurve], EdgeCurve]) -> C | None:
    """``change`` applied to a strip edge, or to each sheet of a strip boundary (the same
    object where no sheet changed); ``None`` for any other curve."""
    from monolayer.freeboundary.topology import StripBoundary

    if isinstance(curve, EdgeCurve):
        return change(curve)  # type: ignore[return-value]
    if isinstance(curve, StripBoundary):
        sheets = tuple(change(e) for e in curve.sheets)
        if all(new is old for new, old in zip(sheets, curve.sheets, strict=True)):
            return curve
        return curve.with_sheets(sheets)  # type: ignore[return-value]
    return None


def unfolded(curve: C, max_arc: float, thickness: float) -> C:
    """``curve`` (an :class:`EdgeCurve`, or the sheets of a strip boundary) with its
    Z-folds cut out (:func:`unfold_points`); the same object where it has none."""

    def one(edge: EdgeCurve) -> EdgeCurve:
        q = unfold_points(edge.points, max_arc, thickness)
        return edge if len(q) == len(edge.points) else EdgeCurve(q, edge.width, edge.ends)

    out = _on_sheets(curve, one)
    return curve if out is None else out


def smoothed(curve: C, passes: int) -> C | None:
    """``curve`` after ``passes`` of the filter :math:`(x_{i-1} + 2x_i + x_{i+1})/4` on its
    inner points (the ends stay on the mirrors), or ``None`` if not a strip edge."""

    def smooth(edge: EdgeCurve) -> EdgeCurve:
        q = np.array(edge.points, dtype=float)
        for _ in range(passes):
            q[1:-1] = 0.25 * q[:-2] + 0.5 * q[1:-1] + 0.25 * q[2:]
        return EdgeCurve(q, edge.width, edge.ends)

    return _on_sheets(curve, smooth)
