"""Simulation API: output times, diagnostics, stop criteria, callbacks, failure handling,
configuration files and the ``monolayer simulate`` command."""

from __future__ import annotations

import re
import tomllib

import numpy as np
import pytest
import xarray as xr

from monolayer import Parameters
from monolayer.cli import main as cli_main
from monolayer.freeboundary import IterationInterval, MeshSpec, Simulation, TimeInterval
from monolayer.freeboundary.config import DEFAULT_CONFIG, load_config, parse_config

pytestmark = pytest.mark.filterwarnings("ignore::monolayer.ParameterRangeWarning")

COARSE = MeshSpec(0.15, 0.3)


def _sim(**kw):
    kw.setdefault("mesh", COARSE)
    return Simulation(Parameters(1, 0.1, 0), k=1.0, amplitude=0.02, **kw)


def test_output_times_exact_and_variables():
    times = [0.0, 0.1, 0.25, 0.3]
    res = _sim().run(0.3, output_times=times)
    ts = res.timeseries
    np.testing.assert_array_equal(ts.t.values, times)
    for var in ("L1", "L_mean", "area", "dt", "min_quality", "L1_cos", "fingers"):
        assert var in ts
    assert res.status == 0 and res.success
    assert len(res.steps.t) >= len(times) - 1
    assert set(res.edges) == set(times)
    # mean front and area are consistent, the one initial finger is seen
    np.testing.assert_allclose(ts.L_mean.values, ts.area.values / np.pi)
    assert np.all(ts.fingers.values == 1)
    assert ts.attrs["param_Lambda"] == 1.0 and "monolayer_version" in ts.attrs


def test_stop_criteria_and_callbacks():
    seen = []
    sim = _sim(max_steps=3)
    sim.add_callback("every2", lambda s: seen.append(s.n_steps), IterationInterval(2))
    res = sim.run(5.0)
    assert res.status == 1 and "max_steps" in res.message
    assert seen == [2]

    sim = _sim(L1_max=0.0201)
    res = sim.run(5.0)
    assert res.status == 1 and "L1_max" in res.message
    assert abs(res.timeseries.L1.values[-1]) > 0.0201

    sim = _sim()
    sim.add_stop_condition("late", lambda s: "custom stop" if s.t > 0.05 else False)
    fired = []
    sim.add_callback("dt", lambda s: fired.append(s.t), TimeInterval(0.02))
    res = sim.run(5.0)
    assert res.message == "custom stop" and res.t > 0.05
    assert len(fired) >= 1


def test_step_size_collapse_keeps_last_good_state():
    with pytest.raises(ValueError, match="dt_initial"):  # below dt_min: refused up front
        _sim(dt_initial=1e-3, dt_min=1.0)
    sim = _sim(dt_min=0.5)  # the automatic first step is far below it
    res = sim.run(1.0)
    assert res.status == -1 and "collapsed" in res.message
    np.testing.assert_allclose(res.edge.points[:, 1], res.edges[0.0][:, 1])
    assert res.t == 0.0


def test_tangled_stage_is_rejected_not_fatal():
    # a first step far too large (inaccurate, or tangling a stage mesh) is rejected, dt is
    # reduced and the run continues
    res = _sim(dt_initial=20.0, max_steps=2).run(30.0)
    assert res.status == 1, res.message
    assert res.stats["rejected"] >= 1
    assert res.timeseries.min_quality.values.min() > 0


def test_default_config_parses_and_matches_documentation():
    data = tomllib.loads(DEFAULT_CONFIG)
    cfg = parse_config(data)
    assert cfg.params == Parameters(1.0, 0.1, 0.0)
    assert cfg.time["stepper"] == "abm4"
    assert len(cfg.output_times()) == 21
    assert cfg.solver.linear == "reuse"


@pytest.mark.parametrize(
    "patch, match",
    [
        ({"initial": {"k": -1}}, "k must be > 0"),
        ({"time": {"stepper": "bdf"}}, "stepper must be one of"),
        ({"mesh": {"tangential": "eulerian"}}, "tangential must be one of"),
        ({"mesh": {"h_edge": 0.5, "h_bulk": 0.1}}, "h_bulk"),
        ({"parameters": {"Lambda": -1, "beta": 0, "alpha": 0}}, "Lambda"),
        ({"output": {"colour": "red"}}, "unknown key"),
        ({"initial": {"modes": {"x": 0.1}}}, "integers"),
        ({"time": {"rtol": "tight"}}, "rtol must be a number"),
        ({"nonsense": {}}, "unknown table"),
    ],
)
def test_bad_config_fails_before_meshing(tmp_path, monkeypatch, patch, match):
    import monolayer.freeboundary.discretisation as disc

    def boom(*a, **k):
        raise AssertionError("a mesh was built for a bad config")

    monkeypatch.setattr(disc, "build_mesh", boom)
    data = tomllib.loads(DEFAULT_CONFIG)
    for table, values in patch.items():
        data.setdefault(table, {}).update(values)
    with pytest.raises(ValueError, match=match):
        parse_config(data)
    # and through the CLI: one line on stderr, exit code 2
    import tomli_w

    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    assert cli_main(["simulate", str(path)]) == 2


def test_cli_print_config_and_tiny_run(tmp_path, capsys):
    assert cli_main(["simulate", "--print-config"]) == 0
    text = capsys.readouterr().out
    assert text == DEFAULT_CONFIG
    cfg = text.replace("t_end = 10.0 ", "t_end = 0.2 ").replace("n_outputs = 21", "n_outputs = 3")
    cfg = cfg.replace('h_edge = "auto"', "h_edge = 0.15").replace('h_bulk = "auto"', "h_bulk = 0.3")
    cfg = cfg.replace("k = 0.5 ", "k = 1.0 ")
    path = tmp_path / "run.toml"
    path.write_text(cfg)
    out = tmp_path / "out"
    assert cli_main(["simulate", str(path), "-o", str(out), "--no-progress", "--gif"]) == 0
    ts = xr.load_dataset(out / "timeseries.nc")
    np.testing.assert_allclose(ts.t.values, [0.0, 0.1, 0.2])
    assert ts.attrs["status"] == 0 and ts.attrs["param_Lambda"] == 1.0
    assert "monolayer_version" in ts.attrs and "rtol" in ts.attrs
    from monolayer.io.timeseries import edges_from_dataset

    assert sorted(edges_from_dataset(ts)) == [0.0, 0.1, 0.2]
    steps = xr.load_dataset(out / "steps.nc")  # every accepted step
    # every accepted step and t = 0; the two output times are among them
    assert steps.sizes["t"] == ts.attrs["steps"] + 1 >= 3 and steps.attrs["status"] == 0
    assert set(ts.t.values) <= set(steps.t.values)
    assert not (out / "edges.nc").exists()  # [output] edges = "" by default
    for name in ("fields.pvd", "checkpoint.npz", "edges.png", "snapshot_final.png"):
        assert (out / name).is_file(), name
    assert (out / "edges.gif").is_file() and (out / "fields.gif").is_file()
    assert load_config(path).t_end == 0.2
    # --out is the same as -o; a finished run has nothing to resume (exit code 0)
    assert cli_main(["simulate", str(path), "--out", str(out), "--resume", "--no-progress"]) == 0


def test_cli_legacy_output_keys(tmp_path):
    """Old ``[output]`` tables keep working: edges.nc, no fields with vtk = "", names."""
    text = (
        "[parameters]\nLambda = 1.0\nbeta = 0.5\nalpha = 0.0\n[initial]\nk = 1.0\n"
        "[mesh]\nh_edge = 0.15\nh_bulk = 0.3\n[time]\nt_end = 0.1\n"
        '[output]\nn_outputs = 2\ntimeseries = "ts.nc"\nsteps = ""\n'
        'edges = "edges.nc"\nvtk = ""\npictures = false\nprogress = false\n'
        "checkpoint_every_steps = 0\ncheckpoint_every_seconds = 0\n"
    )
    path = tmp_path / "old.toml"
    path.write_text(text)
    out = tmp_path / "out"
    assert cli_main(["simulate", str(path), "--output", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["checkpoint.npz", "edges.nc", "ts.nc"]
    edges = xr.load_dataset(out / "edges.nc")
    assert edges.x.shape[0] == 2 and edges.attrs["status"] == 0
    assert int(edges.n_points[0]) == np.count_nonzero(np.isfinite(edges.x.values[0]))


def test_checkpoint_state_restarts_exactly():
    """run(restart=checkpoint_state()) continues bit-identically (same mesh, no remesh)."""
    from monolayer.io.checkpoint import load_checkpoint, save_checkpoint

    def make():
        return Simulation(
            Parameters(Lambda=1.0, beta=0.5, alpha=-0.5),
            k=1.0,
            amplitude=0.1,
            mesh=MeshSpec(0.15, 0.3),
            rtol=1e-6,
            dt_max=0.07,
        )

    times = np.linspace(0.0, 0.3, 4)
    ref = make().run(0.3, output_times=times)
    states = {}

    class Grab:
        def write(self, sim):
            states[sim.n_steps] = sim.checkpoint_state()
            assert sim.last_record()["t"] == sim.t

        def close(self, sim, result):
            pass

    first = make()
    first.add_writer("grab", Grab(), IterationInterval(1))
    first.run(0.3, output_times=times)
    assert 0 in states  # writers fire once at t = 0, after the initial solve
    n = sorted(states)[len(states) // 2]
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        save_checkpoint(Path(d) / "c.npz", states[n])
        state = load_checkpoint(Path(d) / "c.npz")
    res = make().run(0.3, output_times=times, restart=state)
    np.testing.assert_array_equal(res.edge.points, ref.edge.points)
    np.testing.assert_array_equal(res.timeseries["L1"].values, ref.timeseries["L1"].values)
    assert res.stats["steps"] == ref.stats["steps"]
    assert sorted(res.edges) == sorted(ref.edges)


def test_physical_parameters_config():
    data = tomllib.loads(DEFAULT_CONFIG)
    del data["parameters"]
    data["physical"] = dict(ell=200.0, mu=1e5, h=5.0, T=0.2, Lc=50.0, zeta=-10.0, xi=1.0)
    data["time"]["t_end_hours"] = 2.0
    with pytest.raises(ValueError, match="t_end_hours and time.t_end are both given"):
        parse_config(data)
    del data["time"]["t_end"]
    cfg = parse_config(data)
    assert cfg.params.Lambda == pytest.approx(4.0)
    assert cfg.t_end == pytest.approx(2.0 / cfg.physical.time_scale)


EXAMPLES = sorted((__import__("pathlib").Path(__file__).parents[1] / "examples").glob("sim_*.toml"))


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_configs_are_valid(path):
    cfg = load_config(path)
    assert cfg.t_end > 0


def test_tiny_example_runs_end_to_end(tmp_path):
    path = next(p for p in EXAMPLES if p.name == "sim_tiny.toml")
    assert cli_main(["simulate", str(path), "-o", str(tmp_path), "--no-progress"]) == 0
    ts = xr.load_dataset(tmp_path / "timeseries.nc")
    assert ts.attrs["param_Ca"] == pytest.approx(0.01)
    assert len(ts.t) == 6


def test_physical_example_records_its_scales(tmp_path):
    path = next(p for p in EXAMPLES if p.name == "sim_physical.toml")
    cfg = load_config(path)
    # shorten the run, keep the physical table
    text = path.read_text().replace("t_end_hours = 2.0", "t_end_hours = 0.01")
    text = text.replace('h_edge = "auto"', "h_edge = 0.15").replace(
        'h_bulk = "auto"', "h_bulk = 0.3"
    )
    text = text.replace("k = 0.5 ", "k = 1.0 ").replace("n_outputs = 21", "n_outputs = 2 ")
    short = tmp_path / "phys.toml"
    short.write_text(text)
    assert cli_main(["simulate", str(short), "-o", str(tmp_path), "--no-progress"]) == 0
    ts = xr.load_dataset(tmp_path / "timeseries.nc")
    assert ts.attrs["time_scale_hours"] == pytest.approx(cfg.physical.time_scale)
    assert ts.attrs["physical_ell"] == cfg.physical.ell
    assert ts.t.values[-1] == pytest.approx(0.01 / cfg.physical.time_scale)


def test_print_config_lists_every_key_with_its_default():
    """``--print-config`` (DEFAULT_CONFIG) and the typed tables of the loader agree."""
    from dataclasses import MISSING, fields

    from monolayer.freeboundary.config import TABLES

    data = tomllib.loads(DEFAULT_CONFIG)
    for table in TABLES:
        shown = data[table.name]
        for f in fields(table):
            default = f.default if f.default is not MISSING else f.default_factory()
            if not f.metadata["shown"]:  # commented out there
                assert f.name not in shown and f"# {f.name} = " in DEFAULT_CONFIG
                continue
            assert shown[f.name] == default, (table.name, f.name)
        assert set(shown) <= {f.name for f in fields(table)}
    out = parse_config(data).output
    assert out["checkpoint_every_steps"] == 50 and out["checkpoint_every_seconds"] == 600.0
    assert out["pictures"] is True and out["movie"] is True


def test_print_config_round_trips_to_the_simulation_defaults():
    """The default configuration is ``Simulation(Parameters(1, 0.1, 0), k=0.5)``."""
    from monolayer.freeboundary import Simulation

    a = Simulation.from_config(DEFAULT_CONFIG)
    b = Simulation(Parameters(1.0, 0.1, 0.0), k=0.5)
    for name in (
        "params", "k", "mesh_spec", "rtol", "atol", "dt_initial", "dt_max", "dt_min",
        "remesh_quality", "tangential", "linear_solver", "max_steps", "wall_time_limit",
        "L1_max",
    ):  # fmt: skip
        assert getattr(a, name) == getattr(b, name), name
    assert a.stepper.name == b.stepper.name and a.stepper.norm == b.stepper.norm
    np.testing.assert_array_equal(a.initial_edge.points, b.initial_edge.points)
    assert a.config.t_end == 10.0 and "contact" in a.stop_conditions


def test_config_errors_name_file_key_and_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[parameters]\nLambda = 1.0\nbeta = 0.1\nalpha = 0.0\n\n[time]\nrtol = -1\n")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}:7: time.rtol must be > 0"):
        load_config(path)


def test_remesh_retries_when_netgen_fails_once(monkeypatch):
    """A netgen failure on one point set is retried with another edge spacing; the remesh
    then succeeds and keeps the edge (same area)."""
    import monolayer.freeboundary.discretisation as disc

    sim = Simulation(Parameters(1, 0.1, 0), k=1.0, amplitude=0.05, mesh=MeshSpec(0.15, 0.3))
    sim.run(0.2, output_times=[0.0, 0.2])
    area = sim._disc.area()
    real = disc.build_mesh
    calls = []

    def flaky(edge, spec, **kwargs):
        calls.append(len(edge.points))
        if len(calls) == 1:
            raise RuntimeError("netgen did not mesh the whole domain (simulated)")
        return real(edge, spec)

    monkeypatch.setattr(disc, "build_mesh", flaky)
    before = sim.state.remeshes
    sim._remesh()
    assert len(calls) == 2 and calls[0] != calls[1]  # a second, different point set
    assert sim.state.remeshes == before + 1
    assert sim._disc.area() == pytest.approx(area, rel=1e-4)


def test_remesh_gives_up_after_every_spacing_failed(monkeypatch):
    import monolayer.freeboundary.discretisation as disc

    sim = Simulation(Parameters(1, 0.1, 0), k=1.0, amplitude=0.05, mesh=MeshSpec(0.15, 0.3))
    sim.run(0.1, output_times=[0.0, 0.1])
    old = sim._disc

    def broken(edge, spec, **kwargs):
        raise RuntimeError("netgen did not mesh the whole domain (simulated)")

    monkeypatch.setattr(disc, "build_mesh", broken)
    with pytest.raises(RuntimeError, match="simulated"):
        sim._remesh()
    assert sim._disc is old  # the last good state is kept


def _contact_config(tmp_path, mode: str, t_end: float):
    """A run whose trough pinches at the mirror x = 0 at t ~ 4.2 (L10 = 0.3, k = 1)."""
    cfg = DEFAULT_CONFIG.replace("t_end = 10.0 ", f"t_end = {t_end} ")
    cfg = cfg.replace("k = 0.5 ", "k = 1.0 ").replace("amplitude = 0.01 ", "amplitude = 0.3 ")
    cfg = cfg.replace('h_edge = "auto"', "h_edge = 0.1").replace('h_bulk = "auto"', "h_bulk = 0.2")
    cfg = cfg.replace("rtol = 1e-5 ", "rtol = 1e-4 ")
    cfg = cfg.replace('mode = "merge" ', f'mode = "{mode}" ')
    for a, b in (
        ("pictures = true", "pictures = false"),
        ("movie = true", "movie = false"),
        ('vtk = "fields"', 'vtk = ""'),
        ("progress = true", "progress = false"),
    ):
        cfg = cfg.replace(a, b)
    path = tmp_path / f"contact_{mode}.toml"
    path.write_text(cfg)
    return path


def test_simulate_stops_at_edge_contact_when_asked(tmp_path, capsys):
    path = _contact_config(tmp_path, "stop", t_end=6.0)
    assert cli_main(["simulate", str(path), "-o", str(tmp_path / "a")]) == 3  # stopped early
    err = capsys.readouterr().err
    assert "edge self-contact at t = 4." in err and "mirror x=0" in err
    ts = xr.load_dataset(tmp_path / "a" / "timeseries.nc")
    assert ts.attrs["status"] != 0 and 4.0 < ts.attrs["last_t"] < 4.5
    assert "self-contact" in ts.attrs["message"]


def test_simulate_records_contact_and_goes_on_when_asked(tmp_path, capsys):
    path = _contact_config(tmp_path, "record", t_end=4.25)
    assert cli_main(["simulate", str(path), "-o", str(tmp_path / "b")]) == 0
    err = capsys.readouterr().err
    assert "contact recorded: edge self-contact at t = 4." in err
    assert xr.load_dataset(tmp_path / "b" / "timeseries.nc").attrs["status"] == 0


def test_bad_contact_table_is_rejected():
    data = tomllib.loads(DEFAULT_CONFIG)
    data["contact"]["max_turn"] = 270
    with pytest.raises(ValueError, match="max_turn"):
        parse_config(data)
    data["contact"]["max_turn"] = 45
    data["contact"]["rel_distance"] = 0
    with pytest.raises(ValueError, match="rel_distance"):
        parse_config(data)


def test_simulate_goes_on_through_the_pinch_by_default(tmp_path, capsys):
    """[contact] mode = "merge": the trough meeting its mirror image at x = 0 at t ~ 4.2
    is a change of topology (events in the time series and on the progress line); the run
    reaches t_end."""
    import json

    path = _contact_config(tmp_path, "merge", t_end=6.0)
    assert cli_main(["simulate", str(path), "-o", str(tmp_path / "m")]) == 0
    err = capsys.readouterr().err
    ts = xr.load_dataset(tmp_path / "m" / "timeseries.nc")
    events = json.loads(ts.attrs["topology_events"])
    assert ts.attrs["status"] == 0 and float(ts.t[-1]) == 6.0
    assert events and all("mirror x = 0" in e["kind"] for e in events)
    assert 4.0 < events[0]["t"] < 4.5 and events[0]["kind"] in err
    assert np.all(ts.n_holes.values >= 0) and "hole_area" in ts
