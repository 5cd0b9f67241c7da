"""R regularisation (the paper's ||zeta||_R), positive definite on all of zeta."""

from __future__ import annotations

import casadi as ca

from .base import QPTask


class Regularization(QPTask):
    """w_a ||v_dot||^2 + w_f (||F_gr||^2 + ||F_c||^2) + eps ||Lambda||^2 + sum_i (1 - s_i) ||Lambda_gr,i||^2.

    Forces are regularised as F = F_hat Lambda rather than Lambda, so the optimum does not depend
    on how many edges approximate a cone; the tiny eps on Lambda makes the Hessian positive
    definite (DAQP and quadprog need it). A swinging foot's coefficients enter nothing else (its
    force is s_i F_hat Lambda_i = 0), so the last term holds them at zero firmly, which interior
    point solvers need (with eps alone the direction is nearly flat).
    """

    name = "regularization"

    def __init__(self, w_acc: float = 1e-3, w_force: float = 1e-4, eps: float = 1e-6) -> None:
        self.w_acc, self.w_force, self.eps = w_acc, w_force, eps

    def build(self, qp, sym) -> None:
        qp.add_cost(sym.v_dot, self.w_acc)
        qp.add_cost(ca.vertcat(ca.vec(sym.F_gr), ca.vec(sym.F_c)), self.w_force)
        qp.add_cost(ca.vertcat(qp.var("lambda_gr"), qp.var("lambda_b")), self.eps)
        cols = qp.layout.cols
        swing = ca.vec(ca.repmat((1.0 - sym.stance).T, cols, 1))  # per coefficient: 1 while its foot swings
        qp.add_cost(qp.var("lambda_gr"), swing)
