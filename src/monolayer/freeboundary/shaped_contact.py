"""Self-contact of the free edges of discs and rings (the strip's is :mod:`.contact`).

The same criterion as the strip's :func:`~monolayer.freeboundary.contact.detect_contact`,
on the whole shape: the wedge's edges are completed by their mirror images into closed
curves (so an edge approaching a mirror line approaches its own image), and two points at
arc positions :math:`s_1, s_2` (periodic) and distance :math:`d` are in contact when

.. math::

    d < d_c \\quad\\text{and}\\quad |s_2 - s_1|_{\\text{periodic}} > \\max(r\\,d,\\; m\\,\\Delta s),

with :math:`d_c` = ``rel_distance`` edge spacings. Points of the outer edge and of a hole's
edge closer than :math:`d_c` are always in contact. Kinds: ``"sulcus closing"`` (the gap
between the two points is outside the tissue), ``"neck pinching"`` (inside: the tissue
thins), ``"hole touching edge"``, ``"self-intersection"`` and ``"kink"`` (the polyline turns
by more than ``max_turn`` degrees at one point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from monolayer.freeboundary.contact import ContactResult, ContactStop
from monolayer.freeboundary.curves import Boundary, BoundaryCurve, loop_crossings, reflect

__all__ = ["whole_loop", "detect_shaped_contact", "ShapedContactStop"]


def whole_loop(curve: BoundaryCurve, m: int | None) -> NDArray[np.float64]:
    """The closed curve of the whole shape from a wedge curve (its 2m mirror images),
    counterclockwise, first point not repeated."""
    if curve.closed or m is None:
        return curve.points
    phi = math.pi / m
    piece = curve.points
    parts = []
    for j in range(m):
        rot = 2.0 * phi * j
        c, s = math.cos(rot), math.sin(rot)
        turn = np.array([[c, -s], [s, c]])
        parts.append(piece[:-1] @ turn.T)
        # the reflection about theta = phi, traversed onwards (reversed), rotated
        back = reflect(piece[::-1], phi)[:-1]
        parts.append(back @ turn.T)
    return np.vstack(parts)


def _arc(loop: NDArray[np.float64]) -> tuple[NDArray[np.float64], float]:
    seg = np.linalg.norm(np.diff(np.vstack([loop, loop[:1]]), axis=0), axis=1)
    return np.concatenate([[0.0], np.cumsum(seg[:-1])]), float(seg.sum())


def _inside(loops: list[NDArray[np.float64]], q: NDArray[np.float64]) -> bool:
    """Whether ``q`` lies in the tissue: inside the outer loop and outside the hole."""
    from matplotlib.path import Path

    inside = Path(loops[0]).contains_point(q)
    return bool(inside and not any(Path(h).contains_point(q) for h in loops[1:]))


def _largest_turn(loop: NDArray[np.float64]) -> tuple[float, int]:
    a = loop - np.roll(loop, 1, axis=0)
    b = np.roll(loop, -1, axis=0) - loop
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    turn = np.degrees(np.abs(np.arctan2(cross, (a * b).sum(axis=1))))
    i = int(np.argmax(turn))
    return float(turn[i]), i


def detect_shaped_contact(
    boundary: Boundary,
    m: int | None,
    h: float,
    rel_distance: float = 2.0,
    arc_ratio: float = 3.0,
    min_separation: int = 3,
    max_turn: float = 45.0,
) -> ContactResult:
    """The closest contact of a disc's or ring's free edges (see the module docstring).

    Parameters
    ----------
    boundary : Boundary
        The free edges (wedge curves, or closed curves of the whole shape).
    m : int or None
        The symmetry of the wedge (``None``: the curves are already whole).
    h : float
        Edge element size; the contact distance is ``rel_distance * h``.
    rel_distance, arc_ratio, min_separation, max_turn : float
        As in :func:`~monolayer.freeboundary.contact.detect_contact`.
    """
    loops = [whole_loop(c, m) for c in boundary.values()]
    d_c = rel_distance * h
    for loop in loops:
        crossings = loop_crossings(loop)
        if crossings:
            return ContactResult("self-intersection", 0.0, n_intersections=crossings)
    best: tuple[float, str, NDArray[np.float64], float, float] | None = None
    for loop in loops:
        s, length = _arc(loop)
        spacing = float(np.median(np.diff(s))) if len(s) > 1 else h
        pairs = cKDTree(loop).query_pairs(d_c, output_type="ndarray")
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            d = np.linalg.norm(loop[i] - loop[j], axis=1)
            apart = np.abs(s[j] - s[i])
            apart = np.minimum(apart, length - apart)
            ok = apart > np.maximum(arc_ratio * d, min_separation * spacing)
            if np.any(ok):
                k = int(np.flatnonzero(ok)[np.argmin(d[ok])])
                if best is None or d[k] < best[0]:
                    mid = 0.5 * (loop[i[k]] + loop[j[k]])
                    kind = "neck pinching" if _inside(loops, mid) else "sulcus closing"
                    best = (float(d[k]), kind, mid, float(s[i[k]]), float(s[j[k]]))
    if len(loops) > 1:
        d, where = cKDTree(loops[1]).query(loops[0], distance_upper_bound=d_c)
        if np.any(np.isfinite(d)):
            i = int(np.argmin(d))
            if best is None or d[i] < best[0]:
                mid = 0.5 * (loops[0][i] + loops[1][int(where[i])])
                best = (float(d[i]), "hole touching edge", mid, math.nan, math.nan)
    if best is not None:
        d, kind, mid, s1, s2 = best
        return ContactResult(kind, d, float(mid[0]), float(mid[1]), s1, s2, threshold=d_c)
    turns = [_largest_turn(loop) for loop in loops]
    k = int(np.argmax([t for t, _ in turns]))
    turn, i = turns[k]
    if turn > max_turn:
        p = loops[k][i]
        return ContactResult("kink", 0.0, float(p[0]), float(p[1]), max_turn=turn)
    return ContactResult("none", math.inf, max_turn=turn)


@dataclass
class ShapedContactStop(ContactStop):
    """:class:`~monolayer.freeboundary.contact.ContactStop` for disc and ring runs."""

    def check(self, sim: Any) -> ContactResult:
        opts = {k: v for k, v in self.options.items() if k in ("arc_ratio", "max_turn")}
        return detect_shaped_contact(
            sim.edge,
            sim.geometry.m,
            float(sim.mesh_spec.h_edge),
            rel_distance=self.rel_distance,
            **opts,
        )
