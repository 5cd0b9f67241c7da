"""The QP's parameter vector p and named, writable views into it."""

from __future__ import annotations

import numpy as np

from robots.errors import UnknownNameError

from .layout import Blocks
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

    def span(self, layout: "Blocks") -> np.ndarray:
        """The view of p that holds every block of ``layout`` (e.g. the references), which the QP
        declared one after the other in the layout's order and shapes: one copy hands them over."""
        names = list(layout)
        first = self.blocks[names[0]].offset
        for name in names:
            blk = self.blocks.get(name)
            if blk is None or blk.shape != layout.shapes[name] or blk.offset != first + layout.offsets[name]:
                raise RuntimeError(f"QP parameter {name!r} is not laid out as the layout declares it "
                                   f"({layout.shapes[name]} at {layout.offsets[name]} from {names[0]!r})")
        return self.vector[first : first + layout.size]
