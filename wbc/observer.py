"""Momentum-based disturbance observer (the paper's reference [33]), inside the QP's graph.

With p = M(q) v the generalized momentum, p_dot = tau_c + C' v - g + tau_ext, where tau_c is the
generalized force of the applied torques and of the QP's contact forces (never the simulator's):
tau_c = S' tau + J_st' F_gr - J_c' F_c, which equals M v_dot + h at the QP's optimum ((9)/(13):
the torques are the actuated rows of the same expression). With h = C v + g and dM/dt = C + C',
the integrand tau_c + C' v - g + r is M v_dot + dM/dt v + r, and the residual

    r(t) = K_O ( p(t) - p(0) - int_0^t (M v_dot + dM/dt v + r) ds )

follows tau_ext as a first-order filter of bandwidth K_O. It is mapped to forces at the four feet
F_hat (least squares on J_feet' F_hat = r), split into stance (F_hat_st, used in the CoM cost (7))
and swing (F_hat_sw, used in the swing command (14) through J_sw M_c^-1 P J_sw' F_hat_sw).

Everything is a CasADi expression of the robot terms and three parameter blocks (``obs_gain``,
``obs_p0`` = p(0), ``obs_int`` = the integral so far); the controller advances ``obs_int`` after
each solve with the affine map ``obs_rate`` (M v_dot + dM/dt v + r) at the solution.

The swing term is evaluated without forming P or M_c: with Lambda^-1 = J M^-1 J' (all feet) and D
the stance rows, J_sw M_c^-1 P J_sw' f equals the swing rows of Lambda^-1 (f + D l), where l solves
(D Lambda^-1 D + I - D) l = -D Lambda^-1 f (the stance feet's reaction that keeps them still); M^-1
goes through the kinematic tree's fill-free L'L factorization (:func:`wbc.symbolic.tree_ltl`).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .symbolic import solve_lower_transposed, spd_solve, tree_ltl


class MomentumObserver:
    """Builds the observer's expressions into :class:`~wbc.tasks.base.Symbols` (``F_ext``,
    ``obs_swing``), the map ``obs_rate`` and the output ``obs_base_force`` (the residual's base
    linear part as a force in {W}, a push on the trunk's origin)."""

    def __init__(self, gain: float, dt: float) -> None:
        self.gain, self.dt = gain, dt

    def build(self, qp, sym, robot) -> None:
        t = sym.t
        K, p0, integral = qp.param("obs_gain"), qp.param("obs_p0", sym.nv), qp.param("obs_int", sym.nv)
        v = t["v"]
        r = K * (ca.mtimes(sym.M, v) - p0 - integral)
        J = sym.J_feet
        JJt = ca.mtimes(J, J.T) + 1e-9 * ca.SX.eye(3 * sym.n_feet)
        F_hat = spd_solve(JJt, ca.mtimes(J, r))
        sym.F_ext = ca.reshape(F_hat, 3, sym.n_feet)
        # the swing term of (14): the swing feet's acceleration caused by their estimated forces, with
        # the stance feet held still
        L = tree_ltl(sym.M, robot.dof_parent)  # M = L' L, so J M^-1 J' = Z' Z with L' Z = J'
        Z = solve_lower_transposed(L, J.T)
        Linv = ca.mtimes(Z.T, Z)
        d = ca.vec(ca.repmat(sym.stance.T, 3, 1))
        f_sw = (1.0 - d) * F_hat
        S = ca.diag(d) @ Linv @ ca.diag(d) + ca.diag(1.0 - d)
        lam = spd_solve(S, -d * ca.mtimes(Linv, f_sw))
        a = ca.mtimes(Linv, f_sw + d * lam)
        sym.obs_swing = ca.reshape((1.0 - d) * a, 3, sym.n_feet)
        qp.add_linear_map("obs_rate", ca.mtimes(sym.M, sym.v_dot) + t["Mdot_v"] + r)
        qp.add_output("obs_base_force", ca.mtimes(t["R_base"], r[:3]))

    def setup(self, params) -> None:
        params["obs_gain"][:] = self.gain

    def reset(self, params, terms) -> None:
        """Start the integral at the state of ``terms``: p(0) = M v, r = 0."""
        M = np.triu(terms.M) + np.triu(terms.M, 1).T
        params["obs_p0"][:] = M @ terms.v
        params["obs_int"][:] = 0.0
