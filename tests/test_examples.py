"""The example configurations as package data: ``monolayer.examples`` and ``monolayer examples``,
and the wheel carries every ``examples/*.toml`` (the installed-wheel demo run itself is the
opt-in ``tests/test_examples_wheel.py``)."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from monolayer.cli import main
from monolayer.examples import copy_example, example_path, examples_dir, list_examples

ROOT = Path(__file__).resolve().parents[1]
TOMLS = sorted(p.name for p in (ROOT / "examples").glob("*.toml"))


def test_the_checkout_reads_examples_folder() -> None:
    assert examples_dir() == ROOT / "examples"
    assert [e.path.name for e in list_examples()] == TOMLS
    demo = next(e for e in list_examples() if e.name == "demo")
    assert demo.kind == "run" and demo.summary.startswith("Flagship demo")
    assert next(e for e in list_examples() if e.name == "sweep_kmax").kind == "sweep"
    assert example_path("fig4e") == example_path("fig4e.toml") == ROOT / "examples/fig4e.toml"
    with pytest.raises(ValueError, match="no example 'nope' .*sim_tiny"):
        example_path("nope")


def test_copy_example_keeps_existing_files(tmp_path: Path) -> None:
    target = copy_example("sim_tiny", tmp_path / "new")
    assert target.read_bytes() == (ROOT / "examples/sim_tiny.toml").read_bytes()
    target.write_text("# mine\n")
    with pytest.raises(FileExistsError):
        copy_example("sim_tiny", tmp_path / "new")
    assert target.read_text() == "# mine\n"
    copy_example("sim_tiny", tmp_path / "new", overwrite=True)
    assert target.read_bytes() == (ROOT / "examples/sim_tiny.toml").read_bytes()


def test_cli_examples(tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["examples"]) == 0
    out = capsys.readouterr().out
    assert all(name.removesuffix(".toml") in out for name in TOMLS)
    assert f"{len(TOMLS)} examples" in out
    assert main(["examples", "fig4e"]) == 0
    assert (tmp_path / "fig4e.toml").read_bytes() == (ROOT / "examples/fig4e.toml").read_bytes()
    assert "monolayer simulate fig4e.toml" in capsys.readouterr().out
    assert main(["examples", "fig4e"]) == 2  # exists: one line, exit 2
    assert "exists" in capsys.readouterr().err
    assert main(["examples", "sweep_kmax", "--out", "sweeps"]) == 0
    assert "monolayer sweep sweeps/sweep_kmax.toml" in capsys.readouterr().out
    assert main(["examples", "demo", "--path"]) == 0
    assert capsys.readouterr().out.strip() == str(ROOT / "examples/demo.toml")
    assert main(["examples", "nope"]) == 2


def test_cli_version(capsys: pytest.CaptureFixture[str]) -> None:
    from monolayer import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"monolayer {__version__}"


def test_demo_without_simulation(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--no-simulation", "--out", str(tmp_path / "out")]) == 0
    assert "alpha_c(Lambda=1, beta=1) = -0.963" in capsys.readouterr().out
    for name in ("baseflow.png", "dispersion.png", "summary.json"):
        assert (tmp_path / "out" / name).is_file()


@pytest.mark.timeout(300)
def test_wheel_carries_the_examples(tmp_path: Path) -> None:
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", str(ROOT), "-w", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    (wheel,) = tmp_path.glob("monolayer-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    shipped = sorted(n.split("/")[-1] for n in names if n.startswith("monolayer/examples/"))
    assert shipped == sorted(["__init__.py", *TOMLS])
