"""Declaring, printing and checking the tables of a TOML configuration.

A table is a frozen dataclass whose fields are declared with :func:`option` (default,
one-line documentation, check). :func:`parse_table` validates a TOML table against it and
raises a :class:`ValueError` naming the file, ``table.key`` and the line (:class:`Where`);
:func:`line` and :func:`toml_literal` print a field as a commented template line.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import field, fields
from pathlib import Path
from typing import Any, ClassVar

__all__ = [
    "Table",
    "Where",
    "option",
    "parse_table",
    "line",
    "toml_literal",
    "positive",
    "nonnegative",
    "between",
    "one_of",
    "auto_or_positive",
    "file_name",
]

# --- field declarations -------------------------------------------------------------------
Check = Callable[[Any], str | None]


def option(
    default: Any,
    doc: str,
    check: Check | None = None,
    *,
    types: tuple[type, ...] | None = None,
    shown: bool = True,
) -> Any:
    """A table field: default, one-line doc (the ``--print-config`` comment), check.

    ``check(value)`` returns ``None`` or what is wrong (``"must be > 0"``). ``types`` default
    to the default's type (a float accepts an integer). ``shown = False``: the key is printed
    commented out in the template.
    """
    if types is None:
        types = (int, float) if isinstance(default, float) else (type(default),)
    meta = {"doc": doc, "check": check, "types": types, "shown": shown}
    if isinstance(default, dict | list):
        return field(default_factory=lambda: type(default)(default), metadata=meta)
    return field(default=default, metadata=meta)


def positive(value: float) -> str | None:
    return None if value > 0 else "must be > 0"


def nonnegative(value: float) -> str | None:
    return None if value >= 0 else "must be >= 0"


def between(low: float, high: float, closed_high: bool = False) -> Check:
    def check(value: float) -> str | None:
        ok = low < value <= high if closed_high else low < value < high
        return None if ok else f"must be in ({low:g}, {high:g}{']' if closed_high else ')'}"

    return check


def one_of(choices: tuple[str, ...]) -> Check:
    def check(value: str) -> str | None:
        return None if value in choices else f"must be one of {', '.join(choices)}"

    return check


def auto_or_positive(value: float | str) -> str | None:
    if isinstance(value, str):
        return None if value == "auto" else 'must be a number or "auto"'
    return positive(value)


def file_name(value: str) -> str | None:
    if value and (Path(value).name != value or value in (".", "..")):
        return "must be a file name in the output directory"
    return None


class Table:
    """Common behaviour of the table dataclasses (mapping-style access for convenience)."""

    name: ClassVar[str] = ""
    comment: ClassVar[str] = ""

    def __getitem__(self, key: str) -> Any:
        return getattr(self, key)

    def to_dict(self) -> dict[str, Any]:
        return {f.name: getattr(self, f.name) for f in fields(self)}  # type: ignore[arg-type]


# --- the template -------------------------------------------------------------------------
def toml_literal(value: Any) -> str:
    """A TOML literal as a person writes it (``1e-5``, not ``1e-05``)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        text = repr(value)
        if "e" in text:
            mantissa, exponent = text.split("e")
            text = f"{mantissa}e{int(exponent)}"
        return text
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, dict):
        return "{" + ", ".join(f'"{k}" = {toml_literal(v)}' for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(toml_literal(v) for v in value) + "]"
    return str(value)


def line(key: str, literal: str, doc: str, commented: bool = False) -> str:
    text = f"{'# ' if commented else ''}{key} = {literal}"
    return f"{text:<24}# {doc}" if len(text) < 24 else f"{text} # {doc}"


# --- validation ---------------------------------------------------------------------------
def _keyline(text: str, table: str | None, key: str | None = None) -> int | None:
    """Line (1-based) of ``key`` in ``[table]`` (or of the table header) in a TOML text."""
    current = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        header = re.match(r"^\[([^\[\]]+)\]", line)
        if header:
            current = header.group(1).strip()
            if key is None and current == table:
                return number
            continue
        if key is not None and current == table and re.match(rf"^{re.escape(key)}\s*=", line):
            return number
    return None


class Where:
    """Formats error locations: ``file:line: table.key ...``."""

    def __init__(self, source: str, text: str | None) -> None:
        self.source, self.text = source, text

    def error(self, table: str | None, key: str | None, message: str) -> ValueError:
        line = _keyline(self.text, table, key) if self.text and table else None
        where = self.source + (f":{line}" if line else "")
        name = f"{table}.{key}" if key else f"[{table}]" if table else ""
        return ValueError(f"{where}: {name + ' ' if name else ''}{message}")


def type_names(types: tuple[type, ...]) -> str:
    names = {
        int: "a number",
        float: "a number",
        str: "a string",
        dict: "a table",
        list: "a list",
        bool: "true or false",
    }
    return " or ".join(sorted({names[t] for t in types}))


def parse_table(cls: type[Table], data: Any, where: Where) -> Table:
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise where.error(cls.name, None, "must be a table")
    allowed = [f.name for f in fields(cls)]  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise where.error(
            cls.name,
            unknown[0],
            f"is an unknown key in [{cls.name}]; allowed: {', '.join(allowed)}",
        )
    values = {}
    for f in fields(cls):  # type: ignore[arg-type]
        if f.name not in data:
            continue
        value, meta = data[f.name], f.metadata
        types = meta["types"]
        if isinstance(value, bool) and bool not in types:
            raise where.error(cls.name, f.name, f"must be {type_names(types)}, got a boolean")
        if not isinstance(value, types):
            raise where.error(cls.name, f.name, f"must be {type_names(types)}, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise where.error(cls.name, f.name, f"must be finite, got {value!r}")
        problem = meta["check"](value) if meta["check"] is not None else None
        if problem:
            raise where.error(cls.name, f.name, f"{problem}, got {value!r}")
        values[f.name] = value
    return cls(**values)
