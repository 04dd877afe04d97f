"""``monolayer explore``: the linear theory as an interactive page in the browser."""

from __future__ import annotations

import argparse
import importlib.util

DEFAULT_PORT = 5006


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "explore",
        help="the linear theory as an interactive page in the browser",
        description="Serve a local page (Bokeh) with the dimensionless and physical parameters "
        "and live plots of omega(k), L0(t), the edge speed, L1(t) and the (Lambda, beta) maps; "
        "a button writes the current point as a monolayer simulate config. Ctrl-C stops it.",
    )
    p.add_argument(
        "--port", type=int, default=DEFAULT_PORT, help=f"local port (default {DEFAULT_PORT})"
    )
    p.add_argument("--no-browser", action="store_true", help="do not open a browser window")
    p.set_defaults(func=run_explore)


def run_explore(args: argparse.Namespace) -> int:
    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port must be between 1 and 65535, got {args.port}")
    if importlib.util.find_spec("bokeh") is None:
        raise ValueError(
            "monolayer explore needs Bokeh: pip install 'monolayer[explore]' (or bokeh>=3.4)"
        )
    from monolayer.explore.app import serve

    serve(args.port, open_browser=not args.no_browser)
    return 0
