"""The rule that carries the controller's gains from the robot they were tuned on to any robot.

The defaults of ``[controller]`` (and the scheduler's peak normal force) were tuned on DogBot V4 +
arm + tray (25.26 kg). For another robot they are scaled so that the closed loop keeps its natural
frequencies and damping ratios:

- the CoM's PD gains (``kp_com``, ``kd_com``: N/m, N s/m) and the scheduler's peak normal force
  by the mass ratio m / m_ref (a force per metre per kilogram is what sets the CoM's frequency);
- the base orientation's PD gains (``kp_base``, ``kd_base``: N m/rad) by the inertia ratio
  I / I_ref, with I the trace of the robot's composite rigid-body inertia about its CoM at the
  neutral configuration (all joints at zero), a number of the model alone;
- everything stated as an acceleration (the swing feet's and the object's gains, the joint-limit
  braking) or as a weight is not scaled: it means the same on any robot.

For DogBot both ratios are exactly 1: its results do not depend on this rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

REFERENCE_MASS = 25.26
"""DogBot V4 + arm + tray (kg): the robot the defaults were tuned on."""
REFERENCE_INERTIA = 7.647854848979961
"""Its composite inertia's trace about the CoM at the neutral configuration (kg m^2)."""


@dataclass(frozen=True)
class GainScale:
    mass: float
    """m / m_ref: the CoM's gains and the peak normal force."""
    inertia: float
    """I / I_ref: the base orientation's gains."""


def neutral_inertia_trace(robot) -> float:
    """Trace of the composite rigid-body inertia about the CoM at the neutral configuration (kg m^2)."""
    data = robot.model.createData()
    pin.ccrba(robot.model, data, pin.neutral(robot.model), np.zeros(robot.nv))
    return float(np.trace(data.Ig.inertia))


def gain_scale(robot) -> GainScale:
    """The scale factors of :mod:`wbc.gains`' rule for ``robot``."""
    return GainScale(robot.mass / REFERENCE_MASS, neutral_inertia_trace(robot) / REFERENCE_INERTIA)
