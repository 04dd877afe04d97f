"""Extension of the velocity off the tissue onto the whole background mesh.

The level set is transported by a velocity :math:`\\mathbf w` defined everywhere
(:mod:`~monolayer.levelset.transport`) whose normal component on the edge is the tissue's,
:math:`\\mathbf w\\cdot\\mathbf n = \\mathbf u\\cdot\\mathbf n` on :math:`\\Gamma`. Two
extensions:

* :func:`extend_velocity` (**closest point**, the one the time stepper uses): with
  :math:`\\phi` a signed distance, the closest edge point of :math:`\\mathbf x` is
  :math:`\\mathbf x - \\phi\\nabla\\phi`, and

  .. math::

      \\mathbf w(\\mathbf x_i) = \\mathbf u_h(\\mathbf x_i - \\phi(\\mathbf x_i)
      \\nabla\\phi(\\mathbf x_i))

  at every P2 node, :math:`\\mathbf w` the P2 interpolant of these values; :math:`\\mathbf
  u_h` is evaluated through the inverse of the isoparametric deformation
  (:meth:`CutGeometry.to_reference`), without which the extension is wrong by
  :math:`O(h^2)` on a curved edge. The extension is
  constant along normals, so it keeps a distance function a distance function and is as
  smooth across the edge as :math:`\\mathbf u_h` along it; the components normal to the
  mirror lines are set to zero on them.
* :func:`extend_harmonic`: :math:`\\mathbf u_h` kept on the active dofs (the ghost penalty
  makes it a smooth continuation one layer of elements beyond the edge) and continued by
  :math:`-\\nabla^2\\mathbf w = 0` over the rest of the background (mirror conditions,
  natural conditions on the far sides). Its gradient jumps where the active elements end,
  and transport by it folds those kinks into :math:`\\phi`: measured, the flat front then
  lags the base flow by an error that grows with the number of steps (``docs/levelset.md``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from monolayer.levelset._xfem import xfem
from monolayer.levelset.fields import CutFields
from monolayer.levelset.transport import NodalP2, evaluate

if TYPE_CHECKING:
    from ngsolve import CoefficientFunction, GridFunction

__all__ = ["extend_velocity", "extend_harmonic"]


def extend_velocity(
    fields: CutFields, nodal: NodalP2, phi: GridFunction, band: float | None = None
) -> CoefficientFunction:
    """Closest-point extension :math:`\\mathbf w(\\mathbf x) = \\mathbf u_h(\\mathbf x -
    \\phi\\nabla\\phi)` (module docstring), as a vector CoefficientFunction of two P2
    GridFunctions on ``nodal.space``.

    With ``band``, only at the nodes with :math:`|\\phi| <` ``band`` (zero elsewhere): the
    transport of the nodes within the band needs no more (``docs/levelset.md``).
    """
    import ngsolve as ngs

    bg = nodal.background
    values = nodal.values(phi)
    inside = slice(None) if band is None else np.flatnonzero(np.abs(values) < band)
    x = nodal.nodes[inside]
    grad = evaluate(ngs.grad(phi), bg, x)
    foot = x - values[inside, None] * grad
    u = np.zeros((len(nodal.nodes), 2))
    u[inside] = evaluate(fields.u, bg, fields.geometry.to_reference(foot))
    x = nodal.nodes
    tol = 1e-12 * max(bg.width, bg.height)
    on = {
        "left": np.abs(x[:, 0]) < tol,
        "right": np.abs(x[:, 0] - bg.width) < tol,
        "bottom": np.abs(x[:, 1]) < tol,
        "top": np.abs(x[:, 1] - bg.height) < tol,
    }
    for side in bg.mirrors:
        u[on[side], 0 if side in ("left", "right") else 1] = 0.0
    comps = []
    for i in range(2):
        gf = ngs.GridFunction(nodal.space, name=f"w{'xy'[i]}")
        nodal.set(gf, u[:, i])
        comps.append(gf)
    return ngs.CF((comps[0], comps[1]))


def extend_harmonic(fields: CutFields) -> GridFunction:
    """:math:`\\mathbf w`: ``fields.u`` on the active dofs, harmonic elsewhere."""
    import ngsolve as ngs

    g = fields.geometry
    bg = g.background
    mesh = g.mesh
    V = ngs.VectorH1(mesh, order=g.order, dirichletx=bg.mirror_x, dirichlety=bg.mirror_y)
    if V.ndof != fields.u.space.ndof:
        raise RuntimeError("the extension space does not number its dofs like u's")
    active = xfem().GetDofsOfElements(V, g.active)
    w = ngs.GridFunction(V, name="w")
    w.vec.data = fields.u.vec
    free = V.FreeDofs() & ~active
    if free.NumSet() == 0:
        return w
    a, v = V.TnT()
    form = ngs.BilinearForm(ngs.InnerProduct(ngs.grad(a), ngs.grad(v)) * ngs.dx).Assemble()
    r = w.vec.CreateVector()
    r.data = -1.0 * (form.mat * w.vec)
    w.vec.data += form.mat.Inverse(free, "sparsecholesky") * r
    return w
