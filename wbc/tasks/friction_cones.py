"""(12) Friction cones of the tray contacts and the ground contacts."""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..cones import cone_generators
from .base import QPTask


class FrictionCones(QPTask):
    """Lambda_b >= 0 and Lambda_gr >= 0 for pyramids (F = F_hat Lambda, see :mod:`wbc.cones`), or
    ||f_t|| <= mu f_n as second-order cones on 3-D forces (``exact``).

    The tray cone uses the object's friction mu; the ground cone the controller's own
    ``ground_friction`` (the blocks' real friction is unknown to the controller). This piece owns
    the cone: the edge generators it writes are the F_hat of every other piece.
    """

    name = "friction_cones"

    def __init__(self, kind: str, edges: int, mu_tray: float, mu_ground: float) -> None:
        self.kind, self.edges = kind, edges
        self.gen_b = cone_generators(mu_tray, kind, edges)
        self.gen_gr = cone_generators(mu_ground, kind, edges)
        self.mu_tray, self.mu_ground = mu_tray, mu_ground

    def build(self, qp, sym) -> None:
        if self.kind == "exact":
            mu_b, mu_gr = qp.param("mu_tray"), qp.param("mu_ground")
            for i in range(sym.n_tray):
                f = sym.F_c[:, i]
                qp.add_second_order_cone(ca.vertcat(mu_b * f[2], f[0], f[1]))
            for i in range(sym.n_feet):
                f = sym.F_gr_raw[:, i]
                qp.add_second_order_cone(ca.vertcat(mu_gr * f[2], f[0], f[1]))
        else:
            qp.set_bounds("lambda_b", 0.0, np.inf)
            qp.set_bounds("lambda_gr", 0.0, np.inf)

    def setup(self, params) -> None:
        params["edges_b"][:] = self.gen_b
        params["edges_gr"][:] = self.gen_gr
        if self.kind == "exact":
            params["mu_tray"][:] = self.mu_tray
            params["mu_ground"][:] = self.mu_ground
