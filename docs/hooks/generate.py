"""MkDocs hook: the pages generated from the code at every build.

* ``reference/cli.md``: ``monolayer --help`` and the help of every subcommand, from the
  parser the console script builds (:func:`monolayer.cli.build_parser`);
* ``reference/configuration.md``: the TOML tables of ``monolayer simulate``, from their
  declarations (:data:`monolayer.freeboundary.config.TABLES`, each field an ``option(...)``
  with its default and documentation), and the commented template
  (``monolayer simulate --print-config``);
* ``reference/api.md`` and ``reference/api/*.md``: one mkdocstrings entry per public name of
  ``monolayer`` (``monolayer.__all__``) and of the subpackages listed in :data:`SUBPACKAGES`;
* ``validation.md``: the validation scripts and benchmarks, from their docstrings, with the
  result files each one writes;
* ``changelog.md``: ``CHANGELOG.md`` of the repository.

The pages exist only in the built site (nothing is written into ``docs/``).
"""

from __future__ import annotations

import ast
import importlib
import inspect
import os
import re
from dataclasses import MISSING, fields
from pathlib import Path

from mkdocs.structure.files import File

ROOT = Path(__file__).resolve().parents[2]

#: Subpackages with an API page of their own: (module, title, one-line description).
SUBPACKAGES = (
    ("monolayer.radial", "Discs and rings", "axisymmetric base states and edge modes"),
    ("monolayer.freeboundary", "Free-boundary solver", "simulations, configurations, results"),
    ("monolayer.sweep", "Sweeps", "parameter sweeps on Dask and their job kinds"),
    ("monolayer.examples", "Example configurations", "the run and sweep files that ship"),
    (
        "monolayer.levelset",
        "Level-set engine",
        "cut-FEM fields and level-set shapes on a fixed mesh",
    ),
    (
        "monolayer.analysis",
        "Analysis of edges and runs",
        "finger statistics, edge spectrum, morphology, for every engine",
    ),
)


# --- command line -------------------------------------------------------------------------
def cli_page() -> str:
    os.environ["COLUMNS"] = "100"  # argparse wraps the help at the terminal width
    from monolayer.cli import build_parser

    parser = build_parser()
    parser.prog = "monolayer"
    out = [
        "# Command line",
        "",
        "Generated from the parser of the `monolayer` console script at each build of this "
        "site: every subcommand and option the installed version has.",
        "",
        "Bad input prints one line on stderr and exits with code 2 before any file or folder "
        "is created. `monolayer --version` prints the version.",
        "",
        "```text",
        parser.format_help().rstrip(),
        "```",
    ]
    subparsers = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, sub in subparsers.choices.items():
        out += ["", f"## `monolayer {name}`", "", "```text", sub.format_help().rstrip(), "```"]
    return "\n".join(out) + "\n"


# --- configuration ------------------------------------------------------------------------
def _cell(text: str) -> str:
    """One line of a Markdown table cell (``|`` and the attribute braces ``{}`` escaped)."""
    text = " ".join(str(text).split())
    return text.replace("|", "\\|").replace("{", "\\{").replace("}", "\\}")


def configuration_page() -> str:
    from monolayer.freeboundary import config
    from monolayer.freeboundary.schema import toml_literal
    from monolayer.parameters import Parameters

    out = [
        "# Configuration of a free-boundary run (TOML)",
        "",
        "`monolayer simulate CONFIG.toml`, `Simulation.from_config(...)` and the `simulation` "
        "sweep kind read one TOML file with the tables below. Every key is optional; a key "
        "that is not listed here, a value of the wrong type or outside its range is refused "
        "with a message naming the file, `table.key` and the line. This page is generated "
        "from the declarations in `monolayer.freeboundary.config` at each build of the site.",
        "",
        "`monolayer simulate --print-config` prints the same defaults as a commented file "
        "(at the end of this page); `monolayer examples` lists the example configurations.",
        "",
        "## `[parameters]`",
        "",
        "The dimensionless groups of the paper (Sec. 2); see `monolayer.Parameters`.",
        "",
        "| key | default | meaning |",
        "|---|---|---|",
    ]
    docs = getattr(config, "_PARAMETER_DOCS", {})
    for key, value in config.DEFAULT_PARAMETERS.to_dict().items():
        out.append(f"| `{key}` | `{toml_literal(float(value))}` | {_cell(docs.get(key, ''))} |")
    out += [
        "",
        "## `[physical]`",
        "",
        "Instead of `[parameters]`: the physical parameters in the units of the paper's "
        "Table 1, converted by `monolayer.PhysicalParameters` (then `[time] t_end_hours` "
        "may be given instead of `t_end`). Example values:",
        "",
        "| key | example | unit |",
        "|---|---|---|",
    ]
    for key, value, unit in getattr(config, "_PHYSICAL_EXAMPLE", ()):
        out.append(f"| `{key}` | `{value}` | {_cell(unit)} |")
    assert Parameters  # the groups are validated by Parameters
    for table in config.TABLES:
        doc = inspect.getdoc(table) or ""
        summary = doc.split(":", 1)[-1].strip() if doc.startswith("``[") else doc
        out += [
            "",
            f"## `[{table.name}]`",
            "",
            _cell(summary.split("\n\n")[0]).replace("``", "`"),
            "",
            "| key | default | meaning |",
            "|---|---|---|",
        ]
        for f in fields(table):
            default = f.default if f.default is not MISSING else f.default_factory()
            note = "" if f.metadata.get("shown", True) else " (not in the template)"
            out.append(
                f"| `{f.name}` | `{_cell(toml_literal(default))}` "
                f"| {_cell(f.metadata.get('doc', ''))}{note} |"
            )
    out += [
        "",
        "## The template",
        "",
        "`monolayer simulate --print-config`:",
        "",
        "```toml",
        config.default_config_text().rstrip(),
        "```",
    ]
    return "\n".join(out) + "\n"


# --- API reference ------------------------------------------------------------------------
def _target(module: str, name: str) -> str | None:
    """The dotted path where mkdocstrings finds ``module.name`` (its defining module)."""
    obj = getattr(importlib.import_module(module), name)
    if inspect.ismodule(obj):
        return obj.__name__
    home = getattr(obj, "__module__", None)
    qual = getattr(obj, "__qualname__", None)
    if home and qual and (inspect.isclass(obj) or inspect.isfunction(obj)):
        return f"{home}.{qual}"
    return None


def _entries(module: str) -> list[str]:
    import monolayer

    mod = importlib.import_module(module)
    out = []
    for name in mod.__all__:
        obj = getattr(mod, name)
        if module != "monolayer" and getattr(monolayer, name, None) is obj:
            out += [
                "",
                f"## `{name}`",
                "",
                f"`{module}.{name}` is `monolayer.{name}`: "
                f"[on the main page](../api.md#{_target(module, name)}).",
            ]
            continue
        if name == "__version__":
            out += [
                "",
                "## `__version__`",
                "",
                f"The package version, a string (`monolayer.__version__ == "
                f'"{mod.__version__}"`); `monolayer --version` prints it.',
            ]
            continue
        target = _target(module, name)
        if target is None:  # a constant (a registry, a tuple of kinds)
            out += ["", f"## `{name}`", "", f"`{module}.{name}`: `{type(obj).__name__}`."]
            continue
        if inspect.ismodule(obj):
            out += [
                "",
                f"## `{name}`",
                "",
                f"The subpackage `{target}`: [its page](api/{target.split('.')[-1]}.md).",
            ]
            continue
        out += [
            "",
            f"::: {target}",
            "    options:",
            f"      heading: {name}",
            "      show_root_heading: true",
        ]
    return out


def api_pages() -> dict[str, str]:
    import monolayer

    top = [
        "# API reference",
        "",
        "Every public name of `monolayer` (`monolayer.__all__`), generated from the NumPy "
        "docstrings of the installed package. The subpackages with public APIs of their own:",
        "",
    ]
    top += [f"* [`{m}`](api/{m.split('.')[-1]}.md): {desc}" for m, _, desc in SUBPACKAGES]
    top += _entries("monolayer")
    pages = {"reference/api.md": "\n".join(top) + "\n"}
    for module, title, _ in SUBPACKAGES:
        mod = importlib.import_module(module)
        head = (inspect.getdoc(mod) or "").split("\n\n")[0]
        text = [f"# `{module}`: {title}", "", head, "", f"Public names (`{module}.__all__`)."]
        text += _entries(module)
        pages[f"reference/api/{module.split('.')[-1]}.md"] = "\n".join(text) + "\n"
    assert monolayer.__all__
    return pages


# --- validation scripts -------------------------------------------------------------------
_RESULT = re.compile(r"""["'/]((?:results|output)/[\w.{}-]*\.(?:json|md|nc|csv|png))""")


def _script_entries(folder: str) -> list[str]:
    out = []
    for path in sorted((ROOT / folder).glob("*.py")):
        if path.stem.endswith("_common"):
            continue
        doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
        summary, _, body = doc.partition("\n\n")
        files = sorted(set(_RESULT.findall(path.read_text(encoding="utf-8"))))
        out += ["", f"### `{folder}/{path.name}`", "", _cell(summary).replace("``", "`")]
        if files:
            out += ["", "Writes " + ", ".join(f"`{folder}/{f}`" for f in files) + "."]
        if body.strip():
            out += ["", '??? note "What it does"', ""]
            out += [f"    {line}".rstrip() for line in body.replace("``", "`").splitlines()]
    return out


def validation_page() -> str:
    out = [
        "# Validation scripts and benchmarks",
        "",
        "The test suite (`make test`) checks every closed form against an independent "
        "numerical solution and the free-boundary solver against the linear theory, on "
        "small cases. The scripts below make the longer measurements that the pages of "
        "this site quote: each writes its numbers to the file named under it, and a page "
        "that quotes a number names the script or the file it comes from. This list is "
        "generated from the scripts' docstrings at each build.",
        "",
        "Run a script from the repository root, e.g. "
        "`nice -n 10 .venv/bin/python validation/freeboundary_flat_front.py`. "
        "`make bench` runs the main benchmarks.",
        "",
        "## Validation (`validation/`)",
    ]
    out += _script_entries("validation")
    out += ["", "## Benchmarks (`benchmarks/`)"]
    out += _script_entries("benchmarks")
    return "\n".join(out) + "\n"


# --- changelog ----------------------------------------------------------------------------
def changelog_page() -> str:
    return (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")


# --- the hook -----------------------------------------------------------------------------
def on_config(config):  # noqa: ANN001, ANN201
    """Add pages that other documents own to the navigation when they exist."""
    for page, section in (("levelset.md", "The model"),):
        if (Path(config["docs_dir"]) / page).is_file():
            for item in config["nav"]:
                if isinstance(item, dict) and section in item:
                    listed = [next(iter(d.values())) for d in item[section]]
                    if page not in listed:
                        item[section].append({"Level-set solver": page})
    return config


# --- reStructuredText roles of the docstrings ---------------------------------------------
#: ``.. math::`` followed by its (indented, so code-block) equation, as rendered.
_MATH_BLOCK = re.compile(
    r"<p>\.\. math::</p>\s*<div class=\"highlight\"><pre><span></span><code>"
    r"(.*?)</code></pre></div>",
    re.S,
)
_MATH_ROLE = re.compile(r":math:<code>(.*?)</code>", re.S)
_XREF_ROLE = re.compile(
    r":(?:py:)?(?:func|meth|class|mod|attr|data|obj|exc|const):<code>(~?)([^<]*)</code>"
)


def _xref(match: re.Match[str]) -> str:
    name = match.group(2)
    return f"<code>{name.rsplit('.', 1)[-1] if match.group(1) else name}</code>"


def on_page_content(html, page, config, files):  # noqa: ANN001, ANN201
    """The NumPy docstrings use reST roles (``:math:``, ``:func:``, ``.. math::``): typeset the
    mathematics with MathJax (as the Markdown pages' ``$...$``) and show cross-references as
    code (``~`` keeps the last component)."""
    html = _MATH_BLOCK.sub(
        lambda m: '<div class="arithmatex">\\[' + re.sub(r"<[^>]+>", "", m.group(1)) + "\\]</div>",
        html,
    )
    html = _MATH_ROLE.sub(
        lambda m: '<span class="arithmatex">\\(' + m.group(1) + "\\)</span>", html
    )
    return _XREF_ROLE.sub(_xref, html)


def on_files(files, config):  # noqa: ANN001, ANN201
    pages = {
        "reference/cli.md": cli_page(),
        "reference/configuration.md": configuration_page(),
        "changelog.md": changelog_page(),
        "validation.md": validation_page(),
        **api_pages(),
    }
    for uri, content in pages.items():
        files.append(File.generated(config, uri, content=content))
    return files
