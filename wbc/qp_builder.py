"""Symbolic assembly of the whole-body QP in CasADi (paper (4)-(6)).

Every cost and constraint is a small :class:`~wbc.tasks.base.QPTerm` that declares named parameter
blocks and adds CasADi expressions of the decision vector zeta and of the parameters. The builder
composes them and lets CasADi derive the QP data by differentiation:

    minimise 1/2 z' H z + g' z   s.t.  A_eq z = b_eq,  l_in <= A_in z <= u_in,  lbz <= z <= ubz,
    and, for exact friction cones, (A_soc z)_{3i..3i+2} in SOC(3).

All QP data are outputs of one CasADi function of the parameter vector p, built once and compiled.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from robots.errors import WaiterError


@dataclass(frozen=True)
class VariableLayout:
    """Named slices of zeta = [v_dot (nv); Lambda_gr; Lambda_b; gamma (3 per foot); s_q (nj)]."""

    nv: int
    n_feet: int
    n_tray: int
    cols: int
    nj: int

    @property
    def blocks(self) -> dict[str, tuple[int, int]]:
        sizes = [
            ("v_dot", self.nv),
            ("lambda_gr", self.n_feet * self.cols),
            ("lambda_b", self.n_tray * self.cols),
            ("gamma", 3 * self.n_feet),
            ("s_q", self.nj),
        ]
        out, start = {}, 0
        for name, n in sizes:
            out[name] = (start, start + n)
            start += n
        return out

    @property
    def size(self) -> int:
        return max(stop for _, stop in self.blocks.values())

    def slice(self, name: str) -> slice:
        a, b = self.blocks[name]
        return slice(a, b)


@dataclass
class ParameterBlock:
    name: str
    shape: tuple[int, int]
    offset: int

    @property
    def size(self) -> int:
        return self.shape[0] * self.shape[1]


@dataclass
class QPBuilder:
    """Collects parameters, cost residuals and constraints; :meth:`function` builds the QP data."""

    layout: VariableLayout
    z: ca.SX = field(init=False)
    params: dict[str, ParameterBlock] = field(default_factory=dict)
    _psyms: list = field(default_factory=list)
    _cost: list = field(default_factory=list)
    _eq: list = field(default_factory=list)
    _in: list = field(default_factory=list)
    _soc: list = field(default_factory=list)
    _bounds: dict = field(default_factory=dict)
    _maps: dict = field(default_factory=dict)
    names: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.z = ca.SX.sym("zeta", self.layout.size)
        self._lbz = [-np.inf] * self.layout.size
        self._ubz = [np.inf] * self.layout.size

    # -- decision variables and parameters ---------------------------------------------------
    def var(self, name: str) -> ca.SX:
        """The symbolic block ``name`` of zeta (see :class:`VariableLayout`)."""
        return self.z[self.layout.slice(name)]

    def param(self, name: str, rows: int = 1, cols: int = 1) -> ca.SX:
        """Declare (or fetch) a parameter block; matrices are stored column-major in p."""
        if name in self.params:
            blk = self.params[name]
            if blk.shape != (rows, cols):
                raise WaiterError(f"parameter {name!r} declared twice with shapes {blk.shape} and {(rows, cols)}")
            return self._psyms[list(self.params).index(name)]
        offset = sum(b.size for b in self.params.values())
        self.params[name] = ParameterBlock(name, (rows, cols), offset)
        sym = ca.SX.sym(name, rows, cols)
        self._psyms.append(sym)
        return sym

    @property
    def n_params(self) -> int:
        return sum(b.size for b in self.params.values())

    # -- QP pieces ------------------------------------------------------------------------------
    def add_cost(self, residual: ca.SX, weight: ca.SX | np.ndarray | float) -> None:
        """Add 1/2 sum_i w_i r_i^2 for a residual r affine in zeta and weights w (vector or scalar)."""
        w = weight if isinstance(weight, ca.SX) else ca.DM(np.broadcast_to(np.asarray(weight, float), (residual.numel(),)))
        self._cost.append(0.5 * ca.dot(w * residual, residual))

    def add_equality(self, expr: ca.SX) -> None:
        """Add expr(zeta, p) = 0 (affine in zeta)."""
        self._eq.append(expr)

    def add_inequality(self, expr: ca.SX, lower, upper) -> None:
        """Add lower <= expr(zeta, p) <= upper (affine in zeta; bounds may be parameters or +-inf)."""
        n = expr.numel()
        lo = lower if isinstance(lower, ca.SX) else ca.DM(np.broadcast_to(np.asarray(lower, float), (n,)))
        hi = upper if isinstance(upper, ca.SX) else ca.DM(np.broadcast_to(np.asarray(upper, float), (n,)))
        self._in.append((expr, lo, hi))

    def add_second_order_cone(self, expr: ca.SX) -> None:
        """Add (t, x) in SOC: ||expr[1:]|| <= expr[0], for a 3-vector affine in zeta."""
        self._soc.append(expr)

    def add_linear_map(self, name: str, expr: ca.SX) -> None:
        """Expose expr(zeta, p) = A z + c as two extra outputs ``A_<name>``, ``c_<name>`` (e.g. torques)."""
        self._maps[name] = expr

    def set_bounds(self, name: str, lower, upper) -> None:
        """Bounds on a whole variable block (numbers or parameter expressions of the block's size)."""
        self._bounds[name] = (lower, upper)

    # -- assembly ---------------------------------------------------------------------------
    def function(self, name: str = "wbc_qp") -> ca.Function:
        """One CasADi function p -> (H, g, A_eq, b_eq, A_in, l_in, u_in, lbz, ubz, A_soc), dense."""
        z, nz = self.z, self.layout.size
        p = ca.vertcat(*[ca.vec(s) for s in self._psyms]) if self._psyms else ca.SX(0, 1)
        cost = ca.sum1(ca.vertcat(*self._cost)) if self._cost else ca.SX(0)
        H, g = ca.hessian(cost, z)
        g = ca.substitute(g, z, ca.DM.zeros(nz))

        def affine(exprs):
            e = ca.vertcat(*exprs) if exprs else ca.SX(0, 1)
            A = ca.jacobian(e, z) if e.numel() else ca.SX(0, nz)
            c = ca.substitute(e, z, ca.DM.zeros(nz)) if e.numel() else ca.SX(0, 1)
            return A, c

        A_eq, c_eq = affine(self._eq)
        A_in, c_in = affine([e for e, _, _ in self._in])
        l_in = (ca.vertcat(*[lo for _, lo, _ in self._in]) if self._in else ca.SX(0, 1)) - c_in
        u_in = (ca.vertcat(*[hi for _, _, hi in self._in]) if self._in else ca.SX(0, 1)) - c_in
        A_soc, c_soc = affine(self._soc)
        lbz, ubz = ca.SX(self._lbz), ca.SX(self._ubz)
        for blk, (lo, hi) in self._bounds.items():
            sl = self.layout.slice(blk)
            n = sl.stop - sl.start
            lbz[sl] = lo if isinstance(lo, ca.SX) else ca.DM(np.broadcast_to(np.asarray(lo, float), (n,)))
            ubz[sl] = hi if isinstance(hi, ca.SX) else ca.DM(np.broadcast_to(np.asarray(hi, float), (n,)))
        outs = [H, g, A_eq, -c_eq, A_in, l_in, u_in, lbz, ubz, A_soc, -c_soc]
        names = ["H", "g", "A_eq", "b_eq", "A_in", "l_in", "u_in", "lbz", "ubz", "A_soc", "b_soc"]
        for key, expr in self._maps.items():
            A, c = affine([expr])
            outs += [A, c]
            names += [f"A_{key}", f"c_{key}"]
        outs = [ca.densify(o) for o in outs]
        return ca.Function(name, [p], outs, ["p"], names)
