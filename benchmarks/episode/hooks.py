"""Per-tick hooks: how a tool sees every tick of an episode without replacing any method.

A hook is any callable taking a :class:`TickInfo`; pass a list as ``run_episode(cfg, hooks=[...])``.
It is called once per control tick, after the controller's torques have been written to the
simulator and the tick's log row recorded, before the simulator steps: everything in the
:class:`TickInfo` is this tick's (the state the controller saw, its references, its QP and its
output). The time a hook takes is outside the tick's timings but inside the loop's wall time. The
same :class:`TickInfo` object is passed every tick, updated in place (copy what you keep). With no
hook registered the loop does not build it.

A hook may also have ``start(episode)`` (called once before the first tick) and
``finish(summary)`` (called once with the run's summary); both are optional.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import mujoco

    from wbc.controller import ControlOutput
    from wbc.estimate import StateEstimate
    from wbc.references import ContactState, References


@dataclass
class TickInfo:
    """What a hook receives: ``k`` (tick index), ``t`` (s), the ``estimate`` (this tick's measured
    state and robot terms), the planner's ``refs`` and ``contact``, the controller's ``output``, the
    ``controller`` itself (a :class:`~wbc.controller.WholeBodyController` has ``qp``, this tick's QP
    data), and the simulator's ``data`` (MuJoCo's MjData before the step)."""

    k: int = 0
    t: float = 0.0
    estimate: "StateEstimate | None" = None
    refs: "References | None" = None
    contact: "ContactState | None" = None
    output: "ControlOutput | None" = None
    controller: Any = None
    data: "mujoco.MjData | None" = None


TickHook = Callable[[TickInfo], None]


@dataclass
class QPRecorder:
    """Keeps a copy of the controller's QP data (and the tick, the output's status and solve time)
    every ``every`` ticks, or at the ticks in ``ticks`` when given."""

    every: int = 1
    ticks: set[int] | None = None
    qps: list = field(default_factory=list)
    index: list[int] = field(default_factory=list)
    status: list[bool] = field(default_factory=list)
    solve_s: list[float] = field(default_factory=list)

    def __call__(self, info: TickInfo) -> None:
        if (info.k in self.ticks) if self.ticks is not None else (info.k % self.every == 0):
            self.qps.append(info.controller.qp.copy())
            self.index.append(info.k)
            self.status.append(bool(info.output.success))
            self.solve_s.append(float(info.output.solve_time_s))


@dataclass
class QPExporter:
    """Saves the QPs of ``count`` ticks spread evenly over the run as qpsolvers ``Problem`` files
    ``directory/tick<k>.npz`` (see :mod:`benchmarks.measure.qp_testset`); exact cones are not QPs
    and are skipped. The tick set is chosen at ``start`` from the episode's length."""

    count: int
    directory: str | Path
    written: list[Path] = field(default_factory=list)
    _ticks: set[int] = field(default_factory=set)

    def start(self, episode) -> None:
        n = episode.n_ticks
        self._ticks = set(np.linspace(0, n - 1, self.count + 2)[1:-1].round().astype(int).tolist()) if self.count > 0 else set()
        Path(self.directory).mkdir(parents=True, exist_ok=True)

    def __call__(self, info: TickInfo) -> None:
        if info.k not in self._ticks:
            return
        from wbc.solvers.qpsolvers_backend import to_qpsolvers_problem

        qp = info.controller.qp
        if qp.b_soc.size:
            return
        path = Path(self.directory) / f"tick{info.k:06d}.npz"
        to_qpsolvers_problem(qp).save(str(path))
        self.written.append(path)


@dataclass
class QPConflicts:
    """A hook: at each tick whose QP was not solved but the solver returned a compromise point
    (ALGLIB's AUL on an infeasible QP: ``Solution.relaxed_x``), which rows that point violates,
    grouped by the task that made them (``QPBuilder.row_origins``) with the largest violation of
    each group: when, and which rows of the QP conflict. Keeps the first ``limit`` such ticks in
    :attr:`events` (``t``, ``k``, ``violated``: (group, violation) largest first)."""

    limit: int = 50
    rel_tol: float = 1e-6
    """A row counts as violated beyond this fraction of the QP's scale (QPData.scale)."""
    events: list = field(default_factory=list)

    def __call__(self, info: TickInfo) -> None:
        out, ctl = info.output, info.controller
        sol = getattr(ctl, "last_solution", None)
        if out.success or sol is None or sol.relaxed_x is None or len(self.events) >= self.limit:
            return
        x, qp = sol.relaxed_x, ctl.qp
        eq, ineq, bounds = ctl.builder.row_origins()
        a = qp.A_in @ x
        residuals = (
            (eq, np.abs(qp.A_eq @ x - qp.b_eq), "equality"),
            (ineq, np.maximum(np.maximum(qp.l_in - a, a - qp.u_in), 0.0), "inequality"),
            (bounds, np.maximum(np.maximum(qp.lbz - x, x - qp.ubz), 0.0), "bound"),
        )
        tol = self.rel_tol * qp.scale()
        worst: dict[str, float] = {}
        for origins, r, kind in residuals:
            for origin, v in zip(origins, r):
                if v > tol:
                    key = f"{origin or 'untagged'} {kind}"
                    worst[key] = max(worst.get(key, 0.0), float(v))
        self.events.append({"t": info.t, "k": info.k, "violated": sorted(worst.items(), key=lambda kv: -kv[1])})
