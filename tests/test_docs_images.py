"""Every image under docs/img is shown by a page: README.md, docs/*.md or docs/img/gallery/*.md.

An image is referenced when a Markdown link or image (``](path)``) or an HTML ``src="path"``
of one of those pages resolves to it. Only files in the repository count (``git ls-files``:
the gallery's PDFs are written next to its PNGs but are not committed).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".gif", ".svg", ".pdf", ".mp4", ".webp"}
LINK = re.compile(r"\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)|src=\"([^\"]+)\"")


def pages() -> list[Path]:
    return [
        ROOT / "README.md",
        *sorted((ROOT / "docs").glob("*.md")),
        *sorted((ROOT / "docs" / "img" / "gallery").glob("*.md")),
    ]


def referenced(page: Path) -> set[Path]:
    """Files that the links of ``page`` point to (resolved; URLs and anchors left out)."""
    out = set()
    for m in LINK.finditer(page.read_text(encoding="utf-8")):
        target = (m.group(1) or m.group(2)).split("#")[0]
        if not target or "://" in target or target.startswith("mailto:"):
            continue
        out.add((page.parent / target).resolve())
    return out


def tracked_images() -> list[Path]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    files = subprocess.run(
        ["git", "ls-files", "docs/img"], cwd=ROOT, capture_output=True, text=True, check=True
    ).stdout.split()
    return [ROOT / f for f in files if Path(f).suffix.lower() in IMAGE_SUFFIXES]


def test_link_pattern_finds_images_and_html() -> None:
    text = '![a](img/x.png) [pdf](img/y.pdf "title") <img src="img/z.png"> [w](https://e.org/q.png)'
    found = [m.group(1) or m.group(2) for m in LINK.finditer(text)]
    assert found == ["img/x.png", "img/y.pdf", "img/z.png", "https://e.org/q.png"]


def test_no_orphan_images() -> None:
    images = tracked_images()
    assert images, "no images found under docs/img"
    shown = set().union(*(referenced(p) for p in pages() if p.is_file()))
    orphans = sorted(str(p.relative_to(ROOT)) for p in images if p.resolve() not in shown)
    assert not orphans, f"images under docs/img that no page shows: {orphans}"


def test_every_image_link_resolves() -> None:
    missing = sorted(
        f"{page.relative_to(ROOT)} -> {target.relative_to(ROOT)}"
        for page in pages()
        if page.is_file()
        for target in referenced(page)
        if target.suffix.lower() in IMAGE_SUFFIXES
        and target.is_relative_to(ROOT)
        and not target.exists()
    )
    assert not missing, f"image links to missing files: {missing}"
