"""Where the episode loop's time goes: each part of a `waiter run` tick timed over a whole episode.

The episode of the config (the default course unless told) runs as `waiter run` runs it, with a
timer around each part of :meth:`benchmarks.episode.loop.Episode.tick` and of the loop around it:
MuJoCo's ``mj_step1`` and the rest of its step, the state read (these three timed inside the
stepper's call, :mod:`benchmarks.episode.stepper`), the rest of that call (the run log's rows it
copies: the simulator's, and the tick's own arrays once they are bound; the stop rule's test of
each state), the estimate (the measurement noise and the robot terms), the planner, the
controller's step, the run log's row (what the loop writes of it), the pushes and hooks, the stop
rule, and what is left: the loop's own
Python, the timers' calls and the actuation's write. Per part: the mean per tick, the median and
p99 of its calls (us), and the share of the loop's wall time. Each timer adds about 0.1-0.3 us to the loop; the real-time
factor printed is the timed loop's, so it is a little below `waiter run`'s.
"""

from __future__ import annotations

import time

import numpy as np

PARTS = ("mj_step1", "mj_step2 + substeps", "state read", "stepper: log rows + call", "estimate (noise + robot terms)",
         "planner", "controller.step", "run log row", "pushes + hooks", "stop rule")


def _timed(fn, sink: list):
    clock = time.perf_counter

    def call(*args, **kwargs):
        t = clock()
        out = fn(*args, **kwargs)
        sink.append(clock() - t)
        return out

    return call


def measure(cfg) -> dict:
    """Run ``cfg``'s episode with its parts timed: per part (:data:`PARTS`) the time (s) of each
    call, with the run's log (``log``) and its summary's figures."""
    from ..episode.loop import Episode

    ep = Episode(cfg)
    parts: dict[str, list] = {name: [] for name in PARTS}
    st = ep.stepper
    clock = time.perf_counter

    def sim_call(fn, stepped: bool):
        def call(i: int) -> None:
            t = clock()
            fn(i)
            total = clock() - t
            out = st.out
            step = out.step_s if stepped else 0.0
            parts["mj_step1"].append(out.step1_s)
            parts["state read"].append(out.read_s)
            if stepped:
                parts["mj_step2 + substeps"].append(step)
            parts["stepper: log rows + call"].append(total - step - out.step1_s - out.read_s)

        return call

    st.advance, st.prepare = sim_call(st.advance, True), sim_call(st.prepare, False)
    noise_and_terms: list[float] = []
    ep.perturb.measure = _timed(ep.perturb.measure, noise_and_terms)
    ep.estimate.update = _timed(ep.estimate.update, noise_and_terms)
    ep.planner.update = _timed(ep.planner.update, parts["planner"])
    ep.controller.step = _timed(ep.controller.step, parts["controller.step"])
    ep.log.record = _timed(ep.log.record, parts["run log row"])  # a tick writes its row by one of the two
    ep.log.record_times = _timed(ep.log.record_times, parts["run log row"])
    ep._apply_pushes = _timed(ep._apply_pushes, parts["pushes + hooks"])
    ep.hooks = [_timed(h, parts["pushes + hooks"]) for h in ep.hooks]
    ep._should_stop = _timed(ep._should_stop, parts["stop rule"])
    summary = ep.run(keep_log=True)
    parts["estimate (noise + robot terms)"] = np.asarray(noise_and_terms).reshape(-1, 2).sum(axis=1)  # two calls a tick
    return {"ticks": ep.log.n, "wall_s": summary["wall_time_s"], "realtime_factor": summary["realtime_factor"],
            "status": summary["status"], "parts": {k: np.asarray(v, float) for k, v in parts.items()},
            "stepper_compiled": st.compiled, "log": summary.log}


def table(result: dict) -> str:
    """The Markdown table of :func:`measure`'s result (us per tick; the share of the loop's wall time)."""
    n, wall = result["ticks"], result["wall_s"]
    lines = [f"{n} ticks, {wall / n * 1e6:.1f} us a tick in all, real-time factor {result['realtime_factor']:.2f}"
             f" (the timed loop), status {result['status']}, the stepper {'compiled' if result['stepper_compiled'] else 'in Python'}",
             "", "| part | mean per tick (us) | median (us) | p99 (us) | share |", "|---|---|---|---|---|"]
    total = 0.0
    for name in PARTS:
        x = np.asarray(result["parts"][name], float) * 1e6
        total += x.sum()
        if x.size == 0:
            lines.append(f"| {name} | 0 | - | - | 0 % |")
            continue
        lines.append(f"| {name} | {x.sum() / n:.1f} | {np.median(x):.1f} | {np.percentile(x, 99):.1f} | {x.sum() / (wall * 1e6):.1%} |".replace("%", " %"))
    rest = wall * 1e6 - total
    lines.append(f"| the rest (the loop's Python, the timers, the actuation's write) | {rest / n:.1f} | - | - | {rest / (wall * 1e6):.1%} |".replace("%", " %"))
    return "\n".join(lines)


def main(argv: list[str] | None = None, prog: str = "waiter phases") -> int:
    from ..config import load_config
    from .args import parser

    args = parser("phases", prog, __doc__.split("\n")[0]).parse_args(argv)
    cfg = load_config(args.config, [*args.set, *([f"scenario.duration={args.seconds}"] if args.seconds else [])])
    blocks = []
    for r in range(args.repeat):
        text = table(measure(cfg))
        blocks.append(f"run {r + 1} of {args.repeat}: {text}" if args.repeat > 1 else text)
        print(blocks[-1], flush=True)
        print()
    if args.out:
        from ..outputs import write_text_atomic

        write_text_atomic(args.out, "\n\n".join(blocks) + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
