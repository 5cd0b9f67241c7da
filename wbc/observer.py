"""Momentum-based disturbance observer (the paper's reference [33]).

With p = M(q) v the generalized momentum, p_dot = tau_c + C^T v - g + tau_ext, where tau_c is the
generalized force of the applied torques and of the QP's contact forces (never the simulator's):
tau_c = S^T tau + J_st^T F_gr - J_c^T F_c. The residual

    r(t) = K_O ( p(t) - p(0) - int_0^t (tau_c + C^T v - g + r) ds )

follows tau_ext as a first-order filter of bandwidth K_O. It is mapped to forces at the four feet
F_hat (least squares on J_feet^T F_hat = r), split into stance (F_hat_st, used in the CoM cost (7))
and swing (F_hat_sw, used in the swing command (14)).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


class MomentumObserver:
    def __init__(self, model: pin.Model, gain: float, dt: float) -> None:
        self.model = model
        self.data = model.createData()
        self.K = gain
        self.dt = dt
        self.r = np.zeros(model.nv)
        self._integral = np.zeros(model.nv)
        self._p0: np.ndarray | None = None
        self._prev = np.zeros(model.nv)  # tau_c + C^T v - g + r of the previous tick
        self._beta = np.zeros(model.nv)
        self._zero = np.zeros(model.nv)
        self._eye = np.eye(model.nv)
        self._swing = np.zeros((4, 3))
        self._M = np.zeros((model.nv, model.nv))
        self._lower = np.tril_indices(model.nv, -1)

    def update(self, q: np.ndarray, v: np.ndarray) -> None:
        """Advance to the state (q, v): integrate the previous tick's terms and recompute r.

        F_hat (the least-squares map of r to the feet) is evaluated inside the compiled QP function.
        """
        g = pin.computeGeneralizedGravity(self.model, self.data, q)
        p = pin.rnea(self.model, self.data, q, self._zero, v) - g  # M v
        if self._p0 is None:
            self._p0 = p.copy()
        else:
            self._integral += self._prev * self.dt
        self.r[:] = self.K * (p - self._p0 - self._integral)
        C = pin.computeCoriolisMatrix(self.model, self.data, q, v)
        self._beta[:] = C.T @ v - g

    def record_applied(self, tau_contacts_and_joints: np.ndarray) -> None:
        """Store tau_c (S^T tau + J_st^T F_gr - J_c^T F_c) applied from this tick to the next."""
        self._prev[:] = tau_contacts_and_joints + self._beta + self.r

    def base_force_world(self, R_base: np.ndarray) -> np.ndarray:
        """The residual's base linear part as a force in {W} (a push on the trunk's origin)."""
        return R_base @ self.r[:3]

    def swing_acceleration(self, M: np.ndarray, J_feet: np.ndarray, stance: np.ndarray) -> np.ndarray:
        """The observer term J_sw M_c^-1 P J_sw^T F_hat_sw of (14), per foot (4 x 3), zeros in stance.

        F_hat solves J_feet^T F_hat = r in the least-squares sense (normal equations, J_feet has full
        row rank), P = I - J_st^+ J_st projects onto the stance constraints' null space and
        M_c = P M + I - P is the constraint-consistent inertia. ``M`` holds crba's upper triangle.
        """
        out = self._swing
        out[:] = 0.0
        if stance.all():
            return out
        Mf = self._M
        Mf[:] = M
        Mf[self._lower] = M.T[self._lower]  # the upper triangle mirrored
        M = Mf
        rows_st = np.repeat(stance, 3)
        f_sw = np.linalg.solve(J_feet @ J_feet.T, J_feet @ self.r)[~rows_st]
        J_st, J_sw = J_feet[rows_st], J_feet[~rows_st]
        P = self._eye - J_st.T @ np.linalg.solve(J_st @ J_st.T, J_st) if J_st.shape[0] else self._eye
        Mc = P @ M + self._eye - P
        out[~stance] = (J_sw @ np.linalg.solve(Mc, P @ (J_sw.T @ f_sw))).reshape(-1, 3)
        return out
