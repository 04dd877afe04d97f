"""Edge curves: the free boundary of the half-cell :math:`0 \\le x \\le \\pi/k`.

The state of a free-boundary simulation is the monolayer edge alone, an open curve from the
mirror line :math:`x = 0` to the mirror line :math:`x = \\pi/k` that meets both at right angles.
:class:`EdgeCurve` stores it as an ordered polyline of points (a value: every operation returns
a new curve). The initial edge of the paper (eqn initial) is

.. math::

    L(x, 0) = 1 - L_{1,0} \\cos(k x), \\qquad 0 \\le x \\le \\pi/k,

optionally plus further cosine modes :math:`\\sum_m a_m \\cos(m k x)` (``m`` integer keeps the
mirror symmetry) or random modes drawn with a seed.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["EdgeCurve"]


#: The mirror lines an edge can end on: ``x = 0``, ``y = 0`` (first end), ``x = W``, ``y = 0``
#: (last end).
FIRST_ENDS = ("left", "bottom")
LAST_ENDS = ("right", "bottom")


@dataclass(frozen=True, eq=False)
class EdgeCurve:
    """An ordered polyline from the mirror :math:`x = 0` to the mirror :math:`x = W`.

    After the sheet has split at its midline (a sulcus reaching :math:`y = 0`) a piece of
    the edge may begin or end on the midline :math:`y = 0` instead (``ends``); it meets that
    mirror at right angles too. The tissue is on the right of the direction of travel
    (below a left-to-right edge).

    Parameters
    ----------
    points : (N, 2) array
        Points ``(x, y)``; the first has ``x = 0``, the last ``x = width`` (or ``y = 0`` at a
        ``"bottom"`` end).
    width : float
        Half-wavelength :math:`W = \\pi/k` of the computational cell.
    ends : (str, str)
        Mirror lines of the first and last point: ``"left"`` (x = 0) or ``"bottom"``, and
        ``"right"`` (x = W) or ``"bottom"``.
    """

    points: NDArray[np.float64]
    width: float
    ends: tuple[str, str] = ("left", "right")

    def __post_init__(self) -> None:
        pts = np.array(self.points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 3:
            raise ValueError("an edge curve needs an (N, 2) array of N >= 3 points")
        if not np.all(np.isfinite(pts)):
            raise ValueError("edge curve has non-finite coordinates")
        first, last = self.ends
        if first not in FIRST_ENDS or last not in LAST_ENDS:
            raise ValueError(f"edge ends must be in {FIRST_ENDS} x {LAST_ENDS}, got {self.ends}")
        inner = slice(1 if first == "bottom" else 0, -1 if last == "bottom" else None)
        if np.any(pts[inner, 1] <= 0.0):
            raise ValueError("edge curve must lie above the mirror line y = 0")
        if first == "left":
            pts[0, 0] = 0.0
        else:
            pts[0, 1] = 0.0
        if last == "right":
            pts[-1, 0] = self.width
        else:
            pts[-1, 1] = 0.0
        pts.setflags(write=False)
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "ends", (first, last))

    @classmethod
    def between_mirrors(cls, points: ArrayLike, width: float) -> EdgeCurve:
        """The edge through ``points`` with its ends read off where they lie: on
        :math:`y = 0` (``"bottom"``) or else on the side mirrors."""
        pts = np.asarray(points, dtype=float)
        tol = 1e-9 * max(1.0, width)
        first = "bottom" if abs(pts[0, 1]) <= tol and pts[0, 0] > tol else "left"
        last = "bottom" if abs(pts[-1, 1]) <= tol and pts[-1, 0] < width - tol else "right"
        return cls(pts, width, (first, last))

    def tissue_polygon(self) -> NDArray[np.float64]:
        """The polygon of the tissue below the edge, clockwise: its points closed along the
        mirror lines through the corners :math:`(W, 0)` and :math:`(0, 0)` it encloses."""
        corners = [[self.width, 0.0]] if self.ends[1] == "right" else []
        corners += [[0.0, 0.0]] if self.ends[0] == "left" else []
        return np.vstack([self.points, *([np.array(corners)] if corners else [])])

    @property
    def spans(self) -> bool:
        """Whether the edge runs from one side mirror to the other (the unsplit sheet)."""
        return self.ends == ("left", "right")

    # --- construction ------------------------------------------------------------------------
    @classmethod
    def from_function(
        cls, height: Callable[[NDArray[np.float64]], ArrayLike], width: float, n: int = 201
    ) -> EdgeCurve:
        """Graph edge :math:`y = h(x)` sampled at ``n`` equally spaced points."""
        x = np.linspace(0.0, width, n)
        y = np.broadcast_to(np.asarray(height(x), dtype=float), x.shape)
        return cls(np.column_stack([x, y]), width)

    @classmethod
    def cosine(
        cls,
        k: float,
        amplitude: float,
        modes: Mapping[int, float] | None = None,
        mean: float = 1.0,
        n: int = 201,
    ) -> EdgeCurve:
        """The paper's initial edge :math:`y = L_0 - L_{1,0}\\cos kx + \\sum_m a_m \\cos(m k x)`.

        Parameters
        ----------
        k : float
            Wavenumber; the cell is :math:`0 \\le x \\le \\pi/k`.
        amplitude : float
            :math:`L_{1,0}`; ``L1(0) = amplitude`` with ``L1 = (h(pi/k) - h(0))/2``.
        modes : mapping of int to float, optional
            Extra cosine modes ``{m: a_m}``, ``m >= 1`` integer (symmetric about the mirrors).
        mean : float
            Mean front position :math:`L_0(0)`.
        """
        if k <= 0:
            raise ValueError(f"wavenumber k must be > 0, got {k!r}")
        extra = dict(modes or {})
        for m in extra:
            if int(m) != m or m < 1:
                raise ValueError(f"cosine mode numbers must be integers >= 1, got {m!r}")

        def height(x: NDArray[np.float64]) -> NDArray[np.float64]:
            y = mean - amplitude * np.cos(k * x)
            for m, a in extra.items():
                y = y + a * np.cos(int(m) * k * x)
            return y

        return cls.from_function(height, np.pi / k, n)

    @classmethod
    def random_modes(
        cls, k: float, amplitude: float, n_modes: int, seed: int, mean: float = 1.0, n: int = 201
    ) -> EdgeCurve:
        """Mean front plus ``n_modes`` cosine modes ``m = 1..n_modes`` with random amplitudes.

        The amplitudes are normal with standard deviation ``amplitude`` drawn from
        ``numpy.random.default_rng(seed)``; mode ``m`` has wavenumber ``m k``.
        """
        rng = np.random.default_rng(seed)
        amps = rng.normal(0.0, amplitude, size=n_modes)
        return cls.cosine(k, 0.0, {m + 1: float(a) for m, a in enumerate(amps)}, mean, n)

    # --- geometry ----------------------------------------------------------------------------
    @property
    def x(self) -> NDArray[np.float64]:
        return self.points[:, 0]

    @property
    def y(self) -> NDArray[np.float64]:
        return self.points[:, 1]

    def arclength(self) -> NDArray[np.float64]:
        """Cumulative chord length :math:`s_i` of the polyline, ``s_0 = 0``."""
        seg = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        return np.concatenate([[0.0], np.cumsum(seg)])

    def is_graph(self) -> bool:
        """Whether the edge is a graph :math:`y = h(x)` (x strictly increasing)."""
        return bool(np.all(np.diff(self.x) > 0.0))

    def self_intersects(self) -> bool:
        """Whether two non-adjacent segments of the polyline cross."""
        return _self_intersects(self.points)

    def curvature(self) -> NDArray[np.float64]:
        """Curvature :math:`\\kappa = \\nabla_s \\cdot n` at the points (positive at a crest).

        Finite differences on the mirror-extended polyline (three-point circle formula).
        """
        p = self._mirror_extended(1)
        a, b, c = p[:-2], p[1:-1], p[2:]
        ab, bc, ca = b - a, c - b, a - c
        num = 2.0 * _cross(ab, bc)
        den = np.linalg.norm(ab, axis=1) * np.linalg.norm(bc, axis=1) * np.linalg.norm(ca, axis=1)
        # Left-to-right with the fluid below: a crest turns clockwise (cross < 0).
        return -num / den

    def _mirror_extended(self, m: int) -> NDArray[np.float64]:
        """The points with ``m`` mirror images of their neighbours beyond each end."""
        p = self.points
        flip_x, flip_y = np.array([-1.0, 1.0]), np.array([1.0, -1.0])
        left = p[1 : m + 1][::-1] * (flip_x if self.ends[0] == "left" else flip_y)
        if self.ends[1] == "right":
            shift = np.array([self.width, 0.0])
            right = (p[-m - 1 : -1][::-1] - shift) * flip_x + shift
        else:
            right = p[-m - 1 : -1][::-1] * flip_y
        return np.vstack([left, p, right])

    def resampled(
        self,
        spacing: float | None = None,
        n: int | None = None,
        max_turn: float | None = None,
        refine: float = 4.0,
    ) -> EdgeCurve:
        """The same curve through points equally spaced in arclength (or graded by curvature).

        A cubic spline of ``x(s)``, ``y(s)`` in the chord length ``s`` of the
        mirror-extended polyline (so the curve meets the mirrors at right angles), evaluated
        at ``n`` points or at the number of points that gives chord ``spacing``. Where the
        cubic overshoots (a steep wall next to a mirror pushed across it, or a graph turned
        into a non-graph), the shape-preserving PCHIP interpolant is used instead.

        With ``max_turn`` (radians) and ``spacing``, the local spacing is
        ``min(spacing, max(spacing / refine, max_turn / |kappa|))``: points cluster where the
        curve turns fast (a sharpening trough keeps its tip instead of being cut by one
        remesh after the other), smoothed over one ``spacing`` so the spacing grades.
        """
        from scipy.interpolate import CubicSpline, PchipInterpolator

        m = min(3, len(self.points) - 1)
        ext = self._mirror_extended(m)
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(ext, axis=0), axis=1))])
        keep = np.concatenate([[True], np.diff(s) > 0])
        s, ext = s[keep], ext[keep]
        s0 = s[m]
        s1 = s[-m - 1]
        if n is None:
            if spacing is None:
                raise ValueError("give spacing or n")
            n = max(3, int(np.ceil((s1 - s0) / spacing)) + 1)
        was_graph = self.is_graph()
        was_simple = was_graph or not self.self_intersects()
        tol = 1e-9 * self.width

        def linear(x: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.column_stack([np.interp(x, s, ext[:, 0]), np.interp(x, s, ext[:, 1])])

        # the cubic first; PCHIP where it overshoots; the polyline itself (never a new
        # crossing) where both do, e.g. a steep wall ending at a mirror, which the
        # right-angle end condition would turn into a loop
        for kind in (CubicSpline, PchipInterpolator, None):
            spline = linear if kind is None else kind(s, ext, axis=0)
            # equal spacing in the arclength of the interpolant itself (or in the integral
            # of the point density 1/ds when graded by curvature)
            n_fine = 4 * n if max_turn is None else int(4 * refine) * n
            u = np.linspace(s0, s1, n_fine)
            q = spline(u)
            seg = np.linalg.norm(np.diff(q, axis=0), axis=1)
            su = np.concatenate([[0.0], np.cumsum(seg)])
            if max_turn is None or spacing is None:
                new = spline(np.interp(np.linspace(0.0, su[-1], n), su, u))
            else:
                density = _spacing_density(q, su, spacing, max_turn, refine)
                count = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * seg)])
                m_pts = max(3, int(np.ceil(count[-1])) + 1)
                new = spline(np.interp(np.linspace(0.0, count[-1], m_pts), count, u))
            inside = (
                np.all(new[1:-1, 0] > -tol)
                and np.all(new[1:-1, 0] < self.width + tol)
                and np.all(new[1:-1, 1] > 0.0)
            )
            graph_kept = not was_graph or bool(np.all(np.diff(new[:, 0]) > 0))
            simple_kept = was_graph or not was_simple or not _self_intersects(new)
            if inside and graph_kept and simple_kept:
                break
        new[:, 0] = np.clip(new[:, 0], 0.0, self.width)
        return EdgeCurve(new, self.width, self.ends)

    def length(self) -> float:
        """Length of the polyline."""
        return float(self.arclength()[-1])

    def __repr__(self) -> str:
        ends = "" if self.spans else f", ends={self.ends}"
        return (
            f"EdgeCurve({len(self.points)} points, width={self.width:.6g}, "
            f"y in [{self.y.min():.6g}, {self.y.max():.6g}]{ends})"
        )


def _spacing_density(
    q: NDArray[np.float64],
    su: NDArray[np.float64],
    spacing: float,
    max_turn: float,
    refine: float,
) -> NDArray[np.float64]:
    """Points per unit length along the finely sampled curve ``q`` (arclength ``su``)."""
    t = np.gradient(q, su, axis=0)
    tt = np.gradient(t, su, axis=0)
    kappa = np.abs(t[:, 0] * tt[:, 1] - t[:, 1] * tt[:, 0])
    # smooth the curvature over one spacing (a running maximum, then a mean) so that the
    # spacing grades instead of jumping
    step = max(float(np.median(np.diff(su))), 1e-300)
    w = max(1, int(round(spacing / step)))
    pad = np.pad(kappa, w, mode="edge")
    windows = np.lib.stride_tricks.sliding_window_view(pad, 2 * w + 1)
    kmax = windows.max(axis=1)
    kernel = np.ones(2 * w + 1) / (2 * w + 1)
    ksm = np.convolve(np.pad(kmax, w, mode="edge"), kernel, mode="valid")
    local = np.minimum(spacing, np.maximum(spacing / refine, max_turn / np.maximum(ksm, 1e-300)))
    return 1.0 / local


def _self_intersects(p: NDArray[np.float64]) -> bool:
    """Whether two non-adjacent segments of the polyline ``p`` cross (candidates from a
    k-d tree, then vectorised: :func:`~monolayer.freeboundary.contact.segment_intersections`)."""
    from monolayer.freeboundary.contact import segment_intersections

    return bool(len(segment_intersections(p)))


def _cross(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
