"""The QP's parameter vector p and named, writable views into it."""

from __future__ import annotations

import numpy as np

from robots.errors import UnknownNameError

from .qp_builder import ParameterBlock


class Params:
    """``params["M"][:] = M`` writes block M (column-major, as CasADi reads it) into ``vector``."""

    def __init__(self, blocks: dict[str, ParameterBlock], vector: np.ndarray) -> None:
        self.vector = vector
        self.blocks = blocks
        self._views: dict[str, np.ndarray] = {}
        for name, blk in blocks.items():
            r, c = blk.shape
            flat = vector[blk.offset : blk.offset + blk.size]
            self._views[name] = flat if c == 1 else flat.reshape(c, r).T

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._views[name]
        except KeyError:
            raise UnknownNameError("QP parameter", name, sorted(self._views)) from None

    def __contains__(self, name: str) -> bool:
        return name in self._views
