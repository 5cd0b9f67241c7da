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
    _, face, top = MAP.query(pts)
    assert np.minimum(face, top) == pytest.approx([plate.size[1] / 2, 0.03, 0.05, 0.02])
    assert [x.tolist() for x in HeightMap(()).query(pts)] == [[0.0] * 4, [np.inf] * 4, [np.inf] * 4]


def test_beside_a_face_and_on_a_top_are_told_apart():
    """A point on the floor near plate_1 is beside its face (the distance to the outline), a point
    on the plate is on its top (the distance inside the outline); the floor has no top, and the
    only block higher than the plate is the bar, 2 m away."""
    plate = BLOCKS["plate_1"]
    cx, cy = plate.center
    edge = cy - plate.size[1] / 2
    z, face, top = MAP.query(np.array([(cx, edge - 0.03), (cx, edge + 0.02)]))
    assert z == pytest.approx([0.0, plate.height])
    bar = BLOCKS["bar"]  # the point is within the bar's x span: the distance is along y
    assert face[0] == pytest.approx(0.03) and face[1] == pytest.approx(edge + 0.02 - bar.center[1] - bar.size[1] / 2)
    assert top[0] == np.inf and top[1] == pytest.approx(0.02)


@pytest.mark.parametrize("inside", [+0.01, -0.01])
def test_a_foothold_on_an_edge_moves_to_the_nearest_safe_point(inside):
    """A nominal foothold 1 cm either side of plate_1's far edge moves to the nearest safe point,
    ``top_margin`` inside the plate: from 1 cm outside that is 4 cm away, the point ``margin``
    beside the face 5 cm; it aims at the plate's height."""
    plate = BLOCKS["plate_1"]
    rule = TerrainFootholds(MAP, margin=0.06, top_margin=0.03, reach=0.08)
    edge = plate.center[1] - plate.size[1] / 2
    nominal = np.array([plate.center[0], edge + inside])
    xy, z = rule.choose(nominal)
    assert xy[1] > edge and MAP.query(xy)[2][0] >= 0.03 - 1e-9 and z == pytest.approx(plate.height)
    assert np.linalg.norm(xy - nominal) <= 0.03 - inside + 0.005  # nearest, on the search grid
    assert rule.moved == 1 and rule.unsafe == 0
    safe = np.array([plate.center[0], edge - 0.07])
    assert rule.choose(safe)[0] == pytest.approx(safe) and rule.moved == 1  # a safe one stays
    xy, z = rule.choose(np.array([plate.center[0], edge - 0.045]))  # beside the face: out to 6 cm
    assert xy[1] == pytest.approx(edge - 0.06, abs=0.005 + 1e-9) and MAP.query(xy)[1][0] >= 0.06 - 1e-9 and z == 0.0


def test_no_safe_point_in_reach_keeps_the_nominal_foothold():
    plate = BLOCKS["plate_1"]
    rule = TerrainFootholds(MAP, margin=0.2, top_margin=0.2, reach=0.05)  # the plate is 0.2 m deep
    nominal = np.array(plate.center)
    xy, z = rule.choose(nominal)
    assert xy == pytest.approx(nominal) and z == pytest.approx(plate.height) and rule.unsafe == 1


def test_a_swings_feet_chosen_together_are_each_ones_choice():
    """``choose_many`` (a swing's two feet in one query) returns what ``choose`` returns for each."""
    plate = BLOCKS["plate_1"]
    edge = plate.center[1] - plate.size[1] / 2
    nominal = np.array([[plate.center[0], edge + 0.01], [plate.center[0], edge - 0.07], [plate.center[0], edge - 0.045]])
    together = TerrainFootholds(MAP).choose_many(nominal)
    alone = TerrainFootholds(MAP)
    for (xy, z), row in zip(together, nominal):
        xy1, z1 = alone.choose(row)
        assert np.array_equal(xy, xy1) and z == z1


def test_the_compiled_query_is_the_numpy_query_to_the_bit():
    """The height map's one compiled call (height_query.c) against its numpy path: heights, face and
    top distances the same on 20,000 random points over the course (on, beside and between the
    blocks, the points on outlines included), on the empty map, and in one point's query."""
    blocks = paper_course().blocks
    compiled, numpy_path = HeightMap(blocks), HeightMap(blocks, compiled=False)
    assert compiled._lib is not None and numpy_path._lib is None
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(-0.7, 0.7, 20000), rng.uniform(-4.6, 0.1, 20000)])
    b = BLOCKS["plate_1"]
    pts[:4] = [(b.center[0] + b.size[0] / 2, b.center[1]), (b.center[0], b.center[1] - b.size[1] / 2), b.center, (9.0, 9.0)]
    got, want = compiled.query(pts), numpy_path.query(pts)
    assert all(np.array_equal(g, w) for g, w in zip(got, want))
    assert np.count_nonzero(got[0]) > 1000 and np.isfinite(got[1]).sum() > 1000 and np.isfinite(got[2]).sum() > 1000
    assert all(np.array_equal(g, w) for g, w in zip(compiled.query(pts[7]), numpy_path.query(pts[7])))
    empty = [x.tolist() for x in HeightMap((), compiled=True).query(pts[:3])]
    assert empty == [[0.0] * 3, [np.inf] * 3, [np.inf] * 3]
