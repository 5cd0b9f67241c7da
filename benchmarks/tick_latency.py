"""Controller tick latency per solver and stage, with the raw solver time on the same matrices.

    python -m benchmarks.tick_latency [--solvers daqp,proxqp,...] [--seconds 2] [--scenes stand]
                                      [--terms numeric,symbolic] [--codegen jit,vm] [--presolve fixed,none]
                                      [--repeat N] [--fresh-cache] [--markdown FILE]

For every solver, robot-terms backend (``controller.terms``: Pinocchio numerically, or the symbolic
CasADi terms), evaluation mode (JIT-compiled or CasADi's VM) and presolve (``controller.presolve``:
fixed variables substituted, or none) it runs the closed loop for the given
simulated time per scene, side by side in one process, and reports median / p99 / max of each
stage: robot terms (Pinocchio or the compiled terms function, and the observer),
QP build (parameters and the compiled CasADi function), solve (presolve and adapter, conversions included),
output (torques and forces) and the whole tick (from reading the state to writing the actuator
command). "raw" is the backend's own solve time on the same QPs (what the library reports, or the
time around its bare call), so tick / raw is the toolkit's overhead factor, measured in one run.
"compile" is the time to build the compiled functions at start (QP + terms; with ``--fresh-cache``
an empty compile cache, i.e. a first start). With ``--repeat N`` every row runs N times, the rows
interleaved (this machine's speed drifts by tens of percent over minutes; interleaving spreads the
drift over all rows), the ticks pooled; "tick median per repeat" shows the spread between repeats.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile

import numpy as np

from .config import load_config
from .scenario import run_episode

STAGES = ("terms", "build", "solve", "output", "tick")


def measure(solver: str, scene: str, seconds: float, codegen: str = "jit", terms: str = "numeric",
            presolve: str = "fixed") -> dict:
    """Closed-loop stage timings (us) and the raw backend solve times of one solver on one scene."""
    import wbc.controller as C

    raw: list[float] = []
    original = C.WholeBodyController.step

    def step(self, *args, **kwargs):
        out = original(self, *args, **kwargs)
        if out.solution is not None and out.solution.success:
            raw.append(out.solution.solve_time_s * 1e6)
        return out

    C.WholeBodyController.step = step
    try:
        cfg = load_config(None, [f"scenario.name={scene}", f"scenario.duration={seconds}", f"controller.solver={solver}",
                                 f"controller.codegen={codegen}", f"controller.terms={terms}", f"controller.presolve={presolve}",
                                 "controller.on_failure=hold"])
        s = run_episode(cfg, keep_log=True)
    finally:
        C.WholeBodyController.step = original
    log = s["_log"]
    res = {st: np.asarray(log[f"{st}_us"]) for st in STAGES}
    res["raw"] = np.asarray(raw)
    res["status"] = s["status"]
    res["realtime_factor"] = s["realtime_factor"]
    res["compile_s"] = s["compile_s"] + s["terms_compile_s"]
    return res


def _fmt(x: np.ndarray) -> str:
    if x.size == 0:
        return "-"
    return f"{np.median(x):.0f} / {np.percentile(x, 99):.0f} / {np.max(x):.0f}"


def main(argv: list[str] | None = None) -> int:
    from wbc.solvers import usable_solvers

    ap = argparse.ArgumentParser(prog="python -m benchmarks.tick_latency", description=__doc__.split("\n\n")[0])
    ap.add_argument("--solvers", default="", help="comma-separated solver names (default: every usable one)")
    ap.add_argument("--scenes", default="stand,walk", help="comma-separated scenes (stand, walk)")
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per solver and scene")
    ap.add_argument("--codegen", default="jit", help="comma-separated evaluation modes: jit, vm")
    ap.add_argument("--terms", default="numeric", help="comma-separated robot-term backends: numeric, symbolic")
    ap.add_argument("--presolve", default="fixed", help="comma-separated presolve modes: fixed, none")
    ap.add_argument("--repeat", type=int, default=1, help="interleaved repetitions of every row, pooled")
    ap.add_argument("--fresh-cache", action="store_true", help="compile into an empty cache (first-start compile times)")
    ap.add_argument("--markdown", default="", help="also write the table to this Markdown file")
    args = ap.parse_args(argv)
    solvers = [s for s in args.solvers.split(",") if s] or list(usable_solvers())
    if args.fresh_cache:
        os.environ["LEGGED_WAITER_CACHE"] = tempfile.mkdtemp(prefix="waiter-cache-")
    header = ("| scene | solver | robot terms | codegen | presolve | terms | build | solve | output | tick | raw solve"
              " | tick / raw (median) | tick median per repeat | realtime x | compile s |")
    lines = [header, "|" + "---|" * 15]
    print("stage times in microseconds: median / p99 / max", file=sys.stderr)
    combos = [(scene, solver, terms, codegen, pre) for scene in args.scenes.split(",") for solver in solvers
              for terms in args.terms.split(",") for codegen in args.codegen.split(",") for pre in args.presolve.split(",")]
    runs: dict[tuple, list[dict]] = {c: [] for c in combos}
    for rep in range(args.repeat):  # interleaved, so a drift of the machine's speed hits every row alike
        for c in combos:
            scene, solver, terms, codegen, pre = c
            runs[c].append(measure(solver, scene, args.seconds, codegen=codegen, terms=terms, presolve=pre))
            print(f"repeat {rep + 1}/{args.repeat}: {' '.join(c)} done", file=sys.stderr, flush=True)
    for c, rs in runs.items():
        r = {k: np.concatenate([x[k] for x in rs]) for k in (*STAGES, "raw")}
        ratio = np.median(r["tick"]) / np.median(r["raw"]) if r["raw"].size else float("nan")
        per_rep = [np.median(x["tick"]) for x in rs]
        rtf = np.median([x["realtime_factor"] for x in rs])
        row = (f"| {' | '.join(c)} | " + " | ".join(_fmt(r[s]) for s in STAGES)
               + f" | {_fmt(r['raw'])} | {ratio:.2f} | {min(per_rep):.0f}-{max(per_rep):.0f} | {rtf:.2f}"
               f" | {rs[0]['compile_s']:.1f} |")
        bad = {x["status"] for x in rs} - {"success", "timeout"}  # a short walk ends before the goal
        if bad:
            row += f" ({', '.join(sorted(bad))})"
        lines.append(row)
    print("\n".join(lines))
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write("Stage times in microseconds (median / p99 / max), "
                     f"{args.seconds:g} s of simulated time per row and repetition ({args.repeat} interleaved, pooled); command: python -m benchmarks.tick_latency "
                     f"{' '.join(argv if argv is not None else sys.argv[1:])}\n\n")
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
