"""A controller of one's own on this project's scenes and metrics: joint PD around the start posture.

Any object with ``reset(estimate)`` and ``step(estimate, refs, contact) -> ControlOutput`` can drive
an episode (the :class:`wbc.controller.Controller` protocol): pass it to
``benchmarks.episode.run_episode(cfg, controller=...)``, or name its factory in a config,
``controller.custom = "pd_standing:make"`` (the module importable, e.g. on ``PYTHONPATH``), which
also works in a campaign's ``[base]`` or ``[axes]``.

Per tick the loop hands the controller this tick's :class:`wbc.estimate.StateEstimate` (``q``, ``v``
in Pinocchio's order, the robot terms of this state: ``estimate.terms.M``, ``.h``, ``.q_j``, ...),
the planner's references and the contact mode; the controller returns the joint torques.

This one ignores the references: it holds the joints at their start angles with a PD law whose
gains are scaled per joint by the mass matrix's diagonal (natural frequency ``omega``, critical
damping: stable at 1 kHz for the light wrist links and the heavy hips alike), plus the joint rows
of the generalised gravity and Coriolis terms h(q, v) (paper eq. (9)'s nonlinear term) less the
joint torques that vertical foot forces carrying the robot's weight about its CoM produce
(``- J_feet^T f``, eq. (9) with the contact forces guessed: the least-norm f_z with sum m g and no
moment about the CoM), clipped to the torque limits. Enough to stand; not to walk or to balance the object actively.
"""

from __future__ import annotations

import numpy as np

from wbc.controller import ControlOutput


class PDStandingController:
    """tau = M_jj (omega^2 (q0 - q_j) - 2 omega v_j) + h_j - (J_feet^T f)_j, clipped to the effort limits."""

    name = "pd_standing"

    def __init__(self, robot, omega: float = 30.0) -> None:
        self.omega = omega
        self.limit = np.asarray(robot.limits.effort, dtype=float)
        self.q0 = np.zeros(robot.nv - 6)
        self.weight = robot.mass * 9.81
        self.foot_forces = np.zeros((4, 3))  # {W}, one row per foot (J_feet's row blocks)
        self.balance = np.ones((3, 4))
        self.out = ControlOutput(np.zeros(robot.nv - 6))

    def reset(self, estimate) -> None:
        self.q0[:] = estimate.terms.q_j

    def step(self, estimate, refs, contact) -> ControlOutput:
        t = estimate.terms
        self.balance[1:] = t.p_feet[:2] - t.com[:2, None]
        self.foot_forces[:, 2] = np.linalg.lstsq(self.balance, [self.weight, 0.0, 0.0], rcond=None)[0]
        inertia = np.diagonal(t.M)[6:]
        tau = inertia * (self.omega**2 * (self.q0 - t.q_j) - 2.0 * self.omega * t.v_j) + t.h[6:] - t.J_feet[:, 6:].T @ self.foot_forces.ravel()
        np.clip(tau, -self.limit, self.limit, out=self.out.tau)
        return self.out

    def describe(self) -> dict:
        return {"name": self.name, "omega": self.omega}


def make(robot, cfg) -> PDStandingController:
    """The factory ``controller.custom = "pd_standing:make"`` names."""
    return PDStandingController(robot)
