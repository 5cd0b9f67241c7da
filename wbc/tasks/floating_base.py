"""(9) Floating-base dynamics: the unactuated rows of (3) as a hard equality."""

from __future__ import annotations

from .base import QPTask


class FloatingBaseDynamics(QPTask):
    """S_u (M v_dot + h - J_st^T F_gr + J_c^T F_c) = 0, S_u selecting the 6 base rows.

    Full rigid-body dynamics (no massless-limb simplification): legs are about half the mass.
    """

    name = "floating_base_dynamics"

    def build(self, qp, sym) -> None:
        qp.add_equality(sym.dynamics[0:6])
