"""The ``[controller]`` section: every key with its default and a validation that names what is wrong."""

from __future__ import annotations

from dataclasses import dataclass, field

from robots.errors import ParameterError, UnknownNameError, require_positive

from .cones import validate_cone
from .codegen import MODES
from .tasks.object_task import OBJECT_TASKS

FAILURE_POLICIES = ("hold", "fallback")
TERMS = ("auto", "numeric", "symbolic")
PRESOLVE = ("fixed", "none")


@dataclass
class ControllerConfig:
    """Whole-body QP controller settings (paper IV-C; starting values from the reference facts).

    ``ground_friction`` is the controller's own ground friction coefficient: the blocks' real
    friction is unknown to it, and the slipperiest block has 0.4. With 0.3 the inner pyramid and the
    exact cone keep every commanded ground force at least 25 % inside the 0.4 block's cone; the outer
    k = 4 pyramid reaches 0.3 sqrt(2) = 0.42 only at its corners.
    """

    solver: str = "daqp"
    cone: str = "inner"
    cone_edges: int = 4
    object_task: str = "consistent"
    ground_friction: float = 0.3
    rate_hz: float = 1000.0
    observer: bool = True
    observer_gain: float = 20.0
    """Bandwidth K_O of the observer (1/s): 80 % of a step in 0.08 s. Higher gains feed the tray
    contact's rattle back into the CoM task and sustain a rocking of small cubes on the tray."""
    codegen: str = "auto"
    terms: str = "auto"
    """Where the robot terms come from: ``numeric`` (Pinocchio each tick, fed to the QP function as
    parameters) or ``symbolic`` (CasADi expressions of (q, v) from pinocchio.casadi or adam, evaluated
    like the QP function; see wbc.robot_terms_symbolic). ``auto`` takes the faster one as measured by
    benchmarks/tick_latency.py (results/tick_latency.md): symbolic when the functions are compiled
    (codegen jit, or auto with a C compiler), numeric under CasADi's VM, where Pinocchio is faster."""
    presolve: str = "fixed"
    """``fixed``: the variables pinned by their bounds in this contact mode (stance-foot slacks, swing-foot
    forces) are substituted before the solve (wbc.presolve; same optimum, about half of DAQP's time,
    benchmarks/qp_reduction.py); ``none``: every solver gets the full QP."""
    on_failure: str = "fallback"
    """``hold``: keep the last torques when a solve fails; ``fallback``: first re-solve with
    ``fallback_solver`` (DAQP's infeasibility test trips on a few ill-conditioned QPs that interior
    point solvers solve), then hold."""
    fallback_solver: str = "clarabel"
    """Comma-separated solver names tried in order when the main solve fails. Clarabel (interior
    point, 0.1 s time limit) proves infeasibility in ~2 ms; ProxQP is not a default because on an
    infeasible QP its inner loop can run for tens of seconds whatever its ``max_iter``."""
    residual_tol: float = 1e-6
    """Largest accepted constraint violation of a solve, relative to the QP's scale (QPData.scale)."""
    kp_com: list = field(default_factory=lambda: [2000.0, 2000.0, 2000.0])
    kd_com: list = field(default_factory=lambda: [300.0, 300.0, 300.0])
    kp_base: list = field(default_factory=lambda: [300.0, 300.0, 300.0])
    kd_base: list = field(default_factory=lambda: [30.0, 30.0, 30.0])
    kp_object: list = field(default_factory=lambda: [250.0] * 6)
    kd_object: list = field(default_factory=lambda: [50.0] * 6)
    kp_swing: float = 250.0
    kd_swing: float = 50.0
    q_com: list = field(default_factory=lambda: [50.0] * 6)
    q_object: list = field(default_factory=lambda: [1000.0] * 3 + [10000.0] * 3)
    """Weights of (8) on G F_c - F_b,ref (object_task = paper), wrench units."""
    q_object_acc: list = field(default_factory=lambda: [1e4] * 3 + [1e4] * 3)
    """Weights on a - y, the tray's acceleration error (object_task = consistent): the tray's own
    rotation must be tracked stiffly (a cube rocks on its edges otherwise), which an M_b-scaled
    weight (inertia ~ 3e-4 kg m^2) would not do."""
    w_swing_slack: float = 1000.0
    w_joint_slack: float = 1e4
    w_acc: float = 1e-3
    w_force: float = 1e-4
    min_normal_force: float = 2.0
    normal_force_ramp_s: float = 0.02
    joint_limit_horizon: float = 0.01

    def validate(self) -> "ControllerConfig":
        validate_cone(self.cone, self.cone_edges)
        if self.object_task not in OBJECT_TASKS:
            raise UnknownNameError("controller.object_task", self.object_task, OBJECT_TASKS)
        if self.codegen not in MODES:
            raise UnknownNameError("controller.codegen", self.codegen, MODES)
        if self.terms not in TERMS:
            raise UnknownNameError("controller.terms", self.terms, TERMS)
        if self.presolve not in PRESOLVE:
            raise UnknownNameError("controller.presolve", self.presolve, PRESOLVE)
        if self.on_failure not in FAILURE_POLICIES:
            raise UnknownNameError("controller.on_failure", self.on_failure, FAILURE_POLICIES)
        for key in ("ground_friction", "rate_hz", "observer_gain", "residual_tol", "joint_limit_horizon"):
            require_positive(f"controller.{key}", getattr(self, key))
        if self.min_normal_force < 0:
            raise ParameterError("controller.min_normal_force", self.min_normal_force, "a force >= 0 N")
        for key, n in (("kp_com", 3), ("kd_com", 3), ("kp_base", 3), ("kd_base", 3), ("kp_object", 6),
                       ("kd_object", 6), ("q_com", 6), ("q_object", 6), ("q_object_acc", 6)):
            val = getattr(self, key)
            if not isinstance(val, (list, tuple)) or len(val) != n or any(float(x) < 0 for x in val):
                raise ParameterError(f"controller.{key}", val, f"a list of {n} numbers >= 0")
        return self
