"""The example configurations (run and sweep files) that ship with the package.

In an installed package they are package data (``monolayer/examples/*.toml``, copied there
from the repository's ``examples/`` folder when the wheel is built); in a source checkout
(an editable install) they are read from ``examples/`` directly. ``monolayer examples``
lists them and copies one out; ``monolayer demo`` runs ``demo.toml``.

>>> from monolayer.examples import example_path, list_examples
>>> [e.name for e in list_examples()][:2]
['demo', 'disc_fingering']
>>> example_path("sim_tiny").name
'sim_tiny.toml'
"""

from __future__ import annotations

import argparse
import shutil
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Example", "examples_dir", "list_examples", "example_path", "copy_example"]

_PACKAGED = Path(__file__).resolve().parent
_CHECKOUT = Path(__file__).resolve().parents[3] / "examples"


@dataclass(frozen=True)
class Example:
    """One example configuration: its name (file stem), file and first comment paragraph."""

    name: str
    path: Path
    description: str

    @property
    def summary(self) -> str:
        """The description up to the end of the file's first line."""
        first = self.path.read_text(encoding="utf-8").splitlines()[0].lstrip("#").strip()
        first = first.removeprefix("Example: ")
        return first[:1].upper() + first[1:]

    @property
    def kind(self) -> str:
        """``"sweep"`` for a sweep file (``monolayer sweep``), else ``"run"``."""
        return "sweep" if self.name.startswith("sweep_") else "run"


def examples_dir() -> Path:
    """The folder that holds the example configurations.

    The package's own copy when it has one (an installed wheel), else the repository's
    ``examples/`` (a source checkout). Raises :class:`FileNotFoundError` when neither exists.
    """
    for folder in (_PACKAGED, _CHECKOUT):
        if any(folder.glob("*.toml")):
            return folder
    raise FileNotFoundError(f"no example configurations in {_PACKAGED} or {_CHECKOUT}")


def _description(path: Path) -> str:
    """The first comment paragraph of a TOML file, as one line."""
    words: list[str] = []
    for text in path.read_text(encoding="utf-8").splitlines():
        if not text.startswith("#"):
            break
        words += text.lstrip("#").split()
    line = " ".join(words).removeprefix("Example: ")
    return line[:1].upper() + line[1:]


def list_examples() -> list[Example]:
    """Every example configuration, sorted by name."""
    return [Example(p.stem, p, _description(p)) for p in sorted(examples_dir().glob("*.toml"))]


def example_path(name: str) -> Path:
    """The file of the example ``name`` (``"fig4e"`` or ``"fig4e.toml"``).

    Raises :class:`ValueError` naming the known examples when there is none of that name.
    """
    stem = name.removesuffix(".toml")
    path = examples_dir() / f"{stem}.toml"
    if not path.is_file():
        known = ", ".join(e.name for e in list_examples())
        raise ValueError(f"no example {name!r} (known: {known})")
    return path


def copy_example(name: str, dest: str | Path = ".", overwrite: bool = False) -> Path:
    """Copy the example ``name`` into the folder ``dest``; returns the new file.

    An existing file is kept (:class:`FileExistsError`) unless ``overwrite``.
    """
    source = example_path(name)
    folder = Path(dest)
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(f"not a folder: {str(folder)!r}")
    target = folder / source.name
    if target.exists() and not overwrite:
        raise FileExistsError(f"{str(target)!r} exists (--force to overwrite it)")
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, target)
    return target


# --- monolayer examples -------------------------------------------------------------------
def register(subparsers: argparse._SubParsersAction) -> None:
    """The ``monolayer examples`` subcommand."""
    parser = subparsers.add_parser(
        "examples",
        help="list the example configurations, or copy one into a folder",
        description=(
            "Without NAME: list the example configurations that ship with the package "
            "(run files for `monolayer simulate`, sweep files for `monolayer sweep`). "
            "With NAME: copy NAME.toml into --out (default: the current folder)."
        ),
    )
    parser.add_argument("name", nargs="?", help="an example to copy out, e.g. fig4e")
    parser.add_argument("--out", default=".", help="folder to copy into (default: .)")
    parser.add_argument("--force", action="store_true", help="overwrite an existing file")
    parser.add_argument("--path", action="store_true", help="print the file's path, no copy")
    parser.set_defaults(func=_command)


def _command(args: argparse.Namespace) -> int:
    if args.name is None:
        items = list_examples()
        width = max(len(e.name) for e in items)
        for e in items:
            text = e.summary if len(e.summary) <= 100 else e.summary[:97] + "..."
            print(f"{e.name:<{width}}  {e.kind:<5}  {text}")
        print(f"\n{len(items)} examples in {examples_dir()}; `monolayer examples NAME` copies one")
        return 0
    if args.path:
        print(example_path(args.name))
        return 0
    target = copy_example(args.name, args.out, overwrite=args.force)
    command = "sweep" if target.stem.startswith("sweep_") else "simulate"
    print(f"wrote {target}; run it with `monolayer {command} {target}`")
    return 0
