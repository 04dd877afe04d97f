"""Fixed background meshes of the level-set engine: rectangles with named mirror lines.

The tissue :math:`\\Omega = \\{\\phi < 0\\}` is cut out of a rectangle
:math:`[0, W] \\times [0, H]` whose sides are named ``bottom`` (:math:`y = 0`), ``right``
(:math:`x = W`), ``top`` (:math:`y = H`) and ``left`` (:math:`x = 0`). Each side is either a
**mirror line** of the solution or a **far side** that the tissue must not reach:

* a mirror line normal to :math:`\\mathbf e_x` (``left``, ``right``) carries
  :math:`u_x = p_x = 0` and zero tangential stress;
* a mirror line normal to :math:`\\mathbf e_y` (``bottom``) carries :math:`u_y = p_y = 0` and
  zero tangential stress.

:func:`strip` is the paper's half-cell :math:`0 \\le x \\le \\pi/k` (mirrors ``left``,
``right``, ``bottom``; the edge crosses the mesh below ``top``); :func:`quadrant` is the
quarter :math:`x, y \\ge 0` of a disc (mirrors ``left``, ``bottom``). A mesh is made with
netgen at ``maxh = h`` and then refined uniformly ``refinements`` times (every triangle
split in four), so that a sequence of refinements is nested and its mesh sizes halve exactly
(what the convergence studies need).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ngsolve import Mesh

__all__ = ["BackgroundMesh", "rectangle", "strip", "quadrant", "SIDES"]

#: Names of the sides of a background rectangle, and the axis each is normal to.
SIDES = {"bottom": "y", "right": "x", "top": "y", "left": "x"}


@dataclass(frozen=True, eq=False)
class BackgroundMesh:
    """A background rectangle :math:`[0, W]\\times[0, H]` with its mirror lines.

    Attributes
    ----------
    mesh : ngsolve.Mesh
        Triangular mesh of the rectangle, sides named as in :data:`SIDES`.
    width, height : float
        :math:`W, H`.
    h : float
        Mesh size (netgen's ``maxh`` halved at every refinement).
    mirrors : tuple of str
        The sides that are mirror lines; the others are far sides.
    """

    mesh: Mesh
    width: float
    height: float
    h: float
    mirrors: tuple[str, ...]

    @property
    def mirror_x(self) -> str:
        """Regular expression of the mirror sides normal to x (:math:`u_x = p_x = 0`)."""
        return "|".join(s for s in self.mirrors if SIDES[s] == "x")

    @property
    def mirror_y(self) -> str:
        """Regular expression of the mirror sides normal to y (:math:`u_y = p_y = 0`)."""
        return "|".join(s for s in self.mirrors if SIDES[s] == "y")

    @property
    def mirror_pattern(self) -> str:
        """Regular expression of all the mirror sides."""
        return "|".join(self.mirrors)

    @property
    def far(self) -> tuple[str, ...]:
        """The sides that are not mirror lines (the tissue must stay away from them)."""
        return tuple(s for s in SIDES if s not in self.mirrors)

    def __repr__(self) -> str:
        return (
            f"BackgroundMesh({self.width:g} x {self.height:g}, h={self.h:g}, "
            f"{self.mesh.ne} triangles, mirrors={'/'.join(self.mirrors)})"
        )


def rectangle(
    width: float,
    height: float,
    h: float,
    mirrors: tuple[str, ...] = ("left", "right", "bottom"),
    refinements: int = 0,
) -> BackgroundMesh:
    """Mesh the rectangle :math:`[0, W]\\times[0, H]` with named sides.

    Parameters
    ----------
    width, height : float
        :math:`W, H > 0`.
    h : float
        Mesh size of the netgen mesh, before refinement.
    mirrors : tuple of str
        Sides (of :data:`SIDES`) that are mirror lines of the solution.
    refinements : int
        Uniform refinements after meshing (each halves the mesh size).
    """
    import ngsolve as ngs
    from netgen.geom2d import SplineGeometry

    for name, v in (("width", width), ("height", height), ("h", h)):
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    unknown = set(mirrors) - set(SIDES)
    if unknown:
        raise ValueError(f"unknown side(s) {sorted(unknown)}; the sides are {list(SIDES)}")
    if int(refinements) < 0:
        raise ValueError(f"refinements must be >= 0, got {refinements!r}")
    geo = SplineGeometry()
    geo.AddRectangle((0.0, 0.0), (float(width), float(height)), bcs=tuple(SIDES))
    ngmesh = geo.GenerateMesh(maxh=float(h))
    for _ in range(int(refinements)):
        ngmesh.Refine()
    mesh = ngs.Mesh(ngmesh)
    return BackgroundMesh(
        mesh, float(width), float(height), float(h) / 2 ** int(refinements), tuple(mirrors)
    )


def strip(k: float, height: float, h: float, refinements: int = 0) -> BackgroundMesh:
    """The half-cell :math:`[0, \\pi/k]\\times[0, H]` of a strip with wavenumber ``k``.

    Mirror lines :math:`x = 0`, :math:`x = \\pi/k` and :math:`y = 0`; the edge must stay
    below :math:`y = H`.
    """
    if not (math.isfinite(k) and k > 0):
        raise ValueError(f"k must be a finite number > 0, got {k!r}")
    return rectangle(math.pi / k, height, h, ("left", "right", "bottom"), refinements)


def quadrant(size: float, h: float, refinements: int = 0) -> BackgroundMesh:
    """The square :math:`[0, S]^2` for the quarter :math:`x, y \\ge 0` of a disc.

    Mirror lines :math:`x = 0` and :math:`y = 0`; the edge must stay inside :math:`r < S`.
    """
    return rectangle(size, size, h, ("left", "bottom"), refinements)
