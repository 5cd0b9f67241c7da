"""Does a smaller form of the whole-body QP solve faster?

    waiter qp-reduction [--scenes walk] [--seconds 2] [--every 3] [--out FILE]

Records the QPs of a closed-loop run (default controller; a :class:`~benchmarks.episode.QPRecorder`
hook), then solves every recorded QP with DAQP (the fastest backend here) in equivalent forms,
side by side in one process:

- ``full``: the QP as the controller states it (zeta = [v_dot; Lambda_gr; Lambda_b], no variable
  fixed by its bounds in any contact mode);
- ``base eliminated``: the six base accelerations eliminated through the floating-base rows (9), a
  square block A_E (the mass matrix's base block): z_E = K y + k, K = -A_E^-1 A_F, k = A_E^-1 b_E;
- ``stance eliminated``: on ticks where every foot is in stance, all of v_dot (24) through every
  equality row of the tick (the floating-base, stance-feet and object rows).

The reduced QP is min 1/2 y' (T'HT) y + (T'(H t + g))' y with z = T y + t (t = [k; 0]), its
constraints mapped through the same T. Per form it prints the size (variables / general rows),
median and p99 of the reduction (NumPy, the part a controller adds) and of the DAQP adapter's call
(wall time, packing and residual check included), their sum, the median condition number of the
Hessian DAQP factorises, the largest difference of the recovered z from the full optimum
(relative to 1 + |z|_inf) and the largest constraint violation of the recovered z on the full QP.
"""

from __future__ import annotations

import sys
import time

import numpy as np

from wbc.solvers.base import QPData
from wbc.solvers.daqp_direct import DaqpAdapter

from ..config import load_config
from ..episode import Episode, QPRecorder


def record_qps(scene: str, seconds: float, every: int) -> tuple[list[QPData], int]:
    """Copies of the QP of every ``every``-th tick of a closed-loop run, and the robot's nv."""
    rec = QPRecorder(every=every)
    episode = Episode(load_config(None, [f"scenario.name={scene}", f"scenario.duration={seconds}", "controller.on_failure=hold"]),
                      hooks=[rec])
    episode.run()
    return rec.qps, episode.robot.nv


def eliminate(qp: QPData, n: int, rows: np.ndarray) -> tuple[QPData, tuple[np.ndarray, np.ndarray]] | None:
    """The QP with its first ``n`` variables eliminated through the equality rows ``rows`` (a square
    block A_E): z_E = K y + k, and (K, k); None when the block is not square."""
    if rows.size != n:
        return None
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
    # bounds on the eliminated variables become rows
    lo, hi = qp.lbz[E], qp.ubz[E]
    bounded = np.isfinite(lo) | np.isfinite(hi)
    A_b = K[bounded]
    A_in = np.vstack([A_in, A_b])
    l_in = np.concatenate([qp.l_in - c_in, lo[bounded] - k[bounded]])
    u_in = np.concatenate([qp.u_in - c_in, hi[bounded] - k[bounded]])
    reduced = QPData(K.T @ HT[E] + HT[F], K.T @ gz[E] + gz[F], A_eq, qp.b_eq[keep] - c_eq,
                     A_in, l_in, u_in, qp.lbz[F], qp.ubz[F])
    return reduced, (K, k)


def compare(qps: list[QPData], nv: int) -> list[dict]:
    """Per form: sizes, reduction and DAQP times (us), cond(H), difference from the full optimum, violation."""
    base_rows = np.arange(6)

    def stance(qp: QPData):
        eq_in = np.flatnonzero(qp.l_in == qp.u_in)
        if eq_in.size + qp.b_eq.size != nv:
            return None
        merged = QPData(qp.H, qp.g, np.vstack([qp.A_eq, qp.A_in[eq_in]]), np.concatenate([qp.b_eq, qp.l_in[eq_in]]),
                        np.delete(qp.A_in, eq_in, axis=0), np.delete(qp.l_in, eq_in), np.delete(qp.u_in, eq_in), qp.lbz, qp.ubz)
        return eliminate(merged, nv, np.arange(nv))

    forms = {
        "full": lambda qp: (qp, None),
        "base eliminated": lambda qp: eliminate(qp, 6, base_rows),
        "stance eliminated (four-leg stance ticks)": stance,
    }
    solver = DaqpAdapter()
    reference = [solver.solve(qp).x for qp in qps]
    rows = []
    for name, reduce in forms.items():
        t_red, t_solve, cond, err, viol, sizes = [], [], [], [], [], set()
        for k, qp in enumerate(qps):
            t0 = time.perf_counter()
            res = reduce(qp)
            t1 = time.perf_counter()
            if res is None:
                continue
            red, back = res
            sol = solver.solve(red)
            t2 = time.perf_counter()
            if sol.success:
                z = sol.x if back is None else np.concatenate([back[0] @ sol.x + back[1], sol.x])
            else:
                z = np.full(qp.n, np.nan)
            t_red.append(t1 - t0)
            t_solve.append(t2 - t1)
            if len(cond) < 1 + k // 10:
                cond.append(np.linalg.cond(red.H))
            ref = reference[k]
            err.append(np.max(np.abs(z - ref)) / (1.0 + np.max(np.abs(ref))) if ref is not None else np.nan)
            viol.append(qp.primal_residual(z) if sol.success else np.inf)
            sizes.add((red.n, red.b_eq.size + red.l_in.size))
        if not t_red:
            continue
        red_us, sol_us = np.array(t_red) * 1e6, np.array(t_solve) * 1e6
        rows.append({"form": name, "count": len(t_red), "sizes": sorted(sizes), "reduce": red_us, "solve": sol_us,
                     "total": red_us + sol_us, "cond": float(np.median(cond)), "err": float(np.nanmax(err)), "viol": float(np.max(viol))})
    return rows


def main(argv: list[str] | None = None, prog: str = "waiter qp-reduction") -> int:
    from .args import parser

    args = parser("qp-reduction", prog, __doc__.split("\n\n")[0]).parse_args(argv)
    scenes = [x for x in args.scenes.split(",") if x]
    qps, nv = [], 0
    for scene in scenes:
        more, nv = record_qps(scene, args.seconds, args.every)
        qps += more
    rows = compare(qps, nv)
    med = lambda x: f"{np.median(x):.0f} / {np.percentile(x, 99):.0f}"  # noqa: E731
    lines = [
        "| form | QPs | variables / general rows | reduce us | DAQP adapter us | sum us | cond(H) | max rel. diff. from full | max violation |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        sizes = ", ".join(f"{n} / {m}" for n, m in r["sizes"])
        lines.append(f"| {r['form']} | {r['count']} | {sizes} | {med(r['reduce'])} | {med(r['solve'])} | {med(r['total'])} | "
                     f"{r['cond']:.1e} | {r['err']:.1e} | {r['viol']:.1e} |")
    head = (f"{len(qps)} QPs of the {', '.join(scenes)} scene{'s' if len(scenes) > 1 else ''} ({args.seconds:g} s each, one tick in {args.every}); "
            "times median / p99 in microseconds")
    print(head)
    print("\n".join(lines))
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(f"{head}; command: waiter qp-reduction {' '.join(argv if argv is not None else sys.argv[1:])}\n\n")
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
