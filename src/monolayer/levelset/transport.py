"""Transport of the level-set function: a semi-Lagrangian step on nodal P2 values.

The edge moves with the normal velocity :math:`\\mathbf u\\cdot\\mathbf n` (eq. kinematic);
with a velocity :math:`\\mathbf w` defined on the whole background (the velocity extended off
the tissue, :mod:`~monolayer.levelset.extension`) the level-set function is transported by

.. math::

    \\partial_t\\phi + \\mathbf w\\cdot\\nabla\\phi = 0,

whose zero level moves with :math:`\\mathbf w\\cdot\\mathbf n = \\mathbf u\\cdot\\mathbf n`.
The step is semi-Lagrangian: :math:`\\phi` is constant along characteristics, so at every
node :math:`\\mathbf x_i` of the P2 space (vertices and edge midpoints)

.. math::

    \\phi^{n+1}(\\mathbf x_i) = \\phi^n(\\mathbf X_i), \\qquad
    \\mathbf X_i = \\mathbf x_i - \\tfrac{\\Delta t}{2}\\big(\\mathbf w^{n+1}(\\mathbf x_i)
      + \\mathbf w^n(\\mathbf x_i - \\Delta t\\,\\mathbf w^{n+1}(\\mathbf x_i))\\big)

(the trapezoidal rule on the characteristic through :math:`\\mathbf x_i` backwards in time,
second order in :math:`\\Delta t`; with :math:`\\mathbf w^{n+1} = \\mathbf w^n` it is
Heun's method in the frozen field), and :math:`\\phi^{n+1}` is the P2 interpolant of these
values. It is unconditionally stable; its error is :math:`O(\\Delta t^2)` from the
characteristics plus :math:`O(h^3)` per step from the interpolation. Departure points
outside the background are reflected across mirror lines (:math:`\\phi` is even across
them) and clamped onto far sides.

NGSolve's P2 basis is hierarchical (vertex hats and edge bubbles), so nodal values are
converted: the coefficient of the bubble of edge :math:`e` is
:math:`(\\phi(\\mathbf m_e) - \\tfrac12(\\phi_a + \\phi_b))/b_e(\\mathbf m_e)`, with the
bubble's value :math:`b_e(\\mathbf m_e)` at the midpoint measured once per mesh.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from monolayer.levelset.background import SIDES, BackgroundMesh

if TYPE_CHECKING:
    from ngsolve import CoefficientFunction, GridFunction

__all__ = ["NodalP2", "evaluate", "semi_lagrangian_step"]


class NodalP2:
    """Nodal values of the P2 space ``H1(mesh, order=2)`` of a background mesh.

    Attributes
    ----------
    space : ngsolve.H1
        The (hierarchical) P2 space.
    nodes : ndarray, shape (n_vertices + n_edges, 2)
        Vertices, then edge midpoints, in the order of :meth:`values` and :meth:`set`.
    """

    def __init__(self, background: BackgroundMesh) -> None:
        import ngsolve as ngs

        mesh = background.mesh
        self.background = background
        self.space = ngs.H1(mesh, order=2)
        V = self.space
        vertices = np.array([v.point for v in mesh.vertices], dtype=float)
        # (a refined mesh keeps its coarse edges, without elements or dofs: skipped)
        edges = [(e, V.GetDofNrs(e)) for e in mesh.edges]
        edges = [(e, d) for e, d in edges if len(d) == 1]
        ends = np.array([[v.nr for v in e.vertices] for e, _ in edges], dtype=int)
        self._ends = ends
        self.nodes = np.vstack([vertices, 0.5 * (vertices[ends[:, 0]] + vertices[ends[:, 1]])])
        self._vdofs = np.array([V.GetDofNrs(v)[0] for v in mesh.vertices], dtype=int)
        self._edofs = np.array([d[0] for _, d in edges], dtype=int)
        if len(self._vdofs) + len(self._edofs) != V.ndof:
            raise RuntimeError("the P2 space has dofs that are neither vertex nor edge dofs")
        probe = ngs.GridFunction(V)
        probe.vec[:] = 0.0
        probe.vec.FV().NumPy()[self._edofs] = 1.0
        mid = self.nodes[len(vertices) :]
        self._bubble = probe(mesh(mid[:, 0], mid[:, 1])).ravel()
        if np.any(np.abs(self._bubble) < 1e-12):
            raise RuntimeError("an edge bubble vanishes at its midpoint: not a P2 H1 space")

    @property
    def n_vertices(self) -> int:
        return len(self._vdofs)

    def set(self, gf: GridFunction, values: NDArray[np.float64]) -> None:
        """Make ``gf`` (on :attr:`space`) the P2 interpolant of nodal ``values``."""
        values = np.asarray(values, dtype=float)
        nv = self.n_vertices
        vv, vm = values[:nv], values[nv:]
        arr = gf.vec.FV().NumPy()
        arr[self._vdofs] = vv
        linear = 0.5 * (vv[self._ends[:, 0]] + vv[self._ends[:, 1]])
        arr[self._edofs] = (vm - linear) / self._bubble

    def nodal_values(self, gf: GridFunction) -> NDArray[np.float64]:
        """Values of a GridFunction on :attr:`space` at :attr:`nodes`, from its coefficients
        (the inverse of :meth:`set`; no point location)."""
        arr = gf.vec.FV().NumPy()
        vv = arr[self._vdofs]
        linear = 0.5 * (vv[self._ends[:, 0]] + vv[self._ends[:, 1]])
        return np.concatenate([vv, linear + arr[self._edofs] * self._bubble])

    def values(self, cf: CoefficientFunction) -> NDArray[np.float64]:
        """Values of a CoefficientFunction (or GridFunction) at :attr:`nodes`.

        A GridFunction on a P2 H1 space of the mesh (numbered like :attr:`space`) is read
        from its coefficients (:meth:`nodal_values`, no point location); anything else is
        evaluated at the nodes.
        """
        if self.owns(cf):
            return self.nodal_values(cf)
        return evaluate(cf, self.background, self.nodes)

    def owns(self, cf: object) -> bool:
        """Whether ``cf`` is a GridFunction on a scalar P2 H1 space numbered like
        :attr:`space` (its nodal values are then :meth:`nodal_values`)."""
        import ngsolve as ngs

        if not isinstance(cf, ngs.GridFunction):
            return False
        V = cf.space
        return (
            V.type == "h1ho"
            and V.ndof == self.space.ndof
            and V.globalorder == 2
            and V.mesh == self.space.mesh
            and cf.dim == 1
        )

    def interpolate(self, cf: CoefficientFunction) -> GridFunction:
        """The P2 interpolant of ``cf`` at the nodes, as a new GridFunction."""
        import ngsolve as ngs

        gf = ngs.GridFunction(self.space, name="phi")
        self.set(gf, self.values(cf))
        return gf


def _fold(points: NDArray[np.float64], background: BackgroundMesh) -> NDArray[np.float64]:
    """Reflect points across the mirror sides and clamp them onto the far sides."""
    pts = np.array(points, dtype=float, copy=True)
    W, H = background.width, background.height
    for side in SIDES:
        axis = 0 if SIDES[side] == "x" else 1
        bound = 0.0 if side in ("left", "bottom") else (W if axis == 0 else H)
        c = pts[:, axis]
        outside = c < bound if bound == 0.0 else c > bound
        if side in background.mirrors:
            c[outside] = 2.0 * bound - c[outside]
    # anything still outside (far sides, or reflected past the opposite side): clamp
    eps = 1e-12 * max(W, H)
    pts[:, 0] = np.clip(pts[:, 0], eps, W - eps)
    pts[:, 1] = np.clip(pts[:, 1], eps, H - eps)
    return pts


def evaluate(
    cf: CoefficientFunction, background: BackgroundMesh, points: NDArray[np.float64]
) -> NDArray:
    """Values of ``cf`` at ``points`` (shape (n, 2)), folded into the background rectangle.

    Returns shape (n,) for a scalar, (n, d) for a d-vector.
    """
    pts = _fold(np.asarray(points, dtype=float).reshape(-1, 2), background)
    mesh = background.mesh
    values = np.asarray(cf(mesh(pts[:, 0], pts[:, 1])))
    return values[:, 0] if values.ndim == 2 and values.shape[1] == 1 else values


def semi_lagrangian_step(
    nodal: NodalP2,
    phi: GridFunction,
    w_old: CoefficientFunction,
    w_new: CoefficientFunction,
    dt: float,
    band: float | None = None,
) -> GridFunction:
    """:math:`\\phi^{n+1}` from :math:`\\phi^n` by the trapezoidal characteristic.

    Parameters
    ----------
    nodal : NodalP2
        Nodes of the P2 space of ``phi``.
    phi : ngsolve.GridFunction
        :math:`\\phi^n` on ``nodal.space`` (unchanged).
    w_old, w_new : ngsolve.CoefficientFunction
        Vector velocities :math:`\\mathbf w^n` and :math:`\\mathbf w^{n+1}` on the whole
        background; ``w_new = w_old`` gives Heun's method on the frozen field (the
        predictor of :class:`~monolayer.levelset.evolution.LevelSetEvolution`).
    dt : float
        Step.
    band : float, optional
        Transport only the nodes with :math:`|\\phi^n| <` ``band`` (the others keep their
        values): with :math:`\\phi` a distance clipped at ``band`` and :math:`\\mathbf w`
        extended over the band, this changes nothing within the band's reach
        (``docs/levelset.md``). By default every node.

    Returns
    -------
    ngsolve.GridFunction
        :math:`\\phi^{n+1}`, the P2 interpolant of :math:`\\phi^n` at the departure points.
    """
    import ngsolve as ngs

    bg = nodal.background
    x = nodal.nodes
    values = nodal.values(phi)
    moving = slice(None) if band is None else np.flatnonzero(np.abs(values) < band)
    x = x[moving]
    wn1 = evaluate(w_new, bg, x)
    foot = x - dt * wn1
    wn = evaluate(w_old, bg, foot)
    departure = x - 0.5 * dt * (wn1 + wn)
    new = values.copy()
    new[moving] = evaluate(phi, bg, departure)
    out = ngs.GridFunction(nodal.space, name="phi")
    nodal.set(out, new)
    return out
