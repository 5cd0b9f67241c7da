"""The generated references (docs/reference/) are what the code generates now, and every config key
has a meaning and a default there."""

import re

from benchmarks.reference import DOCS, REFERENCES, main


def test_the_committed_references_are_up_to_date():
    assert main(["--check"]) == 0, "run `python -m benchmarks.reference` and commit docs/reference/"


def test_every_config_key_is_documented():
    rows = [ln for ln in REFERENCES["config.md"]().splitlines() if re.match(r"\| `\w+` \|", ln)]
    assert len(rows) > 80
    undocumented = [r.split("|")[1].strip() for r in rows if not r.rstrip("|").split("|")[-1].strip()]
    assert not undocumented, f"keys without a docstring: {undocumented}"


def test_every_subcommand_is_in_the_cli_reference():
    from benchmarks.cli import build_parser

    text = (DOCS / "cli.md").read_text()
    sub = next(a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    for name in sub.choices:
        assert f"## waiter {name}" in text
