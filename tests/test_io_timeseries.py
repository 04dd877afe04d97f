"""Time-series NetCDF: padded edges, attributes, readable after every output, resume."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from monolayer.io.timeseries import (
    TimeseriesRecorder,
    edges_from_dataset,
    timeseries_dataset,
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
