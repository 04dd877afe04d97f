"""The tutorial notebooks (``docs/tutorials/*.py``, jupytext percent format) run top to bottom
in a Jupyter kernel without an error, each in well under a minute; the documentation site
renders them (``tests/test_docs.py``)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

jupytext = pytest.importorskip("jupytext", reason="the docs extra: pip install -e '.[docs]'")
nbclient = pytest.importorskip("nbclient", reason="the docs extra: pip install -e '.[docs]'")

TUTORIALS = sorted((Path(__file__).resolve().parents[1] / "docs" / "tutorials").glob("*.py"))


def test_the_four_tutorials_exist() -> None:
    assert [p.stem for p in TUTORIALS] == [
        "dask_sweep",
        "disc_critical_radius",
        "free_boundary_run",
        "linear_stability",
    ]


@pytest.mark.timeout(240)
@pytest.mark.parametrize("path", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs(
    path: Path, tmp_path: Path, tmp_path_factory: pytest.TempPathFactory, monkeypatch
) -> None:
    # the kernel's connection file and IPython's profile in a folder of the test's own (a
    # clean machine's HOME may not be writable)
    jupyter = tmp_path_factory.mktemp("jupyter")
    monkeypatch.setenv("JUPYTER_RUNTIME_DIR", str(jupyter / "runtime"))
    monkeypatch.setenv("IPYTHONDIR", str(jupyter / "ipython"))
    nb = jupytext.read(path)
    cells = [c for c in nb.cells if c.cell_type == "code"]
    assert nb.cells[0].cell_type == "markdown" and nb.cells[0].source.startswith("# ")
    assert len(cells) >= 4
    client = nbclient.NotebookClient(
        nb,
        timeout=180,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},  # the kernel's working folder
    )
    start = time.perf_counter()
    client.execute()  # raises CellExecutionError naming the cell that failed
    elapsed = time.perf_counter() - start
    outputs = [o for c in cells for o in c.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs), "no figure drawn"
    assert list(tmp_path.iterdir()) == [], "a tutorial wrote into its working folder"
    assert elapsed < 60, f"{path.name} took {elapsed:.0f} s (a tutorial runs in under a minute)"
