"""Symbolic assembly of the whole-body QP in CasADi (paper (4)-(6)).

Every cost and constraint is a small :class:`~wbc.tasks.base.QPTask` that declares named parameter
blocks and adds CasADi expressions of the decision vector zeta, of the robot terms and of the
parameters. The builder composes them and lets CasADi derive the QP data by differentiation:

    minimise 1/2 z' H z + g' z   s.t.  lba <= A z <= uba (the first ``n_eq`` rows equalities,
    lba = uba),  lbz <= z <= ubz,  and, for exact friction cones, (A_soc z - b_soc)_{3i..3i+2} in SOC(3).

All QP data are outputs of one CasADi function of (robot terms, parameters), built once and
compiled (:meth:`QPBuilder.qp_function`); the quantities that follow from a solution (torques,
forces: the pieces' affine maps of zeta) are a second, small function of (terms, parameters, x)
(:meth:`QPBuilder.post_function`), and :meth:`QPBuilder.tick_function` composes the two with a
CasADi conic solver: one graph from the state's terms to the actuator command.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from robots.errors import WaiterError

from .robot_terms import term_layout

SOLVER_INFINITY = 1e30
"""Infinite bounds as active-set solvers take them (DAQP's and qpOASES' convention)."""
QP_OUTPUTS = ("H", "g", "A", "lba", "uba", "lbz", "ubz", "A_soc", "b_soc")
"""The QP data outputs, in order (then the affine maps ``A_<name>``, ``c_<name>``, then extra outputs)."""


@dataclass(frozen=True)
class VariableLayout:
    """Named slices of zeta = [v_dot (nv); Lambda_gr (cols per foot); Lambda_b (cols per tray contact)].

    No variable is pinned by its bounds in any contact mode: contact changes move bounds, weights
    and parameters of one fixed sparsity.
    """

    nv: int
    n_feet: int
    n_tray: int
    cols: int

    @property
    def blocks(self) -> dict[str, tuple[int, int]]:
        sizes = [("v_dot", self.nv), ("lambda_gr", self.n_feet * self.cols), ("lambda_b", self.n_tray * self.cols)]
        out, start = {}, 0
        for name, n in sizes:
            out[name] = (start, start + n)
            start += n
        return out

    @property
    def size(self) -> int:
        return self.nv + (self.n_feet + self.n_tray) * self.cols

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


def _as_sx(value, n: int) -> ca.SX:
    if isinstance(value, ca.SX):
        return value
    return ca.SX(ca.DM(np.broadcast_to(np.asarray(value, float), (n,))))


@dataclass
class QPBuilder:
    """Collects parameters, cost residuals and constraints; :meth:`qp_function` builds the QP data."""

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
    _extra: dict = field(default_factory=dict)
    origin: str = ""
    """The name of the task adding rows now (the controller sets it around each task's ``build``):
    every equality and inequality row records it (:meth:`row_origins`)."""
    _eq_origin: list = field(default_factory=list)
    _in_origin: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.z = ca.SX.sym("zeta", self.layout.size)
        terms = term_layout(self.layout.nv)
        self.n_terms = terms.size
        self.t = ca.SX.sym("terms", self.n_terms)
        self.terms: dict[str, ca.SX] = {}
        for name, (r, c) in terms.shapes.items():
            self.terms[name] = ca.reshape(self.t[terms.slice(name)], r, c)

    # -- decision variables and parameters ---------------------------------------------------
    def var(self, name: str) -> ca.SX:
        """The symbolic block ``name`` of zeta (see :class:`VariableLayout`)."""
        return self.z[self.layout.slice(name)]

    def param(self, name: str, rows: int = 1, cols: int = 1) -> ca.SX:
        """Declare (or fetch) a parameter block; matrices are stored column-major in p."""
        if name in self.params:
            blk = self.params[name]
            if blk.shape != (rows, cols):
                raise WaiterError(f"QP parameter {name!r} declared twice, with shapes {blk.shape} and {(rows, cols)}")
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
        w = weight if isinstance(weight, ca.SX) else _as_sx(weight, residual.numel())
        if w.numel() == 1 and residual.numel() > 1:
            w = ca.repmat(w, residual.numel(), 1)
        self._cost.append((residual, w))

    def add_equality(self, expr: ca.SX) -> None:
        """Add expr(zeta) = 0 (affine in zeta)."""
        self._eq.append(expr)
        self._eq_origin += [self.origin] * expr.numel()

    def add_inequality(self, expr: ca.SX, lower, upper) -> None:
        """Add lower <= expr(zeta) <= upper (affine in zeta; bounds may be parameters or +-inf; equal
        bounds make the row an equality of that tick)."""
        n = expr.numel()
        self._in.append((expr, _as_sx(lower, n), _as_sx(upper, n)))
        self._in_origin += [self.origin] * n

    def add_second_order_cone(self, expr: ca.SX) -> None:
        """Add (t, x) in SOC: ||expr[1:]|| <= expr[0], for a 3-vector affine in zeta."""
        self._soc.append(expr)

    def add_linear_map(self, name: str, expr: ca.SX) -> None:
        """Name an expression affine in zeta (e.g. the torques): :meth:`post_function` evaluates it at a
        solution, and the exported QP function gives it as ``A_<name>``, ``c_<name>``."""
        self._maps[name] = expr

    def add_output(self, name: str, expr: ca.SX) -> None:
        """Expose an expression of the terms and parameters only (e.g. an estimate) as an output."""
        self._extra[name] = expr

    def set_bounds(self, name: str, lower, upper) -> None:
        """Bounds on a whole variable block (numbers or parameter expressions of the block's size)."""
        self._bounds[name] = (lower, upper)

    def row_origins(self) -> tuple[list[str], list[str], list[str]]:
        """Which task made each equality row, each inequality row, and which variable block each
        bound belongs to: the names to read an infeasible QP's violated rows by."""
        bounds = [name for name, (a, b) in self.layout.blocks.items() for _ in range(b - a)]
        return list(self._eq_origin), list(self._in_origin), bounds

    # -- assembly ---------------------------------------------------------------------------
    @property
    def n_eq(self) -> int:
        return sum(e.numel() for e in self._eq)

    @property
    def maps(self) -> dict[str, ca.SX]:
        """The named affine expressions of zeta (:meth:`add_linear_map`)."""
        return dict(self._maps)

    def _affine(self, exprs: list) -> tuple[ca.SX, ca.SX]:
        z, nz = self.z, self.layout.size
        e = ca.vertcat(*exprs) if exprs else ca.SX(0, 1)
        if not e.numel():
            return ca.SX(0, nz), ca.SX(0, 1)
        return ca.jacobian(e, z), ca.substitute(e, z, ca.DM.zeros(nz))

    def hessian_sparsity(self) -> ca.Sparsity:
        """The structural nonzeros of H (its blocks: :func:`wbc.solvers.structured_daqp.hessian_blocks`)."""
        return self._hessian_and_gradient()[0].sparsity()

    def _hessian_and_gradient(self) -> tuple[ca.SX, ca.SX]:
        """H = sum_i R_i' W_i R_i and g = sum_i R_i' W_i c_i for the residuals r_i = R_i z + c_i: the
        upper triangle is formed and mirrored (the graph holds each product once)."""
        nz = self.layout.size
        if not self._cost:
            return ca.SX(nz, nz), ca.SX(nz, 1)
        r = ca.vertcat(*[res for res, _ in self._cost])
        w = ca.vertcat(*[wt for _, wt in self._cost])
        R = ca.jacobian(r, self.z)
        c = ca.substitute(r, self.z, ca.DM.zeros(nz))
        WR = R * ca.repmat(w, 1, nz)
        X = ca.mtimes(R.T, WR)
        upper = ca.triu(X)
        return upper + ca.triu(X, False).T, ca.mtimes(WR.T, c)

    def outputs(self, maps: bool = False) -> dict[str, ca.SX]:
        """Every output expression of (terms, p), dense, by name (with ``maps``: the affine maps as
        ``A_<name>``, ``c_<name>`` too)."""
        z, nz = self.z, self.layout.size
        H, g = self._hessian_and_gradient()
        A_eq, c_eq = self._affine(self._eq)
        A_in, c_in = self._affine([e for e, _, _ in self._in])
        lo = ca.vertcat(*[lo for _, lo, _ in self._in]) if self._in else ca.SX(0, 1)
        hi = ca.vertcat(*[hi for _, _, hi in self._in]) if self._in else ca.SX(0, 1)
        lbz, ubz = ca.SX(-np.inf * np.ones(nz)), ca.SX(np.inf * np.ones(nz))
        for blk, (lo_b, hi_b) in self._bounds.items():
            sl = self.layout.slice(blk)
            n = sl.stop - sl.start
            lbz[sl] = _as_sx(lo_b, n)
            ubz[sl] = _as_sx(hi_b, n)
        A_soc, c_soc = self._affine(self._soc)
        out = {
            "H": H, "g": g, "A": ca.vertcat(A_eq, A_in),
            "lba": ca.vertcat(-c_eq, lo - c_in), "uba": ca.vertcat(-c_eq, hi - c_in),
            "lbz": lbz, "ubz": ubz, "A_soc": A_soc, "b_soc": -c_soc,
        }
        if maps:
            for key, expr in self._maps.items():
                A, c = self._affine([expr])
                out[f"A_{key}"], out[f"c_{key}"] = A, c
        out.update(self._extra)
        return {k: ca.densify(v) for k, v in out.items()}

    def _inputs(self) -> list[ca.SX]:
        p = ca.vertcat(*[ca.vec(s) for s in self._psyms]) if self._psyms else ca.SX(0, 1)
        return [self.t, p]

    def qp_function(self, name: str = "wbc_qp", maps: bool = False) -> ca.Function:
        """``wbc_qp(terms, p)``: the QP data (:data:`QP_OUTPUTS`), the extra outputs, and with ``maps``
        the affine maps as matrices (for a runtime that applies them itself)."""
        outs = self.outputs(maps)
        return ca.Function(name, self._inputs(), list(outs.values()), ["terms", "p"], list(outs))

    def post_function(self, outputs: Callable[[dict[str, ca.SX], list[ca.SX]], dict[str, ca.SX]],
                      name: str = "wbc_post") -> ca.Function:
        """``wbc_post(terms, p, x)``: ``outputs(maps, [terms, p])`` with zeta = x, e.g. the clipped
        torques from the map ``tau`` (a few thousand operations: no matrix of the maps is formed)."""
        t, p = self._inputs()
        outs = {k: ca.densify(v) for k, v in outputs(self.maps, [t, p]).items()}
        return ca.Function(name, [t, p, self.z], list(outs.values()), ["terms", "p", "x"], list(outs))

    def tick_function(self, plugin: str, options: dict, post: ca.Function, name: str = "wbc_tick") -> ca.Function:
        """``wbc_tick(terms, p)``: the QP data, solved by the CasADi conic ``plugin`` in the same graph,
        then ``post`` (:meth:`post_function`) at the solution, and the solution's largest constraint
        violation: outputs = the QP function's, ``x``, post's, ``violation``. When the solver fails,
        the call returns nonzero with the QP data written (they are computed before the solver) and
        x and the later outputs untouched."""
        qp = self.qp_function()
        T = ca.MX.sym("terms", self.n_terms)
        P = ca.MX.sym("p", self.n_params)
        res = qp(terms=T, p=P)
        n, m = self.layout.size, res["A"].shape[0]
        conic = ca.conic(f"{name}_{plugin}", plugin, {"h": ca.Sparsity.dense(n, n), "a": ca.Sparsity.dense(m, n)}, options)
        big = SOLVER_INFINITY
        clip = lambda b: ca.fmin(ca.fmax(b, -big), big)  # noqa: E731 - infinite sides as the solver's infinity
        sol = conic(h=res["H"], g=res["g"], a=res["A"], lba=clip(res["lba"]), uba=clip(res["uba"]),
                    lbx=clip(res["lbz"]), ubx=clip(res["ubz"]))
        x = sol["x"]
        after = post(terms=T, p=P, x=x)
        post_names = [post.name_out(i) for i in range(post.n_out())]
        ax = ca.mtimes(res["A"], x)
        violation = ca.mmax(ca.vertcat(res["lbz"] - x, x - res["ubz"], res["lba"] - ax, ax - res["uba"]))
        names = [qp.name_out(i) for i in range(qp.n_out())]
        outs = [res[k] for k in names] + [x] + [after[k] for k in post_names] + [violation]
        return ca.Function(name, [T, P], outs, ["terms", "p"], names + ["x", *post_names, "violation"])
