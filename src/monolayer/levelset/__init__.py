"""The level-set engine: the tissue as :math:`\\{\\phi < 0\\}` on a fixed background mesh.

Cut (unfitted) finite elements with ngsxfem: the fields of the model are solved with
P\\ :sub:`k` elements of a background mesh restricted to the elements the tissue touches,
the edge condition :math:`\\mathbf p = \\mathbf n` by Nitsche's method, the cut elements
stabilised by a ghost penalty, and the curved edge represented to order :math:`k + 1` by an
isoparametric mapping of the cut elements (``docs/levelset.md``).

* :mod:`~monolayer.levelset.background`: background rectangles with named mirror lines;
* :mod:`~monolayer.levelset.levelset`: level-set functions of initial shapes;
* :mod:`~monolayer.levelset.cutgeometry`: the discrete domain, its edge and normal;
* :mod:`~monolayer.levelset.fields`: polarity and force balance on the cut domain;
* :mod:`~monolayer.levelset.transport`, :mod:`~monolayer.levelset.extension`,
  :mod:`~monolayer.levelset.redistance`, :mod:`~monolayer.levelset.evolution`: moving the
  edge (semi-Lagrangian transport of :math:`\\phi`, velocity extension, redistancing, Heun
  steps, fixed or adaptive);
* :mod:`~monolayer.levelset.topology`: pieces of the tissue and of its edge;
* :mod:`~monolayer.levelset.events`: changes of topology as typed events, from the zero
  contour as polygons (pieces and holes).

Importing this package is cheap; ngsxfem (which prints a banner from compiled code, silenced
here) is imported on first use of a solver.
"""

from __future__ import annotations

import importlib

__all__ = [
    "BackgroundMesh",
    "strip",
    "quadrant",
    "rectangle",
    "flat_front",
    "cosine_front",
    "disc",
    "cosine_front_distance",
    "CutGeometry",
    "OutsideBackgroundError",
    "CutFields",
    "CutFieldSolver",
    "solve_fields",
    "FieldReuse",
    "Topology",
    "count_pieces",
    "EventKind",
    "TopologyEvent",
    "TissueShape",
    "tissue_shape",
    "shape_from_values",
    "find_events",
]

_WHERE = {
    "BackgroundMesh": "background",
    "strip": "background",
    "quadrant": "background",
    "rectangle": "background",
    "flat_front": "levelset",
    "cosine_front": "levelset",
    "disc": "levelset",
    "cosine_front_distance": "levelset",
    "CutGeometry": "cutgeometry",
    "OutsideBackgroundError": "cutgeometry",
    "CutFields": "fields",
    "CutFieldSolver": "fields",
    "solve_fields": "fields",
    "FieldReuse": "fields",
    "Topology": "topology",
    "count_pieces": "topology",
    "EventKind": "events",
    "TopologyEvent": "events",
    "TissueShape": "events",
    "tissue_shape": "events",
    "shape_from_values": "events",
    "find_events": "events",
}


def __getattr__(name: str) -> object:
    if name in _WHERE:
        value = getattr(importlib.import_module(f"monolayer.levelset.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'monolayer.levelset' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(__all__)
