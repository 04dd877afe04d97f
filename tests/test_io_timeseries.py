"""Time-series NetCDF: padded edges, attributes, readable after every output, resume."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from monolayer.io.timeseries import (
    TimeseriesRecorder,
    edges_from_dataset,
    pad_edges,
    timeseries_dataset,
    unpad_edges,
    write_netcdf_atomic,
)


def _edge(n: int, t: float) -> np.ndarray:
    x = np.linspace(0.0, np.pi, n)
    return np.column_stack([x, 1.0 + t - 0.01 * np.exp(t) * np.cos(x)])


def _read(path):
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


def test_padded_edges_round_trip(tmp_path):
    edges = [_edge(11, 0.0), _edge(17, 0.5), _edge(5, 1.0)]
    ds = timeseries_dataset(
        [0.0, 0.5, 1.0],
        {"L1": [0.01, 0.02, 0.03]},
        edges,
        attrs={"param_Lambda": 8.0, "dt_max": None, "monolayer_version": "0.1.0", "ok": True},
        long_names={"L1": "amplitude"},
    )
    assert ds["edge_x"].dims == ("t", "point") and ds.sizes["point"] == 17
    write_netcdf_atomic(ds, tmp_path / "ts.nc")
    back = _read(tmp_path / "ts.nc")
    assert list(back["edge_n"].values) == [11, 17, 5]
    for (t, e), ref in zip(edges_from_dataset(back).items(), edges, strict=True):
        assert e.tobytes() == ref.tobytes()
        assert t in (0.0, 0.5, 1.0)
    assert np.isnan(back["edge_x"].values[0, 11:]).all()
    assert back.attrs["param_Lambda"] == 8.0 and back.attrs["dt_max"] == "None"
    assert back.attrs["ok"] == 1
    assert back["L1"].attrs["long_name"] == "amplitude"


def test_shape_checks():
    with pytest.raises(ValueError, match="edge curves"):
        timeseries_dataset([0.0, 1.0], {}, [_edge(3, 0)])
    with pytest.raises(ValueError, match="diagnostic 'L1'"):
        timeseries_dataset([0.0], {"L1": [1.0, 2.0]}, [_edge(3, 0)])


def test_recorder_file_is_current_after_every_output(tmp_path):
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path, attrs={"k": 1.0})
    for i, t in enumerate([0.0, 0.25, 0.5]):
        rec.append(t, {"t": t, "L1": 0.01 * (i + 1), "area": 3.0 + t}, _edge(9 + 2 * i, t))
        back = _read(path)  # what a crash right now would leave behind
        assert back.sizes["t"] == i + 1 and back.attrs["status"] == "running"
        assert back["L1"].values[-1] == 0.01 * (i + 1)
    with pytest.raises(ValueError, match="not after"):
        rec.append(0.5, {"L1": 0.0}, _edge(3, 0.5))
    rec.close("failed", "remeshing failed at t = 0.5", steps=12)
    back = _read(path)
    assert back.attrs["status"] == "failed" and back.attrs["steps"] == 12
    assert [p.name for p in tmp_path.iterdir()] == ["timeseries.nc"]  # no temp files left


def test_recorder_reload_and_truncate_for_resume(tmp_path):
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path, attrs={"k": 0.5}, long_names={"L1": "amplitude"})
    for t in (0.0, 1.0, 2.0, 3.0):
        rec.append(t, {"L1": t / 10, "fingers": 1.0}, _edge(7 + int(t), t))
    again = TimeseriesRecorder.load(path)
    assert again.times == [0.0, 1.0, 2.0, 3.0] and again.attrs["k"] == 0.5
    assert again.long_names == {"L1": "amplitude"}
    again.truncate(1.5)  # checkpoint at t = 1.5
    again.append(2.0, {"L1": 0.2, "fingers": 1.0}, _edge(9, 2.0))
    back = _read(path)
    assert list(back["t"].values) == [0.0, 1.0, 2.0]
    ref = _read(path)
    assert ref["edge_y"].values[1, :8].tobytes() == _edge(8, 1.0)[:, 1].tobytes()


def test_put_inserts_in_order_or_replaces():
    rec = TimeseriesRecorder(None)
    for t in (0.0, 2.0):
        rec.append(t, {"L1": t}, _edge(3, t))
    rec.put(1.0, {"L1": 1.0}, _edge(4, 1.0))
    rec.put(2.0, {"L1": 20.0}, _edge(5, 2.0))
    assert rec.times == [0.0, 1.0, 2.0]
    assert [r["L1"] for r in rec.rows] == [0.0, 1.0, 20.0]
    assert [len(e) for e in rec.edges] == [3, 4, 5]
    assert rec.write() is None  # memory only


# --- the appendable file ----------------------------------------------------------------------
def _record(rec, i, n_points=None):
    t = 0.1 * i
    n = n_points if n_points is not None else 6 + (5 * i) % 9  # grows and shrinks
    rec.append(t, {"t": t, "L1": 0.01 * np.exp(t), "area": 3.0 + t}, _edge(n, t))


def test_appended_file_equals_the_dataset_in_memory(tmp_path):
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path, attrs={"k": 1.0, "modes": [1, 2]}, long_names={"L1": "amp"})
    for i in range(12):
        _record(rec, i)
        xr.testing.assert_identical(_read(path), rec.dataset())
    rec.close("ok", "reached t_end", steps=40)
    back = _read(path)
    xr.testing.assert_identical(back, rec.dataset())
    assert back.attrs["status"] == "ok" and back.attrs["steps"] == 40
    assert list(back.attrs["modes"]) == [1, 2]


def test_records_are_appended_in_place_along_unlimited_dimensions(tmp_path):
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path)
    _record(rec, 0)
    inode = path.stat().st_ino
    for i in range(1, 5):
        _record(rec, i)
        assert path.stat().st_ino == inode  # extended, not replaced
    with h5py.File(path, "r") as h:
        assert h["edge_x"].maxshape == (None, None) and h["L1"].maxshape == (None,)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["timeseries.nc"]


def test_truncate_shrinks_the_file_at_once(tmp_path):
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path)
    for i in range(6):
        _record(rec, i)
    rec.truncate(0.25)
    assert list(_read(path)["t"].values) == [0.0, 0.1, 0.2]
    _record(rec, 3, n_points=4)
    again = TimeseriesRecorder.load(path)
    again.truncate(0.15)  # a resume: reload, then cut at the checkpoint time
    assert list(_read(path)["t"].values) == [0.0, 0.1]
    _record(again, 2)
    xr.testing.assert_identical(_read(path), again.dataset())


def test_put_and_a_new_diagnostic_rewrite_what_changed(tmp_path):
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path)
    for i in (0, 2, 4):
        _record(rec, i)
    rec.put(0.1, {"L1": 5.0, "area": 1.0}, _edge(20, 0.1))  # longer edge, inserted
    rec.put(0.4, {"L1": 7.0, "area": 2.0}, _edge(3, 0.4))  # replaced
    rec.write()
    xr.testing.assert_identical(_read(path), rec.dataset())
    rec.append(0.5, {"L1": 1.0, "area": 1.0, "fingers": 2.0}, _edge(5, 0.5))
    back = _read(path)
    xr.testing.assert_identical(back, rec.dataset())
    assert np.isnan(back["fingers"].values[:-1]).all() and back["fingers"].values[-1] == 2.0


def test_a_reader_holding_the_file_open_does_not_stop_the_run(tmp_path):
    h5py = pytest.importorskip("h5py")
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path)
    _record(rec, 0)
    with h5py.File(path, "r"):  # e.g. a notebook looking at the file
        _record(rec, 1)  # cannot extend a file open elsewhere: replaced atomically instead
    _record(rec, 2)
    xr.testing.assert_identical(_read(path), rec.dataset())


def test_load_ignores_variables_not_on_t(tmp_path):
    path = tmp_path / "timeseries.nc"
    rec = TimeseriesRecorder(path)
    for i in range(3):
        _record(rec, i)
    ds = rec.dataset()
    ds["last_edge_x"] = ("last_point", np.arange(4.0))  # the final file of a run has these
    write_netcdf_atomic(ds, path)
    again = TimeseriesRecorder.load(path)
    assert set(again.rows[0]) == {"L1", "area"} and again.times == rec.times


_KILLED = """
import os, sys
import numpy as np
from monolayer.io.timeseries import TimeseriesRecorder

rec = TimeseriesRecorder(sys.argv[1], attrs={"k": 1.0})
for i in range(7):
    x = np.linspace(0.0, np.pi, 10 + i)
    rec.append(0.1 * i, {"L1": float(i)}, np.column_stack([x, 1.0 + 0 * x]))
os._exit(9)  # killed: no close, no interpreter shutdown
"""


def test_a_run_killed_mid_way_leaves_a_readable_file(tmp_path):
    import subprocess
    import sys

    path = tmp_path / "timeseries.nc"
    proc = subprocess.run([sys.executable, "-c", _KILLED, str(path)], capture_output=True)
    assert proc.returncode == 9, proc.stderr.decode()
    back = _read(path)
    assert back.sizes["t"] == 7 and back.attrs["status"] == "running"
    assert list(back["edge_n"].values) == list(range(10, 17))
    assert list(back["L1"].values) == [float(i) for i in range(7)]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["timeseries.nc"]
    again = TimeseriesRecorder.load(path)  # and a resumed run continues it
    again.truncate(0.35)
    assert len(again) == 4 and _read(path).sizes["t"] == 4


def test_pad_and_unpad_edges():
    curves = [_edge(3, 0.0), _edge(0, 0.1), _edge(5, 0.2)]
    x, y, n = pad_edges(curves)
    assert x.shape == y.shape == (3, 5) and list(n) == [3, 0, 5] and n.dtype == np.int64
    assert np.isnan(x[0, 3:]).all() and np.isnan(y[1]).all()
    for back, ref in zip(unpad_edges(x, y, n), curves, strict=True):
        assert back.shape == ref.shape and back.tobytes() == ref.tobytes()
    assert pad_edges(curves, n_points=8)[0].shape == (3, 8)
    with pytest.raises(ValueError, match="shorter"):
        pad_edges(curves, n_points=4)
    x0, y0, n0 = pad_edges([])
    assert x0.shape == (0, 0) and unpad_edges(x0, y0, n0) == []
