"""Controller tick latency per solver and stage, with the raw solver time on the same matrices.

    python -m benchmarks.tick_latency [--solvers daqp,proxqp,...] [--seconds 2] [--scenes stand]
                                      [--markdown FILE]

For every solver it runs the closed loop (JIT-compiled QP function) for the given simulated time
per scene, and reports median / p99 / max of each stage: robot terms (Pinocchio and the observer),
QP build (parameters and the compiled CasADi function), solve (the adapter, conversions included),
output (torques and forces) and the whole tick (from reading the state to writing the actuator
command). "raw" is the backend's own solve time on the same QPs (what the library reports, or the
time around its bare call), so tick / raw is the toolkit's overhead factor, measured in one run.
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from .config import load_config
from .scenario import run_episode

STAGES = ("terms", "build", "solve", "output", "tick")


def measure(solver: str, scene: str, seconds: float, codegen: str = "jit") -> dict:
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
                                 f"controller.codegen={codegen}", "controller.on_failure=hold"])
        s = run_episode(cfg, keep_log=True)
    finally:
        C.WholeBodyController.step = original
    log = s["_log"]
    res = {st: np.asarray(log[f"{st}_us"]) for st in STAGES}
    res["raw"] = np.asarray(raw)
    res["status"] = s["status"]
    res["realtime_factor"] = s["realtime_factor"]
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
    ap.add_argument("--codegen", default="jit", help="jit | vm")
    ap.add_argument("--markdown", default="", help="also write the table to this Markdown file")
    args = ap.parse_args(argv)
    solvers = [s for s in args.solvers.split(",") if s] or list(usable_solvers())
    header = "| scene | solver | terms | build | solve | output | tick | raw solve | tick / raw (median) | realtime x |"
    lines = [header, "|" + "---|" * 10]
    print("stage times in microseconds: median / p99 / max", file=sys.stderr)
    print(header)
    print(lines[1])
    for scene in args.scenes.split(","):
        for solver in solvers:
            r = measure(solver, scene, args.seconds, args.codegen)
            ratio = np.median(r["tick"]) / np.median(r["raw"]) if r["raw"].size else float("nan")
            row = (f"| {scene} | {solver} | " + " | ".join(_fmt(r[s]) for s in STAGES)
                   + f" | {_fmt(r['raw'])} | {ratio:.2f} | {r['realtime_factor']:.2f} |")
            if r["status"] not in ("success", "timeout"):  # a short walk ends before the goal
                row += f" ({r['status']})"
            lines.append(row)
            print(row, flush=True)
    if args.markdown:
        with open(args.markdown, "w") as fh:
            fh.write("Stage times in microseconds (median / p99 / max), "
                     f"{args.seconds:g} s of simulated time per row, codegen {args.codegen}.\n\n")
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
