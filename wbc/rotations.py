"""Rotation helpers for the task errors: the SO(3) logarithm (exponential coordinates)."""

from __future__ import annotations

import numpy as np


def log_so3(R: np.ndarray) -> np.ndarray:
    """Exponential coordinates Delta_phi = Delta_theta n of a rotation matrix (paper IV-C.1)."""
    c = 0.5 * (np.trace(R) - 1.0)
    c = min(1.0, max(-1.0, c))
    theta = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if theta < 1e-6:
        return 0.5 * w
    if np.pi - theta < 1e-6:  # near pi: axis from the symmetric part
        A = 0.5 * (R + np.eye(3))
        axis = A[:, int(np.argmax(np.diag(A)))]
        return theta * axis / np.linalg.norm(axis)
    return theta / (2.0 * np.sin(theta)) * w
