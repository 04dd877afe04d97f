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

import weakref
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from monolayer.freeboundary.equations import bitarray_to_numpy
from monolayer.freeboundary.layout import STRIP_LAYOUT, BoundaryLayout

__all__ = ["ALEMotion", "rate_transfer"]


class ALEMotion:
    """Edge displacement state, harmonic extension and ordered edge sampling on one mesh.

    Parameters
    ----------
    mesh : ngsolve.Mesh
        The reference mesh (not deformed when this object is built).
    order : int
        Order of the displacement field (equal to the geometry order: isoparametric).

    Notes
    -----
    ``mesh.SetDeformation(d)`` makes a native reference cycle (the mesh holds ``d``, whose
    space holds the mesh) that Python's collector cannot see: every mesh a run leaves behind
    stayed in memory, about 5.4 MB a remesh at 2k nodes. The deformation is therefore unset
    when this object is collected, which frees the mesh once nothing else holds it (a mesh
    kept beyond its motion goes back to its reference shape).
    """

    def __init__(self, mesh, order: int = 2, layout: BoundaryLayout = STRIP_LAYOUT) -> None:  # noqa: ANN001
        import ngsolve as ngs

        self.mesh = mesh
        self.layout = layout
        mesh.UnsetDeformation()
        weakref.finalize(self, mesh.UnsetDeformation)  # (breaks the native cycle; Notes)
        free = layout.free_names
        self.V = ngs.VectorH1(
            mesh,
            order=order,
            dirichletx=layout.dirichlet_x(free),
            dirichlety=layout.dirichlet_y(free),
        )
        self.d = ngs.GridFunction(self.V, name="deformation")
        self.rate_gf = ngs.GridFunction(self.V)
        self._rate_n = ngs.InnerProduct(self.rate_gf, ngs.specialcf.normal(2))  # (normal_rate)
        ndof = self.V.ndof
        edge = ~bitarray_to_numpy(ngs.VectorH1(mesh, order=order, dirichlet=free).FreeDofs())
        mx = ~bitarray_to_numpy(
            ngs.VectorH1(mesh, order=order, dirichletx=layout.dirichlet_x()).FreeDofs()
        )
        my = ~bitarray_to_numpy(
            ngs.VectorH1(mesh, order=order, dirichlety=layout.dirichlet_y()).FreeDofs()
        )
        self.state_index = np.flatnonzero(edge & ~mx & ~my)
        self._mirror = mx | my
        self.ndof = ndof
        d, w = self.V.TnT()
        c = 1.0 / ngs.specialcf.mesh_size
        form = c * ngs.InnerProduct(ngs.grad(d), ngs.grad(w)) * ngs.dx
        slide = layout.penalty_form(d, w)  # nodes slide along oblique mirror lines
        self._aext = ngs.BilinearForm(form if slide is None else form + slide)
        self._aext.Assemble()
        from monolayer.freeboundary.equations import choose_inverse, deterministic_threads

        deterministic_threads()
        kind = choose_inverse("auto", self.V.ndof)
        self._inv_ext = self._aext.mat.Inverse(self.V.FreeDofs(), kind)
        self._edge = mesh.Boundaries(free)
        self._init_vertices()
        self._chains = {name: self._chain(name) for name in layout.free}
        self._edge_index = self._chains[layout.free[0]]
        self.n_edge_segments = (len(self._edge_index) - 1) // 2
        self._init_corner_projection()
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
        rate = arr[self.state_index].copy()
        for ix, iy, (tx, ty) in self._corners:  # corners slide along oblique mirror lines
            along = rate[ix] * tx + rate[iy] * ty
            rate[ix], rate[iy] = along * tx, along * ty
        return rate

    def normal_rate(
        self, rate: NDArray[np.float64], name: str | None = None
    ) -> NDArray[np.float64]:
        r""":math:`\dot{\mathbf d}\cdot\mathbf n` of a state rate at the ordered sample points
        of a free edge (default: the first). By the kinematic condition this is the edge's
        normal speed :math:`u\cdot n`, whatever the nodes' tangential motion."""
        arr = self.rate_gf.vec.FV().NumPy()
        arr[:] = 0.0
        arr[self.state_index] = rate
        return self.edge_values(self._rate_n, name)

    def normal_state(self, delta: float) -> NDArray[np.float64]:
        """The state of a uniform normal displacement :math:`\\delta\\,\\mathbf n` of every
        free edge of the undeformed mesh (its P2 interpolant; the mirror components fixed)."""
        import ngsolve as ngs

        self.mesh.UnsetDeformation()
        gf = ngs.GridFunction(self.V)
        gf.Set(delta * ngs.specialcf.normal(2), ngs.BND, definedon=self._edge)
        self.mesh.SetDeformation(self.d)
        return np.array(gf.vec.FV().NumPy()[self.state_index], dtype=float)

    # --- state <-> values at the edge's sample points ---------------------------------------
    def sample_values(self, state: NDArray[np.float64]) -> NDArray[np.float64]:
        """The edge field of a state vector (a displacement or a rate) at the ordered sample
        points of the first free edge (vertices and midpoints), ``(M, 2)``."""
        arr = self.rate_gf.vec.FV().NumPy()
        arr[:] = 0.0
        arr[self.state_index] = state
        return np.asarray(self.edge_values(self.rate_gf), dtype=float).reshape(-1, 2)

    def state_from_samples(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """Inverse of :meth:`sample_values`: the state whose P2 edge field takes ``values``
        (``(M, 2)``) at the sample points (vertex values; an edge's bubble coefficient from
        its midpoint). Only for a mesh whose state is its first free edge's."""
        vertex, bubble, phi = self._sample_dofs()
        out = np.zeros(self.size)
        at_v = vertex >= 0
        out[vertex[at_v]] = values[at_v]
        mid = np.zeros_like(values)
        mid[1:-1:2] = values[1:-1:2] - 0.5 * (values[0:-2:2] + values[2::2])
        at_e = bubble >= 0
        out[bubble[at_e]] = mid[at_e] / phi[at_e]
        return out

    def _sample_dofs(self) -> tuple[NDArray[np.int64], NDArray[np.int64], NDArray[np.float64]]:
        """For each sample point and component, the state entry of its vertex (vertices) or
        edge-bubble (midpoints) coefficient (-1: none), and the bubble's midpoint value."""
        cached = getattr(self, "_sample_map", None)
        if cached is not None:
            return cached
        local = self.state_index % self._ncomp
        is_vertex = local < len(self._xref)
        code = np.arange(1, self.size + 1, dtype=float)
        v = np.rint(self.sample_values(np.where(is_vertex, code, 0.0))).astype(np.int64) - 1
        ones = self.sample_values(np.where(is_vertex, 0.0, 1.0))
        coded = self.sample_values(np.where(is_vertex, 0.0, code))
        odd = np.zeros(len(v), dtype=bool)
        odd[1::2] = True
        vertex = np.where(odd[:, None], -1, v)
        has_bubble = odd[:, None] & (np.abs(ones) > 1e-12)
        phi = np.where(has_bubble, ones, 1.0)
        bubble = np.where(has_bubble, np.rint(coded / phi).astype(np.int64) - 1, -1)
        self._sample_map = (vertex, bubble, phi)
        return self._sample_map

    # --- edge sampling -----------------------------------------------------------------------
    def _chain(self, name: str) -> NDArray[np.int64]:
        """Indices into the boundary sample points of the free edge ``name``, in order.

        The sample points are the vertices and midpoints of every boundary segment. An open
        edge runs from the end on the first mirror line (the strip: ``x = 0``; a wedge:
        ``theta = 0``); a closed one from its point nearest the ray ``theta = 0``,
        counterclockwise, its first point not repeated.
        """
        import ngsolve as ngs

        mesh = self.mesh
        if not hasattr(self, "_pts"):
            ir = ngs.IntegrationRule([(0.0, 0, 0), (0.5, 0, 0), (1.0, 0, 0)], [1.0, 1.0, 1.0])
            self._pts = mesh.MapToAllElements({ngs.ET.SEGM: ir}, ngs.BND)
            self._xy = np.asarray(ngs.CoefficientFunction((ngs.x, ngs.y))(self._pts)).reshape(
                -1, 3, 2
            )
            self._mats = [el.mat for el in mesh.Elements(ngs.BND)]
        xy = self._xy
        segs = [i for i, m in enumerate(self._mats) if m == name]

        def key_of(i: int, j: int) -> tuple[float, float]:
            return (round(xy[i, j, 0], 10), round(xy[i, j, 1], 10))

        ends: dict[tuple[float, float], list[tuple[int, int]]] = {}
        for i in segs:
            for j in (0, 2):
                ends.setdefault(key_of(i, j), []).append((i, j))
        loose = [key for key, v in ends.items() if len(v) == 1]
        if loose:
            if self.layout.polar:
                start = min(loose, key=lambda k: np.arctan2(k[1], k[0]))
            else:
                start = min(loose, key=lambda k: k[0])
            first = None
        else:  # closed: start nearest theta = 0, go counterclockwise
            start = min(ends, key=lambda k: abs(np.arctan2(k[1], k[0])))
            options = ends[start]
            first = max(options, key=lambda ij: _turn(start, xy[ij[0], 2 - ij[1]]))
        order = []
        key = start
        used: set[int] = set()
        while True:
            nxt = [(i, j) for i, j in ends[key] if i not in used]
            if first is not None:
                nxt, first = [first], None
            if not nxt:
                break
            i, j = nxt[0]
            used.add(i)
            order.append((i, j))
            key = key_of(i, 2 - j)
        if len(order) != len(segs):
            raise RuntimeError(f"boundary {name!r} is not a single chain of segments")
        idx = []
        for i, j in order:
            idx += [3 * i + j, 3 * i + 1]
        if loose:
            i, j = order[-1]
            idx.append(3 * i + (2 - j))
        return np.array(idx)

    def _init_corner_projection(self) -> None:
        """State positions of the edge vertices on oblique mirror lines, and the lines'
        directions: their rate is projected onto the line."""
        import ngsolve as ngs

        self._corners: list[tuple[int, int, tuple[float, float]]] = []
        if not self.layout.oblique:
            return
        position = {int(dof): pos for pos, dof in enumerate(self.state_index)}
        free = set(self.layout.free)
        for name, (nx, ny) in self.layout.oblique:
            on_line = set()
            on_edge = set()
            for el in self.mesh.Elements(ngs.BND):
                vs = {v.nr for v in el.vertices}
                if el.mat == name:
                    on_line |= vs
                elif el.mat in free:
                    on_edge |= vs
            for v in sorted(on_line & on_edge):
                ix, iy = position.get(v), position.get(v + self._ncomp)
                if ix is not None and iy is not None:
                    self._corners.append((ix, iy, (-ny, nx)))

    def edge_values(self, cf, name: str | None = None) -> NDArray[np.float64]:  # noqa: ANN001
        """Values of ``cf`` at the ordered vertices and segment midpoints of a free edge
        (2N+1 points on an open edge, 2N on a closed one; default: the first free edge)."""
        vals = np.asarray(cf(self._pts))
        index = self._edge_index if name is None else self._chains[name]
        return vals.reshape(vals.shape[0], -1)[index].squeeze()

    def edge_points(self, name: str | None = None) -> NDArray[np.float64]:
        """Current (deformed) points of a free edge, vertices and midpoints, in order."""
        import ngsolve as ngs

        return self.edge_values(ngs.CoefficientFunction((ngs.x, ngs.y)), name)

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


def _turn(a: tuple[float, float], b: NDArray[np.float64]) -> float:
    """Sign of the turn from point ``a`` to point ``b`` about the origin (> 0 counterclockwise)."""
    return float(a[0] * b[1] - a[1] * b[0])


def rate_transfer(
    old: ALEMotion, new: ALEMotion
) -> Callable[[NDArray[np.float64]], NDArray[np.float64]] | None:
    """Carry edge rates (state vectors) from the nodes of ``old`` to those of ``new``, a mesh
    of the same edge, by the nodes' current position along it; ``None`` unless both meshes
    have one free edge (the strip without holes).

    With material (Lagrangian) nodes a node's past velocity is that of the material point now
    at its place, so a multistep history goes on across a remesh: each component of the
    rate is sampled at the old edge's vertices and midpoints, interpolated by a cubic spline
    in the arclength of the old sample polyline (the new points projected onto it), and
    turned into the new P2 edge coefficients.
    """
    if len(old.layout.free) != 1 or len(new.layout.free) != 1 or old.layout.polar:
        return None
    from scipy.interpolate import CubicSpline
    from scipy.spatial import cKDTree

    p_old, p_new = old.edge_points(), new.edge_points()
    seg = np.diff(p_old, axis=0)
    length = np.linalg.norm(seg, axis=1)
    s_old = np.concatenate([[0.0], np.cumsum(length)])
    # the new points' arclength: projected onto the nearer of the two old segments at the
    # nearest old point
    near = cKDTree(p_old).query(p_new)[1]
    best = np.full(len(p_new), np.inf)
    s_new = np.zeros(len(p_new))
    for i in (near - 1, near):
        i = np.clip(i, 0, len(seg) - 1)
        t = np.einsum("ij,ij->i", p_new - p_old[i], seg[i]) / length[i] ** 2
        t = np.clip(t, 0.0, 1.0)
        dist = np.linalg.norm(p_old[i] + t[:, None] * seg[i] - p_new, axis=1)
        better = dist < best
        best[better] = dist[better]
        s_new[better] = (s_old[i] + t * length[i])[better]

    def transfer(rate: NDArray[np.float64]) -> NDArray[np.float64]:
        spline = CubicSpline(s_old, old.sample_values(rate), axis=0)
        return new.state_from_samples(spline(s_new))

    return transfer
