"""Output paths, checked before anything runs: writable, not a directory (or not a file), and never
the same file as an input or as another output.

Every path is compared resolved (symlinks followed, ``..`` removed), so ``--log my.toml`` onto the
config ``my.toml`` or ``--log x --json x`` is a one-line error (exit 2) instead of a lost file. A
symlinked output is written through to its target: the link keeps pointing at the new content.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path

from robots.errors import WaiterError

from .atomic import atomic_open


def resolved(path: str | Path) -> Path:
    """``path`` with every symlink followed (also for a file that does not exist yet)."""
    return Path(os.path.realpath(path))


def output_file(path: str | None, option: str) -> Path | None:
    """Check, before anything runs, that ``path`` can be written as a file: its directory exists (or
    is created) and is writable, and the path is not a directory. Returns the resolved path (a
    symlink's target), the file that will be written."""
    if not path:
        return None
    p = resolved(path)
    if p.is_dir():
        raise WaiterError(f"{option} {path!r} is a directory; expected a file path")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WaiterError(f"{option} {path!r}: cannot create its directory ({exc.strerror})") from None
    if not os.access(p.parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise WaiterError(f"{option} {path!r} is not writable")
    return p


def output_dir(path: str | None, option: str) -> Path | None:
    """Check, before anything runs, that ``path`` is (or can be made) a writable directory."""
    if not path:
        return None
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise WaiterError(f"{option} {path!r} is a file; expected a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise WaiterError(f"{option} {path!r}: cannot create it ({exc.strerror})") from None
    if not os.access(p, os.W_OK):
        raise WaiterError(f"{option} {path!r} is not writable")
    return p


def refuse_clashes(inputs: Iterable[tuple[str, str | Path | None]], outputs: Iterable[tuple[str, str | Path | None]]) -> None:
    """Refuse (one line naming both) an output that is an input or another output, compared resolved.

    ``inputs`` and ``outputs``: pairs of a label (``"the config"``, ``"--log"``) and a path (or None)."""
    seen: dict[Path, str] = {}
    for label, p in inputs:
        if p:
            seen.setdefault(resolved(p), f"{label} {str(p)!r}")
    for label, p in outputs:
        if not p:
            continue
        r = resolved(p)
        if r in seen:
            raise WaiterError(f"{label} {str(p)!r} is the same file as {seen[r]}: an output never overwrites an input or "
                              "another output; choose another path")
        seen[r] = f"{label} {str(p)!r}"


def write_text_atomic(path: Path, text: str) -> None:
    with atomic_open(path) as fh:
        fh.write(text)
