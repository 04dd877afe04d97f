"""Fingers of an edge: their lengths, widths, spacings and tilts, and the front's roughness.

One definition for simulated and measured edges alike: the input is the edge as ordered
points ``(N, 2)`` (a traced experimental front in um, or a run's stored edge), or a list of
them for several pieces. The tissue lies below the edge (:math:`y` smaller) and its fingers
point towards :math:`+y`, as on a strip's front; rotate other edges first.

**Crests and troughs.** Along each piece, ordered by arclength, the heights :math:`y_i` are
reduced to their alternating extremes at a threshold :math:`\\delta` (the *prominence*): a
crest is a point whose height is not exceeded before the edge has dropped by more than
:math:`\\delta` below it on both sides, a trough likewise upside down, so crests and troughs
alternate, each crest stands more than :math:`\\delta` above both its neighbouring troughs,
the trough between two crests is the lowest point between them and the crest between two
troughs the highest. Of points of equal height the first along the piece is taken. The
default :math:`\\delta` is :data:`PROMINENCE_SPACINGS` = 4 times the median distance
between consecutive points: a crest must stand several sampling steps above its troughs, so
a wiggle of the sampling never counts. Pass ``prominence`` in the edge's length unit to
measure bumps of a given height (e.g. 10 um on an experiment's front).

**Fingers.** A finger is a crest with a trough on each side. A crest at an open end of a
piece has a trough on one side only and is not a finger. With ``mirrors`` (the :math:`x` of
the mirror lines of a symmetric domain, ``(0, pi/k)`` for a strip's half-cell) an end of a
piece that lies on a mirror is continued by the piece's mirror image, so a crest on a mirror
is a finger whose neighbouring trough on the far side is the image of the one on the near
side, and a trough on a mirror is the trough of the fingers on both sides of it. A crest
next to a mirror whose dip to its own image is not deeper than :math:`\\delta` is one
finger with its image, straddling the mirror. Such fingers and those with a tip on a mirror
are their own mirror images (``on_mirror``). Without ``mirrors`` no end is continued.

For a finger with tip :math:`\\mathbf t` (the crest) and troughs :math:`\\mathbf a` (before
it along the piece) and :math:`\\mathbf b` (after it), the *chord* is the segment
:math:`\\mathbf a \\mathbf b`, :math:`\\hat{\\mathbf n}` its unit normal towards the tip and
:math:`d(\\mathbf p) = \\hat{\\mathbf n} \\cdot (\\mathbf p - \\mathbf a)` the height of a
point above the chord's line. Walking from the tip along the edge towards either trough,
the *wall* at level :math:`\\ell \\in (0, L)` is the first place where :math:`d` falls to
:math:`\\ell` (linear between points; an overhanging wall counts where the walk meets it).

* **length** :math:`L = d(\\mathbf t)`: the distance from the tip to the line through the
  bottoms of the two neighbouring troughs, along its normal. For equal troughs (a chord
  parallel to :math:`x`) it is the tip's height above them.
* **width**: the distance between the two walls at half the length,
  :math:`\\ell = L/2` (the full width at half length; :math:`2\\sigma\\sqrt{2\\ln 2}` for a
  Gaussian finger of standard deviation :math:`\\sigma` above distant troughs).
* **tilt**: the signed angle, in degrees, from the :math:`y` axis to the finger's axis,
  positive when the axis leans towards :math:`+x`. The axis is the straight line fitted (by
  total least squares) through the midpoints of the two walls at the 12 levels
  :math:`\\ell = L (1 - f)`, :math:`f` from 0.15 to 0.70 of the length below the tip (the
  tip itself and the finger's base, where it widens into its troughs, are left out). A
  finger that is its own mirror image has tilt 0 by the symmetry. A tilt is the direction of a
  finger's body and means little for a bump wider than it is long (compare ``lengths``
  with ``widths``).
* **spacing**: the distance along :math:`x` from the tip to the next tip in :math:`+x`,
  among the tips of all the pieces and, between two mirrors, their mirror images (period
  :math:`2(m_1 - m_0)`); NaN for the last tip without two mirrors. On a periodic front of
  period :math:`\\lambda` every spacing is :math:`\\lambda`.

**Front.** With the front's width :math:`W_f` (the distance between the outermost mirrors
if two are given, else the extent in :math:`x` of all the points):

* **mean**: the area between the edge and :math:`y = 0` over the width,
  :math:`\\bar y = \\sum_p A_p / W_f`, each piece's :math:`A_p` the area of the polygon its
  points close with :math:`y = 0` along verticals at its two ends (the shoelace formula).
  For a graph :math:`y = h(x)` this is :math:`\\frac1{W_f}\\int h\\,dx` (trapezoids); for an
  overhanging edge it is the tissue's area per width (the pockets under an overhang are not
  tissue), the solver's ``L_mean``. Between pieces (a sheet split at its midline) there is
  no tissue: those gaps add width and no area.
* **max**: the largest :math:`y` of the points.
* **roughness**: the rms deviation of the edge's height from the mean,
  :math:`\\bigl(\\sum_i w_i (y_i - \\bar y)^2 / \\sum_i w_i\\bigr)^{1/2}`, with the
  trapezoidal weights :math:`w_i` of :math:`|dx|` along each piece: for a graph the rms over
  :math:`x`; on an overhanging edge every branch over an :math:`x` counts with its own
  :math:`|dx|`. Zero for a flat edge.

**Relation to the solver's finger count.** :func:`~monolayer.analysis.crests.finger_count`
(the recorded ``fingers`` diagnostic and :func:`~monolayer.analysis.spectrum.finger_history`)
counts crests of topographic prominence above a threshold on the half-cell mirrored to one
period :math:`2W`. Every crest of prominence above :math:`\\delta` is a crest here and
conversely, so on a half-cell edge with ``mirrors=(0, W)``,
:attr:`FingerStatistics.count_per_period` (each interior finger with its mirror image, a
finger on a mirror once) equals ``finger_count(edge, delta)``; :attr:`FingerStatistics.count`
counts the fingers of the edge as given. The count is the same definition; the lengths are
not the prominences (a prominence is measured from the higher of the two troughs, a length
from the chord joining them).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "PROMINENCE_SPACINGS",
    "FingerStatistics",
    "finger_statistics",
    "split_pieces",
]

#: Default prominence threshold, in units of the median distance between consecutive points.
PROMINENCE_SPACINGS = 4.0

#: Fractions of the length below the tip at which the walls' midpoints define the axis.
TILT_LEVELS = np.linspace(0.15, 0.70, 12)


@dataclass(frozen=True)
class FingerStatistics:
    """The fingers of an edge and its front (definitions: :mod:`monolayer.analysis.fingers`).

    The per-finger arrays have one entry per finger, in the order of the pieces and, on each
    piece, of arclength.

    Attributes
    ----------
    tips : (n, 2) array
        The tips (crests).
    troughs : (n, 2, 2) array
        The bottoms of each finger's two neighbouring troughs (before and after it along the
        piece; a mirror image across a mirror).
    lengths : (n,) array
        Distance from the tip to the line through the two troughs, along its normal.
    widths : (n,) array
        Distance between the two walls at half the length.
    spacings : (n,) array
        Distance along :math:`x` to the next finger's tip (NaN for none).
    tilts : (n,) array
        Signed angle of the finger's axis from the :math:`y` axis, degrees, positive towards
        :math:`+x`.
    on_mirror : (n,) bool array
        The finger is its own mirror image: its tip lies on a mirror line, or it straddles
        one (its two troughs are mirror images of each other).
    piece : (n,) int array
        Index of the piece the finger is on.
    mean, max, roughness : float
        The front's mean (area over width), its largest :math:`y` and the rms deviation of
        :math:`y` from the mean.
    width : float
        The front's width :math:`W_f` the mean is taken over.
    prominence : float
        The threshold :math:`\\delta` used.
    """

    tips: NDArray[np.float64]
    troughs: NDArray[np.float64]
    lengths: NDArray[np.float64]
    widths: NDArray[np.float64]
    spacings: NDArray[np.float64]
    tilts: NDArray[np.float64]
    on_mirror: NDArray[np.bool_]
    piece: NDArray[np.intp]
    mean: float
    max: float
    roughness: float
    width: float
    prominence: float

    @property
    def count(self) -> int:
        """Number of fingers of the edge as given."""
        return int(len(self.lengths))

    @property
    def count_per_period(self) -> int:
        """Fingers per period of a half-cell between two mirrors: each finger inside it
        with its mirror image, a finger on a mirror once (:math:`2 n_{inside} + n_{mirror}`,
        the convention of :func:`~monolayer.analysis.crests.finger_count`)."""
        return int(2 * np.count_nonzero(~self.on_mirror) + np.count_nonzero(self.on_mirror))

    def __repr__(self) -> str:
        return (
            f"FingerStatistics(count={self.count}, mean={self.mean:.4g}, max={self.max:.4g}, "
            f"roughness={self.roughness:.4g}, prominence={self.prominence:.3g})"
        )


def _as_pieces(edge: ArrayLike | Sequence[ArrayLike]) -> list[NDArray[np.float64]]:
    """The pieces of ``edge`` as checked ``(N, 2)`` float arrays (ValueError otherwise)."""
    if isinstance(edge, list | tuple) and not len(edge):
        raise ValueError("no edge: give (N, 2) points or a list of them")
    if isinstance(edge, list | tuple) and np.ndim(edge[0]) == 2:
        raw = list(edge)
    else:
        arr = np.asarray(edge, dtype=float)
        raw = list(arr) if arr.ndim == 3 else [arr]
    if not raw:
        raise ValueError("no edge: give (N, 2) points or a list of them")
    pieces = []
    for i, p in enumerate(raw):
        try:
            a = np.asarray(p, dtype=float)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"edge piece {i} is not an array of numbers ({exc})") from None
        if a.ndim != 2 or a.shape[1] != 2:
            raise ValueError(f"edge piece {i} has shape {a.shape}, expected (N, 2) points")
        if len(a) < 3:
            raise ValueError(f"edge piece {i} has {len(a)} points, at least 3 are needed")
        if not np.all(np.isfinite(a)):
            raise ValueError(
                f"edge piece {i} has NaN or infinite coordinates (split a NaN-separated "
                "curve into pieces first: split_pieces)"
            )
        pieces.append(a)
    return pieces


def split_pieces(points: ArrayLike) -> list[NDArray[np.float64]]:
    """The curves of stored edge points separated by rows of NaN (empty curves left out)."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    gaps = np.isnan(pts).any(axis=1)
    out, start = [], 0
    for i in [*np.flatnonzero(gaps), len(pts)]:
        if i > start:
            out.append(pts[start:i])
        start = i + 1
    return out


def _zigzag(y: NDArray[np.float64], delta: float) -> list[tuple[int, int]]:
    """Alternating extremes ``(index, +1 crest / -1 trough)`` of ``y`` at threshold delta."""
    ext: list[tuple[int, int]] = []
    i_max = i_min = 0
    mode = 0  # 0: undecided, +1: after a trough (seeking a crest), -1: after a crest
    for i in range(1, len(y)):
        v = y[i]
        if mode == 0:
            if v > y[i_max]:
                i_max = i
            if v < y[i_min]:
                i_min = i
            if y[i_max] - y[i_min] > delta:
                if i_min < i_max:
                    ext.append((i_min, -1))
                    mode = 1
                else:
                    ext.append((i_max, 1))
                    mode, i_min = -1, i
        elif mode == 1:
            if v > y[i_max]:
                i_max = i
            elif y[i_max] - v > delta:
                ext.append((i_max, 1))
                mode, i_min = -1, i
        else:
            if v < y[i_min]:
                i_min = i
            elif v - y[i_min] > delta:
                ext.append((i_min, -1))
                mode, i_max = 1, i
    if mode == 1:
        ext.append((i_max, 1))  # a crest at the end: no trough after it
    elif mode == -1:
        ext.append((i_min, -1))  # the lowest point after the last crest
    return ext


def _wall(pts: NDArray, d: NDArray, tip: int, stop: int, level: float) -> NDArray:
    """Where the walk from ``tip`` towards ``stop`` first has ``d <= level`` (linear)."""
    step = 1 if stop > tip else -1
    idx = np.arange(tip, stop + step, step)
    j = int(np.flatnonzero(d[idx] <= level)[0])  # d[stop] = 0 < level: always found
    a, b = idx[j - 1], idx[j]
    f = (d[a] - level) / (d[a] - d[b])
    return pts[a] + f * (pts[b] - pts[a])


def _measure(pts: NDArray, tip: int, ia: int, ib: int) -> tuple[float, float, float, NDArray]:
    """Length, width, tilt (degrees) and the unit chord normal of one finger."""
    a, b = pts[ia], pts[ib]
    chord = b - a
    norm = float(np.hypot(*chord))
    n = np.array([-chord[1], chord[0]]) / norm if norm > 0 else np.array([0.0, 1.0])
    if float(n @ (pts[tip] - a)) < 0:
        n = -n
    d = (pts - a) @ n
    L = float(d[tip])
    if not L > 0:  # the tip on the chord's line (troughs far apart in y): nothing to measure
        return math.nan, math.nan, math.nan, n
    left = _wall(pts, d, tip, ia, 0.5 * L)
    right = _wall(pts, d, tip, ib, 0.5 * L)
    width = float(np.hypot(*(right - left)))
    mids = np.array(
        [
            0.5 * (_wall(pts, d, tip, ia, L * (1 - f)) + _wall(pts, d, tip, ib, L * (1 - f)))
            for f in TILT_LEVELS
        ]
    )
    centred = mids - mids.mean(axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    if float(axis @ n) < 0:
        axis = -axis
    tilt = float(np.degrees(np.arctan2(axis[0], axis[1])))
    return L, width, tilt, n


def _spacings(x: NDArray, on_mirror: NDArray, lines: list[float]) -> NDArray:
    """Distance along :math:`x` from each tip to the next one in :math:`+x`: among all the
    tips and, between two mirrors, their mirror images (period :math:`2(m_1 - m_0)`)."""
    if x.size == 0:
        return np.zeros(0)
    own = np.arange(x.size)
    if len(lines) >= 2:
        m0, m1 = min(lines), max(lines)
        period = 2.0 * (m1 - m0)
        images = np.flatnonzero(~on_mirror)  # a tip on a mirror is its own image
        pos = np.concatenate([x, 2.0 * m0 - x[images]])
    else:
        period, pos = math.nan, x
    order = np.argsort(pos, kind="stable")
    rank = np.empty(pos.size, dtype=np.intp)
    rank[order] = np.arange(pos.size)
    nxt = rank[own] + 1
    wrap = nxt >= pos.size
    ahead = pos[order[np.where(wrap, 0, nxt)]] + np.where(wrap, period, 0.0)
    return ahead - x


def _median_spacing(pieces: list[NDArray]) -> float:
    steps = np.concatenate([np.hypot(*np.diff(p, axis=0).T) for p in pieces])
    return float(np.median(steps))


def finger_statistics(
    edge: ArrayLike | Sequence[ArrayLike],
    prominence: float | None = None,
    *,
    mirrors: Sequence[float] | None = None,
    rtol: float = 1e-8,
) -> FingerStatistics:
    """The fingers of an edge (count, lengths, widths, spacings, tilts) and its front.

    The definitions are those of the module :mod:`monolayer.analysis.fingers`: a finger is a
    crest of the height :math:`y` along the arclength standing more than ``prominence``
    above the troughs on both its sides; its length runs from its tip to the line joining the
    bottoms of those two troughs (along that line's normal), its width is the distance
    between its walls at half the length, its tilt the signed angle of its axis from the
    :math:`y` axis (degrees, positive towards :math:`+x`), its spacing the distance along
    :math:`x` to the next finger's tip; the front's mean is its area over its width, its
    roughness the rms deviation of :math:`y` from the mean.

    Parameters
    ----------
    edge
        Ordered edge points ``(N, 2)``, :math:`N \\ge 3`, or a list of such arrays, one per
        piece (their fingers counted together). Points must be finite.
    prominence
        The threshold :math:`\\delta \\ge 0`, in the edge's length unit (default
        :data:`PROMINENCE_SPACINGS` times the median distance between consecutive points).
    mirrors
        :math:`x` of the mirror lines of a symmetric domain, e.g. ``(0.0, W)`` for a strip's
        half-cell :math:`0 \\le x \\le W = \\pi/k`. An end of a piece within
        ``rtol * max(1, extent)`` of a mirror is continued by the piece's mirror image.
        ``None``: no mirrors (no end is continued).
    rtol
        Relative distance of an end from a mirror that counts as on it.

    Returns
    -------
    FingerStatistics

    Raises
    ------
    ValueError
        For a piece that is not ``(N, 2)``, has fewer than 3 points or a NaN or infinite
        coordinate, or for a negative or non-finite ``prominence``.
    """
    pieces = _as_pieces(edge)
    if prominence is None:
        delta = PROMINENCE_SPACINGS * _median_spacing(pieces)
    else:
        delta = float(prominence)
        if not (math.isfinite(delta) and delta >= 0):
            raise ValueError(f"prominence must be a finite number >= 0, got {prominence!r}")
    allx = np.concatenate([p[:, 0] for p in pieces])
    extent = float(allx.max() - allx.min())
    tol = rtol * max(1.0, extent, *(abs(float(m)) for m in (mirrors or ())))
    lines = [float(m) for m in (mirrors or ())]

    def mirror_at(x: float) -> float | None:
        near = [m for m in lines if abs(x - m) <= tol]
        return near[0] if near else None

    rows: list[dict[str, Any]] = []
    for k, p in enumerate(pieces):
        n = len(p)
        start, end = mirror_at(float(p[0, 0])), mirror_at(float(p[-1, 0]))
        parts, offset = [], 0
        if start is not None:
            left = p[::-1][:-1].copy()
            left[:, 0] = 2 * start - left[:, 0]
            parts.append(left)
            offset = len(left)
        parts.append(p)
        if end is not None:
            right = p[::-1][1:].copy()
            right[:, 0] = 2 * end - right[:, 0]
            parts.append(right)
        ext = np.vstack(parts)

        def original(i: int, n: int = n, offset: int = offset) -> int:
            """Index in the piece of extended point ``i`` (its mirror image if outside)."""
            j = i - offset
            if j < 0:
                return -j
            if j >= n:
                return 2 * (n - 1) - j
            return j

        extremes = _zigzag(ext[:, 1], delta)
        found = []  # (extended index of the tip, troughs' extended indices)
        for e in range(1, len(extremes) - 1):
            i, kind = extremes[e]
            if kind == 1 and extremes[e - 1][1] == -1 and extremes[e + 1][1] == -1:
                found.append((i, extremes[e - 1][0], extremes[e + 1][0]))
        kept: set[int] = set()
        chosen = []
        for order, (i, ia, ib) in enumerate(found):  # the piece's own tips first
            if offset <= i < offset + n:
                kept.add(i - offset)
                chosen.append((order, i, ia, ib))
        for order, (i, ia, ib) in enumerate(found):  # a merged crest across a mirror
            if not offset <= i < offset + n and original(i) not in kept:
                kept.add(original(i))
                chosen.append((order, i, ia, ib))
        for _, i, ia, ib in sorted(chosen, key=lambda c: original(c[1])):
            L, w, tilt, _ = _measure(ext, i, ia, ib)
            j = original(i)
            # its own mirror image: the tip on a mirror, or troughs that are images
            on_mirror = (
                (j == 0 and start is not None)
                or (j == n - 1 and end is not None)
                or (ia != ib and original(ia) == original(ib))
            )
            rows.append(
                {
                    "tip": p[j],
                    "troughs": np.array([ext[ia], ext[ib]]),
                    "length": L,
                    "width": w,
                    "tilt": 0.0 if on_mirror else tilt,
                    "on_mirror": bool(on_mirror),
                    "piece": k,
                }
            )

    spacings = _spacings(
        np.array([r["tip"][0] for r in rows]),
        np.array([r["on_mirror"] for r in rows], dtype=bool),
        lines,
    )
    for r, sp in zip(rows, spacings, strict=True):
        r["spacing"] = float(sp)

    # the front
    width = (max(lines) - min(lines)) if len(lines) >= 2 else extent
    area = 0.0
    for p in pieces:  # the shoelace formula, the verticals and y = 0 adding nothing
        area += abs(0.5 * float(np.sum(np.diff(p[:, 0]) * (p[1:, 1] + p[:-1, 1]))))
    mean = area / width if width > 0 else math.nan
    sq, wsum = 0.0, 0.0
    for p in pieces:
        dx = np.abs(np.diff(p[:, 0]))
        w = np.zeros(len(p))
        w[:-1] += dx / 2
        w[1:] += dx / 2
        sq += float(np.sum(w * (p[:, 1] - mean) ** 2))
        wsum += float(w.sum())
    roughness = math.sqrt(sq / wsum) if wsum > 0 else math.nan

    def col(name: str, dtype: Any = float) -> NDArray:
        return np.array([r[name] for r in rows], dtype=dtype)

    return FingerStatistics(
        tips=np.array([r["tip"] for r in rows], dtype=float).reshape(-1, 2),
        troughs=np.array([r["troughs"] for r in rows], dtype=float).reshape(-1, 2, 2),
        lengths=col("length"),
        widths=col("width"),
        spacings=col("spacing"),
        tilts=col("tilt"),
        on_mirror=col("on_mirror", bool),
        piece=col("piece", np.intp),
        mean=float(mean),
        max=float(max(float(p[:, 1].max()) for p in pieces)),
        roughness=float(roughness),
        width=float(width),
        prominence=float(delta),
    )
