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

Both systems are symmetric positive definite; they are reassembled on the moved mesh and
refactorised with sparse Cholesky reusing the symbolic factorisation (``Update``).
"""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from monolayer.parameters import Parameters

__all__ = ["FieldSolver", "bitarray_to_numpy", "LINEAR_SOLVERS", "choose_inverse"]

# Direct solvers of NGSolve by name. Measured here (P2 vector Laplacian, one refactorisation
# with the symbolic analysis reused): sparsecholesky has a fixed ~25 ms overhead but scales
# well (40 ms at 4k dofs, 0.19 s at 15k); umfpack takes 1.5 ms at 260 dofs, 0.34 s at 4k.
LINEAR_SOLVERS = ("auto", "sparsecholesky", "umfpack")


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
    """Resolve ``"auto"`` to umfpack below 1500 unknowns and sparsecholesky above."""
    if name not in LINEAR_SOLVERS:
        raise ValueError(f"unknown linear solver {name!r}; choose one of {LINEAR_SOLVERS}")
    if name == "auto":
        return "umfpack" if ndof < 1500 else "sparsecholesky"
    return name


class FieldSolver:
    """Polarity and velocity on one (possibly deformed) mesh.

    Parameters
    ----------
    mesh : ngsolve.Mesh
        Mesh with boundaries ``bottom``, ``left``, ``right``, ``edge``.
    params : Parameters
        Dimensionless groups (Lambda, beta, alpha, Ca).
    order : int
        Polynomial order of ``p`` and ``u``.
    inverse : str
        Direct solver from :data:`LINEAR_SOLVERS` (``"auto"`` picks by size).
    """

    def __init__(  # noqa: ANN001
        self, mesh, params: Parameters, order: int = 2, inverse: str = "auto"
    ) -> None:
        import ngsolve as ngs

        deterministic_threads()
        self.mesh = mesh
        self.params = params
        self.order = int(order)
        self.inverse = inverse
        choose_inverse(inverse, 0)
        self.timings = {"assemble": 0.0, "factorise": 0.0, "solve": 0.0}
        self.Vp = ngs.VectorH1(
            mesh, order=order, dirichletx="left|right|edge", dirichlety="bottom|edge"
        )
        self.Vu = ngs.VectorH1(mesh, order=order, dirichletx="left|right", dirichlety="bottom")
        self.p = ngs.GridFunction(self.Vp, name="p")
        self.u = ngs.GridFunction(self.Vu, name="u")
        n = ngs.specialcf.normal(2)
        self.normal = n
        t = ngs.CoefficientFunction((-n[1], n[0]))
        Lam, beta, alpha, Ca = params.Lambda, params.beta, params.alpha, params.Ca

        p, q = self.Vp.TnT()
        self.ap = ngs.BilinearForm(
            ngs.InnerProduct(ngs.grad(p), ngs.grad(q)) * ngs.dx + Lam**2 * p * q * ngs.dx
        )
        u, v = self.Vu.TnT()
        self._tau = ngs.Parameter(0.0)
        form = 2 * ngs.InnerProduct(ngs.Sym(ngs.grad(u)), ngs.Sym(ngs.grad(v))) * ngs.dx
        if beta > 0:
            form += beta * u * v * ngs.dx
        if Ca > 0:
            gu = ngs.grad(u).Trace() * t
            gv = ngs.grad(v).Trace() * t
            form += Ca * self._tau * ngs.InnerProduct(gu, gv) * ngs.ds("edge")
        self.au = ngs.BilinearForm(form)
        rhs = self.p * v * ngs.dx
        if alpha != 0:
            pp = ngs.OuterProduct(self.p, self.p)
            rhs += alpha * ngs.InnerProduct(pp, ngs.grad(v)) * ngs.dx
        if Ca > 0:
            rhs += -Ca * ngs.InnerProduct(ngs.grad(v).Trace() * t, t) * ngs.ds("edge")
        self.fu = ngs.LinearForm(rhs)
        self._inv_p = None
        self._inv_u = None
        mirror = ngs.VectorH1(mesh, order=order, dirichletx="left|right").FreeDofs()
        self._mirror_x_np = ~bitarray_to_numpy(mirror)
        self._edge = mesh.Boundaries("edge")

    def solve(self, capillary_dt: float = 0.0) -> None:
        """Assemble and solve for ``p`` then ``u`` on the current mesh geometry."""
        import ngsolve as ngs

        t0 = time.perf_counter()
        self.ap.Assemble()
        self._tau.Set(float(capillary_dt))
        self.au.Assemble()
        t1 = time.perf_counter()
        if self._inv_p is None:
            kind = choose_inverse(self.inverse, self.Vu.ndof)
            self._inv_p = self.ap.mat.Inverse(self.Vp.FreeDofs(), kind)
            self._inv_u = self.au.mat.Inverse(self.Vu.FreeDofs(), kind)
        else:
            self._inv_p.Update()
            self._inv_u.Update()
        t2 = time.perf_counter()
        pv = self.p.vec
        pv[:] = 0.0
        self.p.Set(self.normal, ngs.BND, definedon=self._edge)
        pv.FV().NumPy()[self._mirror_x_np] = 0.0
        r = pv.CreateVector()
        r.data = -1.0 * (self.ap.mat * pv)
        pv.data += self._inv_p * r
        t3 = time.perf_counter()
        self.fu.Assemble()
        t4 = time.perf_counter()
        self.u.vec.data = self._inv_u * self.fu.vec
        t5 = time.perf_counter()
        self.timings["assemble"] += (t1 - t0) + (t4 - t3)
        self.timings["factorise"] += t2 - t1
        self.timings["solve"] += (t3 - t2) + (t5 - t4)


def bitarray_to_numpy(bits) -> NDArray[np.bool_]:  # noqa: ANN001
    """An :class:`ngsolve.BitArray` as a boolean NumPy array."""
    return np.array(list(bits), dtype=bool)
