"""The whole-body controller: robot terms -> QP data (CasADi) -> solver -> joint torques, per tick."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from robots import ObjectSpec, Robot

from .codegen import BufferedFunction
from .cones import columns_per_contact
from .config import ControllerConfig
from .observer import MomentumObserver
from .params import Params
from .presolve import FixedVariables
from .qp_builder import QPBuilder, VariableLayout
from .references import ContactState, References
from .robot_terms import RobotTerms
from .robot_terms_symbolic import SymbolicRobotTerms, resolve_terms
from .solvers import SOC_SOLVERS, QPData, Solution, SolverAdapter, make_solver
from .tasks import (
    CentroidalWrench,
    FloatingBaseDynamics,
    FootContacts,
    FrictionCones,
    JointLimits,
    ObjectTask,
    QPTerm,
    Regularization,
    Symbols,
    TickContext,
    TorqueLimits,
)
from .tasks.base import REFERENCE_BLOCKS

STAGES = ("terms", "build", "solve", "output")


@dataclass
class TickOutput:
    """Result of one tick: torques (Pinocchio joint order), QP status and forces, stage timings (s)."""

    tau: np.ndarray
    status: str
    success: bool
    tray_forces: np.ndarray  # (4, 3) QP's tray-on-object forces at the cube vertices, tray frame
    ground_forces: np.ndarray  # (4, 3) QP's ground reaction forces, world frame
    solution: Solution | None
    timings: dict[str, float] = field(default_factory=dict)


class WholeBodyController:
    """Build once from a :class:`ControllerConfig`, then call :meth:`step` every control tick.

    ``extra_terms`` are user :class:`~wbc.tasks.QPTerm` pieces (costs or constraints) added to the
    QP before compilation, e.g. a :class:`~wbc.tasks.PostureTask`.
    """

    def __init__(
        self,
        robot: Robot,
        config: ControllerConfig | None = None,
        obj: ObjectSpec | None = None,
        extra_terms: list[QPTerm] | tuple[QPTerm, ...] = (),
    ) -> None:
        t0 = time.perf_counter()
        self.config = cfg = (config or ControllerConfig()).validate()
        self.obj = obj or ObjectSpec()
        self.robot = robot
        self.dt = 1.0 / cfg.rate_hz
        exact = cfg.cone == "exact"
        self.solver = make_solver(cfg.solver, soc=exact)
        names = [n.strip() for n in cfg.fallback_solver.split(",") if n.strip()] if cfg.on_failure == "fallback" else []
        self.fallback = [make_solver(n, soc=exact) for n in names if not (exact and n not in SOC_SOLVERS)]
        self.presolve = FixedVariables() if cfg.presolve == "fixed" else None
        self.terms_mode = resolve_terms(cfg.terms, cfg.codegen)
        self.terms = (SymbolicRobotTerms(robot, self.obj.side, cfg.codegen) if self.terms_mode == "symbolic"
                      else RobotTerms(robot, self.obj.side))
        cols = columns_per_contact(cfg.cone, cfg.cone_edges)
        self.layout = VariableLayout(nv=robot.nv, n_feet=4, n_tray=4, cols=cols, nj=robot.nj)
        builder = QPBuilder(self.layout)
        sym = Symbols(builder, robot.nv)
        self.cones = FrictionCones(cfg.cone, cfg.cone_edges, self.obj.friction, cfg.ground_friction)
        self.tasks: list[QPTerm] = [
            FloatingBaseDynamics(),
            TorqueLimits(robot.limits.effort),
            FootContacts(cfg.kp_swing, cfg.kd_swing, cfg.w_swing_slack, exact),
            self.cones,
            CentroidalWrench(robot.mass, cfg.kp_com + cfg.kp_base, cfg.kd_com + cfg.kd_base, cfg.q_com),
            ObjectTask(cfg.object_task, self.obj.mass, self.obj.inertia, cfg.kp_object, cfg.kd_object,
                       cfg.q_object if cfg.object_task == "paper" else cfg.q_object_acc),
            JointLimits(robot.limits, cfg.joint_limit_horizon, cfg.joint_limit_horizon, cfg.w_joint_slack),
            Regularization(cfg.w_acc, cfg.w_force),
            *extra_terms,
        ]
        for task in self.tasks:
            task.build(builder, sym)
        self.builder = builder
        self.function = builder.function()
        self.compiled = BufferedFunction(self.function, cfg.codegen)
        self.params = Params(builder.params, self.compiled.inputs[0])
        self.params["half_side"][:] = self.obj.side / 2.0
        for task in self.tasks:
            task.setup(self.params)
        self.terms.bind(self.params)
        self._per_tick_terms = [t for t in self.tasks if type(t).update is not QPTerm.update]
        self._refs = {name: self.params[name] for name in REFERENCE_BLOCKS}
        # the QP data are views of the compiled function's output buffers: evaluating it updates them
        out = {n: self.compiled.output(n) for n in self.compiled.names_out}
        mat = {"H", "A_eq", "A_in", "A_soc", "A_tau"}
        out = {k: (v if k in mat else v.reshape(-1)) for k, v in out.items()}
        self.qp = QPData(**{f: out[f] for f in QPData.__dataclass_fields__})
        self.A_tau, self.c_tau = out["A_tau"], out["c_tau"]
        self.observer = MomentumObserver(robot.model, cfg.observer_gain, self.dt) if cfg.observer else None
        self._x = None
        self.tau = np.zeros(robot.nj)
        self._tray = np.zeros((4, 3))
        self._ground = np.zeros((4, 3))
        self.failures = 0
        self.fallbacks = 0
        self.setup_time_s = time.perf_counter() - t0

    # ---------------------------------------------------------------------------------------------
    def step(self, q: np.ndarray, v: np.ndarray, refs: References, contact: ContactState) -> TickOutput:
        """One control tick at the Pinocchio state (q, v)."""
        t0 = time.perf_counter()
        terms = self.terms
        terms.update(q, v)
        obs = self.observer
        if obs is not None:
            obs.update(q, v)
            self._refs["r_obs"][:] = obs.r
            if not contact.stance.all():
                self._refs["obs_swing"][:] = obs.swing_acceleration(terms.M, terms.J_feet, contact.stance).T
        t1 = time.perf_counter()
        self._write_references(refs, contact)
        if self._per_tick_terms:
            ctx = TickContext(q, v, terms, refs, contact)
            for task in self._per_tick_terms:
                task.update(ctx, self.params)
        self.compiled()
        t2 = time.perf_counter()
        sol = self._solve(self.solver, self._x)
        ok = self._accepted(sol)
        if not ok and self.fallback:
            self.fallbacks += 1
            for backup in self.fallback:
                sol = self._solve(backup, None)
                ok = self._accepted(sol)
                if ok:
                    break
        t3 = time.perf_counter()
        if ok:
            x = sol.x
            self._x = x
            np.clip(self.A_tau @ x + self.c_tau, -self.robot.limits.effort, self.robot.limits.effort, out=self.tau)
            self._forces_from(x)
            status = "optimal"
        else:
            self.failures += 1
            status = sol.status if not sol.success else f"inaccurate (residual {sol.primal_residual:.2e})"
        if obs is not None:
            # S^T tau + J_st^T F_gr - J_c^T F_c equals M v_dot + h by (9)/(13) at the QP's optimum
            # (the torques are the actuated rows of the same expression)
            vdot = self._x[: self.robot.nv] if self._x is not None else np.zeros(self.robot.nv)
            obs.record_applied(pin.rnea(self.robot.model, obs.data, q, v, vdot))
        t4 = time.perf_counter()
        return TickOutput(
            self.tau, status, ok, self._tray, self._ground, sol,
            {"terms": t1 - t0, "build": t2 - t1, "solve": t3 - t2, "output": t4 - t3},
        )

    def _solve(self, solver: SolverAdapter, x0: np.ndarray | None) -> Solution:
        """Solve this tick's QP with ``solver``, its fixed variables substituted first unless the
        presolve is off or the adapter needs one QP size (its solution and residual are then those of
        the full QP: the reduced QP's rows are the full rows at the fixed values)."""
        pre = self.presolve
        if pre is None or solver.fixed_size:
            return solver.solve(self.qp, x0)
        sol = solver.solve(pre.reduce(self.qp), pre.restrict(x0))
        if sol.x is not None:
            sol.x = pre.expand(sol.x)
        return sol

    def _accepted(self, sol: Solution) -> bool:
        """A successful solve whose constraint violation is within ``residual_tol`` of the QP's scale
        (>= 1, so a residual within ``residual_tol`` itself passes without computing the scale)."""
        if not sol.success:
            return False
        tol = self.config.residual_tol
        return sol.primal_residual <= tol or sol.primal_residual <= tol * self.qp.scale()

    def _write_references(self, r: References, contact: ContactState) -> None:
        """Copy the planners' references and the contact mode into their parameter blocks."""
        P = self._refs
        P["com_ref"][:, 0], P["com_ref"][:, 1], P["com_ref"][:, 2] = r.com_pos, r.com_vel, r.com_acc
        P["base_quat_ref"][:] = r.base_quat
        P["base_w_ref"][:, 0], P["base_w_ref"][:, 1] = r.base_omega, r.base_omega_dot
        P["obj_ref"][:, 0], P["obj_ref"][:, 1], P["obj_ref"][:, 2] = r.obj_pos, r.obj_vel, r.obj_acc
        P["obj_quat_ref"][:] = r.obj_quat
        P["obj_w_ref"][:, 0], P["obj_w_ref"][:, 1] = r.obj_omega, r.obj_omega_dot
        P["foot_pos_ref"][:] = r.foot_pos.T
        P["foot_vel_ref"][:] = r.foot_vel.T
        P["foot_acc_ref"][:] = r.foot_acc.T
        P["stance"][:] = contact.stance
        P["f_min"][:] = contact.min_normal_force
        P["f_max"][:] = contact.max_normal_force

    def _forces_from(self, x: np.ndarray) -> None:
        L, cols = self.layout, self.layout.cols
        lam_gr = x[L.slice("lambda_gr")].reshape(4, cols)
        lam_b = x[L.slice("lambda_b")].reshape(4, cols)
        self._ground[:] = lam_gr @ self.cones.gen_gr.T
        self._tray[:] = lam_b @ self.cones.gen_b.T

    def contact_state(self, stance=None) -> ContactState:
        """A ContactState with the configured minimum normal force on stance feet."""
        st = np.ones(4, dtype=bool) if stance is None else np.asarray(stance, dtype=bool)
        return ContactState(st, np.where(st, self.config.min_normal_force, 0.0))
