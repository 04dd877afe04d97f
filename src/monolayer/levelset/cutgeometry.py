"""The discrete tissue domain cut out of a background mesh by a level-set function.

Given :math:`\\phi` (a CoefficientFunction or a GridFunction on the background mesh), the
domain :math:`\\Omega_h` and its edge :math:`\\Gamma_h` are built as in isoparametric
unfitted FEM (Lehrenfeld 2016, ngsxfem's ``LevelSetMeshAdaptation``):

1. :math:`\\phi` is interpolated into P\\ :sub:`order` (:math:`\\phi_h`) and into P1
   (:math:`\\hat\\phi_h`); the zero level of :math:`\\hat\\phi_h` is straight in every
   element, which makes the cut quadrature exact;
2. a P\\ :sub:`order` deformation :math:`\\Theta_h` of the cut elements maps the zero level
   of :math:`\\hat\\phi_h` onto that of :math:`\\phi_h` (geometry error
   :math:`O(h^{order+1})`), and every integral below is taken on the deformed elements. On
   the mirror lines the deformation is kept tangential (``boundary_tangential``), so the
   edge ends on them;
3. elements are sorted by :math:`\\hat\\phi_h`: *active* (some part in
   :math:`\\Omega_h`), *cut* (crossed by :math:`\\Gamma_h`); the **ghost-penalty facets** are
   the interior facets between two active elements of which at least one is cut.

The discrete outward normal is :math:`\\mathbf n_h = \\nabla\\hat\\phi_h/|\\nabla\\hat\\phi_h|`
evaluated on the deformed elements, i.e. the normal of the curved edge.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from monolayer.levelset._xfem import lsetcurv, xfem
from monolayer.levelset.background import BackgroundMesh

if TYPE_CHECKING:
    from ngsolve import CoefficientFunction, Mesh
    from xfem import CutDifferentialSymbol, FacetPatchDifferentialSymbol

__all__ = ["CutGeometry", "OutsideBackgroundError"]

#: Largest deformation of the isoparametric mapping, relative to the mesh size (ngsxfem's
#: ``threshold``); the deformation is O(h^2) for a resolved edge, far below it.
DEFORMATION_THRESHOLD = 0.1


#: One ``LevelSetMeshAdaptation`` per mesh, order and mirror pattern: building one costs more
#: than computing a deformation with it, and its results are copied out at every use.
_ADAPTATIONS: dict[tuple[int, int, str], tuple[object, object]] = {}


def _adaptation(background: BackgroundMesh, order: int) -> object:
    """The cached (zeroed) ``LevelSetMeshAdaptation`` of a background mesh and order."""
    mesh = background.mesh
    key = (id(mesh), order, background.mirror_pattern)
    cached = _ADAPTATIONS.get(key)
    if cached is None or cached[0] is not mesh:
        adaptation = lsetcurv().LevelSetMeshAdaptation(
            mesh,
            order=order,
            threshold=DEFORMATION_THRESHOLD,
            discontinuous_qn=True,
            boundary_tangential=background.mirror_pattern or False,
        )
        if len(_ADAPTATIONS) > 8:
            _ADAPTATIONS.clear()
        _ADAPTATIONS[key] = cached = (mesh, adaptation)
    adaptation = cached[1]
    adaptation.deform.vec[:] = 0.0  # (as built: no memory of an earlier deformation)
    return adaptation


def _copy(gf: object) -> object:
    import ngsolve as ngs

    out = ngs.GridFunction(gf.space, name=gf.name)
    out.vec.data = gf.vec
    return out


class OutsideBackgroundError(ValueError):
    """The tissue reaches a far side of the background mesh (where no condition holds)."""


@dataclass(eq=False)
class CutGeometry:
    """:math:`\\Omega_h = \\{\\hat\\phi_h\\circ\\Theta_h^{-1} < 0\\}` on a background mesh.

    Parameters
    ----------
    background : BackgroundMesh
        The fixed mesh and its mirror lines.
    phi : ngsolve.CoefficientFunction or ngsolve.GridFunction
        Level-set function, negative in the tissue.
    order : int
        Order of :math:`\\phi_h` and of the deformation :math:`\\Theta_h` (the fields use the
        same order).

    Raises
    ------
    OutsideBackgroundError
        If :math:`\\hat\\phi_h \\le 0` at a vertex of a far side of the background.
    ValueError
        If the tissue is empty.
    """

    background: BackgroundMesh
    phi: CoefficientFunction
    order: int = 2

    def __post_init__(self) -> None:
        import ngsolve as ngs

        X = xfem()
        mesh = self.background.mesh
        self.order = int(self.order)
        if self.order < 1:
            raise ValueError(f"order must be >= 1, got {self.order}")
        adaptation = _adaptation(self.background, self.order)
        # (copies: the adaptation is shared with the next geometry of this mesh)
        self.deformation = _copy(adaptation.CalcDeformation(self.phi))
        self.lset_p1 = _copy(adaptation.lset_p1)
        self._check_far_sides()
        self.cut_info = X.CutInfo(mesh, self.lset_p1)
        self.active = ngs.BitArray(self.cut_info.GetElementsOfType(X.HASNEG))
        self.cut = ngs.BitArray(self.cut_info.GetElementsOfType(X.IF))
        if self.active.NumSet() == 0:
            raise ValueError("the level set is positive everywhere: the tissue is empty")
        self.ghost_facets = X.GetFacetsWithNeighborTypes(
            mesh, a=self.active, b=self.cut, use_and=True
        )

    # --- integration measures and the normal ---------------------------------------------
    @property
    def mesh(self) -> Mesh:
        return self.background.mesh

    @property
    def edge_quadrature(self) -> int:
        """Quadrature order of edge integrals, :math:`2\\,order + 2`."""
        return 2 * self.order + 2

    @property
    def dx(self) -> CutDifferentialSymbol:
        """Volume measure of :math:`\\Omega_h` (cut elements integrated on their part)."""
        X = xfem()
        return X.dCut(
            self.lset_p1, X.NEG, definedonelements=self.active, deformation=self.deformation
        )

    def dx_order(self, order: int) -> CutDifferentialSymbol:
        """:attr:`dx` with quadrature of the given order (for errors of smooth data)."""
        X = xfem()
        return X.dCut(
            self.lset_p1,
            X.NEG,
            order=int(order),
            definedonelements=self.active,
            deformation=self.deformation,
        )

    @property
    def ds(self) -> CutDifferentialSymbol:
        """Line measure of the free edge :math:`\\Gamma_h`, quadrature of order
        :attr:`edge_quadrature` (the mapped edge is not polynomial)."""
        X = xfem()
        return X.dCut(
            self.lset_p1,
            X.IF,
            order=self.edge_quadrature,
            definedonelements=self.cut,
            deformation=self.deformation,
        )

    @property
    def dw(self) -> FacetPatchDifferentialSymbol:
        """Facet-patch measure of the ghost-penalty facets."""
        return xfem().dFacetPatch(definedonelements=self.ghost_facets, deformation=self.deformation)

    @property
    def normal(self) -> CoefficientFunction:
        """:math:`\\mathbf n_h = \\nabla\\hat\\phi_h/|\\nabla\\hat\\phi_h|` (outward on
        the edge)."""
        import ngsolve as ngs

        g = ngs.grad(self.lset_p1)
        return g / ngs.Norm(g)

    def to_reference(self, points: NDArray[np.float64], iterations: int = 3) -> NDArray:
        """:math:`\\Theta_h^{-1}` at physical ``points`` (shape (n, 2)).

        The fields live on the deformed cut elements: the value of a field at the physical
        point :math:`\\mathbf y` is its background GridFunction at
        :math:`\\mathbf z = \\Theta_h^{-1}(\\mathbf y)`, found by the fixed point
        :math:`\\mathbf z \\leftarrow \\mathbf y - \\mathbf d(\\mathbf z)` (:math:`\\mathbf d`
        the deformation, :math:`O(h^{2})` with gradient :math:`O(h)`: each iteration gains
        a factor :math:`O(h)`). Without it a field evaluated on a curved edge is off by
        :math:`|\\mathbf d||\\nabla u| = O(h^2)`.
        """
        from monolayer.levelset.transport import evaluate

        y = np.asarray(points, dtype=float).reshape(-1, 2)
        z = y.copy()
        for _ in range(int(iterations)):
            z = y - evaluate(self.deformation, self.background, z)
        return z

    # --- diagnostics ----------------------------------------------------------------------
    def integrate(self, cf: CoefficientFunction | float, where: str = "domain") -> float:
        """:math:`\\int_{\\Omega_h} f\\,dx` (``where="domain"``) or :math:`\\int_{\\Gamma_h} f\\,ds`
        (``where="edge"``) on the curved geometry."""
        import ngsolve as ngs

        measure = {"domain": self.dx_order(self.edge_quadrature), "edge": self.ds}.get(where)
        if measure is None:
            raise ValueError(f"where must be 'domain' or 'edge', got {where!r}")
        return float(ngs.Integrate(ngs.CF(cf) * measure, self.mesh))

    def area(self) -> float:
        """:math:`|\\Omega_h|`."""
        return self.integrate(1.0, "domain")

    def edge_length(self) -> float:
        """:math:`|\\Gamma_h|`."""
        return self.integrate(1.0, "edge")

    def edge_mode(self, m: int = 0) -> float:
        """Cosine coefficient :math:`L_m` of a strip edge :math:`y = L(x)`, :math:`0 \\le x
        \\le W`.

        With :math:`n_y\\,ds = dx` on a graph,

        .. math::

            L_m = \\frac{2 - \\delta_{m0}}{W}\\int_0^W L(x)\\cos\\frac{m\\pi x}{W}\\,dx
                = \\frac{2 - \\delta_{m0}}{W}\\int_{\\Gamma_h} y\\,n_y
                  \\cos\\frac{m\\pi x}{W}\\,ds,

        so :math:`L_0` is the mean position and, for :math:`L = L_0 + a\\cos kx` on the
        half-cell :math:`W = \\pi/k`, :math:`L_1 = a`.
        """
        import math

        import ngsolve as ngs

        m = int(m)
        if m < 0:
            raise ValueError(f"m must be >= 0, got {m}")
        W = self.background.width
        weight = (1.0 if m == 0 else 2.0) / W
        mode = ngs.cos(m * math.pi * ngs.x / W)
        return weight * self.integrate(ngs.y * self.normal[1] * mode, "edge")

    @property
    def n_active(self) -> int:
        """Number of active elements (those with a part in the tissue)."""
        return int(self.active.NumSet())

    def _check_far_sides(self) -> None:
        bg = self.background
        if not bg.far:
            return
        mesh = bg.mesh
        region = mesh.Boundaries("|".join(bg.far))
        mask = np.array(list(region.Mask()), dtype=bool)
        import ngsolve as ngs

        vertices = {v.nr for el in mesh.Elements(ngs.BND) if mask[el.index] for v in el.vertices}
        values = self.lset_p1.vec.FV().NumPy()[sorted(vertices)]
        if values.size and values.min() <= 0.0:
            raise OutsideBackgroundError(
                f"the tissue reaches a far side ({'/'.join(bg.far)}) of the background mesh "
                f"(min phi there {values.min():.3g}); enlarge the background"
            )

    def __repr__(self) -> str:
        return (
            f"CutGeometry(order={self.order}, {self.n_active} active of {self.mesh.ne} "
            f"triangles, {int(self.cut.NumSet())} cut, {int(self.ghost_facets.NumSet())} "
            f"ghost-penalty facets)"
        )
