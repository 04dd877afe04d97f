"""Weak forms of the polarity and force-balance problems on the current domain.

Polarity (paper eqn pol and the edge condition of eqn stress):

.. math::

    \\nabla^2 \\mathbf p = \\Lambda^2 \\mathbf p \\ \\text{in}\\ \\Omega, \\qquad
    \\mathbf p = \\mathbf n \\ \\text{on the edge}, \\qquad
    p_y = 0 \\ (y = 0), \\qquad p_x = 0 \\ (x = 0, \\pi/k),

weakly :math:`\\int_\\Omega \\nabla\\mathbf p : \\nabla\\mathbf q + \\Lambda^2 \\mathbf p
\\cdot\\mathbf q = 0` with the Dirichlet data imposed strongly (component-wise on the mirrors).

Force balance (paper eqn mom, :math:`\\sigma = \\nabla u + \\nabla u^T - \\alpha pp`,
:math:`f = -\\beta u + p`, edge traction :math:`\\sigma n = -\\mathrm{Ca}\\,\\kappa n`):

.. math::

    \\int_\\Omega 2\\,\\varepsilon(\\mathbf u):\\varepsilon(\\mathbf v) + \\beta\\,\\mathbf u
    \\cdot \\mathbf v = \\int_\\Omega \\mathbf p\\cdot\\mathbf v + \\alpha\\,(\\mathbf p
    \\mathbf p):\\nabla \\mathbf v
    - \\mathrm{Ca}\\int_{\\text{edge}} \\nabla_s \\mathbf x : \\nabla_s \\mathbf v \\, ds,

using :math:`\\kappa \\mathbf n = -\\Delta_s \\mathbf x` (the end terms vanish: :math:`v_x = 0`
on the mirrors, which the edge meets at right angles), with :math:`u_y = 0` on
:math:`y = 0` and :math:`u_x = 0` on :math:`x = 0, \\pi/k`. With
``capillary_dt = tau > 0`` the edge term is taken at :math:`\\mathbf x + \\tau \\mathbf u`
(semi-implicit surface tension), which adds :math:`\\mathrm{Ca}\\,\\tau\\int \\nabla_s
\\mathbf u:\\nabla_s\\mathbf v\\,ds` to the left-hand side.

Both systems are symmetric positive definite and are reassembled on the moved mesh. The
polarity components decouple on meshes without oblique mirror lines: one scalar P2 system,
factorised once per component (:class:`FieldSolver`). How the systems are solved
(:data:`LINEAR_SOLVERS`):

* ``"reuse"`` (the default): the factorisation made at the first solve of a step attempt
  (:meth:`FieldSolver.refresh`) preconditions conjugate gradients at the other solves of the
  step, starting from the previous solve's solution; it is refreshed when CG needs more than
  :data:`CG_MAXITER` iterations. The solve depends only on the state at which the step
  starts, so runs stay bit-reproducible and resumable. Measured on Fig. 4(e) (15-28k
  unknowns): 5-7 CG iterations per solve, each a 2.3 ms pair of triangular solves against a
  20-30 ms refactorisation; with ``abm4`` (two evaluations a step) every step is one
  refactorisation and one CG solve. The CG tolerance :data:`CG_TOL` = 1e-9 (relative, of
  the preconditioned residual) is below the time-step errors of the convergence studies
  (``tests/test_linear_solvers.py``: the same run as ``"direct"`` to 1e-7).
* ``"direct"`` (also ``"auto"``): refactorise at every solve (umfpack below 1500 unknowns,
  sparse Cholesky above), reusing the symbolic factorisation (``Update``);
  ``"sparsecholesky"`` and ``"umfpack"`` force one of the two.

Measured alternatives that lost (``benchmarks/results/linear_solvers.md``): CG with
NGSolve's BDDC preconditioner is slower than the direct path at every size from 7e2 to
1.8e5 unknowns; MKL PARDISO (the ``mkl`` wheel) refactorised the 18k-unknown systems in
24-27 ms against 28-31 ms for sparse Cholesky, but its solves took 8-12 ms against 3 ms.
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.layout import STRIP_LAYOUT, BoundaryLayout
from monolayer.parameters import Parameters

__all__ = [
    "FieldSolver",
    "bitarray_to_numpy",
    "LINEAR_SOLVERS",
    "choose_inverse",
    "pcg",
    "CG_MAXITER",
    "CG_TOL",
]

# Direct solvers of NGSolve by name. Measured here (P2 vector Laplacian, one refactorisation
# with the symbolic analysis reused): sparsecholesky has a fixed ~25 ms overhead but scales
# well (40 ms at 4k dofs, 0.19 s at 15k); umfpack takes 1.5 ms at 260 dofs, 0.34 s at 4k.
LINEAR_SOLVERS = ("reuse", "auto", "direct", "sparsecholesky", "umfpack")

#: Conjugate gradients preconditioned by a kept factorisation (``"reuse"``): relative
#: tolerance of the preconditioned residual, and the iteration count beyond which the
#: factorisation is refreshed at the current geometry.
CG_TOL = 1e-9
CG_MAXITER = 12


def deterministic_threads() -> None:
    """Run NGSolve's sparse factorisations on one thread, so that runs are reproducible.

    Measured: with NGSolve's default thread pool, ``sparsecholesky`` gives results that
    differ in the last bits from one process (and one factorisation update) to the next;
    two runs of the same configuration then split at the first remesh (netgen sees
    slightly different edge points) and end up to 3 % apart in L1 at the end of Fig. 4(e).
    With one thread every solve is bit-identical, and on this 2-core machine no slower.
    """
    import ngsolve as ngs

    global _THREADS_SET
    if not _THREADS_SET:  # GetNumThreads() says 1 before, yet the factorisation is threaded
        ngs.SetNumThreads(1)
        _THREADS_SET = True


_THREADS_SET = False


def choose_inverse(name: str, ndof: int) -> str:
    """The direct factorisation of a solver name: umfpack below 1500 unknowns, else
    sparsecholesky (unless the name is one of the two)."""
    if name not in LINEAR_SOLVERS:
        raise ValueError(f"unknown linear solver {name!r}; choose one of {LINEAR_SOLVERS}")
    if name in ("sparsecholesky", "umfpack"):
        return name
    return "umfpack" if ndof < 1500 else "sparsecholesky"


def pcg(mat, pre, rhs, x, tol: float = CG_TOL, maxiter: int = CG_MAXITER) -> int | None:  # noqa: ANN001
    """Preconditioned conjugate gradients for ``mat x = rhs`` from ``x`` (updated in place).

    ``pre`` is an approximate inverse on the free dofs (zero on the Dirichlet ones, which
    keep the values of ``x``). Returns the iterations, or ``None`` when the preconditioned
    residual did not fall below ``tol`` (relative) within ``maxiter``.
    """
    import ngsolve as ngs

    r = rhs.CreateVector()
    r.data = rhs - mat * x
    z = r.CreateVector()
    z.data = pre * r
    d = z.CreateVector()
    d.data = z
    rz = ngs.InnerProduct(r, z)
    if rz == 0.0:
        return 0
    # relative to the preconditioned right-hand side, not to the first residual: a good
    # starting guess (the previous stage's solution) then saves iterations
    zb = rhs.CreateVector()
    zb.data = pre * rhs
    goal = tol * tol * abs(ngs.InnerProduct(rhs, zb))
    if abs(rz) <= goal:
        return 0
    q = r.CreateVector()
    for it in range(1, maxiter + 1):
        q.data = mat * d
        step = rz / ngs.InnerProduct(d, q)
        x.data += step * d
        r.data -= step * q
        z.data = pre * r
        rz_new = ngs.InnerProduct(r, z)
        if abs(rz_new) <= goal:
            return it
        d.data = z + (rz_new / rz) * d
        rz = rz_new
    return None


class FieldSolver:
    """Polarity and velocity on one (possibly deformed) mesh.

    Parameters
    ----------
    mesh : ngsolve.Mesh
        Mesh with the boundaries named in ``layout``.
    params : Parameters
        Dimensionless groups (Lambda, beta, alpha, Ca).
    order : int
        Polynomial order of ``p`` and ``u``.
    inverse : str
        Linear solver from :data:`LINEAR_SOLVERS` (``"auto"`` is ``"direct"``; the
        configuration's default is ``"reuse"``).
    layout : BoundaryLayout
        Free edges and mirror lines (default: the strip's ``edge``, ``left``, ``right``,
        ``bottom``).

    Notes
    -----
    Without oblique mirror lines the polarity equation does not couple the components of
    :math:`\\mathbf p`: each solves :math:`-\\nabla^2 p_i + \\Lambda^2 p_i = 0` with its own
    Dirichlet set (the free edges and the mirror lines normal to :math:`e_i`), so one scalar
    P2 matrix is assembled and factorised once per component. Measured at 18k unknowns
    (Fig. 4e at t = 16): assembly 5.5 ms against 10.8 ms for the vector form, whose sparsity
    pattern also holds the zero blocks between components, and two refactorisations of 8 ms
    against one of 31 ms.
    """

    def __init__(  # noqa: ANN001
        self,
        mesh,
        params: Parameters,
        order: int = 2,
        inverse: str = "auto",
        layout: BoundaryLayout = STRIP_LAYOUT,
    ) -> None:
        import ngsolve as ngs

        deterministic_threads()
        self.mesh = mesh
        self.params = params
        self.order = int(order)
        self.inverse = inverse
        choose_inverse(inverse, 0)
        self.reuse = inverse == "reuse"
        self.timings = {"assemble": 0.0, "factorise": 0.0, "solve": 0.0}
        self.counts = {"factorisations": 0, "cg_solves": 0, "cg_iterations": 0}
        self.layout = layout
        free = layout.free_names
        self.Vp = ngs.VectorH1(
            mesh,
            order=order,
            dirichletx=layout.dirichlet_x(free),
            dirichlety=layout.dirichlet_y(free),
        )
        self.Vu = ngs.VectorH1(
            mesh, order=order, dirichletx=layout.dirichlet_x(), dirichlety=layout.dirichlet_y()
        )
        self.p = ngs.GridFunction(self.Vp, name="p")
        self.u = ngs.GridFunction(self.Vu, name="u")
        n = ngs.specialcf.normal(2)
        self.normal = n
        t = ngs.CoefficientFunction((-n[1], n[0]))
        Lam, beta, alpha, Ca = params.Lambda, params.beta, params.alpha, params.Ca

        # polarity: component-wise scalar systems (one matrix, one Dirichlet set each), or
        # the vector system where an oblique mirror's penalty couples the components
        self.scalar_polarity = not layout.oblique
        if self.scalar_polarity:
            Vs = ngs.H1(mesh, order=order)
            p, q = Vs.TnT()
            self.ap = ngs.BilinearForm(ngs.grad(p) * ngs.grad(q) * ngs.dx + Lam**2 * p * q * ngs.dx)
            self._p_systems = [
                (f"p{c}", ngs.H1(mesh, order=order, dirichlet=layout.join(free, *mirrors)))
                for c, mirrors in (("x", layout.mirror_x), ("y", layout.mirror_y))
            ]
            self._p_systems = [(name, V.FreeDofs()) for name, V in self._p_systems]
            self._p_masks = [bitarray_to_numpy(free) for _, free in self._p_systems]
            self._ns = Vs.ndof
            self._ps = [ngs.GridFunction(Vs).vec for _ in range(2)]  # lift, correction
        else:
            p, q = self.Vp.TnT()
            pform = ngs.InnerProduct(ngs.grad(p), ngs.grad(q)) * ngs.dx
            pform += Lam**2 * p * q * ngs.dx
            mirror_p = layout.penalty_form(p, q)  # p.nu = 0 on oblique mirror lines
            self.ap = ngs.BilinearForm(pform if mirror_p is None else pform + mirror_p)
            self._p_systems = [("p", self.Vp.FreeDofs())]
            self._p_masks = [bitarray_to_numpy(self.Vp.FreeDofs())]
        u, v = self.Vu.TnT()
        self._tau = ngs.Parameter(0.0)
        form = 2 * ngs.InnerProduct(ngs.Sym(ngs.grad(u)), ngs.Sym(ngs.grad(v))) * ngs.dx
        if beta > 0:
            form += beta * u * v * ngs.dx
        if Ca > 0:
            gu = ngs.grad(u).Trace() * t
            gv = ngs.grad(v).Trace() * t
            form += Ca * self._tau * ngs.InnerProduct(gu, gv) * ngs.ds(free)
        mirror_u = layout.penalty_form(u, v)
        if mirror_u is not None:
            form += mirror_u
        self.au = ngs.BilinearForm(form)
        rhs = self.p * v * ngs.dx
        if alpha != 0:
            pp = ngs.OuterProduct(self.p, self.p)
            rhs += alpha * ngs.InnerProduct(pp, ngs.grad(v)) * ngs.dx
        # the edge tension at x + shift (shift: an edge displacement, zero unless given)
        self.shift = ngs.GridFunction(ngs.VectorH1(mesh, order=order), name="shift")
        self._shifted = False
        if Ca > 0:
            gv = ngs.grad(v).Trace() * t
            rhs += -Ca * ngs.InnerProduct(gv, t) * ngs.ds(free)
            gz = ngs.grad(self.shift).Trace() * t
            rhs += -Ca * ngs.InnerProduct(gv, gz) * ngs.ds(free)
        self.fu = ngs.LinearForm(rhs)
        self._inv: dict[str, object] = {}
        self._fresh: set[str] = set()  # systems factorised in the current step attempt
        # the lift p = n on the free edges, with the mirror components zeroed where an
        # edge meets an axis mirror (the normal is along the mirror there)
        mirror_x = ngs.VectorH1(mesh, order=order, dirichletx=layout.dirichlet_x()).FreeDofs()
        mirror_y = ngs.VectorH1(mesh, order=order, dirichlety=layout.dirichlet_y()).FreeDofs()
        self._mirror_x_np = ~bitarray_to_numpy(mirror_x)
        self._mirror_y_np = ~bitarray_to_numpy(mirror_y)
        self._edge = mesh.Boundaries(free)

    def refresh(self) -> None:
        """Factorise anew at the next solve (called at the start of every step attempt)."""
        self._fresh = set()

    def solve(
        self,
        capillary_dt: float = 0.0,
        shift: NDArray[np.float64] | None = None,
        polarity: bool = True,
    ) -> None:
        """Assemble and solve for ``p`` then ``u`` on the current mesh geometry.

        Parameters
        ----------
        capillary_dt : float
            :math:`\\tau`: the edge tension is taken at :math:`\\mathbf x + \\tau\\mathbf u`
            (adds :math:`\\mathrm{Ca}\\,\\tau\\int\\nabla_s\\mathbf u:\\nabla_s\\mathbf v\\,ds`
            to the force balance).
        shift : array, optional
            Coefficients of an edge displacement :math:`\\mathbf z` in the P2 vector space
            of the mesh (the ALE displacement's): the tension is taken at
            :math:`\\mathbf x + \\mathbf z + \\tau\\mathbf u`, adding
            :math:`-\\mathrm{Ca}\\int\\nabla_s\\mathbf z:\\nabla_s\\mathbf v\\,ds` to the
            right-hand side (ignored at ``Ca = 0``).
        polarity : bool
            Solve for ``p`` (``False``: keep ``p``, solved on this same geometry before).
        """
        t0 = time.perf_counter()
        if polarity:
            self.ap.Assemble()
        self._tau.Set(float(capillary_dt))
        self.au.Assemble()
        t1 = time.perf_counter()
        self.timings["assemble"] += t1 - t0
        if polarity:
            self._solve_polarity()
        t2 = time.perf_counter()
        if self.params.Ca > 0 and (shift is not None or self._shifted):
            arr = self.shift.vec.FV().NumPy()
            arr[:] = 0.0 if shift is None else shift
            self._shifted = shift is not None
        self.fu.Assemble()
        self.timings["assemble"] += time.perf_counter() - t2
        uv = self.u.vec  # (CG starts from the previous solve's u)
        self._solve_system("u", self.au.mat, self.Vu.FreeDofs(), self.fu.vec, uv)

    def _solve_polarity(self) -> None:
        """``p = lift + c`` with ``A c = -A lift`` on the free dofs (per component)."""
        import ngsolve as ngs

        pv = self.p.vec
        parr = pv.FV().NumPy()
        previous = parr.copy() if self.reuse else None
        pv[:] = 0.0
        self.p.Set(self.normal, ngs.BND, definedon=self._edge)  # p = n on the edge: the lift
        parr[self._mirror_x_np] = 0.0
        parr[self._mirror_y_np] = 0.0
        mat = self.ap.mat
        if not self.scalar_polarity:
            ((name, free),) = self._p_systems
            r = pv.CreateVector()
            r.data = -1.0 * (mat * pv)
            c = pv.CreateVector()
            c[:] = 0.0
            if previous is not None:  # the previous solve's p on the free dofs (CG's start)
                c.FV().NumPy()[:] = np.where(self._p_masks[0], previous, 0.0)
            self._solve_system(name, mat, free, r, c)
            pv.data += c
            return
        ns = self._ns
        lift, c = self._ps
        for i, (name, free) in enumerate(self._p_systems):
            part = slice(i * ns, (i + 1) * ns)
            lift.FV().NumPy()[:] = parr[part]
            r = lift.CreateVector()
            r.data = -1.0 * (mat * lift)
            carr = c.FV().NumPy()
            carr[:] = 0.0 if previous is None else np.where(self._p_masks[i], previous[part], 0.0)
            self._solve_system(name, mat, free, r, c)
            parr[part] += carr

    def _solve_system(self, name: str, mat, free, rhs, x) -> None:  # noqa: ANN001
        """``x = mat^{-1} rhs`` on the free dofs ``free`` (zero elsewhere).

        ``"direct"``: refactorise (symbolic analysis reused). ``"reuse"``: factorise at the
        first solve of a step attempt, then CG from ``x`` preconditioned by that
        factorisation, refactorising when CG needs more than :data:`CG_MAXITER` iterations.
        """
        t0 = time.perf_counter()
        inv = self._inv.get(name)
        if self.reuse and inv is not None and name in self._fresh:
            if self._cg(mat, inv, rhs, x):
                self.timings["solve"] += time.perf_counter() - t0
                return
        t1 = time.perf_counter()
        if inv is None:
            inv = self._inv[name] = mat.Inverse(free, choose_inverse(self.inverse, self.Vu.ndof))
        else:
            inv.Update()
        self._fresh.add(name)
        self.counts["factorisations"] += 1
        t2 = time.perf_counter()
        x.data = inv * rhs
        self.timings["factorise"] += t2 - t1
        self.timings["solve"] += (t1 - t0) + (time.perf_counter() - t2)

    def _cg(self, mat, pre, rhs, x) -> bool:  # noqa: ANN001
        iterations = pcg(mat, pre, rhs, x)
        self.counts["cg_solves"] += 1
        if iterations is None:
            self.counts["cg_iterations"] += CG_MAXITER
            return False
        self.counts["cg_iterations"] += iterations
        return True


def bitarray_to_numpy(bits) -> NDArray[np.bool_]:  # noqa: ANN001
    """An :class:`ngsolve.BitArray` as a boolean NumPy array."""
    return np.array(list(bits), dtype=bool)
