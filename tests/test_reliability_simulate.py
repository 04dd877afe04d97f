"""Bad input to ``monolayer simulate``, its configuration and the ``Simulation`` API.

Every case is refused with one line on stderr and exit code 2 before any file or folder is
created (CLI), or with a ``ValueError``/``TypeError`` naming the argument (API); the cases
with a correct answer (a damaged time series next to a valid checkpoint, a run stopped by
a criterion) check the answer. The same input run twice gives bit-identical outputs,
remeshing included.
"""

from __future__ import annotations

import fcntl
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from monolayer import Parameters
from monolayer.cli import main as cli_main
from monolayer.freeboundary import MeshSpec, RunState, Simulation
from monolayer.io.checkpoint import save_checkpoint

TINY = """\
[parameters]
Lambda = 1.0
beta = 0.5
alpha = 0.0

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
pictures = false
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
"""


def _patch(text: str, table: str, line: str) -> str:
    """``text`` with ``line`` added at the top of ``[table]``."""
    return text.replace(f"[{table}]\n", f"[{table}]\n{line}\n")


def _files(root: Path) -> set[Path]:
    return {p for p in root.rglob("*")}


def _refused(capsys, tmp_path: Path, argv: list[str], match: str, keep: set[Path]) -> None:
    """Exit 2, one line on stderr containing ``match``, no new file or folder."""
    assert cli_main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert match in err[0] and "Traceback" not in err[0], err[0]
    assert _files(tmp_path) == keep, sorted(map(str, _files(tmp_path) - keep))


CONFIG_CASES = {
    "tiny h_edge (netgen would run for minutes)": (
        TINY.replace("h_edge = 0.15", "h_edge = 1e-6"),
        "triangles",
    ),
    "h_edge larger than the domain": (
        TINY.replace("h_edge = 0.15", "h_edge = 100").replace("h_bulk = 0.3", "h_bulk = 100"),
        "does not resolve the domain",
    ),
    "wavenumber too large for the mesh": (TINY.replace("k = 1.0", "k = 1e6"), "pi/k"),
    "a billion outputs": (TINY.replace("n_outputs = 3", "n_outputs = 1000000000"), "n_outputs"),
    "empty file": ("", "sets nothing"),
    "only comments": ("# nothing here\n", "sets nothing"),
    "not TOML": ("this is not toml\n", "not valid TOML"),
    "unknown table": (TINY + "[nonsense]\nx = 1\n", "unknown table"),
    "unknown key": (_patch(TINY, "time", "colour = 1"), "unknown key"),
    "string for a number": (_patch(TINY, "mesh", 'grading = "steep"'), "grading must be"),
    "boolean for a number": (_patch(TINY, "mesh", "order = true"), "boolean"),
    "nan tolerance": (_patch(TINY, "time", "rtol = nan"), "finite"),
    "negative t_end": (TINY.replace("t_end = 0.2", "t_end = -1.0"), "t_end must be > 0"),
    "stepper": (_patch(TINY, "time", 'stepper = "euler"'), "stepper must be one of"),
    "linear solver": (TINY + '[solver]\nlinear = "magic"\n', "linear must be one of"),
    "amplitude": (TINY.replace("amplitude = 0.05", "amplitude = 5.0"), "amplitude"),
    "modes keys": (_patch(TINY, "initial", 'modes = {"x" = 0.1}'), "integers"),
    "output time beyond t_end": (_patch(TINY, "output", "output_times = [0.0, 5.0]"), "lie in"),
    "output file outside the folder": (
        _patch(TINY, "output", 'timeseries = "../ts.nc"'),
        "file name",
    ),
    "h_bulk below h_edge": (TINY.replace("h_bulk = 0.3", "h_bulk = 0.1"), "h_bulk"),
    "physical and dimensionless": (PHYSICAL + "\n" + TINY, "not both"),
    "physical without Lc": (
        TINY.replace("[parameters]\nLambda = 1.0\nbeta = 0.5\nalpha = 0.0\n", "")
        + PHYSICAL.replace("Lc = 50.0\n", ""),
        "Lc",
    ),
    "empty physical table": (
        TINY.replace("[parameters]\nLambda = 1.0\nbeta = 0.5\nalpha = 0.0\n", "[physical]\n"),
        "physical",
    ),
    "t_end_hours without physical": (_patch(TINY, "time", "t_end_hours = 2.0"), "physical"),
    "contact max_turn": (TINY + "[contact]\nmax_turn = 270.0\n", "max_turn"),
}


@pytest.mark.parametrize("case", list(CONFIG_CASES))
def test_bad_config_is_refused_before_anything_is_created(tmp_path, capsys, case):
    text, match = CONFIG_CASES[case]
    path = tmp_path / "run.toml"
    path.write_text(text)
    keep = _files(tmp_path)
    _refused(capsys, tmp_path, ["simulate", str(path), "--out", str(tmp_path / "out")], match, keep)


def _config(tmp_path: Path, text: str = TINY) -> Path:
    path = tmp_path / "run.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (["--checkpoint-steps", "-1"], "--checkpoint-steps"),
        (["--checkpoint-seconds", "-5"], "--checkpoint-seconds"),
        (["--checkpoint-seconds", "nan"], "--checkpoint-seconds"),
        (["--resume"], "no checkpoint"),
    ],
)
def test_bad_options_create_nothing(tmp_path, capsys, options, match):
    path = _config(tmp_path)
    keep = _files(tmp_path)
    argv = ["simulate", str(path), "--out", str(tmp_path / "out"), *options]
    _refused(capsys, tmp_path, argv, match, keep)


def test_config_that_is_a_directory(tmp_path, capsys):
    (tmp_path / "configs").mkdir()
    keep = _files(tmp_path)
    _refused(capsys, tmp_path, ["simulate", str(tmp_path / "configs")], "directory", keep)


@pytest.mark.parametrize("where", ["a file", "under a file", "empty", "dir for a file"])
def test_unusable_output_folder(tmp_path, capsys, where):
    path = _config(tmp_path)
    (tmp_path / "plain").write_text("x")
    if where == "a file":
        out, match = tmp_path / "plain", "is a file"
    elif where == "under a file":
        out, match = tmp_path / "plain" / "run", "is a file"
    elif where == "empty":
        out, match = "", "--out"
    else:
        out, match = tmp_path / "out", "is a directory where the run writes a file"
        (tmp_path / "out" / "timeseries.nc").mkdir(parents=True)
    keep = _files(tmp_path)
    _refused(capsys, tmp_path, ["simulate", str(path), "--out", str(out)], match, keep)


def test_a_second_run_into_a_folder_in_use_is_refused(tmp_path, capsys):
    path = _config(tmp_path)
    out = tmp_path / "out"
    out.mkdir()
    fd = os.open(out / ".monolayer.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # the "first run"
        os.write(fd, b"12345\n")
        keep = _files(tmp_path)
        _refused(capsys, tmp_path, ["simulate", str(path), "--out", str(out)], "in use", keep)
    finally:
        os.close(fd)
    assert cli_main(["simulate", str(path), "--out", str(out)]) == 0  # free again
    assert not (out / ".monolayer.lock").exists()


@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> tuple[Path, Path]:
    """A finished tiny run and its configuration."""
    tmp = tmp_path_factory.mktemp("finished")
    path = _config(tmp)
    assert cli_main(["simulate", str(path), "--out", str(tmp / "out")]) == 0
    return path, tmp / "out"


def _unfinished_copy(finished, tmp_path: Path, **changes) -> tuple[Path, Path]:
    """The finished run's folder with its checkpoint turned into a mid-run one."""
    import shutil

    from monolayer.io.checkpoint import load_checkpoint

    path, out = finished
    copy = tmp_path / "out"
    shutil.copytree(out, copy)
    state, header = load_checkpoint(copy / "checkpoint.npz", with_metadata=True)
    state.pop("final_status")
    state.update(changes)
    save_checkpoint(copy / "checkpoint.npz", state, metadata=header["metadata"])
    return path, copy


@pytest.mark.parametrize("bad", ["t nan", "dt negative", "garbage file"])
def test_resume_refuses_an_invalid_checkpoint_and_touches_nothing(finished, tmp_path, capsys, bad):
    if bad == "garbage file":
        path, out = _unfinished_copy(finished, tmp_path)
        (out / "checkpoint.npz").write_bytes(b"PK\x03\x04 not a zip")
    else:
        change = {"t": math.nan} if bad == "t nan" else {"dt": -1.0}
        path, out = _unfinished_copy(finished, tmp_path, **change)
    before = {p: p.read_bytes() for p in out.iterdir()}
    assert cli_main(["simulate", str(path), "--out", str(out), "--resume"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "checkpoint" in err[0], err
    assert {p: p.read_bytes() for p in out.iterdir()} == before  # nothing rewritten


def test_resume_rebuilds_a_damaged_time_series_from_the_checkpoint(finished, tmp_path):
    _, ref = finished
    path, out = _unfinished_copy(finished, tmp_path)
    (out / "timeseries.nc").write_bytes(b"garbage")
    assert cli_main(["simulate", str(path), "--out", str(out), "--resume"]) == 0
    a, b = xr.load_dataset(ref / "timeseries.nc"), xr.load_dataset(out / "timeseries.nc")
    np.testing.assert_array_equal(a.t.values, b.t.values)
    np.testing.assert_array_equal(a.L1.values, b.L1.values)
    np.testing.assert_array_equal(a.edge_y.values, b.edge_y.values)


def test_a_run_stopped_by_a_criterion_exits_3(tmp_path, capsys):
    path = _config(tmp_path, _patch(TINY, "time", "max_steps = 1"))
    assert cli_main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 3
    assert "stopped before t_end" in capsys.readouterr().err
    ts = xr.load_dataset(tmp_path / "out" / "timeseries.nc")
    assert ts.attrs["status"] == 1 and "max_steps" in ts.attrs["message"]


# --- the API --------------------------------------------------------------------------------
P = Parameters(1.0, 0.1, 0.0)
COARSE = MeshSpec(0.15, 0.3)

API_CASES = [
    ({"k": True}, TypeError, "k"),
    ({"k": "1"}, TypeError, "k"),
    ({"k": -1.0}, ValueError, "k"),
    ({"k": math.inf}, ValueError, "k"),
    ({"amplitude": math.nan}, ValueError, "amplitude"),
    ({"rtol": 0.0}, ValueError, "rtol"),
    ({"atol": -1.0}, ValueError, "atol"),
    ({"dt_max": -1.0}, ValueError, "dt_max"),
    ({"dt_initial": 0.0}, ValueError, "dt_initial"),
    ({"dt_min": math.nan}, ValueError, "dt_min"),
    ({"max_steps": -1}, ValueError, "max_steps"),
    ({"max_steps": 2.5}, TypeError, "max_steps"),
    ({"wall_time_limit": -5.0}, ValueError, "wall_time_limit"),
    ({"L1_max": 0.0}, ValueError, "L1_max"),
    ({"random_modes": -2}, ValueError, "random_modes"),
    ({"tangential": "eulerian"}, ValueError, "tangential"),
    ({"error_norm": "l1"}, ValueError, "error_norm"),
    ({"linear_solver": "magic"}, ValueError, "linear_solver"),
    ({"stepper": "euler"}, ValueError, "stepper"),
    ({"remesh_quality": 1.5}, ValueError, "remesh_quality"),
    ({"mesh": "fine"}, TypeError, "mesh"),
    ({"mesh": MeshSpec(100.0, 100.0)}, ValueError, "h_edge"),
    ({"mesh": MeshSpec(1e-6, 0.1)}, ValueError, "triangles"),
    ({"edge": np.column_stack([np.linspace(0, 1, 5), np.ones(5)])}, ValueError, "width"),
    ({"edge": np.column_stack([np.linspace(0, np.pi, 5), np.zeros(5)])}, ValueError, "above"),
]


@pytest.mark.parametrize(("kwargs", "error", "match"), API_CASES)
def test_simulation_arguments_are_checked(kwargs, error, match):
    args = {"k": 1.0, "mesh": COARSE, **kwargs}
    with pytest.raises(error, match=match):
        Simulation(P, **args)


def test_simulation_accepts_numpy_scalars():
    sim = Simulation(P, k=np.int64(1), amplitude=np.float64(0.01), mesh=COARSE, max_steps=3)
    assert sim.k == 1.0


def test_from_config_refuses_unknown_overrides_and_bad_run_times():
    with pytest.raises(TypeError, match="colour"):
        Simulation.from_config(TINY, colour="red")
    sim = Simulation.from_config(TINY)
    for t_end in (-1.0, math.nan, math.inf):
        with pytest.raises(ValueError, match="t_end"):
            sim.run(t_end)
    with pytest.raises(ValueError, match="t_end"):
        Simulation(P, k=1.0, mesh=COARSE).run()  # no configuration, no t_end


def test_run_state_from_an_invalid_checkpoint():
    good = RunState(t=0.5, dt=0.1, edge_ref=np.ones((4, 2)), y=np.zeros(3), f=np.zeros(3))
    RunState.from_checkpoint(good.to_checkpoint())
    for change in ({"t": math.nan}, {"dt": 0.0}, {"scale": -1.0}, {"y": np.array([np.inf])}):
        with pytest.raises(ValueError, match="invalid state"):
            RunState.from_checkpoint({**good.to_checkpoint(), **change})
    with pytest.raises(ValueError, match="lacks"):
        RunState.from_checkpoint({"t": 0.5})


# --- reproducibility ------------------------------------------------------------------------
REMESHING = """\
[parameters]
Lambda = 1.0
beta = 0.1
alpha = 0.0

[initial]
k = 1.0
amplitude = 0.3

[mesh]
h_edge = 0.1
h_bulk = 0.2
remesh_quality = 0.7

[time]
t_end = 3.8
rtol = 1e-4

[output]
n_outputs = 5
vtk = ""
pictures = false
progress = false
"""


def test_the_same_input_twice_gives_bit_identical_outputs_remeshing_included(tmp_path):
    """Two processes run the same configuration: identical time series and steps."""
    path = _config(tmp_path, REMESHING)
    for name in ("a", "b"):
        cmd = [sys.executable, "-m", "monolayer", "simulate", str(path), "-o", str(tmp_path / name)]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
    a = xr.load_dataset(tmp_path / "a" / "steps.nc")
    b = xr.load_dataset(tmp_path / "b" / "steps.nc")
    assert a.remeshes.values[-1] >= 1  # the comparison covers a remesh
    for name in ("t", "L1", "L_mean", "speed_max", "n_nodes"):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    ta = xr.load_dataset(tmp_path / "a" / "timeseries.nc")
    tb = xr.load_dataset(tmp_path / "b" / "timeseries.nc")
    np.testing.assert_array_equal(ta.edge_x.values, tb.edge_x.values)
    np.testing.assert_array_equal(ta.edge_y.values, tb.edge_y.values)
