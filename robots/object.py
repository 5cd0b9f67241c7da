"""The transported object: a homogeneous cube (assumption A1) and its tray contact points (A3)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, require_positive

TRAY_HALF_SIDE = 0.1
"""Half the side of the square tray (m): the tray is 0.2 x 0.2 m."""
VERTEX_SIGNS = ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))
"""The order of the cube's four bottom vertices (the tray contact points), counter-clockwise seen
from above: (+x, +y), (-x, +y), (-x, -y), (+x, -y) in {B}. Every array of per-vertex forces
(the QP's ``lambda_b``, the run log's ``tray_forces_qp``, the OCP's forces) uses this order."""


def bottom_vertices(side: float) -> np.ndarray:
    """The four bottom vertices (4 x 3) of a cube of side ``side`` in its CoM frame {B}:
    (+-d/2, +-d/2, -d/2) in :data:`VERTEX_SIGNS` order."""
    h = side / 2.0
    return np.array([[sx * h, sy * h, -h] for sx, sy in VERTEX_SIGNS])


@dataclass(frozen=True)
class ObjectSpec:
    """The transported cube: mass m (kg), tray/object friction mu, side d (m)."""

    mass: float = 0.3
    friction: float = 0.7
    side: float = 0.08

    def __post_init__(self) -> None:
        require_positive("object.mass", self.mass)
        require_positive("object.friction", self.friction)
        require_positive("object.side", self.side)
        if self.side > 2 * TRAY_HALF_SIDE:
            raise ParameterError("object.side", self.side, f"a side <= {2 * TRAY_HALF_SIDE} m (the tray is 0.2 x 0.2 m)")

    @property
    def inertia(self) -> float:
        """Principal moment of inertia of the homogeneous cube, m d^2 / 6 (kg m^2)."""
        return self.mass * self.side**2 / 6.0

    @property
    def vertices(self) -> np.ndarray:
        """The tray contact points in {B} (:func:`bottom_vertices`)."""
        return bottom_vertices(self.side)
