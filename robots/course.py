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
    trail: float = 0.0
    """How far behind the object's CoM (m, along the path) the robot carries a part higher than the
    lintel outside the tray's footprint (:func:`robots.check.trailing_reach`; 0 for DogBot + arm, whose
    higher parts are under the tray): the object stays under the lintel until that part has passed."""


PAPER_BLOCKS = (
    Block("plate_1", "box", (0.248, -0.518), (0.5, 0.2), 0.02, 0.8),
    Block("disc_1", "disc", (0.012, -1.025), (0.3,), 0.015, 0.4),
    Block("plate_2", "box", (-0.035, -1.659), (0.5, 0.5), 0.02, 0.8),
    Block("disc_2", "disc", (-0.027, -2.297), (0.3,), 0.015, 0.4),
    Block("bar", "box", (0.468, -2.694), (1.0, 0.1), 0.035, 0.6),
)


LINTEL_THICKNESS = 0.1
"""The paper's lintel spans 0.65 to 0.75 m: a wall for a higher gap is at least this much higher."""
TRAIL_MARGIN = 0.02
"""A robot part within this distance (m) below the lintel at the start counts as higher than it
(:attr:`Course.trail`): the object planners' default clearance."""
GOAL_OFFSET = (0.0, OBJECT_GOAL[1] - OBJECT_START[1], 0.0)
"""p_f - p_i: the object travels 3.4 m along -y."""


def paper_course(lintel_height: float = 0.65) -> Course:
    """The paper's course: the five blocks and the wall with a 1 m x ``lintel_height`` gap."""
    return Course(blocks=PAPER_BLOCKS, wall=Wall(gap_height=lintel_height))


def course_for(object_start: tuple[float, float, float], lintel_height: float | None = None, *,
               obstacles: bool = True) -> Course:
    """The course laid for a robot whose object starts at ``object_start`` (its description's
    ``start.object``): the paper's blocks where the paper puts them (their heights are a fraction of
    any of the shipped robots' legs), the wall with its gap ``lintel_height`` high (default: the
    object's start height less the paper's dip of 0.15 m, rounded to the micrometre: the paper's
    0.65 m for DogBot's 0.80 m; the wall at least a lintel of 0.1 m higher), and the goal 3.4 m further along -y at the start's height.
    ``obstacles = False``: the same start and goal on flat ground (the ``walk`` and ``stand`` scenes)."""
    from .description import TRAY_CLEARANCE_DIP

    start = tuple(float(x) for x in object_start)
    goal = tuple(a + b for a, b in zip(start, GOAL_OFFSET))
    if start == OBJECT_START:
        goal = OBJECT_GOAL
    if not obstacles:
        return Course(object_start=start, object_goal=goal)
    h = round(start[2] - TRAY_CLEARANCE_DIP, 6) if lintel_height is None else float(lintel_height)
    wall = Wall(gap_height=h, height=max(Wall.height, round(h + LINTEL_THICKNESS, 6)))
    return Course(blocks=PAPER_BLOCKS, wall=wall, object_start=start, object_goal=goal)
