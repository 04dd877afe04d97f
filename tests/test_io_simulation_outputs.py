"""Outputs of a real (tiny) free-boundary run: time series, ParaView series, checkpoint,
pictures; readable while the run goes on and after a failure; CLI exit codes."""

from __future__ import annotations

import meshio
import numpy as np
import pytest
import xarray as xr

from monolayer.cli import main as cli_main
from monolayer.freeboundary.schedules import AtOutputTimes
from monolayer.io import outputs as fio
from monolayer.io.checkpoint import load_checkpoint
from monolayer.io.timeseries import edges_from_dataset
from monolayer.io.vtk import read_pvd

CONFIG = """\
[parameters]
Lambda = 0.0
beta = 0.0
alpha = -0.5
Ca = 0.01

[initial]
k = 1.0
amplitude = 0.05

[mesh]
h_edge = 0.15
h_bulk = 0.3

[time]
t_end = 0.2

[output]
n_outputs = 3
progress = false
"""

PHYSICAL = """\
[physical]
ell = 100.0
mu = 1e4
h = 5.0
T = 0.5
Lc = 50.0
zeta = -5.0
xi = 0.2
gamma = 0.0
"""


def _read(path):
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        return ds.load()


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One tiny run with all outputs; files are inspected while it runs."""
    from monolayer.freeboundary import Simulation

    tmp = tmp_path_factory.mktemp("run")
    cfg_path = tmp / "sim.toml"
    cfg_path.write_text(CONFIG)
    sim = Simulation.from_config(cfg_path)
    out = tmp / "out"
    outputs = fio.attach_outputs(
        sim, out, sim.config.output_times(), checkpoint_every_steps=1, attrs={"note": "test"}
    )
    seen = []

    def peek(s):  # a reader looking at the files while the run goes on
        if (out / "timeseries.nc").is_file():
            ds = _read(out / "timeseries.nc")
            entries = read_pvd(out / "fields.pvd")
            assert all(f.is_file() for _, f in entries)
            seen.append((s.n_steps, ds.sizes["t"], len(entries), ds.attrs["status_name"]))

    sim.add_callback("peek", peek)
    result = sim.run()  # the configuration's t_end and output times
    return sim, result, out, outputs, seen


def test_timeseries_file(run):
    sim, result, out, _, seen = run
    ds = _read(out / "timeseries.nc")
    np.testing.assert_array_equal(ds["t"].values, [0.0, 0.1, 0.2])
    for name in result.timeseries.data_vars:  # every diagnostic of the solver core
        np.testing.assert_array_equal(ds[name].values, result.timeseries[name].values)
    for t, edge in edges_from_dataset(ds).items():
        np.testing.assert_array_equal(edge, result.edges[t])
    assert list(ds["edge_n"].values) == [len(result.edges[t]) for t in (0.0, 0.1, 0.2)]
    assert ds.attrs["status"] == 0 and ds.attrs["message"] == result.message
    assert ds.attrs["success"] == 1 and ds.attrs["status_name"] == "reached_end"
    assert ds.attrs["param_alpha"] == -0.5 and ds.attrs["note"] == "test"
    assert "monolayer_version" in ds.attrs and ds.attrs["stepper"] == "abm4"
    np.testing.assert_array_equal(ds["last_edge_y"].values, result.edge.points[:, 1])
    # while running: the file grew output by output and said "running"
    assert seen and all(status == "running" for *_, status in seen)
    assert [n for _, n, _, _ in seen] == sorted(n for _, n, _, _ in seen)


def test_fields_series(run):
    sim, result, out, _, _ = run
    entries = read_pvd(out / "fields.pvd")
    # writers run after accepted steps (and at t = 0 if the solver calls them there)
    assert [t for t, _ in entries if t > 0] == [0.1, 0.2]
    last = meshio.read(entries[-1][1])
    assert {"u", "|u|", "p", "|p|", "stress"} <= set(last.point_data)
    assert last.cells[0].type == "triangle6"
    # the snapshot is on the moved mesh: its top nodes are the final edge
    edge = result.edges[0.2]
    top = last.points[np.isin(np.round(last.points[:, 0], 12), np.round(edge[:, 0], 12))]
    assert top[:, 1].max() == pytest.approx(edge[:, 1].max(), rel=1e-10)
    # |p| = 1 on the edge (p = n), |u| > 0 somewhere
    assert last.point_data["|p|"].max() == pytest.approx(1.0, abs=1e-5)  # P2 interpolant of n
    assert last.point_data["|u|"].max() > 0


def test_checkpoint_written(run):
    sim, result, out, outputs, _ = run
    state, header = load_checkpoint(out / "checkpoint.npz", with_metadata=True)
    assert state["t"] == result.t and state["n_steps"] == result.stats["steps"]
    assert state["final_status"] == 0
    assert outputs.checkpoint.count == result.stats["steps"] + 1  # every step, and the end
    assert header["monolayer_version"] and state["resumable"] is True


@pytest.mark.filterwarnings("ignore::monolayer.plotting.movies.MovieFallbackWarning")
def test_pictures_from_files(run):
    _, _, out, _, _ = run
    import imageio.v3 as iio

    from monolayer.plotting.runs import make_pictures

    files = make_pictures(out, movies=True, force_gif=True, dpi=30)
    names = sorted(p.name for p in files)
    assert names == ["edges.gif", "edges.png", "fields.gif", "snapshot_final.png"]
    img = np.asarray(iio.imread(out / "snapshot_final.png"))[..., :3]
    assert np.mean(np.any(img < 245, axis=-1)) > 0.3  # not blank
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 100
    assert iio.imread(out / "fields.gif", index=None).shape[0] == len(read_pvd(out / "fields.pvd"))


def test_physical_run_failure_and_exit_codes(tmp_path, monkeypatch, capsys):
    """A failure mid-run: specific message, exit code 1, files so far readable."""
    cfg = tmp_path / "phys.toml"
    text = (
        CONFIG.replace(
            "[parameters]\nLambda = 0.0\nbeta = 0.0\nalpha = -0.5\nCa = 0.01\n", PHYSICAL
        )
        .replace("t_end = 0.2", "t_end = 0.3")
        .replace("n_outputs = 3", "n_outputs = 4")
    )
    text = text.replace("h_edge = 0.15", "h_edge = 0.1")
    cfg.write_text(text)
    real = fio.extract_fields

    def flaky(*args, **kwargs):
        if kwargs["time"] > 0.15:  # at the second output time (0.2)
            raise FloatingPointError("injected failure")
        return real(*args, **kwargs)

    monkeypatch.setattr(fio, "extract_fields", flaky)
    out = tmp_path / "out"
    drawn = {}

    def spy_edges(edges, k, path, length_scale=None, *args, **kwargs):
        drawn["length_scale"] = length_scale
        drawn["times"] = sorted(edges)

    monkeypatch.setattr("monolayer.plotting.snapshots.plot_edges", spy_edges)
    code = cli_main(["simulate", str(cfg), "--out", str(out), "--no-movies", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 1
    assert "failed: simulation aborted: FloatingPointError: injected failure" in err
    ds = _read(out / "timeseries.nc")
    assert ds.attrs["status"] == -1 and "injected failure" in ds.attrs["message"]
    # t = 0 and two outputs (the time series is written before the fields at an output)
    assert ds.sizes["t"] == 3
    assert ds.attrs["length_scale_um"] == 100.0
    assert len([t for t, _ in read_pvd(out / "fields.pvd") if t > 0]) == 1
    ckpt = load_checkpoint(out / "checkpoint.npz")
    assert ckpt["n_steps"] >= 1 and ckpt["final_status"] == -1
    assert "injected failure" in ckpt["final_message"]
    # pictures of what was written, in um (the run has physical parameters)
    assert drawn == {"length_scale": 100.0, "times": list(ds["t"].values)}
    assert (out / "snapshot_final.png").is_file()


def test_cli_errors(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[time]\nt_end = -1\n")
    assert cli_main(["simulate", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "t_end must be > 0" in capsys.readouterr().err
    good = tmp_path / "good.toml"
    good.write_text(CONFIG)
    assert cli_main(["simulate", str(good), "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "no checkpoint at" in capsys.readouterr().err


def test_resume_refuses_an_unresumable_or_foreign_checkpoint(tmp_path, capsys):
    from monolayer.io.checkpoint import save_checkpoint

    cfg = tmp_path / "sim.toml"
    cfg.write_text(CONFIG)
    out = tmp_path / "out"
    save_checkpoint(out / "checkpoint.npz", {"t": 0.1, "resumable": False}, {"config": CONFIG})
    assert cli_main(["simulate", str(cfg), "--out", str(out), "--resume"]) == 2
    assert "cannot be resumed" in capsys.readouterr().err
    save_checkpoint(out / "checkpoint.npz", {"t": 0.1, "resumable": True}, {"config": "other"})
    assert cli_main(["simulate", str(cfg), "--out", str(out), "--resume"]) == 2
    assert "differs from the configuration" in capsys.readouterr().err


def test_output_time_schedule():
    sched = AtOutputTimes(np.array([0.0, 0.5, 1.0]))

    class S:
        t = 0.5 * (1 + 1e-14)

    assert sched(S())
    S.t = 0.75
    assert not sched(S())
    # the stepper lands on the next output time
    assert sched.next_time(0.0) == 0.5 and sched.next_time(0.75) == 1.0
    assert sched.next_time(1.0) is None


class _FakeDisc:
    def __init__(self, sim):
        self.sim = sim
        self.edge0 = type("E", (), {"points": self.edge_points()})()

    def edge_points(self):
        x = np.linspace(0.0, np.pi, 5)
        return np.column_stack([x, 1.0 + self.sim.t + 0 * x])


class _FakeSim:
    """What the writers read from a simulation (no finite elements)."""

    def __init__(self):
        self.t, self.n_steps = 0.0, 0
        self.disc = _FakeDisc(self)
        self.rows = [{"t": 0.0, "L1": 0.0}]

    def attrs(self):
        return {"k": 1.0}

    def last_record(self):
        return dict(self.rows[-1])

    def checkpoint_state(self):
        return {"t": self.t, "n_steps": self.n_steps}

    def step(self, dt):
        self.t += dt
        self.n_steps += 1
        self.rows.append({"t": self.t, "L1": 0.1 * self.t})


def test_timeseries_on_disk_holds_every_output_before_each_checkpoint(tmp_path):
    sim = _FakeSim()
    times = AtOutputTimes(np.arange(0.0, 1.01, 0.25))
    ts = fio.TimeseriesOutput(tmp_path / "ts.nc", times)
    ck = fio.CheckpointOutput(tmp_path / "ck.npz", before_save=ts.flush)
    ts.initialize(sim)
    ts.write(sim)  # t = 0
    for n in (2, 3):
        sim.step(0.25)
        ts.write(sim)  # every output time is on disk as soon as it is reached
        assert _read(tmp_path / "ts.nc").sizes["t"] == n
    ts.write(sim)  # the same time twice is one record
    ck.write(sim)
    ds = _read(tmp_path / "ts.nc")
    assert list(ds["t"].values) == [0.0, 0.25, 0.5]
    np.testing.assert_allclose(ds["L1"].values, [0.0, 0.025, 0.05])
    assert load_checkpoint(tmp_path / "ck.npz")["t"] == 0.5
