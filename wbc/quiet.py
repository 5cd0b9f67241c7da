"""Silence C libraries that print banners to the process's stdout (qpOASES, HiGHS)."""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys

try:
    _LIBC = ctypes.CDLL(None)
except OSError:  # pragma: no cover - no C library handle on this platform
    _LIBC = None


def _flush_c_stdio() -> None:
    """Flush C's stdio buffers, so text written while redirected goes to the redirect target."""
    if _LIBC is not None:
        _LIBC.fflush(None)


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
        _flush_c_stdio()
        os.dup2(devnull, fd)
        yield
    finally:
        _flush_c_stdio()
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


def quiet_if(noisy: bool):
    """:func:`quiet_c_stdout` when ``noisy``, else a no-op context."""
    return quiet_c_stdout() if noisy else contextlib.nullcontext()
