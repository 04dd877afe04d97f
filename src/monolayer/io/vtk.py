"""ParaView output: ``.vtu`` snapshots of the fields on the moving mesh and a ``.pvd`` series.

Each snapshot is a complete unstructured grid (the mesh moves and is rebuilt by remeshing,
so every snapshot carries its own points and cells) with point data

* ``u`` and ``|u|``: velocity and speed,
* ``p`` and ``|p|``: polarity and its modulus,
* ``stress``: the tensor :math:`\\sigma = \\nabla u + (\\nabla u)^T - \\alpha\\, p p` (paper
  Sec. 2), 9 components (3x3, row-major, zero third row/column) as ParaView expects,

vectors padded with a zero third component. P2 fields are written on quadratic triangles
(``triangle6``: the vertices and edge midpoints of the curved isoparametric mesh), so the
curved edge is drawn exactly; P1 fields on linear triangles.

:class:`PVDWriter` appends snapshots ``{name}_{index:06d}.vtu`` and rewrites ``{name}.pvd``
atomically after each one, so the collection is readable at any moment (including after a
crash) and lists only complete files.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from monolayer.io.atomic import atomic_path, atomic_write_text
from monolayer.io.p2 import P2_EDGES, P2_POINTS, split_quadratic

__all__ = ["FieldSnapshot", "extract_fields", "PVDWriter", "read_pvd", "write_vtu"]


@dataclass
class FieldSnapshot:
    """Fields at the nodes of a triangle mesh at one time.

    Attributes
    ----------
    points : (N, 2) array
        Node coordinates (deformed mesh).
    triangles : (M, 3) or (M, 6) int array
        Linear triangles, or quadratic ones (vertices then midpoints of edges 01, 12, 20).
    point_data : dict of str to array
        Nodal fields, first axis ``N``.
    time : float
        Model time.
    """

    points: NDArray[np.float64]
    triangles: NDArray[np.int64]
    point_data: dict[str, NDArray[np.float64]] = field(default_factory=dict)
    time: float = 0.0

    @property
    def cell_type(self) -> str:
        """meshio cell type: ``"triangle"`` or ``"triangle6"``."""
        return "triangle6" if self.triangles.shape[1] == 6 else "triangle"

    def linear_triangles(self) -> NDArray[np.int64]:
        """Linear triangles for plotting (each quadratic triangle split into four)."""
        return split_quadratic(self.triangles)

    def __repr__(self) -> str:
        return (
            f"FieldSnapshot(t={self.time:.6g}, {len(self.points)} nodes, "
            f"{len(self.triangles)} {self.cell_type}, fields={sorted(self.point_data)})"
        )


def extract_fields(
    mesh: Any,
    gf_p: Any,
    gf_u: Any,
    alpha: float,
    quadratic: bool | None = None,
    time: float = 0.0,
) -> FieldSnapshot:
    """Nodal values of ``u``, ``|u|``, ``p``, ``|p|`` and the stress on an NGSolve mesh.

    The fields are evaluated element by element at the reference vertices (and edge
    midpoints) through the current mesh map, so a mesh deformed with
    ``mesh.SetDeformation`` gives deformed coordinates and gradients on the deformed
    domain. Continuous fields agree between elements; the stress (discontinuous) is
    averaged over the elements sharing a node.

    Parameters
    ----------
    mesh : ngsolve.Mesh
        The (possibly deformed) 2D triangle mesh.
    gf_p, gf_u : ngsolve.GridFunction
        Polarity and velocity (``VectorH1``).
    alpha : float
        Contractility :math:`\\alpha` in :math:`\\sigma = \\nabla u + (\\nabla u)^T - \\alpha pp`.
    quadratic : bool, optional
        Write quadratic triangles (default: when ``gf_u`` has order >= 2).
    time : float
        Model time stored in the snapshot.

    Returns
    -------
    FieldSnapshot
    """
    import ngsolve as ngs

    if quadratic is None:
        quadratic = int(getattr(gf_u.space, "globalorder", 1)) >= 2
    npt = 6 if quadratic else 3
    ir = ngs.IntegrationRule([(a, b, 0.0) for a, b in P2_POINTS[:npt]], [1.0] * npt)
    mpts = mesh.MapToAllElements({ngs.ET.TRIG: ir}, ngs.VOL)
    tris = np.array([[v.nr for v in el.vertices] for el in mesh.Elements(ngs.VOL)], dtype=np.int64)
    nv = mesh.nv
    if quadratic:
        pairs = np.sort(tris[:, P2_EDGES], axis=2).reshape(-1, 2)
        _, inv = np.unique(pairs, axis=0, return_inverse=True)
        cells = np.column_stack([tris, nv + inv.reshape(-1, 3)])
    else:
        cells = tris
    n_nodes = int(cells.max()) + 1

    grad_u = ngs.grad(gf_u)
    sigma = grad_u + grad_u.trans - alpha * ngs.OuterProduct(gf_p, gf_p)
    cf = ngs.CoefficientFunction((ngs.x, ngs.y, gf_u, gf_p, sigma))
    vals = np.asarray(cf(mpts)).reshape(len(cells), npt, -1)  # x y | ux uy | px py | s(4)

    flat = cells.reshape(-1)
    acc = np.zeros((n_nodes, vals.shape[-1]))
    np.add.at(acc, flat, vals.reshape(-1, vals.shape[-1]))
    count = np.bincount(flat, minlength=n_nodes).astype(float)
    if np.any(count == 0):
        raise ValueError("mesh has nodes that belong to no triangle")
    nodal = acc / count[:, None]
    # continuous quantities: take one element's value, not the average (bit-stable)
    first = np.empty(n_nodes, dtype=np.int64)
    first[flat[::-1]] = np.arange(len(flat))[::-1]
    exact = vals.reshape(-1, vals.shape[-1])[first]
    points = exact[:, 0:2]
    u, p = exact[:, 2:4], exact[:, 4:6]
    s = nodal[:, 6:10]
    zeros = np.zeros(n_nodes)
    stress = np.column_stack(
        [s[:, 0], s[:, 1], zeros, s[:, 2], s[:, 3], zeros, zeros, zeros, zeros]
    )
    data = {
        "u": np.column_stack([u, zeros]),
        "|u|": np.hypot(u[:, 0], u[:, 1]),
        "p": np.column_stack([p, zeros]),
        "|p|": np.hypot(p[:, 0], p[:, 1]),
        "stress": stress,
    }
    return FieldSnapshot(points, cells, data, float(time))


# --- writing ---------------------------------------------------------------------------------
def write_vtu(path: str | Path, snap: FieldSnapshot) -> Path:
    """Write one snapshot as ``.vtu`` atomically (temp file, then rename)."""
    import meshio

    path = Path(path)
    pts = np.column_stack([snap.points, np.zeros(len(snap.points))])
    mesh = meshio.Mesh(
        pts,
        [(snap.cell_type, np.asarray(snap.triangles, dtype=np.int64))],
        point_data=dict(snap.point_data),
        field_data={"TimeValue": np.array([snap.time])},
    )
    with atomic_path(path, ".vtu") as tmp:
        meshio.write(tmp, mesh, file_format="vtu")
    return path


def read_pvd(path: str | Path) -> list[tuple[float, Path]]:
    """The ``(time, vtu path)`` entries of a ``.pvd`` collection, in file order."""
    path = Path(path)
    root = ET.parse(path).getroot()
    out = []
    for ds in root.iter("DataSet"):
        out.append((float(ds.get("timestep", "0")), path.parent / ds.get("file", "")))
    return out


class PVDWriter:
    """A ParaView ``.pvd`` collection of ``.vtu`` snapshots, always readable.

    Parameters
    ----------
    directory : str or Path
        Output directory (created if missing).
    name : str
        Collection name: ``{name}.pvd`` and ``{name}_{index:06d}.vtu``.
    resume_time : float, optional
        Continue an existing collection: keep its snapshots at times ``<= resume_time``
        (those written after a checkpoint are superseded by the resumed run) and number new
        files after them. Without it an existing collection of this name is replaced.
    attrs : mapping, optional
        Extra attributes stored on the ``Collection`` element (parameters, version).
    """

    def __init__(
        self,
        directory: str | Path,
        name: str = "fields",
        resume_time: float | None = None,
        attrs: Mapping[str, Any] | None = None,
    ) -> None:
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.name = name
        self.pvd_path = self.directory / f"{name}.pvd"
        self.attrs = {k: str(v) for k, v in (attrs or {}).items()}
        self.entries: list[tuple[float, str]] = []
        pattern = re.compile(rf"^{re.escape(name)}_(\d{{6}})\.vtu$")
        index = 0
        if resume_time is not None and self.pvd_path.is_file():
            tol = 1e-12 * max(1.0, abs(resume_time))
            for t, p in read_pvd(self.pvd_path):
                if t <= resume_time + tol and p.is_file():
                    self.entries.append((t, p.name))
                    m = pattern.match(p.name)
                    if m:
                        index = max(index, int(m.group(1)) + 1)
            self._write_pvd()
        else:
            # a fresh collection: files of an older run with this name are stale
            for f in self.directory.glob(f"{name}_*.vtu"):
                if pattern.match(f.name):
                    f.unlink()
        self._index = index

    def __len__(self) -> int:
        return len(self.entries)

    def write(self, snap: FieldSnapshot) -> Path:
        """Append one snapshot; the ``.pvd`` lists it once its ``.vtu`` is complete."""
        fname = f"{self.name}_{self._index:06d}.vtu"
        path = write_vtu(self.directory / fname, snap)
        self._index += 1
        self.entries.append((float(snap.time), fname))
        self._write_pvd()
        return path

    def _write_pvd(self) -> None:
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection", **self.attrs)
        for t, fname in self.entries:
            ET.SubElement(coll, "DataSet", timestep=repr(t), group="", part="0", file=fname)
        ET.indent(root)
        text = ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"
        atomic_write_text(self.pvd_path, text)

    def __repr__(self) -> str:
        return f"PVDWriter({str(self.pvd_path)!r}, {len(self.entries)} snapshots)"
