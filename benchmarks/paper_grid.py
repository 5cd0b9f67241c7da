"""The paper's 27 objects (m x mu x d) on the default course, one episode each, as a Markdown table.

    python -m benchmarks.paper_grid [--jobs 2] [--out FILE] [--set section.key=value ...]

A plain grid run (no repetitions, no statistics); ``waiter campaign`` (benchmarks issue) is the
general tool. Each row is the summary of one ``waiter run`` with that object.
"""

from __future__ import annotations

import argparse
import itertools
import sys
from multiprocessing import Pool

from .config import load_config
from .scenario import run_episode

MASSES = (0.2, 0.3, 0.4)
FRICTIONS = (0.4, 0.7, 1.0)
SIDES = (0.06, 0.08, 0.1)


def _one(args: tuple) -> dict:
    (m, mu, d), overrides = args
    s = run_episode(load_config(None, [*overrides, f"object.mass={m}", f"object.friction={mu}", f"object.side={d}"]))
    return {"m": m, "mu": mu, "d": d, **{k: s[k] for k in ("status", "slip_max_m", "object_goal_error_m", "R", "R_sim", "T", "S",
                                                        "qp_failures", "fallback_solves", "realtime_factor")}}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.paper_grid", description=__doc__.split("\n\n")[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE")
    args = ap.parse_args(argv)
    cells = [(c, tuple(args.set)) for c in itertools.product(MASSES, FRICTIONS, SIDES)]
    with Pool(args.jobs) as pool:
        rows = list(pool.imap(_one, cells))
    lines = ["| m (kg) | mu | d (m) | status | slip (mm) | goal error (mm) | R | R_sim | T (mm) | S | QP failures | fallback solves |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['m']} | {r['mu']} | {r['d']} | {r['status']} | {r['slip_max_m'] * 1e3:.2f} | {r['object_goal_error_m'] * 1e3:.1f}"
                     f" | {r['R']:.4f} | {r['R_sim']:.4f} | {r['T'] * 1e3:.2f} | {r['S']:.2f} | {r['qp_failures']} | {r['fallback_solves']} |")
    ok = sum(r["status"] == "success" for r in rows)
    lines.append(f"\n{ok} of {len(rows)} succeed.")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
