"""The course's height map and the foothold rule that reads it (``planner.footholds = "terrain"``).

A perceptive walker knows the ground it steps on (an elevation map from its cameras or a map of the
site); here the map is the course's block list, exact: the height at a point is the top of the block
under it, 0 elsewhere, and the distance to the nearest edge is analytic (box: to its rectangle,
disc: to its circle). A swing's nominal foothold (planners/walking.py) moves to the nearest point of
a grid around it whose distance to every edge is at least ``margin`` (the foot sphere's radius plus
the swing's tracking error), and aims at that point's height. Without a safe point in reach the
nominal foothold is kept.
"""

from __future__ import annotations

import numpy as np

from robots.course import Block


class HeightMap:
    """Heights and edge distances of the blocks of a course, for many points at once (n x 2 arrays)."""

    def __init__(self, blocks: tuple[Block, ...]) -> None:
        self.boxes = [b for b in blocks if b.shape == "box"]
        self.discs = [b for b in blocks if b.shape == "disc"]

    def _signed(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distances (n x blocks; < 0 inside) to each block's outline and the blocks' heights."""
        cols, tops = [], []
        for b in self.boxes:
            q = np.abs(xy - b.center) - np.multiply(b.size, 0.5)
            outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
            cols.append(outside + np.minimum(q.max(axis=1), 0.0))
            tops.append(b.height)
        for b in self.discs:
            cols.append(np.linalg.norm(xy - b.center, axis=1) - b.size[0])
            tops.append(b.height)
        if not cols:
            return np.full((len(xy), 0), np.inf), np.zeros(0)
        return np.column_stack(cols), np.asarray(tops)

    def height(self, xy: np.ndarray) -> np.ndarray:
        """The ground's height (m) at each point: the highest block containing it, else 0."""
        sd, tops = self._signed(np.atleast_2d(xy))
        return np.where(sd < 0.0, tops, 0.0).max(axis=1, initial=0.0)

    def edge_distance(self, xy: np.ndarray) -> np.ndarray:
        """Distance (m) from each point to the nearest block edge (inf without blocks)."""
        sd, _ = self._signed(np.atleast_2d(xy))
        return np.abs(sd).min(axis=1, initial=np.inf)


class TerrainFootholds:
    """The foothold rule of ``planner.footholds = "terrain"``.

    ``margin``: the least distance (m) of a foothold from a block edge; ``reach``: how far (m) a
    foothold may move from the nominal one; ``resolution``: the search grid's spacing (m).
    """

    def __init__(self, heights: HeightMap, margin: float = 0.045, reach: float = 0.08, resolution: float = 0.005) -> None:
        self.map = heights
        self.margin = margin
        r = np.arange(-reach, reach + 1e-9, resolution)
        grid = np.stack(np.meshgrid(r, r), axis=-1).reshape(-1, 2)
        grid = grid[np.linalg.norm(grid, axis=1) <= reach + 1e-9]
        self._offsets = grid[np.argsort(np.linalg.norm(grid, axis=1), kind="stable")]  # nearest first
        self.moved = 0
        """Footholds moved off an edge so far."""
        self.unsafe = 0
        """Footholds with no safe point in reach (kept nominal)."""

    def choose(self, nominal_xy: np.ndarray) -> tuple[np.ndarray, float]:
        """The foothold (x, y) nearest to ``nominal_xy`` that is ``margin`` from every edge, and the
        ground's height there."""
        if self.map.edge_distance(nominal_xy)[0] >= self.margin:
            return np.asarray(nominal_xy, float), float(self.map.height(nominal_xy)[0])
        cand = nominal_xy + self._offsets
        ok = np.flatnonzero(self.map.edge_distance(cand) >= self.margin)
        if ok.size == 0:
            self.unsafe += 1
            return np.asarray(nominal_xy, float), float(self.map.height(nominal_xy)[0])
        self.moved += 1
        xy = cand[ok[0]]
        return xy, float(self.map.height(xy)[0])
