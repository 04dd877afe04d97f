"""The gallery page (``monolayer figures --gallery FILE``): every figure with its caption.

The page is written from what the run produced, so that it can be regenerated, not edited:
for each figure the image, what the paper's figure shows (the figure module's docstring),
our findings (the module's ``NOTES``, if any: observations that the numbers support, with
the runs that measured them), the nonlinear runs behind the panels (status, time reached,
wall time, cached or computed), the numbers measured on them (the module's
``summary(results)``, if any), links to their movies (``--movies``), and at the end the
table of the paper's quantitative statements next to our computed values
(:mod:`monolayer.figures.statements`). A call that makes some figures only (``--only``)
keeps the other figures' sections of the page written before (:func:`previous_sections`).
"""

from __future__ import annotations

import importlib
import os
import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["gallery_markdown", "previous_sections"]


def _caption(module: Any) -> str:
    """The module docstring without its title line, reST math turned into ``$...$``."""
    doc = (module.__doc__ or "").strip()
    lines = doc.splitlines()
    body = "\n".join(lines[1:]).strip()  # the first line is the title
    body = re.sub(r":math:`([^`]*)`", r"$\1$", body)
    return body.replace("``", "`")


def previous_sections(text: str) -> tuple[dict[str, str], dict[str, str]]:
    """The figure sections of a gallery page written before (by figure name, from the image
    link under each ``## `` heading) and, by figure name, the call that made each: the
    page's own command and date, or, for a section that page had kept itself, the call its
    ``* kept (...) from ...`` line names."""
    sections: dict[str, str] = {}
    parts = re.split(r"(?m)^(?=## )", text)
    head = parts[0].splitlines()
    command = next((ln[len("* command: ") :] for ln in head if ln.startswith("* command: ")), "?")
    when = next((ln[len("* made: ") :] for ln in head if ln.startswith("* made: ")), "?")
    own = f"{command}, made {when}"
    origin: dict[str, str] = {}
    for ln in head:
        m = re.match(r"\* kept \(([\w, ]+)\) from (.*)$", ln)
        if m:
            for name in m.group(1).split(","):
                origin[name.strip()] = m.group(2)
    for part in parts[1:]:
        m = re.search(r"!\[(\w+)\]\(", part)
        if m:
            sections[m.group(1)] = part.rstrip() + "\n"
    return sections, {name: origin.get(name, own) for name in sections}


def gallery_markdown(
    reports: Sequence[Any],
    statements: str,
    *,
    page: str | Path,
    image_dir: str | Path,
    mode: str,
    command: str,
    previous: str | None = None,
) -> str:
    """Markdown of the gallery page.

    Parameters
    ----------
    reports : sequence of FigureReport
        What :func:`monolayer.figures.make_figures` returned.
    statements : str
        The statements table (:func:`~monolayer.figures.statements.statements_markdown`).
    page : path
        Where the page will be written (image links are made relative to it).
    image_dir : path
        Folder of the PNG files.
    mode : {"quick", "full"}
    command : str
        The command line that made the page (printed on it).
    previous : str, optional
        The page as written before (a call with ``--only``): the sections of the figures not
        made by this call are kept from it, in the order of
        :data:`~monolayer.figures.FIGURES`, and the header says which and which call made
        them (``* kept (fig0, fig1) from `command`, made date``).
    """
    from monolayer._version import __version__
    from monolayer.figures import FIGURES
    from monolayer.figures.runner import solver_fingerprint

    rel = Path(os.path.relpath(Path(image_dir), Path(page).parent))
    made = {rep.name for rep in reports}
    kept, origin = previous_sections(previous) if previous else ({}, {})
    kept = {name: text for name, text in kept.items() if name not in made}
    out = [
        "# Gallery: every figure of the paper, regenerated",
        "",
        "Written by `monolayer figures --gallery` (do not edit by hand: rerun it).",
        "",
        f"* command: `{command}`",
        f"* made: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, monolayer "
        f"{__version__}, {mode} mode",
        "* linear-theory panels: `monolayer.baseflow`, `monolayer.linear`; nonlinear panels: "
        "`monolayer.freeboundary.Simulation` (runs cached by their inputs; solver source "
        f"fingerprint `{solver_fingerprint()}`)",
    ]
    groups: dict[str, list[str]] = {}
    for name in FIGURES:
        if name in kept:
            groups.setdefault(origin[name], []).append(name)
    for source, names in groups.items():  # the other figures, as an earlier call made them
        out.append(f"* kept ({', '.join(names)}) from {source}")
    out.append("")
    by_name = {rep.name: rep for rep in reports}
    for name in FIGURES:
        if name in kept:
            out += [kept[name].rstrip(), ""]
        if name in by_name:
            out += _section(by_name[name], rel)
    out += ["## The paper's statements next to ours", "", statements.rstrip(), ""]
    return "\n".join(out)


def _section(rep: Any, rel: Path) -> list[str]:
    """The lines of one figure's section: image, caption, notes, runs, measured numbers,
    movies, cost."""
    from monolayer.figures import figure_label

    module = importlib.import_module(f"monolayer.figures.{rep.name}")
    out = [
        f"## {figure_label(rep.name)}: {module.TITLE}",
        "",
        f"![{rep.name}]({(rel / f'{rep.name}.png').as_posix()})",
        "",
        f"**The paper's figure.** {_caption(module)}",
        "",
    ]
    notes = getattr(module, "NOTES", "").strip()
    if notes:
        out += [f"**Ours.** {notes}", ""]
    runs = rep.run_summary()
    if runs:
        out += ["Nonlinear runs behind the panels:", ""]
        out += [f"* {line}" for line in runs]
        out.append("")
    measured = list(getattr(rep, "measured", []))
    if measured:
        out += ["Measured on these runs (the figure module's `summary`):", ""]
        out += [f"* {line}" for line in measured]
        out.append("")
    movies = list(getattr(rep, "movies", []))
    if movies:
        links = ", ".join(
            f"[{Path(m).stem}]({(rel / 'movies' / Path(m).name).as_posix()})" for m in movies
        )
        out += [f"Movies (the edge at every output time, then the fields): {links}.", ""]
    out += [f"Made in {rep.seconds:.1f} s.", ""]
    return out
