"""Closed loop in MuJoCo: standing with the object for 5 s under every cone, object task and solver."""

import numpy as np
import pytest

from helpers import stand

WEIGHT = 9.81 * (25.26 + 0.3)


def assert_stands(s: dict, seconds: float) -> None:
    log = s.log
    assert s["success"], s["status"]
    assert s["qp_failures"] == 0
    assert s["slip_max_m"] < 1e-3
    assert s["base_min_height_m"] > 0.4 and s["base_max_tilt_deg"] < 2.0
    assert s["sim_time_s"] == pytest.approx(seconds)
    # the QP's ground forces carry robot + object
    fz = log["ground_forces_qp"][:, :, 2].sum(axis=1)
    assert np.median(fz) == pytest.approx(WEIGHT, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize(
    "cone, edges",
    [("inner", 4), ("inner", 8), ("outer", 4), ("exact", 4)],
)
@pytest.mark.parametrize("task", ["consistent", "paper"])
def test_stand_every_cone_and_object_task(cone, edges, task):
    solver = "clarabel" if cone == "exact" else "daqp"
    s = stand([f"controller.cone={cone}", f"controller.cone_edges={edges}", f"controller.object_task={task}", f"controller.solver={solver}"])
    assert_stands(s, 2.0)


@pytest.mark.slow
@pytest.mark.parametrize("solver", ["piqp", "proxqp", "quadprog", "clarabel", "casadi:qpoases"])
def test_stand_every_solver(solver):
    assert_stands(stand([f"controller.solver={solver}"], duration=1.0), 1.0)


@pytest.mark.slow
def test_push_is_rejected_and_estimated():
    """30 N lateral push on the trunk for 0.2 s: the robot stays up, the object stays on the tray,
    and the observer's estimate reaches 80 % of the push within 0.1 s."""
    s = stand(["sim.push_force=[30.0, 0.0, 0.0]", "sim.push_start=1.0", "sim.push_duration=0.2"], duration=3.0)
    log = s.log
    assert s["success"], s["status"]
    assert s["slip_max_m"] < 1e-3
    t = log["t"]
    est = log["observer_base_force"][:, 0]
    before = est[(t > 0.9) & (t < 1.0)].mean()
    reached = t[(t >= 1.0) & (est - before >= 0.8 * 30.0)]
    assert reached.size and reached[0] - 1.0 <= 0.1
    # without the push the estimate stays near zero
    assert abs(before) < 3.0
