"""``monolayer figures``: regenerate every figure of the paper from the library."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``figures`` subcommand."""
    f = subparsers.add_parser(
        "figures",
        help="regenerate every figure of the paper (fig0..fig8, PNG and PDF) and the discs figure",
        description="Regenerate Figs. 0 (b, c) and 1-8 of the paper from the library: "
        "linear theory from the base-flow and stability code, nonlinear panels "
        "from the free-boundary solver (runs cached by their inputs); then the gallery's "
        "discs figure (critical radius, disc runs against the radial theory).",
    )
    f.add_argument(
        "--out", default="figures", metavar="DIR", help="output folder (default figures/)"
    )
    f.add_argument(
        "--quick",
        action="store_true",
        help="reduced resolution and short nonlinear runs (a few minutes)",
    )
    f.add_argument(
        "--only",
        action="append",
        metavar="figN",
        help="only these figures (repeatable or a comma list, e.g. fig1,fig4 or discs)",
    )
    f.add_argument(
        "--cache",
        default="figures_cache",
        metavar="DIR",
        help="folder of cached nonlinear runs (default figures_cache/)",
    )
    f.add_argument(
        "--no-nonlinear",
        action="store_true",
        help="skip the free-boundary runs (linear theory alone, with a note)",
    )
    f.add_argument(
        "--max-run-seconds",
        type=float,
        default=None,
        metavar="S",
        help="wall-time limit of each nonlinear run (it stops early and the "
        "panel says so; default: none, runs go to the paper's times)",
    )
    f.add_argument(
        "--statements",
        action="store_true",
        help="also write statements.md/.json: the paper's numbers next to ours",
    )
    f.add_argument(
        "--gallery",
        metavar="FILE",
        default=None,
        help="also write the gallery page FILE (e.g. docs/gallery.md): every "
        "figure with its caption, our findings, the runs and the statements; with --only, "
        "the other figures' sections (and statements, summary entries) are kept from the "
        "files written before",
    )
    f.add_argument(
        "--movies",
        action="store_true",
        help="also write a movie (mp4) of every nonlinear run to OUT/movies/: the edge at "
        "every output time, then the sampled fields",
    )
    f.set_defaults(func=run_figures)


def run_figures(args: argparse.Namespace) -> int:
    """Handler: returns the exit code (ValueError for bad input)."""
    from monolayer.commands.common import check_output_dir, check_output_file
    from monolayer.figures import FIGURES, make_figures, parse_only
    from monolayer.io.atomic import atomic_write_text

    names = parse_only(args.only)  # validates before any work
    if args.max_run_seconds is not None and not args.max_run_seconds > 0:
        raise ValueError("--max-run-seconds must be > 0")
    check_output_dir(args.out, "--out")
    check_output_dir(args.cache, "--cache")
    check_output_file(args.gallery, "--gallery")

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    t0 = time.perf_counter()
    reports = make_figures(
        args.out,
        quick=args.quick,
        only=names,
        cache=args.cache,
        nonlinear=not args.no_nonlinear,
        log=log,
        max_run_seconds=args.max_run_seconds,
        movies=args.movies,
    )
    mode = "quick" if args.quick else "full"
    out = Path(args.out)
    # a call with --only keeps what the files written before say of the other figures
    partial = bool(args.only) and {r.name for r in reports} != set(FIGURES)
    made = {r.name for r in reports}
    summary = {
        "mode": mode,
        "nonlinear": not args.no_nonlinear,
        "figures": {
            r.name: {
                "seconds": round(r.seconds, 2),
                "files": [str(p) for p in r.files],
                "runs": r.run_summary(),
                "measured": r.measured,
                "movies": [str(p) for p in r.movies],
            }
            for r in reports
        },
    }
    if partial:
        before = _read_json(out / "figures_summary.json")
        if before.get("mode") == mode and before.get("nonlinear") == summary["nonlinear"]:
            figures = before.get("figures", {})
            summary["figures"] = {
                n: summary["figures"][n] if n in made else figures[n]
                for n in FIGURES
                if n in made or n in figures
            }
    if args.statements or args.gallery:
        from monolayer.figures.statements import (
            compute_statements,
            nonlinear_statements,
            secondary_growth_statements,
            statements_markdown,
        )

        pairs = [(r.name, x) for r in reports for x in r.runs]
        simulated = nonlinear_statements(pairs, mode) + secondary_growth_statements(pairs, mode)
        if partial:
            simulated = _merge_rows(simulated, _read_json(out / "statements.json"), made, mode)
        rows = compute_statements() + simulated
        atomic_write_text(out / "statements.md", statements_markdown(rows))
        atomic_write_text(out / "statements.json", json.dumps(rows, indent=2))
        log(f"wrote {out / 'statements.md'}")
        if args.gallery:
            from monolayer.figures.gallery import gallery_markdown

            page = Path(args.gallery)
            page.parent.mkdir(parents=True, exist_ok=True)
            command = _command_line(args)
            previous = page.read_text(encoding="utf-8") if partial and page.is_file() else None
            if previous is not None and f", {mode} mode" not in previous:
                previous = None  # a page of the other mode: nothing to keep
            atomic_write_text(
                page,
                gallery_markdown(
                    reports,
                    statements_markdown(rows),
                    page=page,
                    image_dir=out,
                    mode=mode,
                    command=command,
                    previous=previous,
                ),
            )
            log(f"wrote {page}")
    atomic_write_text(out / "figures_summary.json", json.dumps(summary, indent=2))
    computed = sum(1 for r in reports for x in r.runs if not x.cached and x.status != "unavailable")
    cached = sum(1 for r in reports for x in r.runs if x.cached)
    print(
        f"{len(reports)} figures in {args.out}/ ({time.perf_counter() - t0:.1f} s; "
        f"nonlinear runs: {computed} computed, {cached} cached)"
    )
    return 0


def _read_json(path: Path) -> dict | list:
    """A JSON file written before ({} if missing or unreadable)."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _merge_rows(new: list[dict], before: object, made: set[str], mode: str) -> list[dict]:
    """The simulation rows of the statements: this call's for the figures it made, the
    previous file's for the others (rows of the same mode), in figure order."""
    from monolayer.figures import FIGURES

    def figure_of(row: dict) -> str:
        return "fig" + "".join(c for c in str(row.get("figure", "")).split(" ")[0] if c.isdigit())

    old = [
        r
        for r in (before if isinstance(before, list) else [])
        if isinstance(r, dict)
        and "(sim.)" in str(r.get("figure", ""))
        and figure_of(r) not in made
        and f"({mode} mode" in str(r.get("ours", ""))
    ]
    rows = new + old
    order = {name: i for i, name in enumerate(FIGURES)}
    return sorted(rows, key=lambda r: order.get(figure_of(r), len(order)))


def _command_line(args: argparse.Namespace) -> str:
    """The ``monolayer figures`` call equivalent to ``args`` (printed on the gallery page)."""
    parts = ["monolayer", "figures", "--out", str(args.out), "--cache", str(args.cache)]
    if args.quick:
        parts.append("--quick")
    for name in args.only or []:
        parts += ["--only", name]
    if args.no_nonlinear:
        parts.append("--no-nonlinear")
    if args.max_run_seconds is not None:
        parts += ["--max-run-seconds", f"{args.max_run_seconds:g}"]
    if args.statements:
        parts.append("--statements")
    if args.movies:
        parts.append("--movies")
    parts += ["--gallery", str(args.gallery)]
    return " ".join(parts)
