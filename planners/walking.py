"""The walking planner: object trajectory -> CoM reference (+*), trot schedule, swing feet."""

from __future__ import annotations

import numpy as np

from robots.state import matrix_to_quat_wxyz, quat_wxyz_to_matrix
from wbc.estimate import StateEstimate
from wbc.references import N_FEET, REFERENCES, TIME_ONLY, ContactState, References

from .base import Planner
from .com_mpc import ComMPC
from .mpc_worker import ComMPCWorker
from .gait import TrotScheduler
from .object_path import ObjectTrajectory
from .swing import SwingTimes, swing_tables
from .terrain import TerrainFootholds

TABLE_COLUMNS = TIME_ONLY.stop
"""The leading entries of :attr:`References.vector` that depend on time only
(:data:`wbc.references.TIME_ONLY`: CoM, base orientation and rates, object {B})."""


class WalkingPlanner(Planner):
    """References for walking while carrying the object (paper IV-B).

    - Object: the planned trajectory (position, velocity, acceleration); the tray level with the
      start's heading, or tilted as the trajectory says (``ocp``). The CoM follows the position, not the tilt.
    - CoM: the object's reference composed with the initial object-to-CoM offset in x, y (the
      paper's "+*"; the heading is constant along this path); its height follows the object's dip
      down to at most ``com_drop`` below the start (a smooth saturation), the arm takes the rest.
    - Feet: the trot scheduler; a swing goes from the lift-off point to a foothold at the CoM
      reference of mid-stance after touchdown plus the foot's nominal offset, the start stance
      re-centred on the CoM (the arm at the -y end puts the start CoM 8 cm off the feet's centre;
      in diagonal support the CoM must be near both diagonals, the support segments, for the ZMP
      to stay on them, so the first steps move the feet under it), plus a Raibert term
      ``raibert_gain`` (v_com - v_ref) T_stance / 2; two cubic splines (lift, lower) of
      ``step_height``. The foothold's height is the lift-off height, or with ``foothold_height =
      "lowest_stance"`` the lower of that and the height of the lowest foot that stays down and
      touches: the controller does not know the blocks, so a foot that steps off one then aims for
      the ground the others stand on (aimed at its lift-off height it can stop on the block's rim,
      a stance foot in the air, and the robot tips over that corner); a foot that steps onto one
      touches down early either way. With a :class:`~planners.terrain.TerrainFootholds`
      (``planner.footholds = "terrain"``) the planner knows them: the foothold moves to the nearest
      point clear of the faces of the blocks beside it and inside the top of the one it stands on,
      and aims at the ground's height there.
    - With a :class:`~planners.com_mpc.ComMPC` (``planner.com = "mpc"``): the CoM's horizontal
      reference is the model-predictive plan, re-solved at its rate from the measured CoM over the
      contact sequence the scheduler forecasts, tracking the "+*" reference above; a swing's
      foothold is the plan's CoM at the mid-stance after touchdown plus the nominal offset (the plan
      starts from the measured state, so no Raibert term is added); the plan itself predicts the
      footholds of later swings at the reference CoM.
    - Each swing's landing is measured against its foothold (the horizontal distance at the tick
      the schedule puts the foot down: :attr:`touchdown_errors`; the run summary's
      ``planner.touchdown_error_median_m`` and ``_max_m``).

    Everything that depends on time only (object and CoM references) is tabulated at every control
    tick when the plan starts (:meth:`reset`); each swing is tabulated when it starts. A tick then
    copies rows.
    """

    name = "walking"

    def __init__(self, trajectory: ObjectTrajectory, scheduler: TrotScheduler, dt: float, step_height: float = 0.05,
                 com_drop: float = 0.05, raibert_gain: float = 0.5, settle_s: float = 2.0,
                 com_mpc: ComMPC | None = None, foothold_height: str = "lift_off",
                 terrain: TerrainFootholds | None = None) -> None:
        self.traj = trajectory
        self.gait = scheduler
        self.gait.stop_s = trajectory.duration
        self.dt = dt
        self.step_height, self.com_drop, self.raibert_gain = step_height, com_drop, raibert_gain
        self.settle_s = settle_s
        self.aim_lowest = foothold_height == "lowest_stance"
        self.terrain = terrain
        self.planning_time_s = trajectory.planning_time_s
        self.refs = References()
        self._feet = self.refs.vector[REFERENCES.span("foot_pos_ref", "foot_acc_ref")].reshape(3, N_FEET, 3)
        """The feet's references as one view (position, velocity, acceleration; foot; xyz)."""
        self._swing_key: tuple | None = None
        self._swing_tab: dict[int, np.ndarray] = {}  # foot -> its swing's (tick, pos/vel/acc, xyz) rows
        self._times: SwingTimes | None = None
        self._stance_prev = [True] * N_FEET
        self.gait_timing = None
        """The trot's timing as fitted to the speed (planners.gait_limits.GaitTiming), when known."""
        self.mpc = com_mpc
        self._mpc_in_worker = isinstance(com_mpc, ComMPCWorker)
        self._plan: tuple[float, np.ndarray, np.ndarray, np.ndarray] | None = None  # t0, C, V, A of the plan in force
        self._replan_t: float | None = None  # the last re-plan tick
        self._pending_t: float | None = None  # the state time of the request a worker is solving
        self._targets = np.zeros((4, 3))  # each foot's foothold of its last swing
        self.touchdown_errors: list[float] = []
        """Horizontal distance (m) from each landed foot to the foothold its swing aimed at."""

    @property
    def duration(self) -> float:
        return self.traj.duration

    def reset(self, estimate: StateEstimate) -> None:
        self.z_obj0 = float(estimate.obj_pos[2])
        self.offset = estimate.com - estimate.obj_pos
        self.com_z0 = float(estimate.com[2])
        self.nominal = estimate.feet - estimate.feet.mean(axis=0)  # the start stance, centred on the CoM
        self.nominal[:, 2] = 0.0
        self.touchdown_errors.clear()
        if self._mpc_in_worker:
            self.mpc.start()
        if self.terrain is not None:  # the foot frame's height above the ground it stands on
            self.foot_z0 = float(np.median(estimate.feet[:, 2] - self.terrain.map.height(estimate.feet[:, :2])))
        r = self.refs
        r.base_quat[:] = estimate.base_quat_wxyz()
        r.obj_quat[:] = estimate.obj_quat_wxyz()
        r.foot_pos[:] = estimate.feet
        self.R_obj0 = quat_wxyz_to_matrix(r.obj_quat)
        n = int(np.ceil((self.traj.duration + self.settle_s) / self.dt)) + 2
        self.table = self._tabulate(np.arange(n) * self.dt)

    def _tabulate(self, ts: np.ndarray) -> np.ndarray:
        """Rows of the time-only references (:data:`TABLE_COLUMNS` wide) at the times ``ts``."""
        P, V, A = self.traj.sample_at(ts)
        tab = np.zeros((ts.size, TABLE_COLUMNS))
        com = REFERENCES.columns(tab, "com_ref")
        com[:, 0], com[:, 1], com[:, 2] = self.com_reference(P, V, A)
        tab[:, REFERENCES.slice("base_quat_ref")] = self.refs.base_quat
        obj = REFERENCES.columns(tab, "obj_ref")
        obj[:, 0], obj[:, 1], obj[:, 2] = P, V, A
        quat = REFERENCES.slice("obj_quat_ref")
        tab[:, quat] = self.refs.obj_quat
        if self.traj.tilts:
            R, W, WD = self.traj.tilt_at(ts)
            tab[:, quat] = [matrix_to_quat_wxyz(Rk @ self.R_obj0) for Rk in R]
            w = REFERENCES.columns(tab, "obj_w_ref")
            w[:, 0], w[:, 1] = W, WD
        return tab

    def com_reference(self, P: np.ndarray, V: np.ndarray, A: np.ndarray):
        """CoM positions, velocities, accelerations (T x 3 each) for the object references P, V, A."""
        C, CV, CA = P + self.offset, V.copy(), A.copy()
        D = self.com_drop
        if D > 0:
            th = np.tanh((self.z_obj0 - P[:, 2]) / D)  # how far the object is below its start, saturated
            dth = 1.0 - th**2
            C[:, 2] = self.com_z0 - D * th
            CV[:, 2] = dth * V[:, 2]
            CA[:, 2] = dth * A[:, 2] - 2.0 * th * dth * V[:, 2] ** 2 / D
        else:
            C[:, 2], CV[:, 2], CA[:, 2] = self.com_z0, 0.0, 0.0
        return C, CV, CA

    def _start_swing(self, estimate: StateEstimate, pair: tuple[int, int], start: float) -> None:
        """Tabulate the swing of ``pair`` starting at ``start`` (nominal length plus the extension)."""
        g = self.gait
        t_mid = start + g.swing_s + g.stance_s / 2.0
        P, V, A = self.traj.sample_one(t_mid)
        c_mid = self.com_reference(P, V, A)[0][0]
        com_vel_ref = self.refs.com_vel  # this tick's
        times = self._swing_times(g.swing_s, int(np.ceil((g.swing_s + g.max_extension_s) / self.dt)) + 2)
        planned = self._planned_com(t_mid)
        staying = [j for j in range(4) if j not in pair and estimate.foot_contact[j]] if self.aim_lowest else []
        lowest = estimate.feet[staying, 2].min() if staying else np.inf  # of the feet that stay down
        targets = c_mid + self.nominal[list(pair)]
        if planned is None:
            targets[:, :2] += self.raibert_gain * (estimate.com_vel[:2] - com_vel_ref[:2]) * g.stance_s / 2.0
        else:
            targets[:, :2] = planned[0] + self.nominal[list(pair), :2]
        chosen = self.terrain.choose_many(targets[:, :2]) if self.terrain is not None else None
        for row, i in enumerate(pair):
            target = targets[row]
            if chosen is None:
                target[2] = min(estimate.feet[i, 2], lowest)
            else:
                target[:2], ground = chosen[row]
                target[2] = ground + self.foot_z0
            self._targets[i] = target
        tables = swing_tables(estimate.feet[list(pair)], targets, self.step_height, g.swing_s, times.ts, times=times)
        for row, i in enumerate(pair):
            self._swing_tab[i] = tables[row]
        self._swing_key = (pair, start)

    def _swing_times(self, swing_s: float, samples: int) -> SwingTimes:
        """The swing's sample times (one per tick, past the nominal end by the longest extension)
        and what depends on them alone, made again only when the swing's length changes."""
        times = self._times
        if times is None or times.T != swing_s or times.ts.size != samples:
            times = self._times = SwingTimes(swing_s, np.arange(samples) * self.dt)
        return times

    def _rows(self, ts: np.ndarray) -> np.ndarray:
        return self.table[np.minimum(np.rint(ts / self.dt).astype(int), len(self.table) - 1)]

    def _solve_mpc(self, estimate: StateEstimate, contact: ContactState) -> None:
        """Re-plan the CoM over the horizon from the measured CoM (the knots start now). With the
        MPC in a worker (:class:`~planners.mpc_worker.ComMPCWorker`) this tick's request is sent and
        the plan of the previous one (one re-plan period old) is taken; the first is waited for."""
        t = estimate.t
        inputs = self._mpc_inputs(estimate, contact)
        if self._mpc_in_worker:
            if self._plan is None and self._pending_t is None:  # the first plan: waited for
                plan, t0 = self.mpc.solve(*inputs), t
            else:
                plan, t0 = (self.mpc.result(), self._pending_t) if self._pending_t is not None else (None, t)
                self.mpc.submit(*inputs)
                self._pending_t = t
        else:
            plan, t0 = self.mpc.solve(*inputs), t
        self._replan_t = t
        if plan is not None:
            self._plan = (t0, *plan)

    def _mpc_inputs(self, estimate: StateEstimate, contact: ContactState) -> tuple:
        """The inputs of a re-plan at ``estimate``'s time (:meth:`ComMPC.solve`'s arguments)."""
        o, t = self.mpc.opt, estimate.t
        N, h = o.knots, o.dt
        starts = t + np.arange(N) * h
        now, ends = self._rows(starts), self._rows(starts + h)
        down = contact.stance & estimate.foot_contact
        ground = float(estimate.feet[down, 2].mean()) if down.any() else float(estimate.feet[:, 2].min())
        stance = np.ones((N, 4), dtype=bool)
        feet = np.repeat(estimate.feet[None, :, :2], N, axis=0)
        later = []  # (foot, its first knot after touchdown, its mid-stance time)
        swings = self.gait.forecast(t, starts[-1] + h)
        # the first knot at or after each lift-off and touchdown (the knots' times are sorted)
        edges = np.searchsorted(starts, [x for _, lift, land in swings for x in (lift, land)]).tolist() if swings else []
        for (i, lift, land), first_up, first_down in zip(swings, edges[::2], edges[1::2]):
            stance[first_up:first_down, i] = False
            if land > starts[-1]:  # it lands after the last knot
                continue
            if lift <= t:  # swinging now: its foothold is tabulated
                feet[first_down:, i] = self._targets[i, :2]
            else:
                later.append((i, first_down, land + self.gait.stance_s / 2.0))
        if later:  # a later swing, predicted at the reference CoM of its mid-stance (predicted from
            # the last plan instead, the default course slips more: results/README.md, planners)
            coms = REFERENCES.columns(self._rows(np.array([mid for _, _, mid in later])), "com_ref")[:, 0, :2]
            for (i, first_down, _), com in zip(later, coms):
                feet[first_down:, i] = com + self.nominal[i, :2]
        com_now, com_end = REFERENCES.columns(now, "com_ref"), REFERENCES.columns(ends, "com_ref")
        obj_now = REFERENCES.columns(now, "obj_ref")
        obj = np.column_stack([obj_now[:, 0, :2], obj_now[:, 0, 2] - ground])
        return (estimate.com[:2], estimate.com_vel[:2], com_end[:, 0, :2], com_end[:, 1, :2], com_now[:, 2, :2],
                com_now[:, 0, 2] - ground, obj, obj_now[:, 2], feet, stance)

    def _planned_com(self, t: float):
        """The last MPC plan's CoM (position, velocity, acceleration; 2 each) at time t, or None
        (no MPC, no plan yet, or t past its horizon)."""
        if self._plan is None:
            return None
        t0, C, V, A = self._plan
        h = self.mpc.opt.dt
        k = int((t - t0 + 1e-9) // h)
        if not 0 <= k < len(C):
            return None
        s = t - t0 - k * h
        return C[k] + s * V[k] + 0.5 * s * s * A[k], V[k] + s * A[k], A[k]

    def update(self, estimate: StateEstimate) -> tuple[References, ContactState]:
        t = estimate.t
        r = self.refs
        k = int(round(t / self.dt))
        r.vector[:TABLE_COLUMNS] = self.table[min(k, len(self.table) - 1)]
        gait = self.gait
        contact = gait.update(t, estimate.foot_contact)
        stance = gait.stance_flags
        pair = gait.swing_pair
        if pair is not None:
            if self._swing_key != (pair, gait.swing_start):
                self._start_swing(estimate, pair, gait.swing_start)
            j = int(round((t - gait.swing_start) / self.dt))
            for i in pair:
                if not stance[i]:
                    tab = self._swing_tab[i]
                    self._feet[:, i] = tab[min(j, len(tab) - 1)]
        prev, self._stance_prev = self._stance_prev, stance
        if stance != prev and any(s and not p for s, p in zip(stance, prev)):
            landed = contact.stance & ~np.array(prev)  # a stance foot's reference is where it stands, at rest
            r.foot_pos[landed] = estimate.feet[landed]
            r.foot_vel[landed] = 0.0
            r.foot_acc[landed] = 0.0
            miss = estimate.feet[landed, :2] - self._targets[landed, :2]  # a foot lands only after a swing
            self.touchdown_errors.extend(np.hypot(miss[:, 0], miss[:, 1]).tolist())
        if self.mpc is not None:
            last = self._replan_t if self._mpc_in_worker else (self._plan[0] if self._plan is not None else None)
            if last is None or t - last >= 1.0 / self.mpc.opt.rate_hz - 0.5 * self.dt:
                self._solve_mpc(estimate, contact)
            planned = self._planned_com(t)
            if planned is not None:
                r.com_pos[:2], r.com_vel[:2], r.com_acc[:2] = planned
        return r, contact

    def describe(self) -> dict:
        out = {**super().describe(), "early_touchdowns": self.gait.early_touchdowns, "late_touchdowns": self.gait.late_touchdowns,
               "stance_s": self.gait.stance_s, "swing_s": self.gait.swing_s}
        if self.touchdown_errors:
            e = np.asarray(self.touchdown_errors)
            out.update(touchdown_error_median_m=float(np.median(e)), touchdown_error_max_m=float(e.max()))
        if self.mpc is not None:
            out.update(self.mpc.stats())
        if self.terrain is not None:
            out.update(footholds_moved=self.terrain.moved, footholds_unsafe=self.terrain.unsafe)
        if self.gait_timing is not None:
            out.update(gait_adapted=self.gait_timing.adapted, peak_swing_joint_speed_estimate=self.gait_timing.peak_joint_speed)
        return out
