"""Compile one C file into a verified shared library of the compile cache (standard library only).

:mod:`wbc.codegen` calls :func:`install` in its own process, and runs this file as a detached job
(``python library_install.py CC SOURCE LIBRARY AFTER FLAGS... -- LINK...``) to build the optimised
tier of a large generated function after a run has started on its quickly compiled one
(:func:`wbc.codegen.compile_cached`). The job waits until the process AFTER has ended (at most
:data:`MAX_WAIT_S`; AFTER 0: no wait), so that it takes no core from the run it follows, then runs
at a lower priority, installs the library the same way (compiled beside it, then moved into place
with its digest, so that no process ever loads a torn library), deletes its copy of the source and
its claim, and says nothing: a job that fails leaves the quick tier in use, and the next start
claims the build again.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path


def digest(path: Path) -> str:
    """The SHA-256 of the file's bytes (hex), the check a cached library is loaded against."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def install(cc: str, src: Path, lib: Path, link: tuple[str, ...], flags: tuple[str, ...]) -> str:
    """Compile ``src`` with ``flags`` beside ``lib`` and move it (then its digest) into place
    atomically; return '' on success, else the compiler's last lines of error output."""
    tmp_lib = lib.with_name(f".{lib.name}.{os.getpid()}.tmp")
    cmd = [cc, *flags, str(src), "-o", str(tmp_lib), *link, "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        tmp_lib.unlink(missing_ok=True)
        err = (res.stderr or res.stdout).strip().splitlines()
        return f"{Path(cc).name} failed on {src.name} (exit {res.returncode}): " + " | ".join(err[-6:])
    tmp_stamp = lib.with_name(f".{lib.stem}.sha256.{os.getpid()}.tmp")
    tmp_stamp.write_text(digest(tmp_lib) + "\n")
    os.replace(tmp_lib, lib)  # atomic: concurrent workers never load a torn library
    os.replace(tmp_stamp, lib.with_suffix(".sha256"))
    return ""


MAX_WAIT_S = 600.0
"""The longest a job waits for the process that started it (a campaign's worker server, a test
session) before it compiles anyway."""


def alive(pid: int) -> bool:
    """Whether process ``pid`` is running (a zombie, ended but not yet reaped, is not)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def claim_path(lib: Path) -> Path:
    """The file that says a detached job is building ``lib`` (it holds the job's process id)."""
    return lib.with_name(f".{lib.name}.building")


def main(argv: list[str]) -> int:
    cc, src, lib, after = argv[0], Path(argv[1]), Path(argv[2]), int(argv[3])
    sep = argv.index("--")
    flags, link = tuple(argv[4:sep]), tuple(argv[sep + 1:])
    deadline = time.monotonic() + MAX_WAIT_S
    while after and alive(after) and time.monotonic() < deadline:
        time.sleep(0.25)
    try:
        os.nice(10)  # whatever runs next keeps its core
    except OSError:
        pass
    try:
        return 1 if install(cc, src, lib, link, flags) else 0
    except OSError:  # the cache went away or filled up: the quick tier stays in use
        return 1
    finally:
        src.unlink(missing_ok=True)
        claim_path(lib).unlink(missing_ok=True)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
