"""Writing a result file atomically: beside its target, flushed to disk, then renamed over it.

A kill while writing leaves the previous file or the new one, never a torn one (docs/reliability.md).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO


@contextmanager
def atomic_open(path: str | Path, mode: str = "w", **kwargs) -> Iterator[IO]:
    """``open(path, mode)`` on a temporary file beside ``path`` that replaces ``path`` on success.

    The temporary file is hidden and ends in ``.tmp``, so a reader listing ``*.json`` (or any other
    suffix) never sees a half-written file; it is named per process (each campaign run is stored by
    its own process). Writers get a file object, so pass the format explicitly where it is read
    from a name (``savefig(fh, format=...)``)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, mode, **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
