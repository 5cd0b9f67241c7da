"""Named blocks of a flat vector: the one place where a layout (the reference vector, the contact
mode, the robot-term vector, a planner's table) is defined; every other module slices it by name.

A block is a (rows, cols) matrix stored column-major, the way CasADi reads a parameter: block
``com_ref`` of shape (3, 3) holds the CoM's position, velocity and acceleration as its three columns,
so :meth:`Blocks.columns` gives ``[position, velocity, acceleration]`` as three rows of a view.
"""

from __future__ import annotations

import numpy as np


class Blocks:
    """Ordered named blocks ``{name: (rows, cols)}`` laid end to end in one vector of :attr:`size`."""

    def __init__(self, shapes: dict[str, tuple[int, int]]) -> None:
        self.shapes = dict(shapes)
        self.offsets: dict[str, int] = {}
        size = 0
        for name, (r, c) in self.shapes.items():
            self.offsets[name] = size
            size += r * c
        self.size = size

    def __contains__(self, name: str) -> bool:
        return name in self.shapes

    def __iter__(self):
        return iter(self.shapes)

    def slice(self, name: str) -> slice:
        """Where block ``name`` lies in the vector."""
        r, c = self.shapes[name]
        return slice(self.offsets[name], self.offsets[name] + r * c)

    def span(self, first: str, last: str) -> slice:
        """The contiguous range from the start of block ``first`` to the end of block ``last``."""
        a, b = self.slice(first).start, self.slice(last).stop
        if b <= a:
            raise ValueError(f"block {last!r} does not come after {first!r}")
        return slice(a, b)

    def column(self, name: str, j: int) -> slice:
        """Where column ``j`` of block ``name`` lies in the vector."""
        r, c = self.shapes[name]
        if not 0 <= j < c:
            raise IndexError(f"block {name!r} has {c} columns, not {j + 1}")
        start = self.offsets[name] + j * r
        return slice(start, start + r)

    def matrix(self, vector: np.ndarray, name: str) -> np.ndarray:
        """Block ``name`` of ``vector`` as a writable (rows, cols) view (a column block: a flat view)."""
        r, c = self.shapes[name]
        flat = vector[..., self.slice(name)]
        return flat if c == 1 else flat.reshape(*flat.shape[:-1], c, r).swapaxes(-1, -2)

    def columns(self, vector: np.ndarray, name: str) -> np.ndarray:
        """Block ``name`` of ``vector`` as a writable (cols, rows) view: one row per column of the
        block (e.g. one row per foot); works on a stack of vectors (..., size) too."""
        r, c = self.shapes[name]
        flat = vector[..., self.slice(name)]
        return flat.reshape(*flat.shape[:-1], c, r)
