"""Polarity and force balance on a cut domain: Nitsche edge condition, ghost penalty.

On :math:`\\Omega_h` (:class:`~monolayer.levelset.cutgeometry.CutGeometry`) with free edge
:math:`\\Gamma_h` and outward normal :math:`\\mathbf n_h`, the fields of the model (paper
eqs. pol, mom, stress)

.. math::

    \\nabla^2\\mathbf p = \\Lambda^2\\mathbf p, \\qquad
    \\nabla\\cdot\\boldsymbol\\sigma - \\beta\\mathbf u + \\mathbf p = 0, \\qquad
    \\boldsymbol\\sigma = \\nabla\\mathbf u + \\nabla\\mathbf u^T - \\alpha\\,\\mathbf p\\mathbf p,

    \\mathbf p = \\mathbf n, \\quad
    \\boldsymbol\\sigma\\cdot\\mathbf n = -\\mathrm{Ca}\\,\\kappa\\,\\mathbf n
    \\quad \\text{on}\\ \\Gamma,

with the mirror lines of the background (:math:`u_x = p_x = 0` on lines normal to x,
:math:`u_y = p_y = 0` on lines normal to y, zero tangential stress: all natural but the
normal components, which are strong Dirichlet conditions) are discretised with P\\ :sub:`k`
elements of the background mesh restricted to the active elements.

**Polarity** (one scalar problem per component, :math:`g = n_{h,i}`): find :math:`p_i` with

.. math::

    \\int_{\\Omega_h} \\nabla p_i\\cdot\\nabla q + \\Lambda^2 p_i q
    - \\int_{\\Gamma_h} (\\partial_n p_i\\, q + \\partial_n q\\, p_i)
    + \\frac{\\lambda_N}{h}\\int_{\\Gamma_h} p_i q
    + \\gamma_p\\Big(\\frac{1}{h^2} + \\Lambda^2\\Big) \\sum_{F} \\int_{\\omega_F}
      [\\![p_i]\\!]_F [\\![q]\\!]_F
    = - \\int_{\\Gamma_h}\\partial_n q\\, g + \\frac{\\lambda_N}{h}\\int_{\\Gamma_h} g q

(symmetric Nitsche, :math:`\\lambda_N =` ``nitsche`` :math:`\\cdot k^2`). The last term on
the left is the *direct* (patch) ghost penalty: on the patch :math:`\\omega_F` of the two
elements sharing a ghost-penalty facet :math:`F`, :math:`[\\![q]\\!]_F` is the difference of
the polynomials of the two elements, both extended to the whole patch. It makes the system
as well conditioned as on a fitted mesh however small the cut parts are.

**Force balance**: find :math:`\\mathbf u` with

.. math::

    \\int_{\\Omega_h} 2\\,\\varepsilon(\\mathbf u):\\varepsilon(\\mathbf v)
      + \\beta\\,\\mathbf u\\cdot\\mathbf v
    + \\gamma_u\\Big(\\frac{2}{h^2} + \\beta\\Big)\\sum_F\\int_{\\omega_F}
      [\\![\\mathbf u]\\!]_F\\cdot[\\![\\mathbf v]\\!]_F
    = \\int_{\\Omega_h} \\mathbf p\\cdot\\mathbf v
      + \\alpha\\,(\\mathbf p\\mathbf p):\\nabla\\mathbf v
    - \\mathrm{Ca}\\int_{\\Gamma_h} \\nabla_\\Gamma\\cdot\\mathbf v\\,ds .

The edge is traction-free but for the tension, so no Nitsche term is needed. The tension
uses :math:`\\kappa\\mathbf n = -\\Delta_\\Gamma\\mathbf x`:
:math:`\\int_\\Gamma\\kappa\\mathbf n\\cdot\\mathbf v = \\int_\\Gamma \\nabla_\\Gamma\\mathbf x :
\\nabla_\\Gamma\\mathbf v = \\int_\\Gamma \\nabla_\\Gamma\\cdot\\mathbf v`, with
:math:`\\nabla_\\Gamma\\cdot\\mathbf v = \\operatorname{tr}\\nabla\\mathbf v -
\\mathbf n\\cdot(\\nabla\\mathbf v)\\mathbf n`; the end-point terms vanish where the edge meets a
mirror line at a right angle (:math:`v` normal to the mirror is zero there). The tension is
explicit (taken on the current edge); a time stepper that needs it implicitly adds
:math:`\\mathrm{Ca}\\,\\tau\\int_\\Gamma\\nabla_\\Gamma\\mathbf u:\\nabla_\\Gamma\\mathbf v`.

Parameters: :data:`NITSCHE` = 10 (times :math:`k^2`), :data:`GHOST_PENALTY` = 0.1 for both
problems. Both systems are symmetric positive definite on the active free dofs and are
solved by sparse Cholesky.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from monolayer.levelset.background import BackgroundMesh
from monolayer.levelset.cutgeometry import CutGeometry
from monolayer.parameters import Parameters

if TYPE_CHECKING:
    from ngsolve import BilinearForm, CoefficientFunction, FESpace, GridFunction

__all__ = [
    "CutFields",
    "CutFieldSolver",
    "FieldReuse",
    "solve_fields",
    "NITSCHE",
    "GHOST_PENALTY",
]

#: Nitsche penalty of the polarity's edge condition, :math:`\lambda_N/k^2`.
NITSCHE = 10.0
#: Ghost-penalty coefficient :math:`\gamma_p = \gamma_u`.
GHOST_PENALTY = 0.1


@dataclass(eq=False)
class CutFields:
    """The polarity and velocity on a cut domain, with edge diagnostics.

    Attributes
    ----------
    geometry : CutGeometry
    params : Parameters
    px, py : ngsolve.GridFunction
        Components of :math:`\\mathbf p` (scalar P\\ :sub:`k` on the background mesh; only
        the active dofs are meaningful).
    u : ngsolve.GridFunction
        :math:`\\mathbf u` (vector P\\ :sub:`k`).
    ndof : dict
        Active free unknowns of each system (``"p"`` is per component).
    timings : dict
        Wall times [s] of ``"assemble"`` and ``"solve"``.
    """

    geometry: CutGeometry
    params: Parameters
    px: GridFunction
    py: GridFunction
    u: GridFunction
    ndof: dict[str, int] = field(default_factory=dict)
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def p(self) -> CoefficientFunction:
        """:math:`\\mathbf p = (p_x, p_y)` as a CoefficientFunction."""
        import ngsolve as ngs

        return ngs.CF((self.px, self.py))

    @property
    def normal_velocity(self) -> CoefficientFunction:
        """:math:`u_n = \\mathbf u\\cdot\\mathbf n_h` (meaningful on the edge)."""
        return self.u * self.geometry.normal

    def edge_mean(self, cf: CoefficientFunction) -> float:
        """Mean of ``cf`` over the edge, :math:`|\\Gamma_h|^{-1}\\int_{\\Gamma_h} f\\,ds`."""
        g = self.geometry
        return g.integrate(cf, "edge") / g.edge_length()

    def mean_normal_velocity(self) -> float:
        """:math:`|\\Gamma_h|^{-1}\\int_{\\Gamma_h}\\mathbf u\\cdot\\mathbf n\\,ds`: the edge
        speed of a flat front or of a disc."""
        return self.edge_mean(self.normal_velocity)

    def edge_speed_mode(self, m: int = 1) -> float:
        """Cosine coefficient :math:`c_m` of the edge's vertical speed on a strip.

        For an edge :math:`y = L(x, t)` over :math:`0 \\le x \\le W`,
        :math:`\\partial_t L = \\sqrt{1 + L_x^2}\\,u_n`, so

        .. math::

            c_m = \\frac{2 - \\delta_{m0}}{W}\\int_0^W \\partial_t L\\,\\cos\\frac{m\\pi x}{W}\\,dx
                = \\frac{2 - \\delta_{m0}}{W}\\int_{\\Gamma_h} u_n \\cos\\frac{m\\pi x}{W}\\,ds .

        For :math:`L = L_0 + a\\cos kx` (:math:`W = \\pi/k`), :math:`c_0` is the flat
        speed :math:`u_0(L_0) + O(a^2)` and :math:`c_1 = \\omega(k, L_0)\\,a + O(a^3)`, the
        linear theory's growth rate (``monolayer.linear.growth_rate``).
        """
        import ngsolve as ngs

        m = int(m)
        if m < 0:
            raise ValueError(f"m must be >= 0, got {m}")
        W = self.geometry.background.width
        weight = (1.0 if m == 0 else 2.0) / W
        mode = ngs.cos(m * math.pi * ngs.x / W)
        return weight * self.geometry.integrate(self.normal_velocity * mode, "edge")

    def l2_error(
        self, cf: CoefficientFunction, exact: CoefficientFunction, order: int = 8
    ) -> float:
        """:math:`\\|f - f_{exact}\\|_{L^2(\\Omega_h)}` with quadrature of order ``order``."""
        import ngsolve as ngs

        g = self.geometry
        d = cf - exact
        return math.sqrt(abs(ngs.Integrate(ngs.InnerProduct(d, d) * g.dx_order(order), g.mesh)))

    def __repr__(self) -> str:
        return (
            f"CutFields({self.params}, order={self.geometry.order}, "
            f"ndof p={self.ndof.get('p')}, u={self.ndof.get('u')})"
        )


class FieldReuse:
    """Assembled systems and factorisations kept between field solves on one background.

    Successive geometries of a run often have the same active elements, cut elements and
    ghost-penalty facets (the edge moves by less than an element): the matrices then have
    the same sparsity, and the systems are reassembled on the new geometry into the same
    matrices and refactorised numerically (``Update`` of the sparse Cholesky
    factorisations), without the symbolic analysis and without rebuilding the spaces and
    forms. The forms are built on private copies of the geometry's P1 level set and
    deformation, so no geometry or result given out is changed afterwards. Any change of the
    element sets, of the parameters or of the order builds everything anew.

    Attributes
    ----------
    reused, built : int
        Solves that reused the kept systems, and solves that built them.
    """

    def __init__(self) -> None:
        self._key: tuple | None = None
        self._system: _System | None = None
        self.reused = 0
        self.built = 0

    def system(self, solver: CutFieldSolver) -> tuple[_System, bool]:
        """The system for ``solver``'s geometry and whether it is a reused one."""
        import numpy as np

        g = solver.geometry
        key = (
            id(g.mesh),
            g.order,
            solver.params,
            solver.nitsche,
            solver.ghost_penalty,
            np.array(list(g.active), dtype=bool).tobytes(),
            np.array(list(g.cut), dtype=bool).tobytes(),
            np.array(list(g.ghost_facets), dtype=bool).tobytes(),
        )
        if self._system is not None and key == self._key and self._system.mesh is g.mesh:
            self._system.shadow.lset_p1.vec.data = g.lset_p1.vec
            self._system.shadow.deformation.vec.data = g.deformation.vec
            self.reused += 1
            return self._system, True
        self._key = key
        self._system = _System(solver, _shadow(g))
        self.built += 1
        return self._system, False

    def __repr__(self) -> str:
        return f"FieldReuse({self.reused} solves reused, {self.built} built)"


def _shadow(geometry: CutGeometry) -> CutGeometry:
    """A copy of ``geometry`` with its own P1 level set, deformation and element sets."""
    import ngsolve as ngs

    shadow = object.__new__(CutGeometry)
    shadow.background = geometry.background
    shadow.phi = geometry.phi
    shadow.order = geometry.order
    for name in ("lset_p1", "deformation"):
        gf = getattr(geometry, name)
        copy = ngs.GridFunction(gf.space, name=gf.name)
        copy.vec.data = gf.vec
        setattr(shadow, name, copy)
    for name in ("active", "cut", "ghost_facets"):
        setattr(shadow, name, ngs.BitArray(getattr(geometry, name)))
    return shadow


class _System:
    """Spaces, forms, solution vectors and (once factorised) inverses on a geometry."""

    def __init__(self, solver: CutFieldSolver, g: CutGeometry) -> None:
        import ngsolve as ngs

        from monolayer.levelset._xfem import xfem

        X = xfem()
        self.shadow = g
        self.mesh = mesh = g.mesh
        bg = g.background
        order = g.order
        P = solver.params
        Lam, beta, alpha, Ca = P.Lambda, P.beta, P.alpha, P.Ca
        h = ngs.specialcf.mesh_size
        n = g.normal
        dx, ds, dw = g.dx, g.ds, g.dw

        def restricted(space: FESpace) -> BilinearForm:
            return X.RestrictedBilinearForm(
                space,
                element_restriction=g.active,
                facet_restriction=g.ghost_facets,
                check_unused=False,
            )

        # polarity: one matrix, two Dirichlet sets (the mirrors normal to x, to y)
        self.V = V = ngs.H1(mesh, order=order, dgjumps=True)
        p, q = V.TnT()
        self.ap = ap = restricted(V)
        ap += (ngs.grad(p) * ngs.grad(q) + Lam**2 * p * q) * dx
        ap += (-(ngs.grad(p) * n) * q - (ngs.grad(q) * n) * p + solver.nitsche / h * p * q) * ds
        ap += solver.ghost_penalty * (1.0 / h**2 + Lam**2) * (p - p.Other()) * (q - q.Other()) * dw
        self.fp = []
        self.free_p = []
        self.pcomps = []
        for i, mirrors in enumerate((bg.mirror_x, bg.mirror_y)):
            Vi = ngs.H1(mesh, order=order, dirichlet=mirrors, dgjumps=True)
            fp = ngs.LinearForm(V)
            fp += (-(ngs.grad(q) * n) * n[i] + solver.nitsche / h * n[i] * q) * ds
            self.fp.append(fp)
            self.free_p.append(X.GetDofsOfElements(Vi, g.active) & Vi.FreeDofs())
            self.pcomps.append(ngs.GridFunction(V, name=f"p{'xy'[i]}"))
        pcf = ngs.CF((self.pcomps[0], self.pcomps[1]))

        # force balance
        self.Vu = Vu = ngs.VectorH1(
            mesh, order=order, dirichletx=bg.mirror_x, dirichlety=bg.mirror_y, dgjumps=True
        )
        u, v = Vu.TnT()
        self.au = au = restricted(Vu)
        eps_u, eps_v = ngs.Sym(ngs.grad(u)), ngs.Sym(ngs.grad(v))
        au += (2.0 * ngs.InnerProduct(eps_u, eps_v) + beta * u * v) * dx
        au += solver.ghost_penalty * (2.0 / h**2 + beta) * (u - u.Other()) * (v - v.Other()) * dw
        self.fu = fu = ngs.LinearForm(Vu)
        rhs = pcf * v
        if alpha != 0:
            rhs += alpha * ngs.InnerProduct(ngs.OuterProduct(pcf, pcf), ngs.grad(v))
        fu += rhs * dx
        if Ca > 0:
            gv = ngs.grad(v)
            div_gamma = ngs.Trace(gv) - ngs.InnerProduct(gv * n, n)
            fu += -Ca * div_gamma * ds
        self.free_u = X.GetDofsOfElements(Vu, g.active) & Vu.FreeDofs()
        self.u = ngs.GridFunction(Vu, name="u")
        self.inv_p: list = []
        self.inv_u = None

    def solve(self, reuse: bool, timings: dict[str, float]) -> None:
        """Assemble and solve both systems (refactorising the kept inverses if ``reuse``)."""
        t0 = time.perf_counter()
        self.ap.Assemble()
        for fp in self.fp:
            fp.Assemble()
        t1 = time.perf_counter()
        if reuse and self.inv_p:
            for inv in self.inv_p:
                inv.Update()
        else:
            self.inv_p = [self.ap.mat.Inverse(free, "sparsecholesky") for free in self.free_p]
        for gf, inv, fp in zip(self.pcomps, self.inv_p, self.fp, strict=True):
            gf.vec.data = inv * fp.vec
        t2 = time.perf_counter()
        self.au.Assemble()
        self.fu.Assemble()
        t3 = time.perf_counter()
        if reuse and self.inv_u is not None:
            self.inv_u.Update()
        else:
            self.inv_u = self.au.mat.Inverse(self.free_u, "sparsecholesky")
        self.u.vec.data = self.inv_u * self.fu.vec
        t4 = time.perf_counter()
        timings["assemble"] += (t1 - t0) + (t3 - t2)
        timings["solve"] += (t2 - t1) + (t4 - t3)


class CutFieldSolver:
    """Assemble and solve the polarity and force balance on a :class:`CutGeometry`.

    Parameters
    ----------
    geometry : CutGeometry
        The cut domain (its order is the order of the fields).
    params : Parameters
        :math:`\\Lambda, \\beta, \\alpha, \\mathrm{Ca}`.
    nitsche : float
        :math:`\\lambda_N/k^2` of the polarity's Nitsche term.
    ghost_penalty : float
        :math:`\\gamma_p = \\gamma_u`.
    reuse : FieldReuse, optional
        Systems kept from the previous solve (of any solver given the same object): reused
        when the element sets are the same (:class:`FieldReuse`). The results are the same
        to rounding.
    """

    def __init__(
        self,
        geometry: CutGeometry,
        params: Parameters,
        nitsche: float = NITSCHE,
        ghost_penalty: float = GHOST_PENALTY,
        reuse: FieldReuse | None = None,
    ) -> None:
        if not isinstance(params, Parameters):
            raise TypeError(f"params must be a monolayer.Parameters, got {type(params).__name__}")
        if not (nitsche > 0 and ghost_penalty > 0):
            raise ValueError("nitsche and ghost_penalty must be > 0")
        self.geometry = geometry
        self.params = params
        self.nitsche = float(nitsche) * geometry.order**2
        self.ghost_penalty = float(ghost_penalty)
        self.reuse = reuse

    def solve(self) -> CutFields:
        """Solve for :math:`\\mathbf p` then :math:`\\mathbf u` (see the module docstring)."""
        import ngsolve as ngs

        timings = {"assemble": 0.0, "solve": 0.0}
        t0 = time.perf_counter()
        if self.reuse is None:
            system, reused = _System(self, self.geometry), False
        else:
            system, reused = self.reuse.system(self)
        timings["assemble"] += time.perf_counter() - t0
        system.solve(reused, timings)
        out = []
        for gf in (*system.pcomps, system.u):  # (copies: a kept system is solved again)
            copy = ngs.GridFunction(gf.space, name=gf.name)
            copy.vec.data = gf.vec
            out.append(copy)
        ndof = {
            "px": int(system.free_p[0].NumSet()),
            "py": int(system.free_p[1].NumSet()),
            "u": int(system.free_u.NumSet()),
        }
        ndof["p"] = max(ndof["px"], ndof["py"])
        return CutFields(self.geometry, self.params, out[0], out[1], out[2], ndof, timings)


def solve_fields(
    params: Parameters,
    background: BackgroundMesh,
    phi: CoefficientFunction,
    order: int = 2,
    nitsche: float = NITSCHE,
    ghost_penalty: float = GHOST_PENALTY,
) -> CutFields:
    """Polarity and velocity of the tissue :math:`\\{\\phi < 0\\}` on a background mesh.

    Builds the isoparametric :class:`CutGeometry` of order ``order`` and solves the
    problems of the module docstring with P\\ :sub:`order` elements.

    Parameters
    ----------
    params : Parameters
        Dimensionless parameters (:math:`\\mathrm{Ca} \\ge 0`).
    background : BackgroundMesh
        Fixed mesh with its mirror lines (:func:`~monolayer.levelset.background.strip`,
        :func:`~monolayer.levelset.background.quadrant`).
    phi : ngsolve.CoefficientFunction or ngsolve.GridFunction
        Level-set function, negative in the tissue (:mod:`monolayer.levelset.levelset`).
    order : int
        Polynomial order of the fields and of the geometry.

    Returns
    -------
    CutFields

    Examples
    --------
    >>> from monolayer import Parameters
    >>> from monolayer.levelset import background, flat_front, solve_fields
    >>> bg = background.strip(k=10.0, height=1.5, h=0.1)
    >>> f = solve_fields(Parameters(0, 0, 0), bg, flat_front(1.03))
    >>> round(f.mean_normal_velocity(), 5)    # u0(L0) = L0^2/6
    0.17682
    """
    return CutFieldSolver(
        CutGeometry(background, phi, order), params, nitsche, ghost_penalty
    ).solve()
