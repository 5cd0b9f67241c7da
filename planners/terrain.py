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
        boxes = [b for b in blocks if b.shape == "box"]
        discs = [b for b in blocks if b.shape == "disc"]
        self._box_c = np.array([b.center for b in boxes], float).reshape(-1, 2)
        self._box_h = np.array([b.size for b in boxes], float).reshape(-1, 2) / 2.0
        self._disc_c = np.array([b.center for b in discs], float).reshape(-1, 2)
        self._disc_r = np.array([b.size[0] for b in discs], float)
        self._tops = np.array([b.height for b in boxes] + [b.height for b in discs], float)

    def _signed(self, xy: np.ndarray) -> np.ndarray:
        """Signed distances (blocks x n, boxes then discs; < 0 inside) to each block's outline (the
        points along the inner axis: numpy's broadcasting is slow over short inner axes)."""
        x, y = xy[:, 0], xy[:, 1]
        qx = np.abs(x - self._box_c[:, :1]) - self._box_h[:, :1]
        qy = np.abs(y - self._box_c[:, 1:]) - self._box_h[:, 1:]
        box = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)) + np.minimum(np.maximum(qx, qy), 0.0)
        disc = np.hypot(x - self._disc_c[:, :1], y - self._disc_c[:, 1:]) - self._disc_r[:, None]
        return np.vstack([box, disc])

    def query(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The ground's height (m) at each point (the highest block containing it, else 0) and the
        distance (m) to the nearest block edge (inf without blocks)."""
        sd = self._signed(np.atleast_2d(np.asarray(xy, float)))
        return np.where(sd < 0.0, self._tops[:, None], 0.0).max(axis=0, initial=0.0), np.abs(sd).min(axis=0, initial=np.inf)

    def height(self, xy: np.ndarray) -> np.ndarray:
        """The ground's height (m) at each point."""
        return self.query(xy)[0]

    def edge_distance(self, xy: np.ndarray) -> np.ndarray:
        """The distance (m) from each point to the nearest block edge."""
        return self.query(xy)[1]


class TerrainFootholds:
    """The foothold rule of ``planner.footholds = "terrain"``.

    ``margin``: the least distance (m) of a foothold from a block edge; ``reach``: how far (m) a
    foothold may move from the nominal one; ``resolution``: the search grid's spacing (m).
    """

    CHUNK = 128
    """Candidates tested per step of the search."""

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
        ground's height there (the search grid, nearest first, in chunks: most footholds are near
        their nominal one, and a swing's start is one tick)."""
        nominal_xy = np.asarray(nominal_xy, float)
        z0, clear = self.map.query(nominal_xy)
        if clear[0] >= self.margin:
            return nominal_xy, float(z0[0])
        for k in range(0, len(self._offsets), self.CHUNK):
            cand = nominal_xy + self._offsets[k:k + self.CHUNK]
            z, clear = self.map.query(cand)
            ok = np.flatnonzero(clear >= self.margin)
            if ok.size:
                self.moved += 1
                return cand[ok[0]], float(z[ok[0]])
        self.unsafe += 1
        return nominal_xy, float(z0[0])
