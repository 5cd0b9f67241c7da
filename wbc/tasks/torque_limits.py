"""(13) Torque limits from the actuated rows of the dynamics, and the torque map of section IV-C.4."""

from __future__ import annotations

from .base import QPTask


class TorqueLimits(QPTask):
    """-tau_max <= S (M v_dot + h - J_st^T F_gr + J_c^T F_c) <= tau_max.

    The same affine expression is exported as the linear map ``tau`` (A_tau z + c_tau), so the
    torques applied after the solve come from exactly the matrices of (9)/(13).
    """

    name = "torque_limits"

    def __init__(self, tau_max) -> None:
        self.tau_max = tau_max

    def build(self, qp, sym) -> None:
        tau = sym.dynamics[6:]
        limit = qp.param("tau_max", tau.numel())
        qp.add_inequality(tau, -limit, limit)
        qp.add_linear_map("tau", tau)

    def setup(self, params) -> None:
        params["tau_max"][:] = self.tau_max
