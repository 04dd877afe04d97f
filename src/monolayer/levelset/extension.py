"""Extension of the velocity off the tissue onto the whole background mesh.

The level set is transported by a velocity :math:`\\mathbf w` defined everywhere
(:mod:`~monolayer.levelset.transport`) whose normal component on the edge is the tissue's,
:math:`\\mathbf w\\cdot\\mathbf n = \\mathbf u\\cdot\\mathbf n` on :math:`\\Gamma`. The
discrete :math:`\\mathbf u` already lives on every active element, i.e. a layer of cut
elements beyond the edge, smoothly (the ghost penalty controls its jumps of derivatives
there); it is kept on those dofs and continued harmonically over the rest of the background:

.. math::

    -\\nabla^2\\mathbf w = 0 \\ \\text{off the active elements}, \\qquad
    \\mathbf w = \\mathbf u_h \\ \\text{on the active dofs},

with the mirror conditions (:math:`w_x = 0` on lines normal to x, :math:`w_y = 0` on lines
normal to y) and natural conditions on the far sides. :math:`\\mathbf w` is continuous and
P\\ :sub:`k`, equal to :math:`\\mathbf u_h` on the edge; it does not keep the level set a
distance function (redistancing does, :mod:`~monolayer.levelset.redistance`).
"""

from __future__ import annotations

from monolayer.levelset._xfem import xfem
from monolayer.levelset.fields import CutFields

__all__ = ["extend_velocity"]


def extend_velocity(fields: CutFields):  # noqa: ANN201 (ngsolve.GridFunction)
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
