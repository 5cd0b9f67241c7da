"""CasADi helpers for the symbolic parts of the QP: rotations, the log map, structured factorizations."""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np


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


def symmetric_from_upper(M_up: ca.SX, pattern: np.ndarray | None = None) -> ca.SX:
    """Full symmetric matrix from its upper triangle (Pinocchio's crba fills only that).

    ``pattern`` (boolean, n x n) marks the entries that can be nonzero; the others become exact
    zeros, which CasADi's simplification then drops from every product (the kinematic tree makes
    most of a floating-base mass matrix zero).
    """
    M = ca.triu(M_up) + ca.triu(M_up, False).T
    if pattern is None:
        return M
    return M * ca.DM(pattern.astype(float))


def tree_ltl(M: ca.SX, parent: Sequence[int]) -> ca.SX:
    """L (lower triangular) with M = L' L, for a mass matrix of a kinematic tree.

    ``parent[k]`` is the parent degree of freedom of k (-1 at the root), with parent[k] < k; then
    M[i, j] is nonzero only between a dof and its ancestors, and the factorization in reverse order
    has no fill-in (Featherstone's LTL): the cost is the sum of the squared tree depths, not n^3.
    """
    n = M.shape[0]
    A = [[M[i, j] for j in range(n)] for i in range(n)]
    for k in range(n - 1, -1, -1):
        A[k][k] = ca.sqrt(A[k][k])
        i = parent[k]
        while i >= 0:
            A[k][i] = A[k][i] / A[k][k]
            i = parent[i]
        i = parent[k]
        while i >= 0:
            j = i
            while j >= 0:
                A[i][j] = A[i][j] - A[k][i] * A[k][j]
                j = parent[j]
            i = parent[i]
    L = ca.SX.zeros(n, n)
    for k in range(n):
        L[k, k] = A[k][k]
        i = parent[k]
        while i >= 0:
            L[k, i] = A[k][i]
            i = parent[i]
    return L


def solve_lower_transposed(L: ca.SX, B: ca.SX) -> ca.SX:
    """X with L' X = B for lower triangular L (back substitution; zero entries of L cost nothing)."""
    n = L.shape[0]
    rows = [None] * n
    for k in range(n - 1, -1, -1):
        acc = B[k, :]
        for i in range(k + 1, n):
            lik = L[i, k]
            if not (lik.is_constant() and float(lik) == 0.0):
                acc = acc - lik * rows[i]
        rows[k] = acc / L[k, k]
    return ca.vertcat(*rows)


def spd_solve(A: ca.SX, B: ca.SX) -> ca.SX:
    """X = A^-1 B for a symmetric positive definite A, by a dense Cholesky factorization A = R' R."""
    n = A.shape[0]
    R = [[None] * n for _ in range(n)]
    for i in range(n):
        s = A[i, i]
        for k in range(i):
            s = s - R[k][i] * R[k][i]
        R[i][i] = ca.sqrt(s)
        for j in range(i + 1, n):
            s = A[i, j]
            for k in range(i):
                s = s - R[k][i] * R[k][j]
            R[i][j] = s / R[i][i]
    # R' Y = B (forward), then R X = Y (backward)
    Y = [None] * n
    for i in range(n):
        acc = B[i, :]
        for k in range(i):
            acc = acc - R[k][i] * Y[k]
        Y[i] = acc / R[i][i]
    X = [None] * n
    for i in range(n - 1, -1, -1):
        acc = Y[i]
        for k in range(i + 1, n):
            acc = acc - R[i][k] * X[k]
        X[i] = acc / R[i][i]
    return ca.vertcat(*X)
