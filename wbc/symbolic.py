"""CasADi helpers for the symbolic parts of the QP: rotations, skew products, log map."""

from __future__ import annotations

import casadi as ca


def quat_wxyz_to_matrix(q: ca.SX) -> ca.SX:
    """Rotation matrix of a unit quaternion (w, x, y, z), as an SX 3 x 3."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    return ca.vertcat(
        ca.horzcat(1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        ca.horzcat(2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        ca.horzcat(2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def log_so3(R: ca.SX) -> ca.SX:
    """Exponential coordinates Delta_phi = Delta_theta n of R (paper IV-C.1), for angles below pi.

    Tracking errors are small; the near-pi branch of the logarithm is not needed here.
    """
    c = ca.fmin(ca.fmax(0.5 * (ca.trace(R) - 1.0), -1.0 + 1e-12), 1.0)
    theta = ca.acos(c)
    vee = ca.vertcat(R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1])
    k = ca.if_else(theta < 1e-5, 0.5 + theta**2 / 12.0, theta / (2.0 * ca.sin(theta)))
    return k * vee


def symmetric_from_upper(M_up: ca.SX) -> ca.SX:
    """Full symmetric matrix from its upper triangle (Pinocchio's crba fills only that)."""
    return ca.triu(M_up) + ca.triu(M_up, False).T
