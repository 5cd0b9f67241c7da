"""R regularisation (the paper's ||zeta||_R), positive definite on all of zeta."""

from __future__ import annotations

import casadi as ca

from .base import QPTerm


class Regularization(QPTerm):
    """w_a ||v_dot||^2 + w_f (||F_gr||^2 + ||F_c||^2) + eps ||Lambda||^2.

    Forces are regularised as F = F_hat Lambda rather than Lambda, so the optimum does not depend
    on how many edges approximate a cone; the tiny eps on Lambda makes the Hessian positive
    definite (daqp and quadprog need it). Slacks have their own weights in their terms.
    """

    name = "regularization"

    def __init__(self, w_acc: float = 1e-3, w_force: float = 1e-4, eps: float = 1e-6) -> None:
        self.w_acc, self.w_force, self.eps = w_acc, w_force, eps

    def build(self, qp, sym) -> None:
        qp.add_cost(sym.v_dot, self.w_acc)
        qp.add_cost(ca.vertcat(ca.vec(sym.F_gr), ca.vec(sym.F_c)), self.w_force)
        qp.add_cost(ca.vertcat(qp.var("lambda_gr"), qp.var("lambda_b")), self.eps)
