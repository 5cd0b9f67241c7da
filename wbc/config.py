"""The ``[controller]`` section: every key with its default and a validation that names what is wrong."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robots.errors import ParameterError, UnknownNameError, WaiterError, require_positive

from .codegen import MODES
from .cones import validate_cone
from .robot_terms import TERMS
from .tasks.object_task import OBJECT_TASKS

FAILURE_POLICIES = ("hold", "fallback", "apply")
TICKS = ("auto", "fused", "staged", "structured")
MAX_CONE_EDGES = 64
"""More edges than this buy nothing over the exact cone and make the QP unreasonably large."""


@dataclass
class ControllerConfig:
    """Whole-body QP controller settings (paper IV-C; starting values from the paper's public code).

    ``ground_friction`` is the controller's own ground friction coefficient: the blocks' real
    friction is unknown to it, and the slipperiest block has 0.4. With 0.3 the inner pyramid and the
    exact cone keep every commanded ground force at least 25 % inside the 0.4 block's cone; the outer
    k = 4 pyramid reaches 0.3 sqrt(2) = 0.42 only at its corners.
    """

    solver: str = "daqp"
    """The QP backend (``waiter solvers`` lists those usable here); daqp is the fastest and the default."""
    solver_settings: str = "closed_loop"
    """A named profile of every backend's tolerances (``wbc.solvers.settings``): closed_loop (1e-7,
    the project's) | default (each solver's own) | low_accuracy (1e-3) | mid_accuracy (1e-6) |
    high_accuracy (1e-9), the last four as qpbenchmark names them; the same profile for every solver
    keeps a comparison fair."""
    custom: str = ""
    """``package.module:factory`` of a controller of one's own (``factory(robot, config)`` returns an
    object with ``reset(estimate)`` and ``step(estimate, refs, contact)``); empty: the whole-body QP."""
    cone: str = "inner"
    """Friction-cone form of the tray and ground contacts: inner or outer pyramid of cone_edges edges, or the exact second-order cone (needs a conic solver, e.g. clarabel)."""
    cone_edges: int = 4
    """Edges k of the pyramid approximation (3 to 64)."""
    object_task: str = "consistent"
    """How the object's dynamics enter the QP: consistent ((1) hard, the tracking (11) softened in the cost), paper ((11) hard, (8) in the cost: the paper's form) or paper_literal (a documented variant without feedback)."""
    ground_friction: float = 0.3
    """The controller's own ground friction coefficient for the feet's cones (see the class doc)."""
    rate_hz: float = 1000.0
    """Control rate (Hz): one QP per tick."""
    velocity_filter_hz: float = 0.0
    """Cut-off (Hz) of the state estimate's first-order low-pass on the measured velocities (joints
    and base twist); 0: the measurements as they come."""
    observer: bool = True
    """The momentum observer of paper IV-C.4 (an external force estimate at the trunk, fed back to the CoM task)."""
    observer_gain: float = 20.0
    """Bandwidth K_O of the observer (1/s): 80 % of a step in 0.08 s. Higher gains feed the tray
    contact's rattle back into the CoM task and sustain a rocking of small cubes on the tray."""
    codegen: str = "auto"
    """``jit``: the functions are compiled to C (cached); ``vm``: CasADi's VM; ``auto``: jit with a C compiler."""
    terms: str = "auto"
    """Where the robot terms come from: ``numeric`` (Pinocchio each tick) or ``symbolic`` (CasADi
    expressions of (q, v) from pinocchio.casadi or adam, compiled like the QP; wbc.robot_terms_symbolic).
    ``auto``: symbolic when the functions are compiled (the faster there), numeric under CasADi's VM
    (where Pinocchio is the faster); the measurements are in results/tick_latency_terms.md."""
    tick: str = "auto"
    """``fused``: the QP data, DAQP (CasADi's daqp conic) and the torques are one compiled call;
    ``staged``: the compiled QP function, then the solver's adapter, then the torques;
    ``structured``: the compiled QP function, then DAQP on the QP's least-distance form built with the
    Hessian's block structure (``wbc.solvers.structured_daqp``: same QP and solver, about half the
    solve's time; needs a C compiler), then the torques;
    ``auto``: structured for ``solver = "daqp"`` with compiled functions, staged otherwise."""
    on_failure: str = "fallback"
    """``hold``: keep the last torques when a solve fails; ``fallback``: first re-solve the same QP
    with each of ``fallback_solvers`` in turn, then hold; ``apply``: apply the point the failed solve
    returned when the solver returns one (an augmented-Lagrangian compromise on an infeasible QP, as
    the paper's controller did with ALGLIB's AUL), else hold. A failed solve counts as a QP failure
    under every policy."""
    fallback_solvers: list = field(default_factory=lambda: ["clarabel"])
    """Solver names tried in order when the main solve fails. Clarabel (interior point) proves
    infeasibility in a few milliseconds; ProxQP is not a default because on an
    infeasible QP its inner loop can run for tens of seconds whatever its ``max_iter``."""
    residual_tol: float = 1e-6
    """Largest accepted constraint violation of a solve, relative to the QP's scale (QPData.scale)."""
    kp_com: list = field(default_factory=lambda: [2000.0, 2000.0, 2000.0])
    """Proportional gains of the CoM task (x, y, z; N/m per kg of DogBot's mass, scaled to the robot's: wbc/gains.py)."""
    kd_com: list = field(default_factory=lambda: [300.0, 300.0, 300.0])
    """Derivative gains of the CoM task (x, y, z)."""
    kp_base: list = field(default_factory=lambda: [300.0, 300.0, 300.0])
    """Proportional gains of the base orientation task (roll, pitch, yaw; scaled by the robot's composite inertia)."""
    kd_base: list = field(default_factory=lambda: [30.0, 30.0, 30.0])
    """Derivative gains of the base orientation task."""
    kp_object: list = field(default_factory=lambda: [250.0] * 6)
    """Proportional gains of the object's pose tracking (11) (x, y, z, then rotation)."""
    kd_object: list = field(default_factory=lambda: [50.0] * 6)
    """Derivative gains of the object's pose tracking (11)."""
    kp_swing: float = 2500.0
    """Proportional gain of the swing feet's task (1/s^2): 2500 / 100 is critically damped; the paper's public code has 250 / 50."""
    kd_swing: float = 100.0
    """PD gains of the swing feet's commanded acceleration in (14). The public code's 250 / 50 is
    overdamped with a slow pole at 5.6 rad/s (a time constant of 0.18 s, longer than a swing): as a
    cost of weight ``w_swing`` beside the trunk's and the object's, (14) lets the foot fall behind
    its spline and nothing pulls it back within the swing, so it lands short of its foothold (by
    1.2 cm median at 0.15 m/s and 2.1 cm at 0.3 m/s on the default course, at most 4.5 cm, the front
    feet most) and a foothold chosen clear of a block's edge comes down on it. 2500 / 100 is
    critically damped at 50 rad/s: 0.33 cm median at either speed (results/README.md, swing gains)."""
    kd_stance: float = 30.0
    """Braking gain (1/s) of a foot the schedule holds in stance while it touches nothing (it slid off
    a block's rim, or has not landed yet): its horizontal and upward velocity is braked by a cost
    instead of (10) (wbc/tasks/feet.py); 0: such a foot keeps its velocity."""
    q_com: list = field(default_factory=lambda: [50.0] * 6)
    """Weights of the centroidal wrench task in the cost (force x, y, z, torque x, y, z)."""
    q_object: list = field(default_factory=lambda: [1e4] * 3 + [1e5] * 3)
    """Weights of (8) on G F_c - F_b,ref (object_task = paper, paper_literal), wrench units: ten times
    the paper's public values (1e3, 1e4), with which the QP's tray forces fall short of the real ones
    in every swing (the forces are free in the dynamics, tied to the motion only by this cost) until
    the joints diverge at 8.7 s on the default course."""
    q_object_acc: list = field(default_factory=lambda: [1e4] * 3 + [1e4] * 3)
    """Weights on a - y, the tray's acceleration error (object_task = consistent): the tray's own
    rotation must be tracked stiffly (a cube rocks on its edges otherwise), which an M_b-scaled
    weight (inertia ~ 3e-4 kg m^2) would not do."""
    w_swing: float = 300.0
    """Weight of the swing feet's acceleration error (the softened (14)). A swinging leg's joints run
    at their speed limit (6 rad/s) in every step of the trot, where the hard joint bounds stop them:
    then this cost pulls the trunk to move the foot: with 1e4 the robot falls on the default course,
    with 1000 (and kd_stance = 0) its slip is 1.46 mm against 0.71 with 300."""
    w_acc: float = 1e-3
    """Regularisation weight on the accelerations v_dot."""
    w_force: float = 1e-4
    """Regularisation weight on the contact forces (F_hat Lambda: comparable across cone_edges)."""
    joint_limit_horizon: float = 0.01
    """Horizon (s) over which the joint position and speed limits become acceleration bounds."""
    joint_brake_acc: float = 100.0
    """The largest deceleration (rad/s^2) the joint limit bounds may ask for (they stay feasible)."""

    def validate(self) -> "ControllerConfig":
        validate_cone(self.cone, self.cone_edges)
        if self.cone != "exact" and self.cone_edges > MAX_CONE_EDGES:
            raise ParameterError("controller.cone_edges", self.cone_edges, f"an integer k in [3, {MAX_CONE_EDGES}] (or cone = 'exact')")
        from .solvers.settings import PROFILES, RENAMED

        if self.solver_settings not in PROFILES and self.solver_settings in RENAMED:
            raise ParameterError("controller.solver_settings", self.solver_settings,
                                 f"one of {', '.join(PROFILES)} (the profile of before version 0.4 named "
                                 f"{self.solver_settings!r} is {RENAMED[self.solver_settings]!r} now)")
        for key, allowed in (("object_task", OBJECT_TASKS), ("codegen", MODES), ("terms", TERMS), ("tick", TICKS),
                             ("on_failure", FAILURE_POLICIES), ("solver_settings", tuple(PROFILES))):
            if getattr(self, key) not in allowed:
                raise UnknownNameError(f"controller.{key}", getattr(self, key), allowed)
        for key in ("ground_friction", "rate_hz", "observer_gain", "residual_tol", "joint_limit_horizon", "joint_brake_acc"):
            require_positive(f"controller.{key}", getattr(self, key))
        for key in ("kp_swing", "kd_swing", "kd_stance", "w_swing", "w_acc", "w_force", "velocity_filter_hz"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ParameterError(f"controller.{key}", v, "a finite number >= 0")
        for key, n in (("kp_com", 3), ("kd_com", 3), ("kp_base", 3), ("kd_base", 3), ("kp_object", 6),
                       ("kd_object", 6), ("q_com", 6), ("q_object", 6), ("q_object_acc", 6)):
            val = getattr(self, key)
            if (not isinstance(val, (list, tuple)) or len(val) != n
                    or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x >= 0 for x in val)):
                raise ParameterError(f"controller.{key}", val, f"a list of {n} finite numbers >= 0")
        self.validate_solvers()
        return self

    def validate_solvers(self) -> None:
        """The main and fallback solvers are usable here and, for the exact cone, take second-order cones;
        the fused tick needs DAQP."""
        from .solvers.registry import require_solver

        exact = self.cone == "exact"
        require_solver(self.solver, soc=exact)
        if not isinstance(self.fallback_solvers, list) or not all(isinstance(n, str) for n in self.fallback_solvers):
            raise ParameterError("controller.fallback_solvers", self.fallback_solvers, "a list of solver names, e.g. [\"clarabel\"]")
        for name in self.fallback_solvers:
            require_solver(name, soc=exact, key="controller.fallback_solvers")
        if self.custom and ":" not in self.custom:
            raise ParameterError("controller.custom", self.custom, "'package.module:factory' (or empty for the whole-body QP)")
        if self.tick in ("fused", "structured") and self.solver != "daqp":
            raise WaiterError(f"controller.tick = {self.tick!r} solves with DAQP; controller.solver = {self.solver!r}"
                              " needs controller.tick = 'staged' (or 'auto')")

    @property
    def fallbacks(self) -> tuple[str, ...]:
        """The solvers re-solving a failed QP under the failure policy (none under ``hold``)."""
        return tuple(self.fallback_solvers) if self.on_failure == "fallback" else ()
