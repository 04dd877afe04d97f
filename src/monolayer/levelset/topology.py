"""The topology of the discrete tissue: how many pieces the tissue and its edge have.

A change of topology (a pinch-off, a merger, a hole that opens or closes) needs nothing of
the level-set engine's fields or transport; detecting that one happened is a count. On the
P1 level set :math:`\\hat\\phi_h` of a :class:`~monolayer.levelset.cutgeometry.CutGeometry`:

* **tissue pieces**: the connected components of the graph whose nodes are the active
  elements (a part in :math:`\\{\\hat\\phi_h < 0\\}`), two of them joined when their common
  facet has a part in the tissue (a vertex with :math:`\\hat\\phi_h < 0`);
* **edge pieces**: the connected components of the graph of cut elements joined across the
  facets that the zero level crosses (vertices of opposite signs); each is a closed edge
  curve or a curve ending on the mirror lines.

Both are counted in the computational cell (a piece that the mirrors join to its image
counts once). Features thinner than the mesh are resolved as the P1 level set sees them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from monolayer.levelset.cutgeometry import CutGeometry

__all__ = ["Topology", "count_pieces"]


@dataclass(frozen=True)
class Topology:
    """Counts of :func:`count_pieces`.

    Attributes
    ----------
    tissue_pieces : int
        Connected components of the tissue.
    edge_pieces : int
        Connected components of the edge.
    """

    tissue_pieces: int
    edge_pieces: int

    def __str__(self) -> str:
        return f"{self.tissue_pieces} tissue piece(s), {self.edge_pieces} edge piece(s)"


def _components(n: int, pairs: np.ndarray, members: np.ndarray) -> int:
    """Connected components among ``members`` (indices < n) joined by ``pairs`` (m, 2)."""
    if members.size == 0:
        return 0
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, labels = connected_components(graph, directed=False)
    return int(np.unique(labels[members]).size)


def count_pieces(geometry: CutGeometry) -> Topology:
    """Count the pieces of the tissue and of its edge (module docstring)."""
    import ngsolve as ngs

    mesh = geometry.mesh
    phi = geometry.lset_p1.vec.FV().NumPy()
    ne = mesh.ne
    # facets (edges) of the mesh with their two elements and two vertices
    owners: dict[int, list[int]] = {}
    for el in mesh.Elements(ngs.VOL):
        for e in el.edges:
            owners.setdefault(e.nr, []).append(el.nr)
    inner = [(nr, els) for nr, els in owners.items() if len(els) == 2]
    if not inner:
        return Topology(0, 0)
    edges = mesh.edges
    facet_vertices = np.array([[v.nr for v in edges[nr].vertices] for nr, _ in inner], dtype=int)
    pairs = np.array([els for _, els in inner], dtype=int)
    fa, fb = phi[facet_vertices[:, 0]], phi[facet_vertices[:, 1]]
    active = np.flatnonzero(np.array(list(geometry.active), dtype=bool))
    cut = np.flatnonzero(np.array(list(geometry.cut), dtype=bool))
    wet = np.minimum(fa, fb) < 0.0
    crossed = (fa < 0.0) != (fb < 0.0)
    return Topology(
        tissue_pieces=_components(ne, pairs[wet], active),
        edge_pieces=_components(ne, pairs[crossed], cut),
    )
