"""Silence C libraries that print banners to the process's stdout (qpOASES, HiGHS)."""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def quiet_c_stdout():
    """Redirect file descriptor 1 to /dev/null for the duration (Python's own stdout is flushed)."""
    try:
        sys.stdout.flush()
        fd = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # no real stdout (e.g. captured): nothing to do
        yield
        return
    saved = os.dup(fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


def quiet_if(noisy: bool):
    """:func:`quiet_c_stdout` when ``noisy``, else a no-op context."""
    return quiet_c_stdout() if noisy else contextlib.nullcontext()
