"""Arbitrary Lagrangian-Eulerian motion of the mesh.

The discrete state is the displacement :math:`\\mathbf d` of the free edge from the reference
mesh, held as the degrees of freedom of a ``VectorH1`` field of the element order on the
``edge`` boundary (vertex and high-order edge coefficients, so the curved edge is represented
exactly in that space). The edge moves with the kinematic condition (paper eqn kinematic)

.. math::

    \\partial_t \\mathbf x_s = (\\mathbf u\\cdot\\mathbf n)\\,\\mathbf n,

tangential motion being free (pure normal motion keeps the nodes of a nearly flat front in
place; remeshing restores spacing when the edge stretches). The rate is the boundary
interpolation of :math:`(\\mathbf u\\cdot\\mathbf n)\\mathbf n` into the trace space. Interior
nodes follow by harmonic extension on the reference mesh,

.. math::

    -\\nabla\\cdot(c\\,\\nabla \\mathbf d) = 0, \\quad \\mathbf d = \\mathbf d_{\\text{edge}}
    \\ \\text{on the edge}, \\quad d_x = 0 \\ (x = 0, \\pi/k), \\quad d_y = 0 \\ (y = 0),

(mirror nodes slide along the mirrors), with :math:`c = 1/h` stiffening the small elements
near the edge. The displaced mesh is used through ``mesh.SetDeformation`` (isoparametric).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.equations import bitarray_to_numpy

__all__ = ["ALEMotion"]


class ALEMotion:
    """Edge displacement state, harmonic extension and ordered edge sampling on one mesh.

    Parameters
    ----------
    mesh : ngsolve.Mesh
        The reference mesh (not deformed when this object is built).
    order : int
        Order of the displacement field (equal to the geometry order: isoparametric).
    """

    def __init__(self, mesh, order: int = 2) -> None:  # noqa: ANN001
        import ngsolve as ngs

        self.mesh = mesh
        mesh.UnsetDeformation()
        self.V = ngs.VectorH1(
            mesh, order=order, dirichletx="left|right|edge", dirichlety="bottom|edge"
        )
        self.d = ngs.GridFunction(self.V, name="deformation")
        self.rate_gf = ngs.GridFunction(self.V)
        ndof = self.V.ndof
        edge = ~bitarray_to_numpy(ngs.VectorH1(mesh, order=order, dirichlet="edge").FreeDofs())
        mx = ~bitarray_to_numpy(ngs.VectorH1(mesh, order=order, dirichletx="left|right").FreeDofs())
        my = ~bitarray_to_numpy(ngs.VectorH1(mesh, order=order, dirichlety="bottom").FreeDofs())
        self.state_index = np.flatnonzero(edge & ~mx & ~my)
        self._mirror = mx | my
        self.ndof = ndof
        d, w = self.V.TnT()
        c = 1.0 / ngs.specialcf.mesh_size
        self._aext = ngs.BilinearForm(c * ngs.InnerProduct(ngs.grad(d), ngs.grad(w)) * ngs.dx)
        self._aext.Assemble()
        from monolayer.freeboundary.equations import choose_inverse, deterministic_threads

        deterministic_threads()
        kind = choose_inverse("auto", self.V.ndof)
        self._inv_ext = self._aext.mat.Inverse(self.V.FreeDofs(), kind)
        self._edge = mesh.Boundaries("edge")
        self._init_edge_sampling()
        self._init_vertices()
        self.state = np.zeros(len(self.state_index))

    # --- state <-> mesh ----------------------------------------------------------------------
    @property
    def size(self) -> int:
        """Number of state unknowns (edge displacement coefficients)."""
        return len(self.state_index)

    def set_state(self, y: NDArray[np.float64]) -> None:
        """Deform the mesh so that the edge displacement is ``y`` (harmonic extension)."""
        vec = self.d.vec
        arr = vec.FV().NumPy()
        arr[:] = 0.0
        arr[self.state_index] = y
        r = vec.CreateVector()
        r.data = -1.0 * (self._aext.mat * vec)
        vec.data += self._inv_ext * r
        self.mesh.SetDeformation(self.d)
        self.state = np.array(y, dtype=float)

    def edge_rate(self, velocity) -> NDArray[np.float64]:  # noqa: ANN001
        """State rate :math:`\\dot{\\mathbf d}` for an edge velocity field (a CoefficientFunction).

        ``velocity`` is interpolated into the trace space on the current (deformed) edge.
        """
        import ngsolve as ngs

        arr = self.rate_gf.vec.FV().NumPy()
        arr[:] = 0.0
        self.rate_gf.Set(velocity, ngs.BND, definedon=self._edge)
        return arr[self.state_index].copy()

    # --- edge sampling -----------------------------------------------------------------------
    def _init_edge_sampling(self) -> None:
        import ngsolve as ngs

        mesh = self.mesh
        ir = ngs.IntegrationRule([(0.0, 0, 0), (0.5, 0, 0), (1.0, 0, 0)], [1.0, 1.0, 1.0])
        self._pts = mesh.MapToAllElements({ngs.ET.SEGM: ir}, ngs.BND)
        xy = np.asarray(ngs.CoefficientFunction((ngs.x, ngs.y))(self._pts)).reshape(-1, 3, 2)
        mats = [el.mat for el in mesh.Elements(ngs.BND)]
        segs = [i for i, m in enumerate(mats) if m == "edge"]
        # chain the edge segments from x = 0 to x = W by matching end points
        ends: dict[tuple[float, float], list[tuple[int, int]]] = {}
        for i in segs:
            for j in (0, 2):
                key = (round(xy[i, j, 0], 10), round(xy[i, j, 1], 10))
                ends.setdefault(key, []).append((i, j))
        start = min((key for key, v in ends.items() if len(v) == 1), key=lambda k: k[0])
        order = []
        key = start
        used = set()
        while True:
            nxt = [(i, j) for i, j in ends[key] if i not in used]
            if not nxt:
                break
            i, j = nxt[0]
            used.add(i)
            order.append((i, j))
            other = 2 - j
            key = (round(xy[i, other, 0], 10), round(xy[i, other, 1], 10))
        if len(order) != len(segs):
            raise RuntimeError("edge boundary is not a single chain of segments")
        idx = []
        for i, j in order:
            idx += [3 * i + j, 3 * i + 1]
        i, j = order[-1]
        idx.append(3 * i + (2 - j))
        self._edge_index = np.array(idx)
        self.n_edge_segments = len(order)

    def edge_values(self, cf) -> NDArray[np.float64]:  # noqa: ANN001
        """Values of ``cf`` at the ordered edge vertices and segment midpoints (2N+1 points)."""
        vals = np.asarray(cf(self._pts))
        return vals.reshape(vals.shape[0], -1)[self._edge_index].squeeze()

    def edge_points(self) -> NDArray[np.float64]:
        """Current (deformed) edge points, vertices and midpoints, ordered from x = 0."""
        import ngsolve as ngs

        return self.edge_values(ngs.CoefficientFunction((ngs.x, ngs.y)))

    # --- vertices and quality ----------------------------------------------------------------
    def _init_vertices(self) -> None:
        import ngsolve as ngs

        mesh = self.mesh
        self._xref = np.array([v.point for v in mesh.vertices])
        self._tris = np.array([[v.nr for v in el.vertices] for el in mesh.Elements(ngs.VOL)])
        self._ncomp = self.V.ndof // 2
        a, b, c = (self._xref[self._tris[:, i]] for i in range(3))
        area = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
        self._orient = np.sign(area)

    def vertex_positions(self) -> NDArray[np.float64]:
        """Deformed positions of the mesh vertices."""
        arr = self.d.vec.FV().NumPy()
        nv = len(self._xref)
        disp = np.column_stack([arr[:nv], arr[self._ncomp : self._ncomp + nv]])
        return self._xref + disp

    def quality(self) -> NDArray[np.float64]:
        """Shape quality of every element (straight-sided measure; < 0 means inverted)."""
        from monolayer.freeboundary.mesh import triangle_quality

        return triangle_quality(self.vertex_positions(), self._tris, self._orient)

    @property
    def triangles(self) -> NDArray[np.int64]:
        return self._tris
