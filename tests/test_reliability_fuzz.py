"""Reliability, second round: no wrong answer with exit 0, no silent overwrite, no traceback.

A fuzz list of bad or unusual inputs, by class (inputs the mesh or the numerics cannot
honour, contradictory keys, output folders owned by another run, sweeps refused before any
point is built): each must exit 2 with one line on stderr naming the problem, and leave
every file as it was (same names, same bytes). Then the cases that must give the right
answer: the growth rate down to k = 1e-300, negative numbers in exponent form, a resume that
raises a stop limit, and the numba cache without a writable HOME.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import monolayer as ml
from monolayer.cli import main
from monolayer.freeboundary import MeshSpec, Simulation
from monolayer.freeboundary.inputs import MAX_H_LAMBDA, MIN_ELEMENTS_PER_WAVELENGTH
from monolayer.linear import exact
from monolayer.linear.chebyshev import growth_rate_chebyshev
from monolayer.numerics.scalar import tanh1

# the tiny run and the physical table of the first reliability round (same inputs)
from test_reliability_simulate import PHYSICAL, TINY  # noqa: E402


def _patch(text: str, table: str, line: str) -> str:
    """``text`` with ``line`` added at the top of ``[table]`` (the table added if missing)."""
    if f"[{table}]\n" not in text:
        return text + f"\n[{table}]\n{line}\n"
    return text.replace(f"[{table}]\n", f"[{table}]\n{line}\n")


def _contents(root: Path) -> dict[str, bytes | None]:
    """Every file and folder under ``root`` with its bytes (None for a folder)."""
    return {
        str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None)
        for p in sorted(root.rglob("*"))
    }


def _refused(capsys, root: Path, argv: list[str], words: list[str]) -> str:
    """Exit 2, one stderr line naming ``words``, no traceback, every file untouched."""
    before = _contents(root)
    code = main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == 2, err
    assert len(lines) == 1, err
    assert "error:" in lines[0] and "Traceback" not in err, err
    for word in words:
        assert word in lines[0], lines[0]
    assert _contents(root) == before, "a file was created, changed or removed"
    return lines[0]


# --- configurations the mesh or the numerics cannot honour, and conflicting keys -----------
CONFIGS = [
    # (id, config text, words of the one line)
    (
        "mode-beyond-mesh",
        _patch(TINY, "initial", 'modes = {"100000" = 0.001}'),
        ["modes", "m = 100000", "h_edge = 0.15", "m <= 10"],
    ),
    (
        "mode-just-beyond-mesh",
        _patch(TINY, "initial", 'modes = {"11" = 0.001}'),
        ["m = 11", "m <= 10"],
    ),
    ("random-modes-beyond-mesh", _patch(TINY, "initial", "random_modes = 50"), ["random_modes"]),
    (
        "polarity-layer-Lambda-100",
        TINY.replace("Lambda = 1.0", "Lambda = 100.0"),
        ["h_edge = 0.15", "1/Lambda", "Lambda = 100", "<= 0.02"],
    ),
    (
        "polarity-layer-auto-mesh",
        TINY.replace("Lambda = 1.0", "Lambda = 1000.0")
        .replace("h_edge = 0.15", 'h_edge = "auto"')
        .replace("h_bulk = 0.3", 'h_bulk = "auto"'),
        ['h_edge ("auto")', "Lambda = 1000"],
    ),
    (
        "polarity-layer-disc",
        '[geometry]\nkind = "disc"\nR0 = 2.0\nm = 4\n'
        + TINY.replace("Lambda = 1.0", "Lambda = 100.0").replace("k = 1.0\n", ""),
        ["h_edge = 0.15", "Lambda = 100"],
    ),
    (
        "disc-mode-beyond-mesh",
        '[geometry]\nkind = "disc"\nR0 = 2.0\nm = 4\n'
        + _patch(TINY, "initial", 'modes = {"30" = 0.001}').replace("k = 1.0\n", ""),
        ["cos(120 theta)", "h_edge = 0.15", "n <= 20"],
    ),
    (
        "dt_min-above-dt_max",
        _patch(TINY, "time", "dt_min = 0.1\ndt_max = 0.01"),
        ["dt_max", "dt_min"],
    ),
    ("dt_max-below-floor", _patch(TINY, "time", "dt_max = 1e-12"), ["dt_max", "step floor"]),
    (
        "dt_initial-below-dt_min",
        _patch(TINY, "time", "dt_min = 1e-3\ndt_initial = 1e-4"),
        ["dt_initial", "dt_min"],
    ),
    (
        "dt_initial-above-dt_max",
        _patch(TINY, "time", "dt_max = 1e-3\ndt_initial = 1e-2"),
        ["dt_initial", "dt_max"],
    ),
    (
        "dt_max-below-floor-before-t_end",
        TINY.replace("t_end = 0.2", "t_end = 20.0").replace(
            "[time]\n", "[time]\ndt_max = 1.5e-8\n"
        ),
        ["dt_max = 1.5e-08", "t_end = 20", "set dt_min"],
    ),
    ("t_end-1e-300", TINY.replace("t_end = 0.2", "t_end = 1e-300"), ["t_end = 1e-300", "floor"]),
    (
        "t_end-below-dt_min",
        _patch(TINY, "time", "dt_min = 0.5"),
        ["t_end = 0.2", "dt_min"],
    ),
    (
        "output-times-closer-than-floor",
        _patch(TINY.replace("n_outputs = 3\n", ""), "output", "output_times = [0, 1e-12, 0.2]"),
        ["output times 0 and 1e-12", "floor"],
    ),
    (
        "too-many-steps",
        TINY.replace("t_end = 0.2", "t_end = 1000.0").replace(
            "[time]\n", "[time]\ndt_max = 1e-6\ndt_min = 1e-7\n"
        ),
        ["t_end / dt_max", "1e+09", "steps"],
    ),
    (
        "t_end-and-t_end_hours",
        PHYSICAL + "\n" + _patch(TINY, "time", "t_end_hours = 3.0").split("\n\n", 1)[1],
        ["t_end_hours", "t_end", "both given"],
    ),
    (
        "contact-stop-false-mode-stop",
        TINY + '\n[contact]\nmode = "stop"\nstop = false\n',
        ["contact.stop = false", "'stop'"],
    ),
    (
        "contact-stop-true-mode-record",
        TINY + '\n[contact]\nmode = "record"\nstop = true\n',
        ["contact.stop = true", "'record'"],
    ),
    (
        "output_times-and-n_outputs",
        _patch(TINY, "output", "output_times = [0.0, 0.1, 0.2]"),
        ["output_times", "n_outputs", "both given"],
    ),
    (
        "edge_file-and-amplitude",
        _patch(TINY, "initial", 'edge_file = "edge.csv"'),
        ["edge_file", "amplitude", "both given"],
    ),
    (
        "two-outputs-one-name",
        _patch(TINY, "output", 'steps = "timeseries.nc"'),
        ["output.steps", "timeseries.nc", "output.timeseries"],
    ),
    (
        "edges-and-fields-one-name",
        _patch(TINY, "output", 'edges = "fields.pvd"'),
        ["fields.pvd", "output.edges"],
    ),
    (
        "output-named-checkpoint",
        _patch(TINY, "output", 'steps = "checkpoint.npz"'),
        ["checkpoint.npz", "itself"],
    ),
]


@pytest.mark.parametrize(("text", "words"), [c[1:] for c in CONFIGS], ids=[c[0] for c in CONFIGS])
def test_config_refused_before_any_work(tmp_path, capsys, text, words):
    (tmp_path / "run.toml").write_text(text)
    (tmp_path / "edge.csv").write_text("0,1\n1.5,1\n3.141592653589793,1\n")
    start = time.perf_counter()
    _refused(
        capsys, tmp_path, ["simulate", str(tmp_path / "run.toml"), "-o", str(tmp_path / "o")], words
    )
    assert time.perf_counter() - start < 5.0  # before any mesh


def test_shipped_examples_pass_the_new_checks():
    """Every example configuration still loads (resolution, step and conflict checks)."""
    from monolayer.freeboundary.config import load_config

    examples = sorted(Path(__file__).parent.parent.glob("examples/*.toml"))
    runs = [p for p in examples if not p.name.startswith("sweep_")]
    assert len(runs) > 15
    for path in runs:
        cfg = load_config(path)
        assert cfg.mesh_spec.h_edge * cfg.params.Lambda <= MAX_H_LAMBDA, path.name


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"params": ml.Parameters(100.0, 0.5, 0.0), "mesh": MeshSpec(0.15, 0.3)}, "polarity"),
        ({"params": ml.Parameters(1000.0, 0.5, 0.0)}, "polarity"),
        ({"modes": {100000: 1e-3}}, "m = 100000"),
        ({"random_modes": 50}, "random_modes"),
        ({"dt_min": 0.1, "dt_max": 0.01}, "dt_min"),
        ({"dt_max": 1e-12}, "step floor"),
        ({"dt_initial": 1e-4, "dt_min": 1e-3}, "dt_initial"),
    ],
)
def test_simulation_api_refuses_the_same(kwargs, match):
    args = {"params": ml.Parameters(1.0, 0.5, 0.0), "k": 1.0, "mesh": MeshSpec(0.15, 0.3)}
    with pytest.raises(ValueError, match=match):
        Simulation(**{**args, **kwargs})


@pytest.mark.parametrize(
    ("t_end", "kwargs", "match"),
    [
        (1e-300, {}, "t_end = 1e-300"),
        (0.2, {"dt_min": 0.5}, "t_end = 0.2"),
        (20.0, {"dt_max": 1.5e-8}, "set dt_min"),
    ],
)
def test_simulation_run_refuses_a_time_span_below_the_floor(t_end, kwargs, match):
    sim = Simulation(ml.Parameters(1.0, 0.5, 0.0), k=1.0, mesh=MeshSpec(0.15, 0.3), **kwargs)
    with pytest.raises(ValueError, match=match):
        sim.run(t_end)
    assert sim.disc is None  # refused before the mesh was built


def test_mode_limit_is_the_half_cell_rule():
    """The fundamental's own rule (h_edge <= (pi/k)/2) is four elements a wavelength."""
    h, k = 0.15, 1.0
    m_max = math.floor(2 * math.pi / (MIN_ELEMENTS_PER_WAVELENGTH * h * k))
    Simulation(ml.Parameters(1.0, 0.5, 0.0), k=k, mesh=MeshSpec(h, 0.3), modes={m_max: 1e-3})
    # random modes of zero amplitude seed nothing (a sweep's noise = 0)
    Simulation(ml.Parameters(1.0, 0.5, 0.0), k=k, mesh=MeshSpec(h, 0.3), random_modes=50,
               random_amplitude=0.0)  # fmt: skip
    with pytest.raises(ValueError, match=f"m = {m_max + 1}"):
        Simulation(
            ml.Parameters(1.0, 0.5, 0.0), k=k, mesh=MeshSpec(h, 0.3), modes={m_max + 1: 1e-3}
        )


def test_disc_modes_are_checked_on_the_edge_length():
    """Mode cos(n theta) of a disc edge of radius R has the wavelength 2 pi R / n."""
    from monolayer.freeboundary import Disc

    p, mesh = ml.Parameters(1.0, 0.5, 0.0), MeshSpec(0.15, 0.3)
    Simulation(p, geometry=Disc(2.0, m=4), mesh=mesh, modes={5: 1e-3})  # n = 20: 4.2 h_edge
    with pytest.raises(ValueError, match=r"cos\(24 theta\)"):
        Simulation(p, geometry=Disc(2.0, m=4), mesh=mesh, modes={6: 1e-3})


def test_polarity_limit_is_where_the_front_speed_holds():
    """At h_edge * Lambda = 2 (the limit) the flat front moves at the base-flow speed within
    2%; at 15 (refused) it moved at twice it. Lambda = 10, h_edge = 0.2: a second or so."""
    Lam, beta = 10.0, 0.5
    h = MAX_H_LAMBDA / Lam
    sim = Simulation(ml.Parameters(Lam, beta, 0.0), k=1.0, amplitude=0.0, mesh=MeshSpec(h, 0.5))
    res = sim.run(0.1)
    L = float(res.timeseries.L_mean.values[-1])
    ref = float(ml.front_position([0.0, 0.1], Lam, beta, 0.0).L0[-1])
    assert abs((L - 1.0) / (ref - 1.0) - 1.0) < 0.02
    with pytest.raises(ValueError, match="polarity"):
        Simulation(ml.Parameters(Lam, beta, 0.0), k=1.0, mesh=MeshSpec(1.01 * h, 0.5))


# --- output folders are owned by one run ------------------------------------------------------
@pytest.fixture(scope="module")
def finished(tmp_path_factory) -> Path:
    """A folder with a finished tiny run (and its config next to it)."""
    root = tmp_path_factory.mktemp("owned")
    (root / "run.toml").write_text(TINY)
    assert main(["simulate", str(root / "run.toml"), "-o", str(root / "out")]) == 0
    return root


def _copy(finished: Path, tmp_path: Path) -> Path:
    shutil.copytree(finished, tmp_path / "w")
    return tmp_path / "w"


def _stopped(tmp_path: Path, steps: int = 1) -> Path:
    """A folder with an unfinished run of TINY (stopped by max_steps, exit code 3)."""
    (tmp_path / "run.toml").write_text(_patch(TINY, "time", f"max_steps = {steps}"))
    assert main(["simulate", str(tmp_path / "run.toml"), "-o", str(tmp_path / "out")]) == 3
    return tmp_path


def test_a_finished_run_is_not_replaced(finished, tmp_path, capsys):
    w = _copy(finished, tmp_path)
    _refused(
        capsys,
        w,
        ["simulate", str(w / "run.toml"), "-o", str(w / "out")],
        ["finished", "--overwrite"],
    )


def test_a_run_of_another_config_is_not_replaced(finished, tmp_path, capsys):
    w = _copy(finished, tmp_path)
    (w / "other.toml").write_text(TINY.replace("beta = 0.5", "beta = 0.6"))
    _refused(
        capsys,
        w,
        ["simulate", str(w / "other.toml"), "-o", str(w / "out")],
        ["different", "--overwrite"],
    )


def test_outputs_without_a_checkpoint_are_not_replaced(finished, tmp_path, capsys):
    w = _copy(finished, tmp_path)
    (w / "out" / "checkpoint.npz").unlink()
    _refused(capsys, w, ["simulate", str(w / "run.toml"), "-o", str(w / "out")], ["timeseries.nc"])


def test_an_unfinished_run_points_to_resume(tmp_path, capsys):
    w = _stopped(tmp_path)
    capsys.readouterr()
    _refused(
        capsys,
        w,
        ["simulate", str(w / "run.toml"), "-o", str(w / "out")],
        ["--resume", "--overwrite"],
    )


def test_resume_and_overwrite_together(finished, tmp_path, capsys):
    w = _copy(finished, tmp_path)
    argv = ["simulate", str(w / "run.toml"), "-o", str(w / "out"), "--resume", "--overwrite"]
    _refused(capsys, w, argv, ["--resume", "--overwrite"])


def test_overwrite_replaces_the_run(finished, tmp_path, capsys):
    w = _copy(finished, tmp_path)
    (w / "other.toml").write_text(
        TINY.replace("beta = 0.5", "beta = 0.6").replace("n_outputs = 3", "n_outputs = 2")
    )
    assert main(["simulate", str(w / "other.toml"), "-o", str(w / "out"), "--overwrite"]) == 0
    ts = xr.load_dataset(w / "out" / "timeseries.nc")
    assert ts.sizes["t"] == 2 and "beta = 0.6" in ts.attrs["config"]
    assert sorted(p.name for p in (w / "out").glob("fields_*.vtu")) == [
        "fields_000000.vtu",
        "fields_000001.vtu",
    ]  # the old run's third piece is gone


def test_an_empty_or_new_folder_is_fine(tmp_path):
    (tmp_path / "run.toml").write_text(TINY.replace("t_end = 0.2", "t_end = 0.05"))
    (tmp_path / "out").mkdir()
    (tmp_path / "out" / "notes.txt").write_text("mine")
    assert main(["simulate", str(tmp_path / "run.toml"), "-o", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "notes.txt").read_text() == "mine"


SWEEP = 'kind = "critical_alpha"\n[fixed]\nbeta = 1.0\n[swept]\nLambda = [1.0, 2.0]\n'


def test_a_different_sweep_is_not_written_into_a_sweep_folder(tmp_path, capsys):
    (tmp_path / "a.toml").write_text(SWEEP)
    (tmp_path / "b.toml").write_text(SWEEP.replace("2.0]", "3.0]"))
    out = str(tmp_path / "out")
    assert main(["sweep", str(tmp_path / "a.toml"), "--serial", "--no-progress", "--out", out]) == 0
    assert main(["sweep", str(tmp_path / "a.toml"), "--serial", "--no-progress", "--out", out]) == 0
    capsys.readouterr()
    argv = ["sweep", str(tmp_path / "b.toml"), "--serial", "--no-progress", "--out", out]
    _refused(capsys, tmp_path, argv, ["different sweep", "--overwrite"])
    assert main([*argv, "--overwrite"]) == 0
    assert list(xr.load_dataset(tmp_path / "out" / "results.nc").Lambda.values) == [1.0, 3.0]


def test_a_huge_sweep_range_is_refused_at_once(tmp_path, capsys):
    (tmp_path / "big.toml").write_text(
        'kind = "critical_alpha"\n[fixed]\nbeta = 1.0\n[swept]\n'
        "Lambda = {start = 0, stop = 1, num = 10000000}\n"
    )
    start = time.perf_counter()
    _refused(
        capsys,
        tmp_path,
        ["sweep", str(tmp_path / "big.toml"), "--serial"],
        ["10,000,000", "--max-jobs"],
    )
    assert time.perf_counter() - start < 5.0  # was 20 s: the values were built first


# --- --resume may raise max_steps, wall_time_limit and t_end ------------------------------------
def test_resume_raises_max_steps_and_goes_on(tmp_path, capsys):
    w = _stopped(tmp_path)
    ref = tmp_path / "ref"
    ref.mkdir()
    (ref / "run.toml").write_text(TINY)
    assert main(["simulate", str(ref / "run.toml"), "-o", str(ref / "out")]) == 0
    (w / "run.toml").write_text(TINY)  # max_steps = 0: unlimited
    assert main(["simulate", str(w / "run.toml"), "-o", str(w / "out"), "--resume"]) == 0
    a = xr.load_dataset(ref / "out" / "timeseries.nc")
    b = xr.load_dataset(w / "out" / "timeseries.nc")
    assert b.attrs["status"] == 0
    np.testing.assert_array_equal(a.t.values, b.t.values)
    np.testing.assert_allclose(a.L1.values, b.L1.values, rtol=1e-6)  # same steps after step 1


def test_resume_raises_t_end_of_a_finished_run(finished, tmp_path):
    w = _copy(finished, tmp_path)
    (w / "run.toml").write_text(TINY.replace("t_end = 0.2", "t_end = 0.3"))
    assert main(["simulate", str(w / "run.toml"), "-o", str(w / "out"), "--resume"]) == 0
    ts = xr.load_dataset(w / "out" / "timeseries.nc")
    assert ts.t.values[-1] == pytest.approx(0.3) and ts.attrs["status"] == 0


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda t: t.replace("beta = 0.5", "beta = 0.6"), ["[parameters] differs"]),
        (lambda t: _patch(t, "time", "rtol = 1e-6"), ["time.rtol differs"]),
        (lambda t: t.replace("t_end = 0.2", "t_end = 0.1"), ["t_end is lowered"]),
        (lambda t: t.replace("max_steps = 3", "max_steps = 1"), ["max_steps is lowered"]),
    ],
    ids=["parameters", "rtol", "lower-t_end", "lower-max_steps"],
)
def test_resume_refuses_any_other_change(tmp_path, capsys, change, words):
    w = _stopped(tmp_path, 2)
    base = _patch(TINY, "time", "max_steps = 3")
    (w / "run.toml").write_text(change(base))
    capsys.readouterr()
    argv = ["simulate", str(w / "run.toml"), "-o", str(w / "out"), "--resume"]
    _refused(capsys, w, argv, [*words, "may be raised"])


# --- negative numbers in any form are values ---------------------------------------------------
@pytest.mark.parametrize("alpha", ["-1e-3", "-1E-3", "-.001", "-0.001"])
def test_negative_numbers_parse_as_values(capsys, alpha):
    argv = ["dispersion", "--Lambda", "1", "--beta", "1", "--k", "0.5", "--json"]
    assert main([*argv, "--alpha", alpha]) == 0
    got = capsys.readouterr().out
    assert main([*argv, "--alpha=-0.001"]) == 0
    assert capsys.readouterr().out == got


def test_negative_ranges_parse_as_values(tmp_path, capsys):
    _refused(capsys, tmp_path, ["map", "--Lambda", "-1e0:1:3"], ["Lambda", ">= 0"])
    assert main(["map", "--Lambda", "0:1:2", "--beta", "0:1:2", "--alpha", "-2e0"]) == 0


def test_unknown_options_stay_unknown(tmp_path, capsys):
    _refused(
        capsys, tmp_path, ["dispersion", "--Lambda", "1", "--beta", "1", "-x"], ["unrecognized"]
    )


# --- closed forms to their limits --------------------------------------------------------------
LIMIT_POINTS = [(0, 0, 0, 0), (1, 0, 0, 0), (1, 0, -1, 0.1), (0, 0, -1, 0), (1, 1, -0.9, 0),
                (8, 1.5, -1.4, 0.05), (1e-9, 0, 0.3, 0)]  # fmt: skip


def test_tanh_keeps_its_digits_at_small_argument():
    for z in (1e-300, 1e-17, 1e-12, 1e-6, 0.05, 0.3, 1.0, 5.0):
        assert tanh1(z) == pytest.approx(math.tanh(z), rel=2e-16)


@pytest.mark.parametrize("params", LIMIT_POINTS)
def test_growth_rate_at_small_k_against_collocation(params):
    """beta = 0 lost every digit below k = 1e-16 (0.3517 and 0.1667 for the limit 1/3)."""
    for k in (1e-2, 1e-5, 1e-8, 1e-12, 1e-16):
        ref = growth_rate_chebyshev(k, 1.0, *params)
        assert float(ml.growth_rate(k, 1.0, *params)) == pytest.approx(ref, abs=1e-13)


@pytest.mark.parametrize("params", LIMIT_POINTS)
def test_growth_rate_k_to_zero_is_the_edge_speed_slope(params):
    """The k -> 0 mode is a uniform shift of the edge: omega(0) = d u0 / d L0 (the first term
    of the series in k^2), here by a sixth-order central difference of the base flow."""
    Lambda, beta, alpha, Ca = params
    h = 1e-3

    def u(L: float) -> float:
        return float(ml.edge_speed(L, Lambda, beta, alpha))

    d1, d2, d3 = (u(1 + n * h) - u(1 - n * h) for n in (1, 2, 3))
    slope = (45 * d1 - 9 * d2 + d3) / (60 * h)
    for k in (1e-10, 1e-20, 1e-100, 1e-300, 5e-324):
        assert float(ml.growth_rate(k, 1.0, *params)) == pytest.approx(slope, abs=1e-10)


@pytest.mark.parametrize("params", LIMIT_POINTS)
def test_growth_rate_is_continuous_across_the_series_switch(params):
    """omega(k) = omega(0) + omega_2 k^2: no step at k L0 = _K_SERIES, and omega_2 from
    k = 1e-3 and 2e-3 agrees (a k^2 law), so the k^2 term at the switch is ~1e-20."""
    ks = exact._K_SERIES * np.array([0.5, 1 - 1e-12, 1.0, 1 + 1e-12, 2.0])
    w = ml.growth_rate(ks, 1.0, *params)
    assert np.ptp(w) <= 4e-16 * max(1.0, abs(w[2]))
    w0 = float(ml.growth_rate(1e-300, 1.0, *params))
    c1 = (float(ml.growth_rate(1e-3, 1.0, *params)) - w0) / 1e-6
    c2 = (float(ml.growth_rate(2e-3, 1.0, *params)) - w0) / 4e-6
    assert abs(c1 - c2) < 1e-4 * max(1.0, abs(c1))
    assert abs(c1) * exact._K_SERIES**2 < 1e-18


def test_growth_rate_at_small_Lambda_against_collocation():
    """Across the contour-mean switch Lambda L0 = 0.05 and down to Lambda = 0."""
    for Lambda in (0.05 * (1 - 1e-9), 0.05 * (1 + 1e-9), 1e-3, 1e-8, 1e-150, 0.0):
        for k in (0.5, 1e-6):
            ref = growth_rate_chebyshev(k, 1.0, Lambda, 0.3, -0.5)
            assert float(ml.growth_rate(k, 1.0, Lambda, 0.3, -0.5)) == pytest.approx(ref, abs=1e-12)


def test_dispersion_at_k_1e_300_is_one_line_and_right(capsys):
    argv = ["dispersion", "--Lambda", "0", "--beta", "0", "--k", "1e-300,1e-18,1e-16", "--json"]
    assert main(argv) == 0
    import json

    omega = json.loads(capsys.readouterr().out)["omega"]
    np.testing.assert_allclose(omega, 1 / 3, rtol=1e-13)


def test_float_errors_are_one_line(monkeypatch, capsys):
    """A float error deep in a computation is one line (exit 2), never a traceback."""
    from monolayer.commands import linear

    class Failing:
        def __init__(self, *args, **kwargs):
            raise ZeroDivisionError("complex division by zero")

    monkeypatch.setattr(linear, "LinearStability", Failing)
    code = main(["dispersion", "--Lambda", "0", "--beta", "0", "--k", "1"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "ZeroDivisionError" in err and "Traceback" not in err


# --- no writable HOME ---------------------------------------------------------------------------
def test_numba_cache_falls_back_to_a_private_temporary_folder(monkeypatch, tmp_path):
    import numba.core.config

    from monolayer.numerics import jitcache

    monkeypatch.setattr(numba.core.config, "CACHE_DIR", numba.core.config.CACHE_DIR)
    calls = []

    def nowhere() -> bool:
        calls.append(numba.core.config.CACHE_DIR)
        return len(calls) > 1  # the sources and HOME refuse; the fallback folder works

    monkeypatch.setattr(jitcache, "cache_available", nowhere)
    monkeypatch.setattr(jitcache.tempfile, "gettempdir", lambda: str(tmp_path))
    assert jitcache._configure() is True
    assert numba.core.config.CACHE_DIR.startswith(str(tmp_path))
    monkeypatch.setattr(jitcache, "_writable", lambda path: False)
    calls.clear()
    assert jitcache._configure() is False  # nowhere at all: no cache, no error


@pytest.mark.skipif(
    os.geteuid() != 0 or shutil.which("setpriv") is None, reason="needs root and setpriv"
)
def test_every_command_runs_without_a_writable_home(tmp_path):
    """As user nobody, HOME missing and the sources read-only: no traceback."""
    env = {**os.environ, "HOME": "/nonexistent"}
    env.pop("NUMBA_CACHE_DIR", None)
    exe = [sys.executable, "-m", "monolayer"]
    for args in (["--version"], ["critical-alpha", "--Lambda", "1", "--beta", "1"]):
        done = subprocess.run(
            ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", *exe, *args],
            capture_output=True, text=True, env=env, cwd="/", timeout=300,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert "Traceback" not in done.stderr
