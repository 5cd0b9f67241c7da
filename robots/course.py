"""Geometry of the paper's course (Fig. 2, section V.A), as plain data that scenes and planners share.

Numbers from the reference facts: blocks of three kinds on the path (0.015 m / friction 0.4 discs,
0.02 m / 0.8 plates, 0.035 m / 0.6 bar), a wall across the path with a gap 1 m wide and 0.65 m high.
The controller does not know the blocks; planners may read the wall (artificial potentials).
"""

from __future__ import annotations

from dataclasses import dataclass

OBJECT_START = (0.0, -0.7, 0.8)
"""p_i, the object's start position in {W} (m)."""
OBJECT_GOAL = (0.0, -4.1, 0.8)
"""p_f = p_i + (0, -3.4, 0), the object's goal in {W} (m)."""


@dataclass(frozen=True)
class Block:
    """A block on the floor: ``shape`` 'disc' (size = (radius,)) or 'box' (size = (x, y) full extents)."""

    name: str
    shape: str
    center: tuple[float, float]
    size: tuple[float, ...]
    height: float
    friction: float


@dataclass(frozen=True)
class Wall:
    """A wall across the path (normal along y) with a rectangular gap centred at x = gap_center_x.

    The gap is ``gap_width`` wide and ``gap_height`` high; a lintel spans it from gap_height to
    ``height``; the pillars on both sides rise to ``height`` and reach ``half_length`` from x = 0.
    """

    y_center: float = -1.642
    depth: float = 0.15
    gap_width: float = 1.0
    gap_height: float = 0.65
    height: float = 0.75
    half_length: float = 2.0
    gap_center_x: float = 0.0

    @property
    def y_range(self) -> tuple[float, float]:
        return (self.y_center - self.depth / 2.0, self.y_center + self.depth / 2.0)


@dataclass(frozen=True)
class Course:
    """Blocks and wall of a scene (the ``walk`` and ``stand`` scenes have neither)."""

    blocks: tuple[Block, ...] = ()
    wall: Wall | None = None
    ground_friction: float = 1.0
    object_start: tuple[float, float, float] = OBJECT_START
    object_goal: tuple[float, float, float] = OBJECT_GOAL


PAPER_BLOCKS = (
    Block("plate_1", "box", (0.248, -0.518), (0.5, 0.2), 0.02, 0.8),
    Block("disc_1", "disc", (0.012, -1.025), (0.3,), 0.015, 0.4),
    Block("plate_2", "box", (-0.035, -1.659), (0.5, 0.5), 0.02, 0.8),
    Block("disc_2", "disc", (-0.027, -2.297), (0.3,), 0.015, 0.4),
    Block("bar", "box", (0.468, -2.694), (1.0, 0.1), 0.035, 0.6),
)


def paper_course(lintel_height: float = 0.65) -> Course:
    """The paper's course: the five blocks and the wall with a 1 m x ``lintel_height`` gap."""
    return Course(blocks=PAPER_BLOCKS, wall=Wall(gap_height=lintel_height))
