"""The whole-body controller: robot terms -> QP data (CasADi) -> solver -> joint torques, per tick.

Three ways through a tick, the same QP and the same torques:

- ``structured`` (``controller.tick``; the default for DAQP with compiled functions): the compiled
  QP function, then DAQP on the QP's least-distance form built with the Hessian's block structure
  (:mod:`wbc.solvers.structured_daqp`, C over the QP function's buffers), then the compiled torques,
  forces and observer update at the solution; about half the solve time of DAQP's own set-up, the
  same solution to DAQP's tolerance;
- ``fused``: one compiled call evaluates the QP data, solves them with DAQP inside the same CasADi
  graph (its daqp conic, DAQP's own dense set-up) and returns the torques, the QP's forces, the
  observer's next state and the solution's constraint violation;
- ``staged``: the compiled (or VM) QP function, then the solver's adapter
  (:mod:`wbc.solvers`), then the torques in NumPy.

A failed or inaccurate solve (violation above ``residual_tol`` of the QP's scale) never stops a run:
under ``on_failure = "fallback"`` each of ``fallback_solvers`` re-solves the same QP data (in the
fused path: the data the failed call wrote), then the last torques are held.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Protocol

import casadi as ca
import numpy as np

from robots import ObjectSpec, Robot

from .codegen import BufferedFunction, daqp_link, resolve_mode
from .cones import columns_per_contact
from .config import ControllerConfig
from .estimate import StateEstimate
from .gains import gain_scale
from .observer import MomentumObserver
from .params import Params
from .qp_builder import QPBuilder, VariableLayout
from .references import CONTACTS, N_FEET, REFERENCES, ContactState, References
from .robot_terms import TermVector, make_robot_terms
from .solvers import QPData, Solution, SolverAdapter, make_solver
from .solvers.casadi_conic import conic_options
from .solvers.settings import backend_options, profile
from .solvers.structured_daqp import StructuredDaqp, StructuredTick
from .tasks import (
    CentroidalWrench,
    FloatingBaseDynamics,
    FootContacts,
    FrictionCones,
    JointLimitBounds,
    ObjectTask,
    QPTask,
    Regularization,
    Symbols,
    TickContext,
    TorqueLimits,
)


def _split(flat: np.ndarray, f: ca.Function) -> list[np.ndarray]:
    """``flat`` cut into consecutive views, one of each output of ``f`` (its nonzeros)."""
    ends = np.cumsum([f.nnz_out(i) for i in range(f.n_out())])
    return [flat[a:b] for a, b in zip([0, *ends[:-1]], ends)]


@dataclass
class ControlOutput:
    """One tick's result: torques (Pinocchio joint order), whether the QP was solved and how, the
    QP's tray-on-object forces at the cube's vertices (4 x 3, tray frame) and ground forces (4 x 3,
    {W}) when the controller has them, and the solve stage's wall time (s)."""

    tau: np.ndarray
    success: bool = True
    status: str = "optimal"
    tray_forces: np.ndarray | None = None
    ground_forces: np.ndarray | None = None
    solve_time_s: float = 0.0
    """Wall time of the solve stage (s): the whole compiled call in the fused tick, the QP function
    and the solver's adapter otherwise."""
    raw_solve_time_s: float = float("nan")
    """The solver's own time for this tick's solve as it reports it (s; nan when unknown: the fused tick)."""
    fallback: bool = False
    base_force_estimate: np.ndarray | None = None
    """An estimate of an external force at the trunk ({W}), when the controller has an observer."""


class Controller(Protocol):
    """What the episode loop drives (see ``run_episode(controller=...)``).

    ``reset(estimate)`` is called once at t = 0, ``step(estimate, refs, contact)`` every control tick
    with this tick's :class:`~wbc.estimate.StateEstimate`, the planner's
    :class:`~wbc.references.References` and :class:`~wbc.references.ContactState`; it returns a
    :class:`ControlOutput` whose ``tau`` (nj torques, Pinocchio's joint order) the loop applies.
    """

    name: str

    def reset(self, estimate: StateEstimate) -> None: ...

    def step(self, estimate: StateEstimate, refs: References, contact: ContactState) -> ControlOutput: ...


class WholeBodyController:
    """Build once from a :class:`ControllerConfig`, then call :meth:`step` every control tick.

    ``terms``: the robot-term object the loop's state estimate fills (bound to the compiled function's
    input, no copy); by default the controller makes its own. ``tasks``: user
    :class:`~wbc.tasks.QPTask` pieces (costs or constraints) added to the QP before compilation,
    e.g. a :class:`~wbc.tasks.PostureTask`. The robot model is not changed.
    """

    name = "wbc"

    def __init__(self, robot: Robot, config: ControllerConfig | None = None, obj: ObjectSpec | None = None, *,
                 terms: TermVector | None = None, tasks: list[QPTask] | tuple[QPTask, ...] = ()) -> None:
        t0 = time.perf_counter()
        self.config = cfg = (config or ControllerConfig()).validate()
        self.obj = obj or ObjectSpec(side=robot.object_side)
        self.robot = robot
        self.dt = 1.0 / cfg.rate_hz
        exact = cfg.cone == "exact"
        self.gain_scale = gain_scale(robot)
        self.terms = terms if terms is not None else make_robot_terms(robot, cfg.terms, cfg.codegen)
        self.layout = VariableLayout(nv=robot.nv, n_feet=N_FEET, n_tray=4, cols=columns_per_contact(cfg.cone, cfg.cone_edges))
        builder = QPBuilder(self.layout)
        sym = Symbols(builder, robot)
        self.observer = MomentumObserver(cfg.observer_gain, self.dt) if cfg.observer else None
        if self.observer is not None:
            self.observer.build(builder, sym, robot)
        self.cones = FrictionCones(cfg.cone, cfg.cone_edges, self.obj.friction, cfg.ground_friction)
        self.tasks: list[QPTask] = [
            FloatingBaseDynamics(),
            TorqueLimits(robot.limits.effort),
            FootContacts(cfg.kp_swing, cfg.kd_swing, cfg.w_swing, cfg.kd_stance),
            self.cones,
            CentroidalWrench(robot.mass, self._scaled(cfg.kp_com, cfg.kp_base), self._scaled(cfg.kd_com, cfg.kd_base), cfg.q_com),
            ObjectTask(cfg.object_task, self.obj.mass, self.obj.inertia, cfg.kp_object, cfg.kd_object,
                       cfg.q_object if cfg.object_task != "consistent" else cfg.q_object_acc),
            JointLimitBounds(robot.limits, robot.leg_of_joint, cfg.joint_limit_horizon, cfg.joint_brake_acc),
            Regularization(cfg.w_acc, cfg.w_force),
            *tasks,
        ]
        for task in self.tasks:
            builder.origin = task.name
            task.build(builder, sym)
        builder.origin = ""
        builder.add_linear_map("tray_forces", ca.vec(sym.F_c))
        builder.add_linear_map("ground_forces", ca.vec(sym.F_gr))
        self.builder, self.symbols = builder, sym
        mode = resolve_mode(cfg.codegen)
        auto_daqp = cfg.tick == "auto" and cfg.solver == "daqp" and mode == "jit"
        self.fused = cfg.tick == "fused"
        self.structured: StructuredDaqp | None = None
        p = np.zeros(builder.n_params)
        self.post_function = f = builder.post_function(self._post_outputs)
        self._x = np.zeros(self.layout.size)
        self._post_flat = np.zeros(sum(f.nnz_out(i) for i in range(f.n_out())))  # every output, one after another
        self.post = BufferedFunction(f, mode, inputs=[self.terms.vector, p, self._x], outputs=_split(self._post_flat, f),
                                     background=True)  # compiles beside the QP function (else the first tick waits for it)
        if self.fused:
            self.function = builder.tick_function("daqp", conic_options("daqp", cfg.solver_settings), self.post_function)
            self.compiled = BufferedFunction(self.function, mode, inputs=[self.terms.vector, p], link=daqp_link())
        else:
            self.function = builder.qp_function()
            self.compiled = BufferedFunction(self.function, mode, inputs=[self.terms.vector, p])
        if cfg.tick == "structured" or auto_daqp:
            opts = backend_options("daqp", cfg.solver_settings)
            self._x_new = np.zeros(self.layout.size)
            self.structured = StructuredDaqp(
                builder.hessian_sparsity(), self.compiled.output_buffer("lba").size,
                {k: self.compiled.output_buffer(k) for k in ("H", "g", "A", "lba", "uba", "lbz", "ubz")}, self._x_new,
                opts.get("primal_tol"), opts.get("iter_limit", profile(cfg.solver_settings).max_iter))
        self.params = Params(builder.params, p)
        self.params["half_side"][:] = self.obj.side / 2.0
        self._p_refs = self.params.span(REFERENCES)
        self._p_contact = self.params.span(CONTACTS)
        for task in self.tasks:
            task.setup(self.params)
        if self.observer is not None:
            self.observer.setup(self.params)
        self._per_tick = [t for t in self.tasks if type(t).update is not QPTask.update]
        self._ctx = TickContext(self.terms, None, None, None)
        self._bind_outputs()
        self._tick: StructuredTick | None = None
        self._tick_pending = self.structured is not None  # made at the first step (the post function compiles meanwhile)
        self.solver = make_solver(cfg.solver, soc=exact, settings=cfg.solver_settings)
        self.fallback: list[SolverAdapter] = [make_solver(n, soc=exact, settings=cfg.solver_settings) for n in cfg.fallbacks]
        self._have_x = False
        self.last_solution: Solution | None = None
        """The staged tick's last solve (its ``relaxed_x`` when it failed with a compromise point)."""
        self.out = ControlOutput(self.tau, tray_forces=self.tray_forces, ground_forces=self.ground_forces,
                                 base_force_estimate=self.obs_base_force if self.observer is not None else None)
        self.failures = 0
        self.fallbacks = 0
        self.setup_time_s = time.perf_counter() - t0

    # -- build ------------------------------------------------------------------------------------
    def _scaled(self, com: list, base: list) -> list:
        """CoM and base-orientation gains of the config carried to this robot (:mod:`wbc.gains`)."""
        s = self.gain_scale
        return [s.mass * k for k in com] + [s.inertia * k for k in base]

    def _post_outputs(self, maps: dict[str, ca.SX], inputs: list[ca.SX]) -> dict[str, ca.SX]:
        """What follows from a solution x: torques (clipped to the limits), the QP's forces and the
        observer's next integral (paper IV-C.4: the torques are the actuated rows of (9)/(13))."""
        limit = ca.DM(self.robot.limits.effort)
        out = {
            "tau": ca.fmin(ca.fmax(maps["tau"], -limit), limit),
            "tray_forces_x": maps["tray_forces"],
            "ground_forces_x": maps["ground_forces"],
        }
        if self.observer is not None:
            blk = self.builder.params["obs_int"]
            p = inputs[1]
            out["obs_int_next"] = p[blk.offset : blk.offset + blk.size] + self.dt * maps["obs_rate"]
        return out

    def _bind_outputs(self) -> None:
        """The QP data as views of the compiled function's output buffers (evaluating refreshes them).
        The torques and forces a tick applies are views of the fused call's outputs (fused) or arrays
        of their own (staged); the post function evaluates them for any other solution."""
        o = {n: self.compiled.output(n) for n in self.compiled.names_out}
        me = self.builder.n_eq
        A, lba, uba = o["A"], o["lba"], o["uba"]
        self.qp = QPData(o["H"], o["g"], A[:me], lba[:me], A[me:], lba[me:], uba[me:], o["lbz"], o["ubz"], o["A_soc"], o["b_soc"])
        self.obs_base_force = o.get("obs_base_force", np.zeros(3))
        self._post_out = {n: self.post.output(n) for n in self.post.names_out}
        if self.fused:
            self._x_out, self._violation = o["x"], o["violation"]
            applied = {k: o[k] for k in self._post_out}
            self._copies = [(applied[k], v) for k, v in self._post_out.items()]
        else:  # laid out as the post function's outputs: applying a solution is one copy
            flat = self._applied_flat = np.zeros_like(self._post_flat)
            applied = dict(zip(self.post.names_out, _split(flat, self.post_function)))
            self._copies = [(flat, self._post_flat)]
        self._applied = applied
        self.tau = applied["tau"]
        self.tray_forces = applied["tray_forces_x"].reshape(4, 3)
        self.ground_forces = applied["ground_forces_x"].reshape(4, 3)
        self._obs_int = self.params["obs_int"] if self.observer is not None else None

    # -- run ----------------------------------------------------------------------------------------
    def reset(self, estimate: StateEstimate) -> None:
        """Start at ``estimate``'s state: the observer's momentum reference, no previous solution."""
        self._sync_terms(estimate)
        if self.observer is not None:
            self.observer.reset(self.params, self.terms)
        self._have_x = False
        self._x[:] = 0.0

    def _sync_terms(self, estimate: StateEstimate) -> None:
        if estimate.terms is not self.terms:  # a caller's own estimate: copy its terms in
            self.terms.vector[:] = estimate.terms.vector

    def step(self, estimate: StateEstimate, refs: References, contact: ContactState) -> ControlOutput:
        """One control tick at ``estimate``'s state with the planner's references and contact mode."""
        t0 = time.perf_counter()
        self._sync_terms(estimate)
        self._p_refs[:] = refs.vector
        self._p_contact[:] = contact.packed()
        if self._per_tick:
            ctx = self._ctx  # one context, its fields this tick's
            ctx.terms, ctx.refs, ctx.contact, ctx.foot_contact = estimate.terms, refs, contact, estimate.foot_contact
            for task in self._per_tick:
                task.update(ctx, self.params)
        out = self.out
        out.fallback = False
        if self.fused:
            ok = self.compiled() == 0 and self._within_tolerance(float(self._violation[0]))
            if ok:
                self._x[:] = self._x_out
                self._have_x = True
                if self._obs_int is not None:
                    self._obs_int[:] = self._applied["obs_int_next"]
                status = "optimal"
            else:
                ok, status = self._fallback(Solution(None, "daqp failed in the fused tick", False, 0.0, solver="daqp"))
        elif self.structured is not None:
            if self._tick_pending:
                self._tick, self._tick_pending = self._structured_tick(), False
            code = self._tick(self.config.residual_tol) if self._tick is not None else self._solve_structured()
            ok = code == 0
            if code == 1 and self._within_tolerance(self.structured.violation):
                self._x[:] = self._x_new
                self._apply_solution()
                ok = True
            if ok:
                self._have_x = True
                status = "optimal"
            else:
                ok, status = self._fallback(Solution(None, f"daqp failed in the structured tick (exit {self.structured.exitflag})",
                                                     False, 0.0, solver="daqp"))
                if not ok:
                    self._advance_observer()
        else:
            self.compiled()
            sol = self.last_solution = self.solver.solve(self.qp, self._x if self._have_x else None)
            out.raw_solve_time_s = sol.solve_time_s
            if self._accepted(sol):
                ok, status = True, sol.status
                self._x[:] = sol.x
                self._have_x = True
                self._apply_solution()
            else:  # a fallback that succeeds has applied its own solution
                ok, status = self._fallback(sol)
                if not ok and self.config.on_failure == "apply" and sol.relaxed_x is not None:
                    self._x[:] = sol.relaxed_x  # the solver's compromise, applied; the tick stays a failure
                    self._have_x = True
                    self._apply_solution()
                    status = f"{status} (applied)"
                elif not ok:
                    self._advance_observer()
        if not ok:
            self.failures += 1
        out.success, out.status = ok, status
        out.solve_time_s = time.perf_counter() - t0
        return out

    def _structured_tick(self) -> StructuredTick | None:
        """The QP function, the structured solve and the post function as one C call (JIT mode)."""
        qp, post = self.compiled.native(), self.post.native()
        if qp is None or post is None:
            return None
        return StructuredTick(self.structured, qp, post, self._x, self._applied_flat, self._post_flat, self._obs_int,
                              self._post_out.get("obs_int_next"))

    def _solve_structured(self) -> int:
        """The structured tick's QP data and solve by two calls: 1 solved (not applied), 2 not solved."""
        self.compiled()
        return 2 if self.structured() != 0 else 1

    def _fallback(self, failed: Solution) -> tuple[bool, str]:
        """Re-solve the same QP data with each fallback solver; on success apply that solution."""
        if self.fallback:
            self.fallbacks += 1
            self.out.fallback = True
            for backup in self.fallback:
                sol = backup.solve(self.qp, None)
                if self._accepted(sol):
                    self._x[:] = sol.x
                    self._have_x = True
                    self._apply_solution()
                    return True, f"{sol.status} ({backup.name} after {failed.solver}: {failed.status})"
                failed = sol
        if self.fused:  # hold: the torques keep their last values; the observer integrates on
            self._advance_observer()
        status = failed.status if not failed.success else f"inaccurate (residual {failed.primal_residual:.2e})"
        return False, status

    def _within_tolerance(self, violation: float) -> bool:
        """A violation within ``residual_tol`` of the QP's scale (>= 1: within the tolerance itself
        passes without computing the scale)."""
        tol = self.config.residual_tol
        return violation <= tol or violation <= tol * self.qp.scale()

    def _accepted(self, sol: Solution) -> bool:
        return sol.success and self._within_tolerance(sol.primal_residual)

    def _apply_solution(self) -> None:
        """Torques, forces and the observer's next state at the solution in ``self._x`` (the post function)."""
        self.post()
        for applied, computed in self._copies:
            applied[:] = computed
        if self._obs_int is not None:
            self._obs_int[:] = self._post_out["obs_int_next"]

    def _advance_observer(self) -> None:
        """A tick without a new solution (the torques are held): the observer integrates with the last
        accepted solution at this tick's terms."""
        if self._obs_int is not None:
            self.post()
            self._obs_int[:] = self._post_out["obs_int_next"]

    def describe(self) -> dict:
        """What the run summary records about the controller."""
        return {
            "name": self.name, "solver": self.config.solver, "solver_settings": self.config.solver_settings,
            "solver_targets": profile(self.config.solver_settings).describe(),
            "solver_options": self.solver.describe() if hasattr(self.solver, "describe") else {},
            "tick": "fused" if self.fused else "structured" if self.structured is not None else "staged",
            "codegen": self.compiled.mode, "compile_s": self.compiled.compile_time_s, "variables": self.layout.size,
            "rows": int(self.qp.b_eq.size + self.qp.l_in.size), "fallback_solves": self.fallbacks, "qp_failures": self.failures,
            "gain_scale": {"mass": self.gain_scale.mass, "inertia": self.gain_scale.inertia},
        }

    def contact_state(self, stance=None, min_normal_force: float | None = None) -> ContactState:
        """A ContactState with a minimum normal force on the stance feet (default: 2 N)."""
        from .references import DEFAULT_MIN_NORMAL_FORCE

        st = np.ones(4, dtype=bool) if stance is None else np.asarray(stance, dtype=bool)
        f = DEFAULT_MIN_NORMAL_FORCE if min_normal_force is None else min_normal_force
        return ContactState(st, np.where(st, f, 0.0))
