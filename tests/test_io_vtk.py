"""ParaView output: field extraction on a deformed curved mesh, pvd/vtu read back by meshio."""

from __future__ import annotations

import meshio
import numpy as np
import pytest

from monolayer.io.vtk import FieldSnapshot, PVDWriter, extract_fields, read_pvd

ngs = pytest.importorskip("ngsolve")

FIELDS = {"u", "|u|", "p", "|p|", "stress"}
ALPHA = -1.4


@pytest.fixture(scope="module")
def fields():
    """P2 fields on a curved mesh of the half cell, deformed by a P2 displacement."""
    from monolayer.freeboundary.edge import EdgeCurve
    from monolayer.freeboundary.mesh import MeshSpec, build_mesh

    mesh = build_mesh(EdgeCurve.cosine(1.0, 0.05), MeshSpec(0.2, 0.4, 0.3, 2))
    V = ngs.VectorH1(mesh, order=2)
    d = ngs.GridFunction(V)
    d.Set(ngs.CF((0.0, 0.1 * ngs.x * ngs.y)))
    mesh.SetDeformation(d)
    p, u = ngs.GridFunction(V), ngs.GridFunction(V)
    # linear in the physical coordinates: exact in P2 on the (quadratic) deformed mesh
    p.Set(ngs.CF((0.1 * ngs.x, ngs.y)))
    u.Set(ngs.CF((0.3 * ngs.x + 0.2 * ngs.y, -0.5 * ngs.x + ngs.y)))
    return mesh, p, u, d


def test_extraction_on_the_deformed_mesh(fields):
    mesh, p, u, d = fields
    snap = extract_fields(mesh, p, u, ALPHA, time=0.25)
    assert snap.cell_type == "triangle6" and snap.time == 0.25
    # nodes: vertices plus one midpoint per mesh edge
    assert len(snap.points) == mesh.nv + len(
        np.unique(
            np.sort(snap.triangles[:, [[0, 1], [1, 2], [2, 0]]], axis=2).reshape(-1, 2), axis=0
        )
    )
    x, y = snap.points.T
    # vertices sit at the deformed positions
    ref = np.array([v.point for v in mesh.vertices])
    np.testing.assert_allclose(snap.points[: mesh.nv, 0], ref[:, 0], atol=1e-12)
    np.testing.assert_allclose(
        snap.points[: mesh.nv, 1], ref[:, 1] * (1 + 0.1 * ref[:, 0]), atol=1e-6
    )
    ux, uy = 0.3 * x + 0.2 * y, -0.5 * x + y
    px, py = 0.1 * x, y
    pd = snap.point_data
    assert set(pd) == FIELDS
    np.testing.assert_allclose(pd["u"][:, :2], np.column_stack([ux, uy]), atol=1e-10)
    np.testing.assert_allclose(pd["|p|"], np.hypot(px, py), atol=1e-10)
    np.testing.assert_allclose(pd["|u|"], np.hypot(ux, uy), atol=1e-10)
    assert np.all(pd["u"][:, 2] == 0) and np.all(pd["p"][:, 2] == 0)
    # sigma = grad u + grad u^T - alpha p p (grad u constant: exact after averaging)
    s = pd["stress"].reshape(-1, 3, 3)
    np.testing.assert_allclose(s[:, 0, 0], 0.6 - ALPHA * px * px, atol=1e-9)
    np.testing.assert_allclose(s[:, 0, 1], 0.2 - 0.5 - ALPHA * px * py, atol=1e-9)
    np.testing.assert_allclose(s[:, 1, 0], s[:, 0, 1], atol=1e-12)
    np.testing.assert_allclose(s[:, 1, 1], 2.0 - ALPHA * py * py, atol=1e-9)
    assert np.all(s[:, 2, :] == 0) and np.all(s[:, :, 2] == 0)


def test_linear_triangles_when_asked(fields):
    mesh, p, u, _ = fields
    snap = extract_fields(mesh, p, u, 0.0, quadratic=False)
    assert snap.cell_type == "triangle" and len(snap.points) == mesh.nv
    lin = extract_fields(mesh, p, u, 0.0).linear_triangles()
    assert lin.shape == (4 * mesh.ne, 3)


def test_pvd_series_reads_back_with_meshio(fields, tmp_path):
    mesh, p, u, _ = fields
    writer = PVDWriter(tmp_path, attrs={"Lambda": 8.0})
    snaps = []
    for i, t in enumerate([0.0, 0.5, 1.0]):
        snap = extract_fields(mesh, p, u, ALPHA, time=t)
        snap.point_data["|u|"] = snap.point_data["|u|"] * (1 + i)  # distinguish the files
        writer.write(snap)
        snaps.append(snap)
        # after every snapshot the collection is complete and lists exactly what exists
        entries = read_pvd(tmp_path / "fields.pvd")
        assert [e[0] for e in entries] == [0.0, 0.5, 1.0][: i + 1]
        assert all(f.is_file() for _, f in entries)
    assert sorted(f.name for f in tmp_path.iterdir()) == [
        "fields.pvd",
        "fields_000000.vtu",
        "fields_000001.vtu",
        "fields_000002.vtu",
    ]
    for (_t, f), snap in zip(read_pvd(tmp_path / "fields.pvd"), snaps, strict=True):
        back = meshio.read(f)
        assert back.cells[0].type == "triangle6"
        np.testing.assert_array_equal(back.cells[0].data, snap.triangles)
        np.testing.assert_array_equal(back.points[:, :2], snap.points)
        assert FIELDS <= set(back.point_data)
        for name in FIELDS:
            np.testing.assert_array_equal(back.point_data[name], snap.point_data[name])
        assert back.point_data["stress"].shape == (len(snap.points), 9)


def test_resume_keeps_earlier_snapshots(tmp_path):
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    tri = np.array([[0, 1, 2]])

    def snap(t):
        return FieldSnapshot(pts, tri, {"|u|": np.full(3, t)}, t)

    w = PVDWriter(tmp_path)
    for t in (0.0, 1.0, 2.0, 3.0):
        w.write(snap(t))
    # a crash after t = 3, checkpoint at t = 1.5: the resumed run rewrites t = 2, 3
    w2 = PVDWriter(tmp_path, resume_time=1.5)
    assert [t for t, _ in w2.entries] == [0.0, 1.0]
    w2.write(snap(2.0))
    entries = read_pvd(tmp_path / "fields.pvd")
    assert [t for t, _ in entries] == [0.0, 1.0, 2.0]
    # numbered as in an uninterrupted run (the superseded file was no longer listed)
    assert entries[-1][1].name == "fields_000002.vtu"
    assert meshio.read(entries[-1][1]).point_data["|u|"][0] == 2.0
    # a fresh writer replaces the old collection and its files
    PVDWriter(tmp_path).write(snap(0.0))
    assert [t for t, _ in read_pvd(tmp_path / "fields.pvd")] == [0.0]
    assert sorted(f.name for f in tmp_path.glob("*.vtu")) == ["fields_000000.vtu"]
