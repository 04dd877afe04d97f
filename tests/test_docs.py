"""The documentation site builds in strict mode (a warning fails it), and its generated
pages cover the code: every public name of ``monolayer`` in the API reference, every TOML
table and key of a run configuration, every subcommand, every tutorial."""

from __future__ import annotations

import html
import os
import re
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pytest

pytest.importorskip("mkdocs", reason="the docs extra: pip install -e '.[docs]'")
pytest.importorskip("mkdocstrings", reason="the docs extra: pip install -e '.[docs]'")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    env.pop("MONOLAYER_DOCS_EXECUTE", None)  # the tutorials run in tests/test_tutorials.py
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log
    assert "WARNING" not in log, log
    return out


def _text(page: Path) -> str:
    return html.unescape(re.sub(r"<[^>]+>", " ", page.read_text(encoding="utf-8")))


def test_api_reference_lists_every_public_name(site: Path) -> None:
    import monolayer

    page = (site / "reference/api/index.html").read_text(encoding="utf-8")
    ids = set(re.findall(r'id="([^"]+)"', page))
    for name in monolayer.__all__:
        obj = getattr(monolayer, name)
        # a class or function under the id of its defining module; a module or the version
        # under a heading of its own name
        target = f"{getattr(obj, '__module__', None)}.{getattr(obj, '__qualname__', None)}"
        assert target in ids or name in ids, name
    # documented, not only named: the docstring of a function and of a class are on the page
    assert "critical contractility" in _text(site / "reference/api/index.html").lower()
    for sub in ("radial", "freeboundary", "sweep", "levelset", "examples"):
        module = __import__(f"monolayer.{sub}", fromlist=["__all__"])
        text = _text(site / f"reference/api/{sub}/index.html")
        for name in module.__all__:
            assert name in text, f"monolayer.{sub}.{name}"


def test_configuration_page_has_every_table_and_key(site: Path) -> None:
    from monolayer.freeboundary.config import TABLES

    text = _text(site / "reference/configuration/index.html")
    assert "[parameters]" in text and "[physical]" in text
    for table in TABLES:
        assert f"[{table.name}]" in text
        for f in fields(table):
            assert re.search(rf"\b{re.escape(f.name)}\b", text), f"[{table.name}] {f.name}"
    assert "monolayer simulate: configuration of a free-boundary" in text  # the template


def test_cli_page_has_every_subcommand(site: Path) -> None:
    from monolayer.cli import build_parser

    text = _text(site / "reference/cli/index.html")
    parser = build_parser()
    (sub,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    for name in sub.choices:
        assert f"monolayer {name}" in text, name


def test_tutorials_and_changelog_are_pages(site: Path) -> None:
    for path in sorted((ROOT / "docs/tutorials").glob("*.py")):
        page = site / "tutorials" / path.stem / "index.html"
        assert page.is_file(), path.name
        first_code = path.read_text(encoding="utf-8").split("# %%\n", 1)[1].splitlines()[0]
        assert first_code.split()[0] in _text(page)  # the code is rendered
    assert "Keep a Changelog" in _text(site / "changelog/index.html")


def test_every_page_is_in_the_navigation() -> None:
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    _Loader.add_multi_constructor("!", lambda loader, suffix, node: None)
    nav = yaml.load((ROOT / "mkdocs.yml").read_text(), Loader=_Loader)["nav"]
    listed = set(re.findall(r"[\w/]+\.(?:md|py)", str(nav)))
    pages = {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs").rglob("*.md")}
    pages |= {str(p.relative_to(ROOT / "docs")) for p in (ROOT / "docs/tutorials").glob("*.py")}
    pages -= {"img/gallery/statements.md", "levelset.md"}  # a figure's table; added by the hook
    assert pages <= listed, sorted(pages - listed)


def test_license_citation_and_changelog_agree_with_the_package() -> None:
    import tomllib

    import yaml

    from monolayer import __version__

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["version"] == __version__
    assert project["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert cff["cff-version"] == "1.2.0" and cff["version"] == __version__
    assert cff["license"] == "MIT" and cff["authors"]
    paper = cff["preferred-citation"]
    assert paper["type"] == "article" and paper["title"].startswith("Fingering instability")
    assert [a["family-names"] for a in paper["authors"]] == ["Trenado", "Bonilla", "Martínez-Calvo"]
    changelog = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    assert f"## [{__version__}]" in changelog


#: What a page that describes the code as it is does not carry: commit hashes, dates, and
#: work sessions (history is in CHANGELOG.md and git). ``gallery_run.md`` is the record that
#: ``monolayer figures --gallery`` writes of its own runs (when and with what they were made).
HISTORY = re.compile(
    r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,12}\b"
    r"|\b\d{1,2} (?:Jan|Feb|Mar|Apr|May|Jun|Jul|Aug|Sep|Oct|Nov|Dec)[a-z]* 20\d\d\b"
    r"|\b20\d\d-[01]\d-[0-3]\d\b"
    r"|\bsession\b",
    re.IGNORECASE,
)


def test_pages_carry_no_history() -> None:
    pages = sorted((ROOT / "docs").rglob("*.md")) + sorted((ROOT / "docs/tutorials").glob("*.py"))
    found = []
    for page in pages:
        if page.name == "gallery_run.md" or "img" in page.parts:
            continue
        for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
            found += [f"{page.name}:{number}: {m.group(0)}" for m in HISTORY.finditer(line)]
    assert not found, found
