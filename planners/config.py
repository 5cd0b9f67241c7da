"""The ``[planner]`` section: the object trajectory, the trot and the contact schedule, validated here."""

from __future__ import annotations

import math
from dataclasses import dataclass

from robots.errors import ParameterError, UnknownNameError, require_positive
from wbc.cones import validate_cone
from wbc.references import DEFAULT_MIN_NORMAL_FORCE

OBJECT_PLANNERS = ("paper", "quintic", "ocp")
COM_PLANNERS = ("offset", "mpc")
FOOTHOLD_HEIGHTS = ("lift_off", "lowest_stance")
FOOTHOLD_RULES = ("blind", "terrain")
MAX_SPEED = 1.0
"""The fastest object speed (m/s) a run may ask for: more than the trot of this robot can follow."""


@dataclass
class PlannerConfig:
    name: str = "paper"
    """Object trajectory planner: paper | quintic | ocp."""
    speed: float = 0.15
    """Cruise speed of the object along the path (m/s)."""
    clearance: float = 0.02
    """Clearance of the object's top (and the robot) from the wall (m)."""
    start_delay: float = 0.5
    """Seconds of standing before the first step."""
    ramp: float = 2.0
    """Seconds to reach the cruise speed (and to stop)."""
    stance_time: float = 0.15
    """The trot's four-leg stance between two swings (s)."""
    swing_time: float = 0.115
    """A diagonal pair's swing (s)."""
    step_height: float = 0.05
    """Apex of a swing foot above its lift-off and touchdown heights (m)."""
    adapt_gait: bool = True
    """When the trot's swing would need more than 95 % of the leg joints' speed limit at ``speed``
    (planners/gait_limits.py), lengthen the swing and shorten the four-leg stance until it does not;
    ``false``: refuse such a speed. A speed no timing carries is refused either way."""
    com_drop: float = 0.05
    """Largest CoM height drop (m) while the object dips; the arm takes the rest."""
    raibert_gain: float = 0.5
    """Raibert's feedback of the CoM velocity error on the footholds (s)."""
    foothold_height: str = "lift_off"
    """``blind`` footholds: the height a swing aims at: ``lift_off`` = the foot's own at lift-off;
    ``lowest_stance`` = the lower of that and the lowest foot that stays down and touches (a foot
    that steps off a block aims at the ground; planners/walking.py, results/README.md, footholds)."""
    footholds: str = "terrain"
    """``terrain``: the planner reads the course's height map (planners/terrain.py): a foothold moves
    to the nearest point within ``foothold_reach`` that is ``foothold_margin`` from every higher
    block and ``foothold_top_margin`` inside the one it stands on, and aims at the ground's height
    there; ``blind``: it does not know the blocks, as the paper's controller (the foothold's height
    as ``foothold_height`` says; a foot can come down on a block's rim: results/README.md,
    footholds)."""
    foothold_margin: float = 0.06
    """terrain: least distance (m) of a foothold from the outline of a block higher than its ground
    (the foot sphere's 0.028 m radius, the 0.5-1.3 cm its centre trails the foot frame and the
    swing's shortfall; planners/terrain.py)."""
    foothold_top_margin: float = 0.03
    """terrain: least distance (m) of a foothold inside the outline of the block it stands on (the
    sphere's centre over the top: the trailing distance and the shortfall)."""
    foothold_reach: float = 0.08
    """terrain: how far (m) a foothold may move from the nominal one."""
    min_normal_force: float = DEFAULT_MIN_NORMAL_FORCE
    """Minimum normal force (N) of a stance foot, ramped in and out over ``normal_force_ramp_s``."""
    normal_force_ramp_s: float = 0.02
    """Seconds over which a foot's normal-force bounds ramp before a lift-off and after a touchdown."""
    com: str = "offset"
    """The CoM's horizontal reference: ``offset`` = the object's plus the start offset (the paper's
    "+*"); ``mpc`` = the model-predictive plan of planners/com_mpc.py tracking it."""
    mpc_rate_hz: float = 50.0
    """mpc: re-planning rate (Hz)."""
    mpc_knots: int = 12
    """mpc: knots of the horizon."""
    mpc_horizon_s: float = 0.48
    """mpc: length of the horizon (s)."""
    mpc_ground_friction: float = 0.3
    """mpc: the ground friction coefficient of the plan's cone (the controller's default)."""
    mpc_worker: bool = False
    """mpc: solve the plan in a worker process beside the control loop (planners/mpc_worker.py): the
    re-plan tick then sends the state and takes the plan made from the state one re-plan period
    earlier, so that no tick waits for a solve; deterministic. ``false``: each plan is solved in the
    tick that re-plans (about 1 ms there) and used at once."""
    ocp_knots: int = 80
    """ocp: grid intervals of the optimal-control problem (planners/ocp.py)."""
    ocp_duration: float = 0.0
    """ocp: fixed duration of the motion (s); 0 = free final time, traded against the other terms."""
    ocp_w_time: float = 1.0
    """ocp: weight of the final time."""
    ocp_w_jerk: float = 1.0
    """ocp: weight of the object's jerk."""
    ocp_w_margin: float = 10.0
    """ocp: weight of the mean cone utilisation (the friction margin)."""
    ocp_safety: float = 0.2
    """ocp: the tray forces stay within (1 - ocp_safety) of the cone."""
    ocp_max_tilt_deg: float = 15.0
    """ocp: largest tilt of the tray (degrees)."""
    ocp_max_acc: float = 2.0
    """ocp: largest acceleration of the object (m/s^2)."""
    ocp_cone: str = "inner"
    """ocp: the friction cone the plan keeps the tray forces in (inner | outer | exact); the
    controller's own cone is ``controller.cone``."""
    ocp_cone_edges: int = 4
    """ocp: edges of the plan's pyramid (ocp_cone inner or outer)."""

    def validate(self) -> "PlannerConfig":
        if self.name not in OBJECT_PLANNERS:
            raise UnknownNameError("planner.name", self.name, OBJECT_PLANNERS)
        for key in ("speed", "stance_time", "swing_time", "ramp"):
            require_positive(f"planner.{key}", getattr(self, key))
        if self.speed > MAX_SPEED:
            raise ParameterError("planner.speed", self.speed, f"a speed in (0, {MAX_SPEED}] m/s")
        for key in ("clearance", "start_delay", "step_height", "com_drop", "raibert_gain", "min_normal_force", "normal_force_ramp_s"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v >= 0):
                raise ParameterError(f"planner.{key}", v, "a finite number >= 0")
        if self.foothold_height not in FOOTHOLD_HEIGHTS:
            raise UnknownNameError("planner.foothold_height", self.foothold_height, FOOTHOLD_HEIGHTS)
        if self.footholds not in FOOTHOLD_RULES:
            raise UnknownNameError("planner.footholds", self.footholds, FOOTHOLD_RULES)
        if self.footholds == "terrain" and self.foothold_height != "lift_off":
            raise ParameterError("planner.foothold_height", self.foothold_height,
                                 "its default (lift_off) with planner.footholds = terrain, which aims at the map's height "
                                 "(lowest_stance is a rule of planner.footholds = blind)")
        for key in ("foothold_margin", "foothold_top_margin", "foothold_reach"):
            require_positive(f"planner.{key}", getattr(self, key))
        if self.com not in COM_PLANNERS:
            raise UnknownNameError("planner.com", self.com, COM_PLANNERS)
        if self.com == "mpc":
            self.mpc_options()
        if self.name == "ocp":
            validate_cone(self.ocp_cone, self.ocp_cone_edges)
            self.ocp_options().validate()
        return self

    def ocp_options(self):
        """The ``ocp_*`` keys as :class:`planners.ocp.OCPOptions` (the speed limit is ``speed``)."""
        from .ocp import OCPOptions

        return OCPOptions(self.ocp_knots, self.ocp_duration, self.ocp_w_time, self.ocp_w_jerk, self.ocp_w_margin,
                          self.ocp_safety, self.ocp_max_tilt_deg, self.ocp_max_acc, self.speed)

    def mpc_options(self):
        """The ``mpc_*`` keys as validated :class:`planners.com_mpc.ComMPCOptions`."""
        from .com_mpc import ComMPCOptions

        return ComMPCOptions(rate_hz=self.mpc_rate_hz, knots=self.mpc_knots, horizon_s=self.mpc_horizon_s,
                             ground_friction=self.mpc_ground_friction).validate()
