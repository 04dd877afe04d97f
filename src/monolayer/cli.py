"""Command-line interface: ``monolayer SUBCOMMAND ...``.

Thin by design: each subcommand lives in a module of :mod:`monolayer.commands` that exposes
``register(subparsers)``; the module parses, calls the library and prints. Bad input prints
one line on stderr and exits with code 2 (no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys
import warnings
from typing import Any

# Subcommand modules, in the order shown by ``monolayer --help``. A module that is missing
# (a feature not installed yet) is skipped silently so the rest of the CLI keeps working.
COMMAND_MODULES = (
    "monolayer.commands.baseflow",
    "monolayer.commands.disc",
    "monolayer.commands.linear",
    "monolayer.commands.simulate",
    "monolayer.commands.spectrum",
    "monolayer.commands.fingers",
    "monolayer.commands.sweep",
    "monolayer.commands.figures",
    "monolayer.commands.explore",
    "monolayer.examples",
    "monolayer.demo",
)


class UsageError(ValueError):
    """Bad command-line input: reported as one line on stderr, exit code 2."""


#: An argument that starts like a negative number is a value, never an option: ``-1e-3``,
#: ``-.5``, ``-inf``, and the ranges and lists ``-1:1:3``, ``-2,-1`` (argparse alone takes
#: only ``-1`` and ``-1.5`` for numbers, and ``--alpha -1e-3`` would be an unknown option).
NEGATIVE_VALUE = re.compile(r"^-(\d|\.\d|inf|nan)", re.IGNORECASE)


class _Parser(argparse.ArgumentParser):
    """argparse with its usage errors as one line (``PROG: error: ... (see --help)``), and
    negative numbers in any form (:data:`NEGATIVE_VALUE`) taken as values."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NEGATIVE_VALUE

    def error(self, message: str) -> None:  # type: ignore[override]
        text = " ".join(message.split())
        self.exit(2, f"{self.prog}: error: {text} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    from monolayer._version import __version__

    parser = _Parser(
        prog="monolayer",
        description="Spreading epithelial monolayers: base flow, linear stability, simulations.",
    )
    parser.add_argument("--version", action="version", version=f"monolayer {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                continue
            raise
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``monolayer`` console script; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, or a usage error already printed
        return int(exc.code or 0) if isinstance(exc.code, int) else 2
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        with warnings.catch_warnings():
            # Range warnings are advice: show them as one line each, not as tracebacks.
            warnings.simplefilter("always")
            warnings.showwarning = _one_line_warning
            result = args.func(args)
    except (ValueError, UsageError) as exc:
        _error(args.command, str(exc))
        return 2
    except OSError as exc:  # FileNotFoundError, PermissionError, IsADirectoryError, ...
        _error(args.command, _os_message(exc))
        return 2
    except ArithmeticError as exc:  # a float error of an extreme input, never a traceback
        _error(
            args.command,
            f"{type(exc).__name__} ({exc}): the inputs are outside the range "
            "the computation can handle",
        )
        return 2
    except MemoryError:
        _error(args.command, "out of memory (lower the grid sizes or --max-points)")
        return 2
    except KeyboardInterrupt:
        print(f"monolayer {args.command}: interrupted", file=sys.stderr)
        return 130
    return int(result or 0)


def _error(command: str, message: str) -> None:
    """One line on stderr, whatever the message holds."""
    text = " ".join(message.split()) or "failed"
    print(f"monolayer {command}: error: {text}", file=sys.stderr)


def _os_message(exc: OSError) -> str:
    """``REASON: 'PATH'`` of an OS error (the path named once)."""
    reason = exc.strerror or str(exc)
    if exc.filename is not None and str(exc.filename) not in reason:
        where = repr(str(exc.filename))
        if exc.filename2 is not None:
            where += f" -> {str(exc.filename2)!r}"
        return f"{reason}: {where}"
    return reason


def _one_line_warning(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
    print(f"warning: {message}", file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
