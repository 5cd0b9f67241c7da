"""The config and command-line references in ``docs/reference/``, generated from the code.

    python -m benchmarks.reference            # rewrite docs/reference/config.md and cli.md
    python -m benchmarks.reference --check    # exit 1 when the committed files differ (a test runs this)

``config.md``: every key of every section, with its type, default, the values it allows and its
meaning, from the config dataclasses: the meaning is the attribute's docstring (the string under
the field), the allowed values are what the section's own validation says when it is given a value
it refuses (so the reference says what the code checks). ``cli.md``: every ``waiter`` subcommand's
help, as its parser prints it.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import math
import os
import sys
import textwrap
from pathlib import Path

from robots.errors import ParameterError, UnknownNameError, WaiterError

DOCS = Path(__file__).resolve().parents[1] / "docs" / "reference"
PROBES = ("__probe__", math.nan, -1, 10**9)
"""Values each key is given in turn to make its section's validation say what it allows."""
NOT_PROBED = {("controller", "solver"): "a name `waiter solvers` prints (the backends installed here)",
              ("controller", "fallback_solvers"): "names `waiter solvers` prints",
              ("controller", "custom"): "`package.module:factory`, or empty",
              ("robot", "name"): "a name `waiter robot list` prints",
              ("robot", "description"): "a description file (TOML), or empty"}
"""Keys whose allowed values depend on the machine or the file system, stated instead of probed."""


def attribute_docs(cls) -> dict[str, str]:
    """The docstrings written under a dataclass's fields (``name: type = default`` then a string)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(cls)))
    body = tree.body[0].body
    out = {}
    for node, nxt in zip(body, body[1:]):
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name) and isinstance(nxt, ast.Expr) \
                and isinstance(nxt.value, ast.Constant) and isinstance(nxt.value.value, str):
            out[node.target.id] = " ".join(nxt.value.value.split())
    return out


def _allowed(section: str, cls, name: str) -> str:
    if (section, name) in NOT_PROBED:
        return NOT_PROBED[(section, name)]
    default = getattr(cls(), name)
    for probe in PROBES:
        if isinstance(default, bool) or (isinstance(default, (int, float)) and isinstance(probe, str)) \
                or (isinstance(default, str) and not isinstance(probe, str)) or isinstance(default, (list, dict)):
            continue
        obj = cls()
        setattr(obj, name, probe)
        try:
            obj.validate()
        except UnknownNameError as exc:
            return ", ".join(f"`{a}`" for a in exc.allowed)
        except ParameterError as exc:
            if exc.name.endswith(name):
                return exc.allowed
        except (WaiterError, TypeError, ValueError):
            continue
    return ""


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def config_reference() -> str:
    from .config import Config

    lines = ["# Config reference", "",
             "Generated from the config dataclasses by `python -m benchmarks.reference` (a test checks that this file "
             "is what the code generates). Set a key in a TOML file's `[section]` or with `--set section.key=value`; "
             "`waiter config` prints every key resolved. Allowed: what the section's validation accepts (it names "
             "the key and these values when it refuses one).", ""]
    for f in dataclasses.fields(Config):
        cls = f.default_factory().__class__
        docs = attribute_docs(cls)
        lines += [f"## [{f.name}]", "", _first_paragraph(cls.__doc__), "",
                  "| key | type | default | allowed | meaning |", "|---|---|---|---|---|"]
        for fld in dataclasses.fields(cls):
            default = getattr(cls(), fld.name)
            typ = fld.type if isinstance(fld.type, str) else getattr(fld.type, "__name__", str(fld.type))
            lines.append(f"| `{fld.name}` | {_cell(typ)} | `{_cell(repr(default))}` | {_cell(_allowed(f.name, cls, fld.name))} "
                         f"| {_cell(docs.get(fld.name, ''))} |")
        lines.append("")
    return "\n".join(lines)


def _first_paragraph(doc: str | None) -> str:
    """The class docstring's first paragraph ('' for the signature a dataclass without one gets)."""
    text = " ".join((doc or "").strip().split("\n\n")[0].split())
    return "" if "(" in text.split(" ")[0] else text


def cli_reference() -> str:
    from .cli import build_parser

    os.environ["COLUMNS"] = "100"  # the help's wrapping, fixed
    parser = build_parser()
    parser.prog = "waiter"
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    lines = ["# Command-line reference", "",
             "Generated from the parsers by `python -m benchmarks.reference` (a test checks that this file is what "
             "the code generates).", "", "```text", parser.format_help().rstrip(), "```", ""]
    for name, p in sub.choices.items():
        lines += [f"## waiter {name}", "", "```text", p.format_help().rstrip(), "```", ""]
    return "\n".join(lines)


REFERENCES = {"config.md": config_reference, "cli.md": cli_reference}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.reference", description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="exit 1 when a committed reference differs from the generated one")
    args = ap.parse_args(argv)
    stale = []
    for name, make in REFERENCES.items():
        text = make() + "\n"
        path = DOCS / name
        if args.check:
            if not path.is_file() or path.read_text() != text:
                stale.append(str(path))
        else:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
            print(path)
    if stale:
        print("out of date (run `python -m benchmarks.reference`): " + ", ".join(stale), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
