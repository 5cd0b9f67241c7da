"""The course's height map and the foothold rule that reads it (``planner.footholds = "terrain"``).

A perceptive walker knows the ground it steps on (an elevation map from its cameras or a map of the
site); here the map is the course's block list, exact: the height at a point is the top of the block
under it, 0 elsewhere, and distances to the outlines are analytic (box: to its rectangle, disc: to
its circle). A foot near an outline is in one of two places, with different needs:

- beside a block higher than the ground it stands on, its sphere can catch the block's face or top
  edge: it needs the sphere's radius from the outline, plus the distance its sphere's centre trails
  the foot frame (0.5-1.3 cm on the course) and the swing's shortfall (a few millimetres with the
  default swing gains, 0.5-2 cm with the public code's 250 / 50: wbc/config.py, kp_swing);
- on top of a block, its sphere rests on the top while its centre is inside the outline: it needs
  only the trailing distance and the shortfall.

A swing's nominal foothold (planners/walking.py) moves to the nearest point of a grid around it
that is at least ``margin`` from the outline of every higher block and at least ``top_margin``
inside the outline of the block it stands on, and aims at that point's height. Without a safe
point in reach the nominal foothold is kept.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

from robots.course import Block

SOURCE = Path(__file__).with_name("height_query.c")


class _HeightMapArgs(ctypes.Structure):
    """``wbc_height_map`` of height_query.c: the blocks' arrays and a scratch row, made once."""

    _fields_ = [(name, ctypes.c_void_p) for name in ("box_c", "box_h", "disc_c", "disc_r", "tops")] \
        + [("nb", ctypes.c_long), ("nd", ctypes.c_long), ("sd", ctypes.c_void_p)]


_SIGNATURES = {"wbc_height_query": (None, [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long, ctypes.c_void_p])}


class HeightMap:
    """Heights and edge distances of the blocks of a course, for many points at once (n x 2 arrays):
    in one compiled call when a C compiler is there (height_query.c; ``compiled = False``: numpy),
    else in numpy, the same values either way."""

    def __init__(self, blocks: tuple[Block, ...], compiled: bool = True) -> None:
        boxes = [b for b in blocks if b.shape == "box"]
        discs = [b for b in blocks if b.shape == "disc"]
        self._box_c = np.array([b.center for b in boxes], float).reshape(-1, 2)
        self._box_h = np.array([b.size for b in boxes], float).reshape(-1, 2) / 2.0
        self._disc_c = np.array([b.center for b in discs], float).reshape(-1, 2)
        self._disc_r = np.array([b.size[0] for b in discs], float)
        self._tops = np.array([b.height for b in boxes] + [b.height for b in discs], float)
        from wbc.codegen import optional_source

        self._lib = optional_source(SOURCE, _SIGNATURES) if compiled else None
        if self._lib is not None:
            self._scratch = np.zeros(max(1, self._tops.size))
            self._args = _HeightMapArgs(*(a.ctypes.data for a in (self._box_c, self._box_h, self._disc_c, self._disc_r, self._tops)),
                                        len(self._box_c), len(self._disc_r), self._scratch.ctypes.data)
            self._ref = ctypes.byref(self._args)

    def _signed(self, xy: np.ndarray) -> np.ndarray:
        """Signed distances (blocks x n, boxes then discs; < 0 inside) to each block's outline (the
        points along the inner axis: numpy's broadcasting is slow over short inner axes)."""
        x, y = xy[:, 0], xy[:, 1]
        qx = np.abs(x - self._box_c[:, :1]) - self._box_h[:, :1]
        qy = np.abs(y - self._box_c[:, 1:]) - self._box_h[:, 1:]
        box = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)) + np.minimum(np.maximum(qx, qy), 0.0)
        disc = np.hypot(x - self._disc_c[:, :1], y - self._disc_c[:, 1:]) - self._disc_r[:, None]
        return np.vstack([box, disc])

    def query(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per point: the ground's height (m: the highest block containing it, else 0), the distance
        (m) to the outline of the nearest block higher than that ground (a face beside the point),
        and the distance inside the outline of the block it stands on (inf for both without such a
        block)."""
        xy = np.atleast_2d(np.asarray(xy, float))
        if self._lib is not None and xy.size:
            xy = np.array(xy, order="C")  # a writable copy: its address through ctypes.c_char, cheaper than xy.ctypes
            out = np.empty((3, xy.shape[0]))
            at = ctypes.addressof
            self._lib.wbc_height_query(self._ref, at(ctypes.c_char.from_buffer(xy)), xy.shape[0], at(ctypes.c_char.from_buffer(out)))
            return out[0], out[1], out[2]
        sd = self._signed(xy)
        ground = np.where(sd < 0.0, self._tops[:, None], 0.0).max(axis=0, initial=0.0)
        higher = self._tops[:, None] > ground + 1e-9
        face = np.where(higher, sd, np.inf).min(axis=0, initial=np.inf)
        top = np.where((sd < 0.0) & ~higher, -sd, np.inf).min(axis=0, initial=np.inf)
        return ground, face, top

    def height(self, xy: np.ndarray) -> np.ndarray:
        """The ground's height (m) at each point."""
        return self.query(xy)[0]


class TerrainFootholds:
    """The foothold rule of ``planner.footholds = "terrain"``.

    ``margin``: the least distance (m) of a foothold from the outline of a block higher than its
    ground; ``top_margin``: the least distance (m) inside the outline of the block it stands on;
    ``reach``: how far (m) a foothold may move from the nominal one; ``resolution``: the search
    grid's spacing (m).
    """

    CHUNK = 128
    """Candidates tested per step of the search."""

    def __init__(self, heights: HeightMap, margin: float = 0.06, top_margin: float = 0.03, reach: float = 0.08,
                 resolution: float = 0.005) -> None:
        self.map = heights
        self.margin, self.top_margin = margin, top_margin
        r = np.arange(-reach, reach + 1e-9, resolution)
        grid = np.stack(np.meshgrid(r, r), axis=-1).reshape(-1, 2)
        norms = np.linalg.norm(grid, axis=1)
        order = np.argsort(norms, kind="stable")  # nearest first
        self._offsets = grid[order[norms[order] <= reach + 1e-9]]
        self.moved = 0
        """Footholds moved off an edge so far."""
        self.unsafe = 0
        """Footholds with no safe point in reach (kept nominal)."""

    def _safe(self, face: np.ndarray, top: np.ndarray) -> np.ndarray:
        """Which points (the distances of :meth:`HeightMap.query`) keep both margins."""
        return (face >= self.margin) & (top >= self.top_margin)

    def choose(self, nominal_xy: np.ndarray) -> tuple[np.ndarray, float]:
        """The foothold (x, y) nearest to ``nominal_xy`` that is safe (the margins), and the ground's
        height there (the search grid, nearest first, in chunks: most footholds are near their
        nominal one, and a swing's start is one tick)."""
        return self.choose_many(np.atleast_2d(np.asarray(nominal_xy, float)))[0]

    def choose_many(self, nominal_xy: np.ndarray) -> list[tuple[np.ndarray, float]]:
        """:meth:`choose` for each row of ``nominal_xy`` (k x 2: a swing's feet), the nominal points
        tested in one query."""
        nominal_xy = np.asarray(nominal_xy, float)
        z0, face, top = self.map.query(nominal_xy)
        safe = self._safe(face, top)
        return [(nominal_xy[i], float(z0[i])) if safe[i] else self._search(nominal_xy[i], float(z0[i]))
                for i in range(len(nominal_xy))]

    def _search(self, nominal_xy: np.ndarray, z0: float) -> tuple[np.ndarray, float]:
        """The nearest safe point of the search grid around an unsafe nominal foothold."""
        for k in range(0, len(self._offsets), self.CHUNK):
            cand = nominal_xy + self._offsets[k:k + self.CHUNK]
            z, face, top = self.map.query(cand)
            ok = np.flatnonzero(self._safe(face, top))
            if ok.size:
                self.moved += 1
                return cand[ok[0]], float(z[ok[0]])
        self.unsafe += 1
        return nominal_xy, z0
