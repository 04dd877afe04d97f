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

Both systems are symmetric positive definite and are reassembled on the moved mesh. How they
are solved (:data:`LINEAR_SOLVERS`):

* ``"direct"`` (the default, also ``"auto"``): refactorise at every solve (umfpack below 1500
  unknowns, sparse Cholesky above), reusing the symbolic factorisation (``Update``);
  ``"sparsecholesky"`` and ``"umfpack"`` force one of the two.
* ``"reuse"``: the factorisation made at the first solve of a step attempt
  (:meth:`FieldSolver.refresh`) preconditions conjugate gradients at the other stages of the
  step, starting from the previous stage's solution; it is refreshed when CG needs more than
  :data:`CG_MAXITER` iterations. The solve depends only on the state at which the step
  starts, so runs stay bit-reproducible and resumable. Measured on Fig. 4(e) (15-28k
  unknowns): 5-7 CG iterations per solve, each a 2.3 ms pair of triangular solves against a
  20 ms refactorisation; the run took 27.6 s against 37.5 s (and 31.8 s against 36.7 s on a
  busier machine), L1 at t = 20 agreeing to 0.3 % (``benchmarks/results/linear_solvers.json``).
  Not the default: its 1e-9 CG tolerance is noise for the time-step convergence studies.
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
LINEAR_SOLVERS = ("auto", "reuse", "direct", "sparsecholesky", "umfpack")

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
        Linear solver from :data:`LINEAR_SOLVERS` (``"auto"`` is ``"direct"``).
    layout : BoundaryLayout
        Free edges and mirror lines (default: the strip's ``edge``, ``left``, ``right``,
        ``bottom``).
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
        self._stale = True  # the next solve factorises (start of a step, new mesh)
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

        p, q = self.Vp.TnT()
        pform = ngs.InnerProduct(ngs.grad(p), ngs.grad(q)) * ngs.dx + Lam**2 * p * q * ngs.dx
        mirror_p = layout.penalty_form(p, q)  # p.nu = 0 on oblique mirror lines
        self.ap = ngs.BilinearForm(pform if mirror_p is None else pform + mirror_p)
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
        if Ca > 0:
            rhs += -Ca * ngs.InnerProduct(ngs.grad(v).Trace() * t, t) * ngs.ds(free)
        self.fu = ngs.LinearForm(rhs)
        self._inv_p = None
        self._inv_u = None
        # the lift p = n on the free edges, with the mirror components zeroed where an
        # edge meets an axis mirror (the normal is along the mirror there)
        mirror_x = ngs.VectorH1(mesh, order=order, dirichletx=layout.dirichlet_x()).FreeDofs()
        mirror_y = ngs.VectorH1(mesh, order=order, dirichlety=layout.dirichlet_y()).FreeDofs()
        self._mirror_x_np = ~bitarray_to_numpy(mirror_x)
        self._mirror_y_np = ~bitarray_to_numpy(mirror_y)
        self._edge = mesh.Boundaries(free)
        self._p_free = bitarray_to_numpy(self.Vp.FreeDofs())

    def refresh(self) -> None:
        """Factorise anew at the next solve (called at the start of every step attempt)."""
        self._stale = True

    def solve(self, capillary_dt: float = 0.0) -> None:
        """Assemble and solve for ``p`` then ``u`` on the current mesh geometry."""
        import ngsolve as ngs

        t0 = time.perf_counter()
        self.ap.Assemble()
        self._tau.Set(float(capillary_dt))
        self.au.Assemble()
        t1 = time.perf_counter()
        direct = not self.reuse or self._stale or self._inv_p is None
        if direct:
            self._factorise()
        t2 = time.perf_counter()
        pv = self.p.vec
        previous = pv.FV().NumPy()[self._p_free].copy() if self.reuse else None
        pv[:] = 0.0
        self.p.Set(self.normal, ngs.BND, definedon=self._edge)  # p = n on the edge: the lift
        pv.FV().NumPy()[self._mirror_x_np] = 0.0
        pv.FV().NumPy()[self._mirror_y_np] = 0.0
        r = pv.CreateVector()
        r.data = -1.0 * (self.ap.mat * pv)  # p = lift + c, A c = -A lift on the free dofs
        if not direct:
            c = pv.CreateVector()
            c[:] = 0.0
            c.FV().NumPy()[self._p_free] = previous  # the previous solve's (same step attempt)
            if self._cg(self.ap.mat, self._inv_p, r, c):
                pv.data += c
            else:  # the kept factorisation is too far from this geometry
                t2 = self._refactorise_timed(t2)
                direct = True
        if direct:
            pv.data += self._inv_p * r
        t3 = time.perf_counter()
        self.fu.Assemble()
        t4 = time.perf_counter()
        uv = self.u.vec
        if direct:
            uv.data = self._inv_u * self.fu.vec
        else:  # from the previous solve's u (same step attempt)
            if not self._cg(self.au.mat, self._inv_u, self.fu.vec, uv):
                t4 = self._refactorise_timed(t4)
                uv.data = self._inv_u * self.fu.vec
        t5 = time.perf_counter()
        self.timings["assemble"] += (t1 - t0) + (t4 - t3)
        self.timings["factorise"] += t2 - t1
        self.timings["solve"] += (t3 - t2) + (t5 - t4)

    def _factorise(self) -> None:
        """Factorise both systems at the current geometry (symbolic analysis reused)."""
        if self._inv_p is None:
            kind = choose_inverse(self.inverse, self.Vu.ndof)
            self._inv_p = self.ap.mat.Inverse(self.Vp.FreeDofs(), kind)
            self._inv_u = self.au.mat.Inverse(self.Vu.FreeDofs(), kind)
        else:
            self._inv_p.Update()
            self._inv_u.Update()
        self._stale = False
        self.counts["factorisations"] += 1

    def _refactorise_timed(self, t_start: float) -> float:
        t = time.perf_counter()
        self._factorise()
        self.timings["factorise"] += time.perf_counter() - t
        return t_start + (time.perf_counter() - t)  # solve time excludes the factorisation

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
