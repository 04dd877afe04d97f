"""Sweep files: parsing, ranges, and one clear error (with its line) for each bad file."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from monolayer.cli import main
from monolayer.sweep.kinds import get_kind
from monolayer.sweep.spec import Sweep, SweepSpecError, expand_range, load_sweep

GOOD = """\
# alpha_c over (Lambda, beta)
kind = "most_unstable"
description = "test"

[fixed]
alpha = -1

[swept]
Lambda = [1, 8]
beta = {start = 0, stop = 3.2, num = 9}
"""


def write(tmp_path: Path, text: str, name: str = "sweep.toml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_good_file(tmp_path: Path) -> None:
    sweep = load_sweep(write(tmp_path, GOOD))
    assert sweep.kind == "most_unstable"
    assert sweep.dims == ("Lambda", "beta")
    assert sweep.shape == (2, 9)
    assert sweep.n_jobs == 18
    assert sweep.swept["Lambda"] == (1.0, 8.0)
    assert sweep.swept["beta"][:3] == (0.0, 0.4, 0.8)  # no 0.4000000000000001
    assert sweep.swept["beta"][-1] == 3.2
    assert sweep.fixed == {"alpha": -1.0}
    assert sweep.inputs == {"alpha": -1.0, "Ca": 0.0, "L0": 1.0}  # the default is an input too
    points = list(sweep.points())
    assert points[0] == {"Lambda": 1.0, "beta": 0.0, "alpha": -1.0, "Ca": 0.0, "L0": 1.0}
    assert points[9]["Lambda"] == 8.0 and points[9]["beta"] == 0.0  # C order
    assert sweep.source.startswith("# alpha_c over")


def test_api_build_matches_file(tmp_path: Path) -> None:
    from_file = load_sweep(write(tmp_path, GOOD))
    built = Sweep.build(
        "most_unstable",
        {"alpha": -1},
        {"Lambda": (1, 8), "beta": {"start": 0, "stop": 3.2, "num": 9}},
        description="test",
    )
    assert built == from_file
    assert 'kind = "most_unstable"' in built.source  # generated TOML for provenance


def test_zip_and_ranges() -> None:
    sweep = Sweep.build(
        "critical_alpha",
        swept={"Lambda": [1, 2, 4], "beta": {"start": 1, "stop": 0, "step": -0.5}},
        combine="zip",
    )
    assert sweep.dims == ("point",) and sweep.shape == (3,)
    assert [p["beta"] for p in sweep.points()] == [1.0, 0.5, 0.0]
    assert expand_range({"start": 0.1, "stop": 10, "num": 3, "scale": "log"}) == [0.1, 1.0, 10.0]
    assert expand_range({"start": 0, "stop": 10, "step": 5}) == [0, 5, 10]
    assert expand_range({"start": 0, "stop": 1, "step": 0.3}) == [0.0, 0.3, 0.6, 0.9]
    assert expand_range({"start": 2, "stop": 5, "num": 1}) == [2]


@pytest.mark.parametrize(
    ("body", "line", "words"),
    [
        # unknown parameter
        (
            'kind = "critical_alpha"\n[swept]\nLambda = [1]\nbeta = [0]\ngamma = [1, 2]\n',
            5,
            ["unknown parameter 'gamma'", "critical_alpha"],
        ),
        # empty range and empty list
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = {start = 0, stop = 1, '
            "num = 0}\n",
            5,
            ["empty range", "beta"],
        ),
        ('kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = []\n', 5, ["empty list"]),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\n'
            "beta = {start = 1, stop = 0, step = 0.5}\n",
            5,
            ["empty range"],
        ),
        # wrong types
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = "one"\n[swept]\nbeta = [0, 1]\n',
            3,
            ["'Lambda'", "real number", "str"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = [0, true]\n',
            5,
            ["'beta'", "real number", "bool"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = {start = 0, stop = 1, '
            "num = 2.5}\n",
            5,
            ["'num' must be an integer"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = 3\n',
            5,
            ["must be a list or a range"],
        ),
        ("kind = 3\n", 1, ["'kind' must be a string"]),
        # a kind that does not exist
        (
            '\n\nkind = "critical_alpah"\n[swept]\nLambda = [1]\n',
            3,
            ["unknown sweep kind 'critical_alpah'", "critical_alpha"],
        ),
        # structure
        (
            'kind = "critical_alpha"\ncombine = "product"\n[fixed]\nLambda = 1\nbeta = 0\n',
            2,
            ["'combine'"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nLambda = [1, 2]\nbeta = [0]\n',
            5,
            ["both fixed and swept"],
        ),
        ('kind = "critical_alpha"\n[swept]\nLambda = [1, 2]\n', 1, ["needs parameter(s) 'beta'"]),
        (
            'kind = "critical_alpha"\ncombine = "zip"\n[swept]\nLambda = [1, 2]\nbeta = [0]\n',
            2,
            ["equal length", "Lambda: 2", "beta: 1"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = [0, 1, 0]\n',
            5,
            ["repeats"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swep]\nbeta = [0]\n',
            4,
            ["unknown key 'swep'"],
        ),
        (
            'kind = "critical_alpha"\n[fixed]\nLambda = 1\n[swept]\nbeta = [0, 1\n',
            5,
            ["not valid TOML"],
        ),
        # the kind's own check of every point, before any job
        (
            'kind = "critical_alpha"\n[fixed]\nbeta = 1\n[swept]\nLambda = [1, -2]\n',
            5,
            ["Lambda = -2.0", "'Lambda' must be >= 0"],
        ),
    ],
)
def test_bad_files_name_the_line(tmp_path: Path, body: str, line: int, words: list[str]) -> None:
    path = write(tmp_path, body)
    with pytest.raises(SweepSpecError) as info:
        load_sweep(path)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: "), message
    assert "\n" not in message
    for word in words:
        assert word in message


def test_cli_bad_file_one_line_exit_2_no_job(tmp_path: Path, capsys, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    path = write(tmp_path, 'kind = "critical_alpha"\n[swept]\nLambda = [1]\nbeta = [0]\nxi = [1]\n')
    assert main(["sweep", str(path), "--serial", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{path}:5:" in err[0] and "'xi'" in err[0]
    assert not (tmp_path / "o").exists()  # nothing started, nothing written


def test_api_errors_name_the_argument() -> None:
    with pytest.raises(SweepSpecError, match=r"swept\['beta'\]: .*empty range"):
        Sweep.build("critical_alpha", {"Lambda": 1}, {"beta": {"start": 0, "stop": 1, "num": 0}})
    with pytest.raises(SweepSpecError, match=r"kind: unknown sweep kind 'nope'"):
        Sweep.build("nope", {}, {"Lambda": [1]})
    with pytest.raises(SweepSpecError, match=r"fixed\['Lambda'\]: .*real number"):
        Sweep.build("critical_alpha", {"Lambda": "1"}, {"beta": [0]})


def test_kind_signature_gives_parameters() -> None:
    kind = get_kind("most_unstable")
    assert list(kind.parameters) == ["Lambda", "beta", "alpha", "Ca", "L0"]
    assert kind.parameters["Ca"].default == 0.0 and kind.parameters["Lambda"].required
    assert list(kind.outputs) == ["k_max", "omega_max", "at_boundary"]
    assert get_kind("critical_alpha").outputs == {
        "alpha_c": get_kind("critical_alpha").outputs["alpha_c"]
    }
