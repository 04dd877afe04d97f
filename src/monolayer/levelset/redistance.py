"""Redistancing: reset the level-set function to the signed distance to its zero level.

Transport by an extended velocity (:mod:`~monolayer.levelset.extension`) keeps the zero
level right but not :math:`|\\nabla\\phi| = 1`; redistancing restores it without moving the
edge (beyond a stated error). The edge is taken from the isoparametric
:class:`~monolayer.levelset.cutgeometry.CutGeometry`: in every cut element the straight zero
segment of :math:`\\hat\\phi_h` is sampled at ``samples`` + 1 points and mapped by the
deformation :math:`\\Theta_h`, which puts the points on the curved zero level of
:math:`\\phi_h` (to :math:`O(h^{k+1})`). The new value at a P2 node is

.. math::

    \\phi(\\mathbf x_i) \\leftarrow \\operatorname{sign}\\phi(\\mathbf x_i)\\,
    \\operatorname{dist}(\\mathbf x_i, \\Gamma_h^{poly}),

the exact distance to the polyline through the mapped points (nearest samples by a k-d tree,
then the segments on either side of each), and :math:`\\phi` is the P2 interpolant of these
values. The polyline's chords differ from the curved edge by at most
:math:`\\kappa\\,\\delta^2/8` with :math:`\\delta \\approx h/\\text{samples}`, which bounds the
displacement of the edge by a redistancing (:math:`8\\cdot 10^{-8}` for :math:`h = 0.05`,
``samples`` = 64, :math:`\\kappa = 1`; measured on the disc: the area moves by
:math:`1\\cdot 10^{-7}` at :math:`h = 0.05`, as much as the P2 interpolation itself).
Near a mirror line the distance is the one to the edge and to its mirror image (the points
are reflected across every mirror side).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from monolayer.levelset.cutgeometry import CutGeometry
from monolayer.levelset.transport import NodalP2, evaluate

if TYPE_CHECKING:
    from ngsolve import CoefficientFunction, GridFunction

__all__ = ["edge_points", "redistance", "SAMPLES"]

#: Points per cut element on the sampled edge (segments per element).
SAMPLES = 64


def edge_points(geometry: CutGeometry, samples: int = SAMPLES) -> NDArray[np.float64]:
    """Points on the curved discrete edge, shape (n_cut, samples + 1, 2), ordered along the
    edge within each cut element."""
    import ngsolve as ngs

    mesh = geometry.mesh
    lset = geometry.lset_p1.vec.FV().NumPy()
    cut = np.flatnonzero(np.array(list(geometry.cut), dtype=bool))
    verts = np.array([v.point for v in mesh.vertices], dtype=float)
    segs = []
    for e in cut:
        el = mesh[ngs.ElementId(ngs.VOL, int(e))]
        vn = [v.nr for v in el.vertices]
        ends = []
        for i in range(3):
            a, b = vn[i], vn[(i + 1) % 3]
            fa, fb = lset[a], lset[b]
            if (fa < 0) != (fb < 0):
                s = fa / (fa - fb)
                ends.append((1 - s) * verts[a] + s * verts[b])
        if len(ends) == 2:
            segs.append(ends)
    if not segs:
        return np.zeros((0, samples + 1, 2))
    ends_ = np.array(segs)  # (n, 2, 2)
    s = np.linspace(0.0, 1.0, int(samples) + 1)[None, :, None]
    flat = (1 - s) * ends_[:, :1, :] + s * ends_[:, 1:, :]  # (n, samples + 1, 2)
    pts = flat.reshape(-1, 2)
    # (the deformation is continuous: a point on an element edge may be looked up in either)
    moved = pts + evaluate(geometry.deformation, geometry.background, pts)
    return moved.reshape(flat.shape)


def _mirrored(points: NDArray[np.float64], geometry: CutGeometry) -> NDArray[np.float64]:
    """Polylines and their reflections across every mirror side."""
    bg = geometry.background
    out = [points]
    for side in bg.mirrors:
        p = points.copy()
        if side == "left":
            p[..., 0] = -p[..., 0]
        elif side == "right":
            p[..., 0] = 2 * bg.width - p[..., 0]
        elif side == "bottom":
            p[..., 1] = -p[..., 1]
        else:
            p[..., 1] = 2 * bg.height - p[..., 1]
        out.append(p)
    return np.concatenate(out, axis=0)


def _distance_to_polylines(
    x: NDArray[np.float64], lines: NDArray[np.float64], clip: float = np.inf
) -> NDArray:
    """Distance of points ``x`` (n, 2) to polylines ``lines`` (m, s + 1, 2), and ``clip``
    for the points whose nearest sample is farther than ``clip`` (not searched)."""
    m, s1, _ = lines.shape
    pts = lines.reshape(-1, 2)
    tree = cKDTree(pts)
    out = np.full(len(x), float(clip))
    if np.isfinite(clip):
        near, _ = tree.query(x, k=1, distance_upper_bound=float(clip))
        inside = np.flatnonzero(np.isfinite(near))
        out[inside] = np.minimum(_distance_to_polylines(x[inside], lines), clip)
        return out
    _, idx = tree.query(x, k=min(4, len(pts)))
    idx = np.atleast_2d(idx).reshape(len(x), -1)
    local = idx % s1
    best = np.full(len(x), np.inf)
    for shift in (-1, 0):  # the segments before and after each nearest sample
        j = local + shift
        ok = (j >= 0) & (j < s1 - 1)
        j0 = np.where(ok, idx + shift, 0)
        a, b = pts[j0], pts[j0 + 1]
        ab = b - a
        t = np.einsum("nkd,nkd->nk", x[:, None, :] - a, ab) / np.maximum(
            np.einsum("nkd,nkd->nk", ab, ab), 1e-300
        )
        t = np.clip(t, 0.0, 1.0)
        d = np.linalg.norm(x[:, None, :] - (a + t[..., None] * ab), axis=-1)
        d = np.where(ok, d, np.inf)
        best = np.minimum(best, d.min(axis=1))
    return best


def redistance(
    nodal: NodalP2,
    phi: CoefficientFunction,
    geometry: CutGeometry,
    samples: int = SAMPLES,
    clip: float | None = None,
) -> GridFunction:
    """The signed distance to the discrete edge of ``geometry`` (built from ``phi``), as a
    new P2 GridFunction on ``nodal.space`` (module docstring).

    With ``clip``, the distance is computed only where it is below ``clip``, and set to
    ``clip`` (with the sign of ``phi``) elsewhere: a band of half-width ``clip`` about the
    edge.
    """
    import ngsolve as ngs

    lines = _mirrored(edge_points(geometry, samples), geometry)
    if lines.shape[0] == 0:
        raise ValueError("redistance: the level set has no zero level on the mesh")
    sign = np.sign(nodal.values(phi))
    dist = _distance_to_polylines(nodal.nodes, lines, np.inf if clip is None else clip)
    out = ngs.GridFunction(nodal.space, name="phi")
    nodal.set(out, np.where(sign < 0, -dist, dist))
    return out
