"""The six-node sampling rule of a quadratic (P2) triangle, shared by every writer and plot.

Fields are sampled on each (curved, deformed) element at its three vertices and the
midpoints of its three edges, in the node order of VTK's ``VTK_QUADRATIC_TRIANGLE``
(meshio ``triangle6``): vertices 0, 1, 2, then the midpoints of edges (0,1), (1,2), (2,0).
The points are given on NGSolve's reference triangle, whose local vertices 0, 1, 2 are
:math:`(1, 0)`, :math:`(0, 1)`, :math:`(0, 0)`, so node ``i < 3`` of an element is its mesh
vertex ``el.vertices[i]``.

For drawing, a quadratic triangle is split into the four linear ones spanned by these nodes
(:data:`P2_SUBTRIANGLES`, all with the orientation of the parent), so a P2 field is shown
piecewise linearly on the once-refined element.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["P2_EDGES", "P2_POINTS", "P2_SUBTRIANGLES", "split_quadratic"]

#: Reference-triangle coordinates of the nodes: vertices 0, 1, 2 (NGSolve's local vertex
#: order), then the midpoints of edges (0,1), (1,2), (2,0).
P2_POINTS: NDArray[np.float64] = np.array(
    [(1.0, 0.0), (0.0, 1.0), (0.0, 0.0), (0.5, 0.5), (0.0, 0.5), (0.5, 0.0)]
)
P2_POINTS.flags.writeable = False

#: Local vertex pairs of the edges whose midpoints are nodes 3, 4, 5.
P2_EDGES: NDArray[np.int64] = np.array([(0, 1), (1, 2), (2, 0)])
P2_EDGES.flags.writeable = False

#: The four linear sub-triangles (node indices), corner triangles at vertices 0, 1, 2 first.
P2_SUBTRIANGLES: NDArray[np.int64] = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2], [3, 4, 5]])
P2_SUBTRIANGLES.flags.writeable = False


def split_quadratic(triangles: ArrayLike) -> NDArray[np.int64]:
    """Linear triangles for drawing: each quadratic triangle split into four.

    Parameters
    ----------
    triangles : (M, 3) or (M, 6) int array
        Linear triangles (returned unchanged) or quadratic ones in :data:`P2_POINTS` order.

    Returns
    -------
    (M, 3) or (4 M, 3) int array
        The corner sub-triangles of every element at vertex 0, then those at vertices 1
        and 2, then the central ones.
    """
    t = np.asarray(triangles, dtype=np.int64)
    if t.ndim != 2 or t.shape[1] not in (3, 6):
        raise ValueError(f"triangles must have 3 or 6 nodes, got shape {t.shape}")
    if t.shape[1] == 3:
        return t
    return np.concatenate([t[:, sub] for sub in P2_SUBTRIANGLES])
