"""Build hook: the example configurations ship as package data.

The repository keeps them in ``examples/`` (where the docs, tests and validation scripts
name them); building the wheel copies ``examples/*.toml`` into ``monolayer/examples/``,
where :mod:`monolayer.examples` finds them in an installed package. Everything else is in
``pyproject.toml``.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

EXAMPLES = Path(__file__).resolve().parent / "examples"


class BuildPyWithExamples(build_py):
    """``build_py`` that also copies ``examples/*.toml`` into the built package."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):  # an editable install reads examples/
            return
        target = Path(self.build_lib) / "monolayer" / "examples"
        target.mkdir(parents=True, exist_ok=True)
        for path in sorted(EXAMPLES.glob("*.toml")):
            shutil.copyfile(path, target / path.name)


setup(cmdclass={"build_py": BuildPyWithExamples})
