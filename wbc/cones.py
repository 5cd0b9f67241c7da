"""Friction cones and their polyhedral approximations (paper section III-A, eq. (12)).

A contact force f (contact frame, normal +z) is inside the Coulomb cone when ||f_t|| <= mu f_n.
Polyhedral approximations write f = F_hat lambda, lambda >= 0, with k unit edges
f_hat_j = Rz(2 pi j / k) Ry(theta) z_hat:

- ``inner``: theta = atan(mu), the edges lie on the cone, their positive span is the pyramid
  inscribed in the cone (safe, conservative: the paper's choice with k = 4);
- ``outer``: theta = atan(mu / cos(pi / k)), the pyramid circumscribing the cone (its faces touch
  the cone; for k = 4 it is the square |f_x|, |f_y| <= mu f_z rotated by 45 deg, whose corners allow
  sqrt(2) mu f_z: optimistic);
- ``exact``: the second-order cone itself, for conic solvers; F_hat is the identity on 3-D forces.
"""

from __future__ import annotations

import numpy as np

from robots.errors import ParameterError, UnknownNameError, require_positive

CONES = ("inner", "outer", "exact")


def validate_cone(kind: str, edges: int) -> None:
    """Raise a clear error for an unknown cone kind or too few edges."""
    if kind not in CONES:
        raise UnknownNameError("controller.cone", kind, CONES)
    if kind != "exact" and (not isinstance(edges, int) or isinstance(edges, bool) or edges < 3):
        raise ParameterError("controller.cone_edges", edges, "an integer k >= 3")


def columns_per_contact(kind: str, edges: int) -> int:
    """Number of QP variables per contact: k cone coefficients, or 3 force components (exact)."""
    return 3 if kind == "exact" else edges


def edge_half_angle(mu: float, kind: str, edges: int) -> float:
    """Half-angle of the edges about the normal: atan(mu) inner, atan(mu / cos(pi/k)) outer."""
    mu = require_positive("friction coefficient", mu)
    if kind == "inner":
        return float(np.arctan(mu))
    if kind == "outer":
        return float(np.arctan(mu / np.cos(np.pi / edges)))
    raise UnknownNameError("polyhedral cone", kind, ("inner", "outer"))


def cone_generators(mu: float, kind: str, edges: int) -> np.ndarray:
    """F_hat,i (3 x columns): the unit edges f_hat_j = Rz(2 pi j/k) Ry(theta) z (j = 1..k), or I3."""
    validate_cone(kind, edges)
    if kind == "exact":
        return np.eye(3)
    theta = edge_half_angle(mu, kind, edges)
    phi = 2.0 * np.pi * np.arange(1, edges + 1) / edges
    s, c = np.sin(theta), np.cos(theta)
    return np.vstack([s * np.cos(phi), s * np.sin(phi), np.full(edges, c)])


def inside_cone(f: np.ndarray, mu: float, tol: float = 0.0) -> np.ndarray:
    """Row-wise test ||f_t|| <= mu f_n + tol for forces f (..., 3) in their contact frames."""
    f = np.asarray(f)
    return np.linalg.norm(f[..., :2], axis=-1) <= mu * f[..., 2] + tol


def inside_polyhedral(f: np.ndarray, mu: float, kind: str, edges: int, tol: float = 0.0) -> np.ndarray:
    """Row-wise test that f (..., 3) lies in the polyhedral cone: every face normal n_j has n_j . f >= -tol."""
    F = cone_generators(mu, kind, edges)
    normals = np.cross(F.T, np.roll(F.T, -1, axis=0))  # e_j x e_{j+1}: inward face normals (edges CCW)
    return np.all(np.asarray(f) @ normals.T >= -tol, axis=-1)
