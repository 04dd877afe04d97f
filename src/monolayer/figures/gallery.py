"""The gallery page (``monolayer figures --gallery FILE``): every figure with its caption.

The page is written from what the run produced, so that it can be regenerated, not edited:
for each figure the image, what the paper's figure shows (the figure module's docstring),
our findings (the module's ``NOTES``, if any: observations that the numbers support, with
the runs that measured them), the nonlinear runs behind the panels (status, time reached,
wall time, cached or computed), and at the end the table of the paper's quantitative
statements next to our computed values (:mod:`monolayer.figures.statements`).
"""

from __future__ import annotations

import importlib
import os
import re
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["gallery_markdown"]


def _caption(module: Any) -> str:
    """The module docstring without its title line, reST math turned into ``$...$``."""
    doc = (module.__doc__ or "").strip()
    lines = doc.splitlines()
    body = "\n".join(lines[1:]).strip()  # the first line is the title
    body = re.sub(r":math:`([^`]*)`", r"$\1$", body)
    return body.replace("``", "`")


def gallery_markdown(
    reports: Sequence[Any],
    statements: str,
    *,
    page: str | Path,
    image_dir: str | Path,
    mode: str,
    command: str,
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
    """
    from monolayer._version import __version__
    from monolayer.figures import figure_label

    rel = Path(os.path.relpath(Path(image_dir), Path(page).parent))
    out = [
        "# Gallery: every figure of the paper, regenerated",
        "",
        "Written by `monolayer figures --gallery` (do not edit by hand: rerun it).",
        "",
        f"* command: `{command}`",
        f"* made: {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, monolayer "
        f"{__version__}, {mode} mode",
        "* linear-theory panels: `monolayer.baseflow`, `monolayer.linear`; nonlinear panels: "
        "`monolayer.freeboundary.Simulation` (runs cached by their inputs)",
        "",
    ]
    for rep in reports:
        module = importlib.import_module(f"monolayer.figures.{rep.name}")
        out += [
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
        out += [f"Made in {rep.seconds:.1f} s.", ""]
    out += ["## The paper's statements next to ours", "", statements.rstrip(), ""]
    return "\n".join(out)
