"""The course's height map and the terrain foothold rule (planners/terrain.py) against the blocks' geometry."""

from __future__ import annotations

import numpy as np
import pytest

from robots.course import paper_course
from planners.terrain import HeightMap, TerrainFootholds

BLOCKS = {b.name: b for b in paper_course().blocks}
MAP = HeightMap(paper_course().blocks)


def test_heights_are_the_tops_of_the_blocks_under_the_points():
    plate, disc, bar = BLOCKS["plate_1"], BLOCKS["disc_1"], BLOCKS["bar"]
    pts = np.array([plate.center, disc.center, bar.center, (plate.center[0], plate.center[1] - 0.11),
                    (disc.center[0] + 0.29, disc.center[1]), (disc.center[0] + 0.31, disc.center[1]), (3.0, 3.0)])
    assert MAP.height(pts) == pytest.approx([plate.height, disc.height, bar.height, 0.0, disc.height, 0.0, 0.0])


def test_edge_distances_follow_the_outlines():
    plate, disc = BLOCKS["plate_1"], BLOCKS["disc_1"]
    cx, cy = plate.center
    pts = np.array([plate.center, (cx, cy - plate.size[1] / 2 - 0.03), (cx + plate.size[0] / 2 + 0.03, cy + plate.size[1] / 2 + 0.04),
                    (disc.center[0], disc.center[1] + disc.size[0] - 0.02)])
    assert MAP.edge_distance(pts) == pytest.approx([plate.size[1] / 2, 0.03, 0.05, 0.02])
    assert HeightMap(()).edge_distance(pts).tolist() == [np.inf] * 4
    assert HeightMap(()).height(pts).tolist() == [0.0] * 4


@pytest.mark.parametrize("inside", [+0.01, -0.01])
def test_a_foothold_on_an_edge_moves_to_the_nearest_safe_point(inside):
    """A nominal foothold 1 cm either side of plate_1's far edge moves across it to the nearest point
    ``margin`` away from every edge, and aims at the ground's height there."""
    plate = BLOCKS["plate_1"]
    rule = TerrainFootholds(MAP, margin=0.045, reach=0.08)
    edge = plate.center[1] - plate.size[1] / 2
    nominal = np.array([plate.center[0], edge + inside])
    xy, z = rule.choose(nominal)
    assert MAP.edge_distance(xy)[0] >= 0.045 - 1e-9
    assert np.linalg.norm(xy - nominal) <= 0.045 + 0.01 + 0.005  # nearest, on the search grid
    assert z == pytest.approx(plate.height if xy[1] > edge else 0.0)
    assert rule.moved == 1 and rule.unsafe == 0
    safe = np.array([plate.center[0], edge - 0.06])
    assert rule.choose(safe)[0] == pytest.approx(safe) and rule.moved == 1  # a safe one stays


def test_no_safe_point_in_reach_keeps_the_nominal_foothold():
    plate = BLOCKS["plate_1"]
    rule = TerrainFootholds(MAP, margin=0.2, reach=0.05)
    nominal = np.array(plate.center)
    xy, z = rule.choose(nominal)
    assert xy == pytest.approx(nominal) and z == pytest.approx(plate.height) and rule.unsafe == 1
