"""Shapes of the monolayer: the strip of the paper, discs and rings (islands with a hole).

A geometry says which domain a run starts from and which symmetry it keeps:

* :class:`Strip` ``(k)``: the half-cell :math:`0 \\le x \\le \\pi/k` below the edge
  :math:`y = 1 - L_{1,0}\\cos kx`, mirror lines :math:`x = 0, \\pi/k` and :math:`y = 0`
  (the paper's domain; ``Simulation(params, k)`` is the shorthand).
* :class:`Disc` ``(R0, m)``: an island :math:`r < R(\\theta)`. With ``m`` the run keeps the
  m-fold mirror symmetry and solves on the wedge :math:`0 \\le \\theta \\le \\pi/m` (mirror
  lines :math:`\\theta = 0` and :math:`\\theta = \\pi/m`), 1/(2m) of the disc; ``m=None`` is
  the whole disc (no symmetry, for random edges).
* :class:`Ring` ``(R_in, R_out, m)``: an annulus :math:`R_{in}(\\theta) < r < R_{out}(\\theta)`
  with an outer free edge and a hole's free edge.

The initial outer edge of a disc or ring is

.. math::

    R(\\theta, 0) = R_0 + a\\cos(m\\theta) + \\sum_j a_j \\cos(j m \\theta)

(``amplitude`` :math:`a`, ``modes`` :math:`\\{j: a_j\\}`; with ``m=None`` the modes are
:math:`a_n\\cos n\\theta` and random modes have random phases). The hole starts circular.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["Strip", "Disc", "Ring", "Geometry", "GeometryError", "geometry_from_table"]


class GeometryError(ValueError):
    """A geometry that cannot be built (bad radii, symmetry or perturbation)."""


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise GeometryError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise GeometryError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def _symmetry(m: Any) -> int | None:
    if m is None:
        return None
    if isinstance(m, bool) or not isinstance(m, int | np.integer) or int(m) < 1:
        raise GeometryError(f"m must be a positive integer (or None: no symmetry), got {m!r}")
    return int(m)


@dataclass(frozen=True)
class Strip:
    """The paper's strip: half-cell :math:`0 \\le x \\le \\pi/k` below the edge.

    Parameters
    ----------
    k : float
        Wavenumber of the perturbation (> 0); the cell is half a wavelength wide.
    """

    k: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", _positive("k", self.k))

    kind = "strip"

    @property
    def width(self) -> float:
        return math.pi / self.k

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "strip", "k": self.k}


class _Round:
    """What discs and rings share: the symmetry wedge and the outer edge's perturbation."""

    m: int | None

    @property
    def sector(self) -> float:
        """Opening angle of the computational wedge: :math:`\\pi/m`, or :math:`2\\pi`."""
        return 2.0 * math.pi if self.m is None else math.pi / self.m

    @property
    def mirror_angles(self) -> tuple[float, float] | None:
        """Angles of the two mirror lines (through the origin), ``None`` for the whole disc."""
        return None if self.m is None else (0.0, math.pi / self.m)

    @property
    def copies(self) -> int:
        """How many wedges make the whole shape (2m, or 1)."""
        return 1 if self.m is None else 2 * self.m

    def perturbation(
        self,
        amplitude: float,
        modes: Mapping[int, float] | None,
        random_modes: int,
        random_amplitude: float,
        seed: int | None,
    ):  # noqa: ANN202 - a function of theta
        """The initial edge's radial perturbation :math:`\\delta R(\\theta)` (a function)."""
        m = self.m
        if m is None and amplitude != 0:
            raise GeometryError(
                f"amplitude = {amplitude!r} seeds the mode cos(m theta) of an m-fold symmetric "
                "shape; the whole shape (m = None, [geometry] m = 0) has no such mode: set "
                "amplitude = 0 and give modes = {n: a_n} or random_modes"
            )
        extra = dict(modes or {})
        for j in extra:
            if int(j) != j or j < 1:
                raise GeometryError(f"mode numbers must be integers >= 1, got {j!r}")
        rng = np.random.default_rng(seed)
        cos_terms: dict[int, float] = {}
        sin_terms: dict[int, float] = {}
        if m is not None:
            cos_terms[m] = float(amplitude)
            for j, a in extra.items():
                cos_terms[int(j) * m] = cos_terms.get(int(j) * m, 0.0) + float(a)
            for j in range(1, random_modes + 1):
                n = j * m
                cos_terms[n] = cos_terms.get(n, 0.0) + float(rng.normal(0.0, random_amplitude))
        else:
            for n, a in extra.items():
                cos_terms[int(n)] = float(a)
            for n in range(1, random_modes + 1):
                a, b = rng.normal(0.0, random_amplitude, size=2)
                cos_terms[n] = cos_terms.get(n, 0.0) + float(a)
                sin_terms[n] = float(b)

        def delta(theta: NDArray[np.float64]) -> NDArray[np.float64]:
            out = np.zeros_like(theta)
            for n, a in cos_terms.items():
                out += a * np.cos(n * theta)
            for n, b in sin_terms.items():
                out += b * np.sin(n * theta)
            return out

        return delta


@dataclass(frozen=True)
class Disc(_Round):
    """A circular island of radius ``R0``, solved on the wedge of its m-fold symmetry.

    Parameters
    ----------
    R0 : float
        Initial (mean) radius, > 0.
    m : int, optional
        Mirror symmetry kept by the run: the wedge :math:`0 \\le \\theta \\le \\pi/m`;
        ``amplitude`` perturbs the edge by :math:`\\cos m\\theta`. ``None`` (default) is the
        whole disc.
    """

    R0: float
    m: int | None = None

    kind = "disc"

    def __post_init__(self) -> None:
        object.__setattr__(self, "R0", _positive("R0", self.R0))
        object.__setattr__(self, "m", _symmetry(self.m))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "disc", "R0": self.R0, "m": self.m}


@dataclass(frozen=True)
class Ring(_Round):
    """An annulus (an island with a hole), solved on the wedge of its m-fold symmetry.

    Parameters
    ----------
    R_in, R_out : float
        Initial radii of the hole's edge and of the outer edge, ``0 < R_in < R_out``.
    m : int, optional
        Mirror symmetry (as for :class:`Disc`); the perturbation is on the outer edge.
    """

    R_in: float
    R_out: float
    m: int | None = None

    kind = "ring"

    def __post_init__(self) -> None:
        r_in, r_out = _positive("R_in", self.R_in), _positive("R_out", self.R_out)
        if r_in >= r_out:
            raise GeometryError(
                f"a ring needs R_in < R_out, got R_in = {r_in:g}, R_out = {r_out:g}"
            )
        object.__setattr__(self, "R_in", r_in)
        object.__setattr__(self, "R_out", r_out)
        object.__setattr__(self, "m", _symmetry(self.m))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "ring", "R_in": self.R_in, "R_out": self.R_out, "m": self.m}


Geometry = Strip | Disc | Ring


def geometry_from_table(table: Mapping[str, Any], k: float | None = None) -> Geometry:
    """A geometry from a ``[geometry]`` table (``kind = "strip" | "disc" | "ring"``)."""
    kind = table.get("kind", "strip")
    m = table.get("m", 0)
    m = None if m in (0, None) else m
    if kind == "strip":
        return Strip(table.get("k", k))
    if kind == "disc":
        return Disc(table.get("R0"), m)
    if kind == "ring":
        return Ring(table.get("R_in"), table.get("R_out"), m)
    raise GeometryError(f'kind must be "strip", "disc" or "ring", got {kind!r}')
