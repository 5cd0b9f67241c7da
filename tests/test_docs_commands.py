"""Every shell command and Python snippet in README.md and docs/ runs, so that a renamed module, flag,
config key or campaign fails here instead of rotting in the documentation.

Commands are the lines of fenced ``bash`` / ``sh`` blocks (and of unlabelled blocks whose first
word is a command), split at ``&&``; Python snippets are the ``python`` blocks. Each is run in a
scratch directory (``examples/`` linked in, the shipped campaign tables it reads copied there) with
these shortenings, so that the whole set runs in minutes:

- ``waiter run``: 0.2 s of simulated time (``--set scenario.duration=0.2 --quiet``); such a short run
  ends before the goal, so exit status 1 (the episode did not succeed) is accepted, never 2 or 3;
- ``waiter campaign``: ``--dry-run`` (the campaign, its keys and flags are checked; nothing runs);
- ``waiter latency``: 0.1 s per row, one repetition; ``waiter qp-reduction``: 0.3 s;
  ``python examples/compare_solvers.py``: 0.3 s;
- ``waiter analyze|plot|compare`` of ``runs/<name>``: a copy of ``results/cones`` stands in for the
  campaign the dry run did not make.

A line whose comment says ``not run: REASON`` is not run (the reason is reported); ``exits N``
says the command is expected to end with status N (e.g. a check that reports a problem). The
install and test commands (``pip install``, ``pytest``) are not run here: they are what CI runs.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SHELL_LANGS = ("bash", "sh", "shell", "console")
COMMAND_WORDS = ("waiter", "python", "python3", "pip", "pytest", "mjpython", "PYTHONPATH=", "MUJOCO_GL=")
ALWAYS_NOT_RUN = {"pip": "an install: CI runs the install on a fresh machine", "pytest": "the test command: CI runs it"}
STAND_IN = "cones"
"""The shipped campaign whose table stands in for ``runs/<name>`` (small: 14 runs)."""


@dataclass
class Command:
    source: str
    """``file:line``."""
    text: str
    not_run: str = ""
    exits: int | None = None
    python: bool = False


def _blocks(path: Path):
    """(language, first line number, lines) of every fenced block."""
    lines = path.read_text().splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("```"):
            lang, start, body = lines[i][3:].strip(), i + 2, []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            yield lang, start, body
        i += 1


def _split_comment(line: str) -> tuple[str, str]:
    """(command, comment): the comment is what follows an unquoted ``#`` after whitespace."""
    quote = None
    for k, ch in enumerate(line):
        if quote:
            quote = None if ch == quote else quote
        elif ch in "'\"":
            quote = ch
        elif ch == "#" and (k == 0 or line[k - 1].isspace()):
            return line[:k].rstrip(), line[k + 1:].strip()
    return line.rstrip(), ""


def collect() -> list[Command]:
    out = []
    for path in DOCS:
        rel = path.relative_to(ROOT).as_posix()
        for lang, start, body in _blocks(path):
            if lang == "python":
                out.append(Command(f"{rel}:{start}", "\n".join(body), python=True))
                continue
            words = [ln.split()[0] for ln in body if ln.strip() and not ln.lstrip().startswith("#")]
            if lang not in SHELL_LANGS and not (lang == "" and words and words[0].startswith(COMMAND_WORDS)):
                continue
            for k, line in enumerate(body):
                text, comment = _split_comment(line)
                if not text:
                    continue
                marks = dict(re.findall(r"(not run|exits)\s*:?\s*([^;)]+)", comment))
                for part in (p.strip() for p in text.split("&&")):
                    first = part.split()[0]
                    out.append(Command(f"{rel}:{start + k}", part, not_run=marks.get("not run", "").strip() or ALWAYS_NOT_RUN.get(first, ""),
                                       exits=int(marks["exits"]) if "exits" in marks else None))
    return out


COMMANDS = collect()


def _shortened(cmd: str) -> tuple[str, bool]:
    """The command with its long parts shortened, and whether exit status 1 is accepted."""
    env, redirect = "", ""
    m = re.match(r"((?:[A-Z_]+=\S+\s+)*)(.*)", cmd)
    env, rest = m.group(1), m.group(2)
    if " > " in rest:
        rest, redirect = rest.split(" > ", 1)
        redirect = " > " + redirect
    words = shlex.split(rest)
    short_ok = False
    if words[:1] == ["waiter"] and len(words) > 1:
        sub = words[1]
        if sub == "run":
            words += ["--set", "scenario.duration=0.2", "--quiet"]
            short_ok = True
        elif sub == "campaign":
            words += ["--dry-run"]
        elif sub == "latency":
            words += ["--seconds", "0.1", "--repeat", "1"]
        elif sub == "qp-reduction":
            words += ["--seconds", "0.3"]
    elif words[:2] == ["python", "examples/compare_solvers.py"]:
        words += ["--seconds", "0.3"]
    return env + shlex.join(words) + redirect, short_ok


@pytest.fixture(scope="module")
def scratch(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("docs")
    (d / "examples").symlink_to(ROOT / "examples")
    wanted = set(re.findall(r"results/([a-z_]+)", " ".join(c.text for c in COMMANDS if not c.python)))
    for name in wanted:
        if (ROOT / "results" / name).is_dir():
            shutil.copytree(ROOT / "results" / name, d / "results" / name)
    for name in set(re.findall(r"runs/([a-z_]+)", " ".join(c.text for c in COMMANDS if not c.python))):
        shutil.copytree(ROOT / "results" / STAND_IN, d / "runs" / name)
    return d


def test_every_documented_command_is_run_or_says_why_not():
    assert len(COMMANDS) >= 30, "the collector found fewer commands than the docs hold"
    run = [c for c in COMMANDS if not c.not_run]
    skipped = [c for c in COMMANDS if c.not_run]
    print(f"\n{len(COMMANDS)} documented commands and snippets: {len(run)} run, {len(skipped)} not run")
    for c in skipped:
        print(f"  not run: {c.source}: {c.text}  ({c.not_run})")
    readme = [c.text for c in run if c.source.startswith("README.md")]
    assert "waiter run" in readme, "the README's main job is not among the commands run"
    assert {c.source.split(":")[0] for c in run} >= {"README.md", "docs/usage.md", "docs/campaigns.md", "docs/robots.md"}


def _anchor(heading: str) -> str:
    """A heading's anchor as GitHub makes it: lower case, punctuation dropped, spaces as hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_every_relative_link_of_the_docs_resolves():
    """A link in README.md, docs/ or results/README.md to a file of the repository names one that
    exists, and a ``#section`` of a Markdown file one of its headings (a moved file or a renamed
    section fails here, not in a reader's browser)."""
    broken = []
    for doc in [*DOCS, ROOT / "results" / "README.md"]:
        for target, section in re.findall(r"\]\(([^)\s#]*)(?:#([^)\s]*))?\)", doc.read_text()):
            if target.startswith(("http://", "https://", "mailto:")):
                continue
            path = (doc.parent / target).resolve() if target else doc
            if not path.exists():
                broken.append(f"{doc.relative_to(ROOT)}: {target}")
            elif section and path.suffix == ".md":
                headings = {_anchor(h) for h in re.findall(r"^#+ (.+)$", path.read_text(), flags=re.M)}
                if section not in headings:
                    broken.append(f"{doc.relative_to(ROOT)}: {target}#{section}")
    assert not broken, "links to nothing: " + "; ".join(broken)


@pytest.mark.slow
@pytest.mark.parametrize("cmd", [c for c in COMMANDS if not c.not_run], ids=lambda c: c.source)
def test_a_documented_command_runs(cmd: Command, scratch: Path):
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    if cmd.python:
        res = subprocess.run([sys.executable, "-c", cmd.text], cwd=scratch, env=env, capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr[-2000:]
        return
    text, short_ok = _shortened(cmd.text)
    text = re.sub(r"^((?:[A-Z_]+=\S+\s+)*)waiter\b", rf"\1{shlex.quote(sys.executable)} -m benchmarks", text)
    text = re.sub(r"^((?:[A-Z_]+=\S+\s+)*)python\b", rf"\1{shlex.quote(sys.executable)}", text)
    res = subprocess.run(["bash", "-c", text], cwd=scratch, env=env, capture_output=True, text=True, timeout=600)
    allowed = {cmd.exits} if cmd.exits is not None else ({0, 1} if short_ok else {0})
    assert res.returncode in allowed, f"{cmd.source}: `{text}` exited {res.returncode}\n{res.stderr[-2000:]}"
    assert "Traceback" not in res.stderr, res.stderr[-2000:]
