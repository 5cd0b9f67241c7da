"""The main job: the paper's course with the object, on the defaults (and with the quintic planner)."""

import numpy as np
import pytest

from benchmarks import CONFIG_DIR
from benchmarks.config import load_config
from benchmarks.episode import run_episode
from planners.terrain import HeightMap
from robots import paper_course


def blocks_stepped_on(log) -> dict[str, int]:
    """Per block, how many feet stood on it (stance contact inside its footprint, on its top)."""
    feet, contact = log["feet_pos"], log["foot_contact"]
    out = {}
    for b in paper_course().blocks:
        cx, cy = b.center
        if b.shape == "disc":
            inside = np.hypot(feet[..., 0] - cx, feet[..., 1] - cy) < b.size[0]
        else:
            inside = (np.abs(feet[..., 0] - cx) < b.size[0] / 2) & (np.abs(feet[..., 1] - cy) < b.size[1] / 2)
        on = inside & contact & (feet[..., 2] > b.height - 0.01)
        out[b.name] = int(on.any(axis=0).sum())
    return out


@pytest.mark.slow
def test_default_course_succeeds(default_course):
    s = default_course
    assert s["config"]["scenario"]["name"] == "course"
    assert s["success"], s["status"]
    assert s["slip_max_m"] < 0.005
    assert s["object_goal_error_m"] < 0.05
    assert not s["wall_contact"] and not s["fell"] and not s["dropped"]


@pytest.mark.slow
def test_every_block_is_stepped_on(default_course):
    stepped = blocks_stepped_on(default_course.log)
    assert all(n >= 1 for n in stepped.values()), stepped


@pytest.mark.slow
def test_the_object_passes_under_the_lintel(default_course):
    log = default_course.log
    wall = paper_course().wall
    lo, hi = wall.y_range
    side = default_course["config"]["object"]["side"]
    inside = (log["object_pos"][:, 1] > lo - side / 2) & (log["object_pos"][:, 1] < hi + side / 2)
    assert inside.any()
    top = log["object_pos"][inside, 2] + side / 2
    assert top.max() < wall.gap_height - 0.01


@pytest.mark.slow
def test_quintic_planner_completes_the_course():
    s = run_episode(load_config(None, ["planner.name=quintic"]))
    assert s["success"], s["status"]


@pytest.mark.slow
def test_simulator_tray_forces_push_and_agree_with_the_qp(default_course):
    """Every simulator tray contact pushes the object away from the tray (the forces are read after
    the step that computed them), and the robustness from them matches the QP's within 3 %."""
    log, s = default_course.log, default_course
    assert (log["tray_forces_sim"][..., 2] >= -1e-9).all()
    touching = log["tray_contacts_sim"] > 0
    assert touching.mean() > 0.99  # the cube may hop off the tray for a tick or two at an impact
    fz = log["tray_wrench_sim"][touching, 2]
    assert (fz >= -1e-9).all() and (fz > 0).mean() > 0.999  # a contact at the instant of separation carries nothing
    assert abs(s["R_sim"] - s["R"]) < 0.03 * s["R"]


@pytest.mark.slow
def test_simulator_tray_wrench_is_what_moves_the_object(default_course):
    """Newton-Euler for the cube at every tick: the simulator's tray-on-object wrench (read from
    MuJoCo's contacts, summed, moved to the object's CoM, logged in the tray frame) equals
    m (a - g) and I w_dot (a homogeneous cube: I = m d^2 / 6 about every axis, so w x I w = 0),
    with a and w_dot MuJoCo's own accelerations of the same step. Checks the contact reading's signs,
    frames and sums, not only that forces exist."""
    import mujoco

    log, cfg = default_course.log, default_course["config"]["object"]
    m, d = cfg["mass"], cfg["side"]
    ticks = np.flatnonzero(log["tray_contacts_sim"] > 0)
    assert ticks.size > 0.9 * log["t"].size  # the object rides on the tray nearly all the time
    R = np.empty((ticks.size, 9))
    for j, i in enumerate(ticks):
        mujoco.mju_quat2Mat(R[j], log["tray_quat_wxyz"][i].astype(float))
    R = R.reshape(-1, 3, 3)
    force = np.einsum("kij,kj->ki", R, log["tray_wrench_sim"][ticks, :3])
    torque = np.einsum("kij,kj->ki", R, log["tray_wrench_sim"][ticks, 3:])
    acc = log["object_acc"][ticks].astype(float)
    weight = m * 9.81
    newton = np.isclose(force, m * (acc[:, :3] - [0.0, 0.0, -9.81]), atol=1e-3 * weight, rtol=1e-3).all(axis=1)
    euler = np.isclose(torque, m * d**2 / 6.0 * acc[:, 3:], atol=1e-3 * weight * d, rtol=1e-3).all(axis=1)
    # MuJoCo's iterative constraint solver can stop short of convergence at an impact; then its qacc and
    # forces differ by its tolerance (a tick or two of the course, 3e-3 N or 1e-4 N m)
    assert newton.mean() > 0.999, np.flatnonzero(~newton)[:10]
    assert euler.mean() > 0.999, np.flatnonzero(~euler)[:10]


@pytest.mark.slow
def test_paper_object_task_carries_the_object():
    """The paper's formulation ((11) hard with the PD-corrected y, (8) in the cost) carries the cube
    over the course, and its QP tray forces stay within 3 % of the simulator's in robustness."""
    s = run_episode(load_config(None, ["controller.object_task=paper"]))
    assert s["success"], s["status"]
    assert s["slip_max_m"] < 0.005
    assert abs(s["R_sim"] - s["R"]) < 0.03 * s["R_sim"]


@pytest.mark.slow
def test_literal_paper_object_task_loses_the_object():
    """(11) with the feed-forward acceleration alone has no feedback on the tray's pose: the tray
    drifts from its reference and the cube slides off within the first seconds of the walk."""
    s = run_episode(load_config(None, ["controller.object_task=paper_literal"]))
    assert not s["success"] and s["status"] in ("slip", "drop")
    assert s["slip_max_m"] > 0.005


RIM_CASE = ["planner.name=quintic", "object.side=0.06", "object.mass=0.2", "object.friction=0.4", "scenario.seed=0"]
"""Seed 0's perturbed start, where a blind foot stepping off plate_1 stops on its rim."""
PAPER_FEET = ["planner.footholds=blind", "controller.kp_swing=250", "controller.kd_swing=50"]
"""The paper's controller's feet: blind footholds and the public code's swing gains (with the
default gains the rim case's foot lands past the rim, where it is aimed)."""


@pytest.mark.slow
def test_a_foot_stepping_off_a_block_lands_on_the_ground():
    """Seed 0's perturbed start with the quintic planner and the 6 cm cube: the back-right foot
    steps off plate_1's far edge at about 3.3 s. Aimed at its lift-off height (the plate's top,
    ``planner.foothold_height = lift_off``) it stops on the rim, in the air, and the robot tips over
    that corner within 0.3 s (a fall at 3.5 s); aimed at the ground the other feet stand on
    (``lowest_stance``), it lands there (both with the paper's swing gains, :data:`PAPER_FEET`)."""
    sets = [*RIM_CASE, *PAPER_FEET, "scenario.duration=4.5"]
    on_rim = run_episode(load_config(CONFIG_DIR / "perturbations.toml", [*sets, "planner.foothold_height=lift_off"]))
    assert on_rim["status"] == "fall" and 3.3 < on_rim["failure_time_s"] < 4.0, on_rim["status"]  # the case is the rim
    s = run_episode(load_config(CONFIG_DIR / "perturbations.toml", [*sets, "planner.foothold_height=lowest_stance"]), keep_log=True)
    assert s["status"] == "timeout" and not s["fell"], s["status"]
    log = s.log
    blocks = {b.name: b for b in paper_course().blocks}
    plate, disc = blocks["plate_1"], blocks["disc_1"]
    far_edge = plate.center[1] - plate.size[1] / 2
    disc_edge = disc.center[1] + disc.size[0]
    t, br = log["t"], log["feet_pos"][:, 3]
    # br standing on the floor between the plate and the disc
    between = (t > 3.2) & (br[:, 1] < far_edge - 0.03) & (br[:, 1] > disc_edge + 0.03) & log["stance"][:, 3]
    assert between.sum() > 100
    assert log["foot_contact"][between, 3].mean() > 0.9
    floor = np.median(log["feet_pos"][(t > 3.2) & log["foot_contact"][:, 1], 1, 2])  # fr walks on the floor here
    assert abs(np.median(br[between, 2]) - floor) < 0.005
    assert s["base_max_tilt_deg"] < 15.0


@pytest.mark.slow
def test_terrain_footholds_keep_every_touchdown_off_the_block_edges():
    """The rim case above on the defaults (``planner.footholds = terrain``): every foot that lands
    stands with its sphere (0.028 m) clear of the face of every block beside it and inside the top
    of the block it stands on (not on a rim), in contact through its stance, and the robot walks on
    over plate_1 and disc_1 upright."""
    sets = [*RIM_CASE, "scenario.duration=6.0"]
    s = run_episode(load_config(CONFIG_DIR / "perturbations.toml", sets), keep_log=True)
    assert s["status"] == "timeout" and not s["fell"], s["status"]
    assert s["planner"]["footholds_moved"] > 0  # the case needs the rule
    log, heights = s.log, HeightMap(paper_course().blocks)
    stance, feet, touching = log["stance"], log["feet_pos"], log["foot_contact"]
    landed = np.argwhere(stance[1:] & ~stance[:-1])  # (tick before landing, foot)
    settled = np.minimum(landed[:, 0] + 21, len(stance) - 1)  # 20 ms after landing
    assert len(landed) > 30
    _, face, top = heights.query(feet[settled, landed[:, 1], :2])
    assert face.min() > 0.028 and top.min() > 0.01, (face.min(), top.min())
    walking = (log["t"] > 1.0)[:, None] & stance
    assert touching[walking].mean() > 0.95
    assert s["base_max_tilt_deg"] < 15.0
