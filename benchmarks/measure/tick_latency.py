"""Controller tick latency per solver and stage, with the solver's own time on the same QPs.

    waiter latency [--solvers daqp,proxqp,...] [--seconds 2] [--scenes stand,walk]
                   [--terms numeric,symbolic] [--codegen jit,vm] [--tick fused,structured,staged]
                   [--repeat N] [--fresh-cache] [--replay SECONDS] [--out FILE]

For every solver, robot-terms backend (``controller.terms``), evaluation mode (``controller.codegen``)
and tick (``controller.tick``: the fused compiled call, structured, or staged) it runs the closed loop for the
given simulated time per scene, side by side in one process, and reports median / p99 / max of each
stage: ``estimate`` (state reading and robot terms), ``plan``, ``control`` (the controller's step),
``solve`` (its solve stage: the whole compiled call in the fused tick) and the whole ``tick`` (from
reading the state to writing the actuator command). "raw" is the solver's own time on the same
QPs: what the backend reports for its solve (DAQP: its setup and solve time, measured in C); in the
fused and the structured ticks, where DAQP runs inside the tick's C code, each tick's QP is
re-solved by DAQP's own Python API after the tick (outside its timing) for that number: raw is then
what DAQP alone takes on the QP, the reference both ticks are compared with. tick / raw is the toolkit's overhead
factor. "compile" is the time to build the compiled functions at start (with ``--fresh-cache`` an
empty compile cache, i.e. a first start). With ``--repeat N`` every row runs N times, the rows
interleaved (this machine's speed drifts over minutes; interleaving spreads the drift over all
rows), the ticks pooled; "tick median per repeat" shows the spread between repeats. ``--replay S``
adds the robot terms + ``controller.step`` alone on S seconds of recorded course states
(:func:`replay`).
"""

from __future__ import annotations

import os
import sys
import tempfile

import numpy as np

from ..config import load_config
from ..episode import TickInfo, run_episode

STAGES = ("estimate", "plan", "control", "solve", "tick")


class RawSolveTime:
    """A hook: the solver's own time of each tick's solve (re-solved by DAQP's API in the fused tick)."""

    def __init__(self) -> None:
        from wbc.solvers.daqp_direct import DaqpAdapter

        self.times: list[float] = []
        self._daqp = DaqpAdapter()

    def __call__(self, info: TickInfo) -> None:
        out = info.output
        if np.isfinite(out.raw_solve_time_s):
            if out.success and not out.fallback:
                self.times.append(out.raw_solve_time_s * 1e6)
        elif out.success and not out.fallback:
            sol = self._daqp.solve(info.controller.qp)
            if sol.success:
                self.times.append(sol.solve_time_s * 1e6)


def measure(solver: str, scene: str, seconds: float, codegen: str = "jit", terms: str = "symbolic", tick: str = "auto",
            overrides: tuple[str, ...] = ()) -> dict:
    """Closed-loop stage timings (us) and the solver's own solve times of one configuration on one
    scene; ``overrides`` are further ``section.key=value`` settings (``planner.com=mpc``, ...)."""
    cfg = load_config(None, [f"scenario.name={scene}", f"scenario.duration={seconds}", f"controller.solver={solver}",
                             f"controller.codegen={codegen}", f"controller.terms={terms}", f"controller.tick={tick}",
                             "controller.on_failure=hold", *overrides])
    raw = RawSolveTime()
    s = run_episode(cfg, keep_log=True, hooks=[raw])
    res = {st: np.asarray(s.log[f"{st}_us"]) for st in STAGES}
    res["raw"] = np.asarray(raw.times)
    res.update(status=s["status"], realtime_factor=s["realtime_factor"], compile_s=s.get("compile_s", 0.0) + s["terms_compile_s"],
               tick_mode=s["controller"].get("tick", "-"))
    return res


class StateRecorder:
    """A hook: copies of every tick's measured state, references and contact mode (for :func:`replay`)."""

    def __init__(self) -> None:
        self.ticks: list[tuple] = []

    def __call__(self, info: TickInfo) -> None:
        est = info.estimate
        self.ticks.append((est.q.copy(), est.v.copy(), est.foot_contact.copy(), info.refs.vector.copy(),
                           info.contact.stance.copy(), info.contact.vector.copy()))


def replay(seconds: float, passes: int = 3, seed: int = 0, overrides: tuple[str, ...] = ()) -> dict:
    """The robot terms and ``controller.step`` alone, timed on the recorded states of ``seconds`` of
    the default course (after its first second), ``passes`` times in a shuffled order: the figure
    that compares with another controller's tick on the same states (no simulator, planner or log)."""
    import time

    from wbc.references import ContactState, References

    cfg = load_config(None, [f"scenario.duration={seconds + 1.0}", *overrides])
    rec = StateRecorder()
    s = run_episode(cfg, hooks=[rec])
    from ..episode import Episode

    ep = Episode(cfg)
    est, ctl = ep.estimate, ep.controller
    refs, contact = References(), ContactState()
    ticks = rec.ticks[int(round(1.0 / ep.dt)):]
    order = np.concatenate([np.random.default_rng(seed + i).permutation(len(ticks)) for i in range(passes)])
    terms_us, step_us, failed = np.empty(order.size), np.empty(order.size), 0
    clock = time.perf_counter
    for i, k in enumerate(order):
        q, v, feet, r, stance, c = ticks[k]
        est.q[:], est.v[:], est.foot_contact[:] = q, v, feet
        refs.vector[:], contact.stance[:], contact.vector[:] = r, stance, c
        t0 = clock()
        est.terms.update(est.q, est.v)
        t1 = clock()
        out = ctl.step(est, refs, contact)
        t2 = clock()
        terms_us[i], step_us[i] = (t1 - t0) * 1e6, (t2 - t1) * 1e6
        failed += not out.success
    return {"states": len(ticks), "passes": passes, "terms": terms_us, "step": step_us, "sum": terms_us + step_us,
            "failed": failed, "status": s["status"]}


def _fmt(x: np.ndarray) -> str:
    if x.size == 0:
        return "-"
    return f"{np.median(x):.0f} / {np.percentile(x, 99):.0f} / {np.max(x):.0f}"


def main(argv: list[str] | None = None, prog: str = "waiter latency") -> int:
    from wbc.solvers import usable_solvers

    from .args import parser

    args = parser("latency", prog, __doc__.split("\n\n")[0]).parse_args(argv)
    solvers = list(usable_solvers()) if args.solvers == "all" else [s for s in args.solvers.split(",") if s]
    if args.fresh_cache:
        os.environ["LEGGED_WAITER_CACHE"] = tempfile.mkdtemp(prefix="waiter-cache-")
    header = ("| scene | solver | robot terms | codegen | tick | estimate | plan | plan mean | control | solve | tick | raw solve"
              " | tick / raw (median) | tick median per repeat | realtime x | compile s |")
    lines = [header, "|" + "---|" * 16]
    print("stage times in microseconds: median / p99 / max", file=sys.stderr)
    combos = [(scene, solver, terms, codegen, tick) for scene in args.scenes.split(",") for solver in solvers
              for terms in args.terms.split(",") for codegen in args.codegen.split(",") for tick in args.tick.split(",")
              if not (tick in ("fused", "structured") and solver != "daqp")]
    runs: dict[tuple, list[dict]] = {c: [] for c in combos}
    for rep in range(args.repeat):  # interleaved, so a drift of the machine's speed hits every row alike
        for c in combos:
            scene, solver, terms, codegen, tick = c
            runs[c].append(measure(solver, scene, args.seconds, codegen=codegen, terms=terms, tick=tick, overrides=tuple(args.set)))
            print(f"repeat {rep + 1}/{args.repeat}: {' '.join(c)} done", file=sys.stderr, flush=True)
    for c, rs in runs.items():
        r = {k: np.concatenate([x[k] for x in rs]) for k in (*STAGES, "raw")}
        ratio = np.median(r["tick"]) / np.median(r["raw"]) if r["raw"].size else float("nan")
        per_rep = [np.median(x["tick"]) for x in rs]
        rtf = np.median([x["realtime_factor"] for x in rs])
        label = (*c[:4], rs[0]["tick_mode"])
        cells = [_fmt(r[s]) for s in STAGES]
        cells.insert(STAGES.index("plan") + 1, f"{np.mean(r['plan']):.0f}")  # amortised: a planner that re-plans every n ticks
        row = (f"| {' | '.join(label)} | " + " | ".join(cells)
               + f" | {_fmt(r['raw'])} | {ratio:.2f} | {min(per_rep):.0f}-{max(per_rep):.0f} | {rtf:.2f}"
               f" | {rs[0]['compile_s']:.1f} |")
        bad = {x["status"] for x in rs} - {"success", "timeout"}  # a short walk ends before the goal
        if bad:
            row += f" ({', '.join(sorted(bad))})"
        lines.append(row)
    if args.replay > 0:
        rp = replay(args.replay, overrides=tuple(args.set))
        lines += ["", f"Replay: {rp['states']} recorded course states x {rp['passes']} shuffled passes"
                      f" ({rp['failed']} failed solves); us, median / p99 / max", "",
                  "| robot terms | controller.step | terms + step |", "|---|---|---|",
                  f"| {_fmt(rp['terms'])} | {_fmt(rp['step'])} | {_fmt(rp['sum'])} |"]
    print("\n".join(lines))
    if args.out:
        with open(args.out, "w") as fh:
            fh.write("Stage times in microseconds (median / p99 / max), "
                     f"{args.seconds:g} s of simulated time per row and repetition ({args.repeat} interleaved, pooled); command: waiter latency "
                     f"{' '.join(argv if argv is not None else sys.argv[1:])}\n\n")
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
