"""Free edges of discs and rings: curves between two mirror lines, or closed curves.

A :class:`BoundaryCurve` is an ordered polyline, counterclockwise about the origin. On a
wedge :math:`0 \\le \\theta \\le \\pi/m` it runs from the mirror line :math:`\\theta = 0` to the
mirror line :math:`\\theta = \\pi/m` and meets both at right angles (mirror symmetry); on the
whole disc it is closed (the first point is not repeated). A :class:`Boundary` holds the free
edges of a domain by name: ``"edge"`` (the outer edge) and, for a ring, ``"hole"``.

Both are values: every operation returns a new one.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.edge import _cross, _spacing_density

__all__ = [
    "BoundaryCurve",
    "Boundary",
    "Mirror",
    "loop_crossings",
    "mirror_line",
    "reflect",
    "polar_modes",
    "signed_area",
]


#: A mirror line at an end of a curve: an angle (the line through the origin at that angle,
#: the inside counterclockwise of it at the start of a curve and clockwise at its end), or
#: ``(nx, ny, c)``: the line :math:`p\cdot n = c` with the inside :math:`p\cdot n > c`.
Mirror = float | tuple[float, float, float]


def mirror_line(mirror: Mirror, end: int) -> tuple[NDArray[np.float64], float]:
    """Inward unit normal :math:`n` and offset :math:`c` of a mirror line (``end`` 0 or 1)."""
    if isinstance(mirror, tuple):
        return np.array(mirror[:2], dtype=float), float(mirror[2])
    a = float(mirror)
    n = np.array([-np.sin(a), np.cos(a)]) if end == 0 else np.array([np.sin(a), -np.cos(a)])
    return n, 0.0


def signed_area(points: NDArray[np.float64]) -> float:
    """Shoelace area of the polygon through ``points`` (closed implicitly); > 0 if ccw."""
    p = np.asarray(points, dtype=float)
    return 0.5 * float(np.sum(_cross(p, np.roll(p, -1, axis=0))))


def loop_crossings(points: NDArray[np.float64]) -> int:
    """Crossing pairs of non-adjacent segments of the polygon through ``points`` (closed
    implicitly; the first and the last segment share a point and do not count)."""
    from monolayer.freeboundary.contact import segment_intersections

    p = np.asarray(points, dtype=float)
    pairs = segment_intersections(np.vstack([p, p[:1]]))
    closing = (pairs[:, 0] == 0) & (pairs[:, 1] == len(p) - 1)
    return int(np.sum(~closing))


def reflect(points: NDArray[np.float64], angle: float) -> NDArray[np.float64]:
    """Mirror images of ``points`` about the line through the origin at ``angle``."""
    c, s = np.cos(2.0 * angle), np.sin(2.0 * angle)
    x, y = points[..., 0], points[..., 1]
    return np.stack([c * x + s * y, s * x - c * y], axis=-1)


def _reflect_line(points: NDArray[np.float64], n: NDArray[np.float64], c: float) -> NDArray:
    return points - 2.0 * (points @ n - c)[..., None] * n


def _onto_line(point: NDArray[np.float64], n: NDArray[np.float64], c: float) -> NDArray:
    return point - (float(point @ n) - c) * n


@dataclass(frozen=True, eq=False)
class BoundaryCurve:
    """An ordered polyline, counterclockwise; between two mirror lines or closed.

    Parameters
    ----------
    points : (N, 2) array
        The points; on a wedge the first lies on the line at ``mirrors[0]`` and the last on
        the line at ``mirrors[1]`` (they are projected onto them).
    mirrors : (Mirror, Mirror) or None
        The mirror lines at the two ends (:data:`Mirror`: angles of lines through the
        origin, or explicit lines); ``None`` for a closed curve.
    """

    points: NDArray[np.float64]
    mirrors: tuple[Mirror, Mirror] | None

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ValueError("a boundary curve needs an (N, 2) array of N >= 3 points")
        if not np.all(np.isfinite(pts)):
            raise ValueError("boundary curve has non-finite coordinates")
        if self.mirrors is not None:
            pts[0] = _onto_line(pts[0], *mirror_line(self.mirrors[0], 0))
            pts[-1] = _onto_line(pts[-1], *mirror_line(self.mirrors[1], 1))
        elif np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)

    @classmethod
    def polar(
        cls,
        radius,  # noqa: ANN001 - a function of theta
        mirrors: tuple[float, float] | None,
        n: int,
    ) -> BoundaryCurve:
        """The curve :math:`r = R(\\theta)` through ``n`` points equally spaced in angle."""
        if mirrors is None:
            theta = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
        else:
            theta = np.linspace(mirrors[0], mirrors[1], n)
        r = np.asarray(radius(theta), dtype=float)
        return cls(np.column_stack([r * np.cos(theta), r * np.sin(theta)]), mirrors)

    # --- geometry ------------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        return self.mirrors is None

    @property
    def radius(self) -> NDArray[np.float64]:
        return np.hypot(self.points[:, 0], self.points[:, 1])

    @property
    def theta(self) -> NDArray[np.float64]:
        """Polar angle of the points, unwrapped along the curve (from ``[0, 2 pi)``)."""
        th = np.unwrap(np.arctan2(self.points[:, 1], self.points[:, 0]))
        return th - 2.0 * np.pi * np.floor(th[0] / (2.0 * np.pi) + 1e-12)

    def loop(self) -> NDArray[np.float64]:
        """The points with the first repeated at the end when closed."""
        p = self.points
        return np.vstack([p, p[:1]]) if self.closed else p

    def polygon(self) -> NDArray[np.float64]:
        """The polygon of the region the curve bounds with its mirror lines: the points,
        and the lines' crossing when the two lines differ (a curve round a corner, e.g. a
        hole cut by both :math:`x = 0` and :math:`y = 0`, or a wedge's sector); a closed
        curve, or one whose ends lie on the same line, closes along its chord."""
        if self.mirrors is None:
            return self.points
        (n0, c0), (n1, c1) = (mirror_line(m, end) for end, m in enumerate(self.mirrors))
        if abs(float(n0[0] * n1[1] - n0[1] * n1[0])) < 1e-12:  # (parallel: one line)
            return self.points
        corner = np.linalg.solve(np.array([n0, n1]), np.array([c0, c1]))
        return np.vstack([self.points, corner[None, :]])

    def segments(self) -> NDArray[np.float64]:
        """Segment lengths (including the closing one)."""
        return np.linalg.norm(np.diff(self.loop(), axis=0), axis=1)

    def length(self) -> float:
        return float(self.segments().sum())

    def is_star_shaped(self) -> bool:
        """Whether the polar angle increases strictly along the curve (``r = R(theta)``)."""
        loop = self.loop()
        th = np.unwrap(np.arctan2(loop[:, 1], loop[:, 0]))
        return bool(np.all(np.diff(th) > 0))

    def self_intersects(self) -> bool:
        """Whether two non-adjacent segments cross (vectorised)."""
        from monolayer.freeboundary.contact import segment_intersections

        if self.closed:
            return loop_crossings(self.points) > 0
        return len(segment_intersections(self.points)) > 0

    def swept_area(self) -> float:
        """:math:`\\tfrac12\\oint (x\\,dy - y\\,dx)` along the curve (the sector it bounds with
        the origin; the mirror lines through the origin add nothing)."""
        p = self.loop()
        return 0.5 * float(np.sum(_cross(p[:-1], p[1:])))

    def extended(self, count: int) -> NDArray[np.float64]:
        """The points with ``count`` more at each end: mirror images, or the periodic copy."""
        p = self.points
        count = min(count, len(p) - 1)
        if self.closed:
            return np.vstack([p[-count:], p, p[:count]])
        m0, m1 = self.mirrors  # type: ignore[misc]
        head = _reflect_line(p[1 : count + 1][::-1], *mirror_line(m0, 0))
        tail = _reflect_line(p[-count - 1 : -1][::-1], *mirror_line(m1, 1))
        return np.vstack([head, p, tail])

    def resampled(
        self,
        spacing: float | None = None,
        n: int | None = None,
        max_turn: float | None = None,
        refine: float = 4.0,
    ) -> BoundaryCurve:
        """The same curve through points equally spaced in arclength (or graded by turning).

        A cubic spline of the mirror-extended (or periodic) polyline in its chord length, so
        the curve keeps meeting the mirrors at right angles; PCHIP, then the polyline
        itself, where the cubic would make the curve cross itself or leave the wedge. The
        grading is that of :meth:`EdgeCurve.resampled
        <monolayer.freeboundary.edge.EdgeCurve.resampled>`.
        """
        from scipy.interpolate import CubicSpline, PchipInterpolator

        m = 3
        ext = self.extended(m)
        m = (len(ext) - len(self.points)) // 2
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ext, axis=0), axis=1))])
        keep = np.concatenate([[True], np.diff(s) > 0])
        s, ext = s[keep], ext[keep]
        s0 = s[m]
        s1 = s0 + self.length() if self.closed else s[-m - 1]
        if n is None:
            if spacing is None:
                raise ValueError("give spacing or n")
            n = max(3, int(np.ceil((s1 - s0) / spacing)) + (0 if self.closed else 1))
        was_simple = not self.self_intersects()

        def linear(x: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.column_stack([np.interp(x, s, ext[:, 0]), np.interp(x, s, ext[:, 1])])

        new = self.points
        for kind in (CubicSpline, PchipInterpolator, None):
            spline = linear if kind is None else kind(s, ext, axis=0)
            n_fine = 4 * n if max_turn is None else int(4 * refine) * n
            u = np.linspace(s0, s1, n_fine)
            q = spline(u)
            seg = np.linalg.norm(np.diff(q, axis=0), axis=1)
            su = np.concatenate([[0.0], np.cumsum(seg)])
            if max_turn is None or spacing is None:
                count = su
                n_pts = n + (1 if self.closed else 0)
            else:
                density = _spacing_density(q, su, spacing, max_turn, refine)
                count = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * seg)])
                n_pts = max(3, int(np.ceil(count[-1])) + 1)
            new = spline(np.interp(np.linspace(0.0, count[-1], n_pts), count, u))
            if self.closed:
                new = new[:-1]
            candidate = BoundaryCurve(new, self.mirrors)
            if (not was_simple or not candidate.self_intersects()) and candidate.in_wedge():
                return candidate
        return BoundaryCurve(new, self.mirrors)

    def in_wedge(self) -> bool:
        """Whether the inner points lie inside the wedge between the mirror lines."""
        if self.closed:
            return True
        p = self.points[1:-1]
        tol = 1e-9 * max(1.0, float(np.max(self.radius)))
        (n0, c0), (n1, c1) = (mirror_line(m, e) for e, m in enumerate(self.mirrors))  # type: ignore[arg-type]
        return bool(np.all(p @ n0 - c0 > -tol) and np.all(p @ n1 - c1 > -tol))

    def __repr__(self) -> str:
        r = self.radius
        kind = "closed" if self.closed else f"mirrors {self.mirrors}"
        return (
            f"BoundaryCurve({len(self.points)} points, {kind}, r in [{r.min():.6g}, {r.max():.6g}])"
        )


def _polar(curve: BoundaryCurve) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    p = curve.loop()
    return np.unwrap(np.arctan2(p[:, 1], p[:, 0])), np.hypot(p[:, 0], p[:, 1])


def _integral(th: NDArray[np.float64], g: NDArray[np.float64]) -> float:
    """:math:`\\int g\\,d\\theta` over the samples: Simpson on the (vertex, midpoint, vertex)
    triples of a P2 edge (exact for quadratics, off-centre midpoints allowed), else the
    trapezoidal rule."""
    from monolayer.freeboundary.diagnostics import _quadratic_weights

    if len(th) % 2 == 0:
        return float(np.trapezoid(g, th))
    t0, t1, t2 = th[:-2:2], th[1:-1:2], th[2::2]
    H = t2 - t0
    w0, w1, w2 = _quadratic_weights((t1 - t0) / H)
    return float(np.sum(H * (w0 * g[:-2:2] + w1 * g[1:-1:2] + w2 * g[2::2])))


def mean_radius(curve: BoundaryCurve) -> float:
    """Angular mean :math:`\\frac1\\Theta\\int R\\,d\\theta` (NaN if not star-shaped)."""
    if not curve.is_star_shaped():
        return float("nan")
    th, r = _polar(curve)
    return _integral(th, r) / float(th[-1] - th[0])


def polar_modes(curve: BoundaryCurve, n: int) -> float:
    """Amplitude of mode ``n`` of :math:`R(\\theta) = \\bar R + \\sum_n (a_n\\cos n\\theta +
    b_n\\sin n\\theta)`: the signed :math:`a_n` on a wedge, :math:`|c_n| = \\sqrt{a_n^2 +
    b_n^2}` on the whole disc.

    :math:`a_n = \\tfrac{2}{\\Theta}\\int_0^\\Theta (R - \\bar R)\\cos n\\theta\\,d\\theta` along
    the sampled edge (Simpson on its P2 triples; the mean is taken out first so that the
    quadrature error scales with the perturbation, not with the radius). On a wedge of angle
    :math:`\\Theta = \\pi/m` (mirror symmetric) only the cosines of multiples of ``m`` are
    present. NaN when the curve is not star-shaped.
    """
    if not curve.is_star_shaped():
        return float("nan")
    th, r = _polar(curve)
    span = float(th[-1] - th[0])
    dr = r - _integral(th, r) / span
    a = 2.0 / span * _integral(th, dr * np.cos(n * th))
    if not curve.closed:
        return a
    b = 2.0 / span * _integral(th, dr * np.sin(n * th))
    return float(np.hypot(a, b))


class Boundary(Mapping[str, BoundaryCurve]):
    """The free edges of a domain by name (``"edge"``, and ``"hole"`` for a ring).

    Packed as one array for checkpoints and edge records: the curves' points in name order,
    separated by a row of NaN.
    """

    NAMES = ("edge", "hole")

    def __init__(self, curves: Mapping[str, BoundaryCurve]) -> None:
        unknown = set(curves) - set(self.NAMES)
        if unknown or "edge" not in curves:
            raise ValueError(f"a boundary has an 'edge' and maybe a 'hole', got {sorted(curves)}")
        self._curves = {k: curves[k] for k in self.NAMES if k in curves}

    def __getitem__(self, name: str) -> BoundaryCurve:
        return self._curves[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._curves)

    def __len__(self) -> int:
        return len(self._curves)

    @property
    def points(self) -> NDArray[np.float64]:
        """All points, packed (NaN rows between the curves)."""
        rows = []
        for i, c in enumerate(self._curves.values()):
            if i:
                rows.append(np.full((1, 2), np.nan))
            rows.append(c.points)
        return np.vstack(rows)

    @classmethod
    def unpack(cls, packed: NDArray[np.float64], mirrors: tuple[Mirror, Mirror] | None) -> Boundary:
        """The inverse of :attr:`points`."""
        arr = np.asarray(packed, dtype=float)
        gaps = np.flatnonzero(np.isnan(arr[:, 0]))
        pieces = np.split(arr, gaps)
        pieces = [p[1:] if i else p for i, p in enumerate(pieces)]
        return cls(
            {name: BoundaryCurve(p, mirrors) for name, p in zip(cls.NAMES, pieces, strict=False)}
        )

    def resampled(self, **kwargs: float | None) -> Boundary:
        return Boundary({k: c.resampled(**kwargs) for k, c in self.items()})  # type: ignore[arg-type]

    def __repr__(self) -> str:
        return f"Boundary({', '.join(f'{k}: {v!r}' for k, v in self.items())})"
