"""Does a reduced formulation of the whole-body QP solve faster? (the QP issue's "eliminate v_dot")

    python -m benchmarks.qp_reduction [--scene walk] [--seconds 2] [--every 3] [--markdown FILE]

Records the QPs of a closed-loop run (default controller), then solves every recorded QP with
DAQP (the fastest backend here) in four equivalent forms, side by side in one process:

- ``full``: the QP as the controller states it (zeta = [v_dot; Lambda_gr; Lambda_b; gamma; s_q]).
- ``fixed``: the fixed variables (lbz == ubz: stance-foot slacks gamma, swing-foot forces)
  substituted, so DAQP does not carry them as active bounds: ``wbc.presolve``, what the
  controller does by default (``controller.presolve = "fixed"``).
- ``base+legs``: after the presolve, also the base and leg accelerations eliminated through the
  floating-base rows (9) and the feet rows (10)/(14), a square block A_E: z_E = K y + k,
  K = -A_E^-1 A_F, k = A_E^-1 b_E; the object rows stay equalities.
- ``all v_dot``: every acceleration eliminated through every equality row (24 x 24).

The reduced QP is min 1/2 y' (T'HT) y + (T'(H t + g))' y with z = T y + t (t = [k; 0]), its constraints mapped
through the same T. Per form it prints the size (variables / general rows, equality rows included),
median and p99 of the reduction (numpy, the part a controller adds) and of the DAQP adapter's call
(wall time, the packing of DAQP's arrays and the residual check included), their sum, the median
condition number of the Hessian DAQP factorises, the largest difference of the recovered z from
the full optimum (relative to 1 + |z|_inf) and the largest constraint violation of the recovered z
on the full QP.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from wbc.presolve import FixedVariables
from wbc.solvers.base import QPData
from wbc.solvers.daqp_direct import DaqpAdapter

from .config import load_config
from .scenario import run_episode


def record_qps(scene: str, seconds: float, every: int) -> tuple[list[QPData], int]:
    """Copies of the QP of every ``every``-th tick of a closed-loop run, and the robot's nv."""
    import wbc.controller as C

    qps: list[QPData] = []
    nv, ticks = [0], [0]
    original = C.WholeBodyController.step

    def step(self, *args, **kwargs):
        out = original(self, *args, **kwargs)
        nv[0] = self.robot.nv
        if ticks[0] % every == 0:
            qps.append(self.qp.copy())
        ticks[0] += 1
        return out

    C.WholeBodyController.step = step
    try:
        run_episode(load_config(None, [f"scenario.name={scene}", f"scenario.duration={seconds}", "controller.on_failure=hold"]))
    finally:
        C.WholeBodyController.step = original
    return qps, nv[0]


def eliminate(qp: QPData, n: int, rows: np.ndarray) -> tuple[QPData, tuple[np.ndarray, np.ndarray]]:
    """The QP with its first ``n`` variables eliminated through the equality rows ``rows`` (a square
    block A_E): z_E = K y + k, and (K, k). ``qp`` has no fixed variables (``FixedVariables.reduce``
    first; v_dot comes first in zeta and is never fixed, so it keeps its place)."""
    E, F = slice(0, n), slice(n, qp.n)
    eq = qp.A_eq[rows]
    S = np.linalg.solve(eq[:, E], np.column_stack([eq[:, F], qp.b_eq[rows]]))
    K, k = -S[:, :-1], S[:, -1]

    def mapped(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:  # C z = (C_E K + C_F) y + C_E k
        return C[:, E] @ K + C[:, F], C[:, E] @ k

    HT, Hk = mapped(qp.H)
    gz = Hk + qp.g
    keep = np.setdiff1d(np.arange(qp.b_eq.size), rows)
    A_eq, c_eq = mapped(qp.A_eq[keep])
    A_in, c_in = mapped(qp.A_in)
    reduced = QPData(K.T @ HT[E] + HT[F], K.T @ gz[E] + gz[F], A_eq, qp.b_eq[keep] - c_eq,
                     A_in, qp.l_in - c_in, qp.u_in - c_in, qp.lbz[F], qp.ubz[F])
    return reduced, (K, k)


def compare(qps: list[QPData], nv: int, n_legs: int = 12) -> list[dict]:
    """Per form: sizes, reduction and DAQP times (us), cond(H), difference from the full optimum, violation."""
    presolve = FixedVariables()
    base_legs = np.arange(6 + n_legs)

    def presolved_then(n: int, rows_of):
        def reduce(qp: QPData):
            small = presolve.reduce(qp)
            assert np.array_equal(presolve.free[:nv], np.arange(nv)), "a v_dot variable is fixed"
            return eliminate(small, n, rows_of(qp))
        return reduce

    def expanded(y: np.ndarray, back: tuple) -> np.ndarray:
        K, k = back
        return presolve.expand(np.concatenate([K @ y + k, y]))

    forms = {
        "full": (lambda qp: (qp, None), lambda y, b: y),
        "fixed (wbc.presolve)": (lambda qp: (presolve.reduce(qp), None), lambda y, b: presolve.expand(y)),
        "base+legs": (presolved_then(base_legs.size, lambda qp: base_legs), expanded),
        "all v_dot": (presolved_then(nv, lambda qp: np.arange(qp.b_eq.size)), expanded),
    }
    daqp_adapter = DaqpAdapter()
    reference: list[np.ndarray] = []
    rows = []
    for name, (reduce, back_map) in forms.items():
        t_red, t_solve, cond, err, viol, sizes = [], [], [], [], [], set()
        for k, qp in enumerate(qps):
            t0 = time.perf_counter()
            red, back = reduce(qp)
            t1 = time.perf_counter()
            sol = daqp_adapter.solve(red)
            t2 = time.perf_counter()
            z = back_map(sol.x, back) if sol.success else np.full(qp.n, np.nan)
            t_red.append(t1 - t0)
            t_solve.append(t2 - t1)
            if k % 10 == 0:
                cond.append(np.linalg.cond(red.H))
            if name == "full":
                reference.append(z)
            err.append(np.max(np.abs(z - reference[k])) / (1.0 + np.max(np.abs(reference[k]))))
            viol.append(qp.primal_residual(z) if sol.success else np.inf)
            sizes.add((red.n, red.b_eq.size + red.l_in.size))
        red_us, sol_us = np.array(t_red) * 1e6, np.array(t_solve) * 1e6
        rows.append({
            "form": name, "sizes": sorted(sizes), "reduce": red_us, "solve": sol_us, "total": red_us + sol_us,
            "cond": float(np.median(cond)), "err": float(np.nanmax(err)), "viol": float(np.max(viol)),
        })
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.qp_reduction", description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default="walk", help="scene to record the QPs from (stand, walk)")
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated seconds to record")
    ap.add_argument("--every", type=int, default=3, help="keep every k-th tick's QP")
    ap.add_argument("--markdown", default="", help="also write the table to this Markdown file")
    args = ap.parse_args(argv)
    qps, nv = record_qps(args.scene, args.seconds, args.every)
    rows = compare(qps, nv)
    med = lambda x: f"{np.median(x):.0f} / {np.percentile(x, 99):.0f}"  # noqa: E731
    lines = [
        "| form | variables / general rows | reduce us | DAQP adapter us | sum us | cond(H) | max rel. diff. from full | max violation |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        sizes = ", ".join(f"{n} / {m}" for n, m in r["sizes"])
        lines.append(f"| {r['form']} | {sizes} | {med(r['reduce'])} | {med(r['solve'])} | {med(r['total'])} | "
                     f"{r['cond']:.1e} | {r['err']:.1e} | {r['viol']:.1e} |")
    head = (f"{len(qps)} QPs of the {args.scene} scene ({args.seconds:g} s, one tick in {args.every}); "
            "times median / p99 in microseconds")
    print(head)
    print("\n".join(lines))
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write(f"{head}; command: python -m benchmarks.qp_reduction {' '.join(argv if argv is not None else sys.argv[1:])}\n\n")
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
