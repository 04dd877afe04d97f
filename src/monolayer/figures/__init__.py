"""Every figure of the paper, regenerated from the library (``monolayer figures``).

One module per paper figure (``fig0`` ... ``fig8``), then the gallery's own figures
(``discs``: the critical radius and free-boundary runs of discs). Each has ``compute(ctx)``,
which calls the library (base flow, linear stability, and free-boundary runs through the
cache of :mod:`monolayer.figures.cache`) and returns plain results, and ``plot(results)``,
which only draws them. :func:`make_figures` runs the selected modules and writes
``NAME.png`` and ``NAME.pdf``; :mod:`monolayer.figures.statements` computes the paper's
quantitative statements next to ours for the gallery.
"""

from __future__ import annotations

import importlib
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib.pyplot as plt

from monolayer.figures.cache import RunCache
from monolayer.figures.context import Context
from monolayer.figures.runner import RunRecord
from monolayer.plotting.style import RC

__all__ = ["FIGURES", "PAPER_FIGURES", "FigureReport", "figure_label", "make_figures", "parse_only"]

#: The paper's figures in order; each name is a module of this package.
PAPER_FIGURES = tuple(f"fig{i}" for i in range(9))
#: Every figure ``monolayer figures`` makes, in order: the paper's, then the gallery's own.
FIGURES = (*PAPER_FIGURES, "discs")


def figure_label(name: str) -> str:
    """Heading of a figure: ``"Fig. 4"`` for ``fig4``, else the module's ``LABEL``."""
    if name in PAPER_FIGURES:
        return f"Fig. {name[3:]}"
    module = importlib.import_module(f"monolayer.figures.{name}")
    return str(getattr(module, "LABEL", name))


@dataclass
class FigureReport:
    """What :func:`make_figures` did for one figure."""

    name: str
    files: list[Path]
    seconds: float
    runs: list[RunRecord] = field(default_factory=list)
    #: Measured numbers of the figure (the module's ``summary(results)``), Markdown lines.
    measured: list[str] = field(default_factory=list)
    #: Movies of the runs (``movies=True``), one per run with edges, in the order of ``runs``.
    movies: list[Path] = field(default_factory=list)

    def run_summary(self) -> list[str]:
        """One line per nonlinear run: parameters, status, last time, cached or not."""
        out = []
        for r in self.runs:
            where = "cached" if r.cached else "computed"
            if r.status == "unavailable":
                where = "not run"
            out.append(
                f"{r.spec.label()}: {r.status} (t_last={r.t_last:.6g}, {where}, "
                f"{r.wall_time:.1f} s) {r.message}"
            )
        return out


def parse_only(values: Iterable[str] | None) -> list[str]:
    """``["fig4", "fig1,fig2"]`` -> ``["fig1", "fig2", "fig4"]`` (the order of :data:`FIGURES`).

    Raises
    ------
    ValueError
        For a name that is not one of :data:`FIGURES` (``fig0`` ... ``fig8``, ``discs``).
    """
    if not values:
        return list(FIGURES)
    names = []
    for v in values:
        for part in str(v).split(","):
            part = part.strip().lower()
            if not part:
                continue
            if part.isdigit():
                part = f"fig{part}"
            if part not in FIGURES:
                raise ValueError(f"unknown figure {part!r}; choose from {', '.join(FIGURES)}")
            names.append(part)
    if not names:
        raise ValueError("--only needs at least one figure name")
    return [f for f in FIGURES if f in set(names)]


def make_figures(
    out: str | Path = "figures",
    *,
    quick: bool = False,
    only: Iterable[str] | None = None,
    cache: str | Path = "figures_cache",
    nonlinear: bool = True,
    formats: tuple[str, ...] = ("png", "pdf"),
    log: Callable[[str], object] = print,
    max_run_seconds: float | None = None,
    movies: bool = False,
) -> list[FigureReport]:
    """Regenerate the selected figures into ``out`` as ``NAME.png`` and ``NAME.pdf``.

    Parameters
    ----------
    out : path
        Output folder (created).
    quick : bool
        Reduced resolution and short nonlinear runs (a few minutes for the whole set).
    only : iterable of str, optional
        Figure names (``"fig4"``, ``"4"``, ``"discs"`` or comma lists); default all.
    cache : path
        Folder of cached nonlinear runs.
    nonlinear : bool
        Run the free-boundary simulations (else linear theory alone, with a note).
    formats : tuple of str
        File formats written.
    log : callable
        Progress messages.
    max_run_seconds : float, optional
        Wall-time limit of each nonlinear run (default none: runs go to the paper's times).
    movies : bool
        Also write a movie of every nonlinear run with edges to ``out/movies/``
        (:func:`monolayer.figures.movies.run_movie`: the edge at every output time, then
        the sampled fields).

    Returns
    -------
    list of FigureReport
    """
    names = parse_only(only)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ctx = Context(
        quick=quick,
        nonlinear=nonlinear,
        cache=RunCache(cache, log=log),
        log=log,
        max_run_seconds=max_run_seconds,
    )
    reports = []
    seen: set[Path] = set()  # movies written by this call
    for name in names:
        module = importlib.import_module(f"monolayer.figures.{name}")
        log(f"{name}: {module.TITLE} [{ctx.mode}]")
        t0 = time.perf_counter()
        first = len(ctx.records)
        data = module.compute(ctx)
        with plt.rc_context(RC):  # type: ignore[arg-type]
            fig = module.plot(data)
            fig.suptitle(
                f"{figure_label(name)}: {module.TITLE}" + ("  [quick mode]" if quick else ""),
                fontsize=10,
            )
            files = []
            for fmt in formats:
                path = out / f"{name}.{fmt}"
                fig.savefig(path)
                files.append(path)
        plt.close(fig)
        summary = getattr(module, "summary", None)
        measured = list(summary(data)) if summary is not None else []
        rep = FigureReport(name, files, time.perf_counter() - t0, ctx.records[first:], measured)
        log(f"  wrote {', '.join(str(f) for f in files)} in {rep.seconds:.1f} s")
        if movies:
            rep.movies = _movies(rep.runs, out / "movies", log, seen)
        reports.append(rep)
    return reports


def _movies(
    runs: list[RunRecord], folder: Path, log: Callable[[str], object], seen: set[Path]
) -> list[Path]:
    """One movie per distinct run of a figure (a run shared by two panels once; one already
    written for another figure, in ``seen``, is not drawn again)."""
    from monolayer.figures.movies import movie_name, run_movie

    written: list[Path] = []
    for rec in runs:
        path = folder / movie_name(rec)
        if path in written:
            continue
        if path in seen:
            written.append(path)
            continue
        t0 = time.perf_counter()
        with plt.rc_context(RC):  # type: ignore[arg-type]
            made = run_movie(rec, path)
        if made is not None:
            written.append(made)
            seen.add(path)
            log(f"  movie {made} ({time.perf_counter() - t0:.1f} s)")
    return written
