"""The ``waiter`` command line."""

from __future__ import annotations

import argparse
import json
import math
import sys

from robots.errors import WaiterError


def _jsonable(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None if math.isnan(x) else (1e308 if x > 0 else -1e308)
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def cmd_solvers(args) -> int:
    from wbc.solvers import usable_solvers

    for name in usable_solvers():
        print(name)
    return 0


def cmd_run(args) -> int:
    from .config import load_config
    from .scenario import run_episode

    cfg = load_config(args.config, args.set or [])
    summary = run_episode(cfg, log_path=args.log, progress=not args.quiet, keep_log=bool(args.plots or args.video),
                          video=args.video, view=args.view)
    log = summary.pop("_log", None)
    if args.plots and log is not None:
        from .episode_plots import plot_episode

        for p in plot_episode(log, args.plots):
            print(f"plot: {p}", file=sys.stderr)
    _print_summary(summary)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(_jsonable(summary), fh, indent=2)
    return 0 if summary["success"] else 1


def cmd_campaign(args) -> int:
    from .campaign import load_campaign
    from .executors import run_campaign

    camp = load_campaign(args.config, args.set or [])
    out = args.out or f"runs/{camp.name}"
    store = run_campaign(camp, out, jobs=args.jobs, executor=args.executor, address=args.address,
                         export_qps=args.export_qps, progress=not args.quiet, reuse=tuple(args.reuse or ()))
    rows = store.rows(camp.runs())
    ok = sum(bool(r.get("success")) for r in rows)
    print(f"campaign {camp.name}: {len(rows)} runs in {store.dir / 'runs.csv'}, {ok} successful, {len(rows) - ok} failed")
    for r in rows:
        if not r.get("success"):
            print(f"  run {r['run_index']} ({r['run_id']}): {r['status']} {r.get('error') or ''}".rstrip())
    return 0


def cmd_analyze(args) -> int:
    from .analysis import analyze

    print(analyze(args.dir))
    return 0


def cmd_plot(args) -> int:
    from .campaign_plots import plot_campaign

    for p in plot_campaign(args.dir):
        print(p)
    return 0


def cmd_export_c(args) -> int:
    from robots import Robot

    from wbc.controller import WholeBodyController
    from wbc.state_function import export_c

    from .config import load_config

    cfg = load_config(args.config, [*(args.set or []), "controller.codegen=vm"])
    ctrl = WholeBodyController(Robot(), cfg.controller, cfg.object_spec())
    files = export_c(ctrl, args.out)
    for kind, path in files.items():
        print(f"{kind}: {path}")
    print(f"robot terms: {json.loads(files['layout'].read_text())['robot_terms']}")
    print(f"how to call it: {files['source'].parent / 'README.md'}")
    return 0


def _print_summary(s: dict) -> None:
    c = s["config"]
    print(f"scenario {c['scenario']['name']}  solver {c['controller']['solver']}  cone {c['controller']['cone']}"
          f" k={c['controller']['cone_edges']}  object m={c['object']['mass']} mu={c['object']['friction']} d={c['object']['side']}")
    print(f"robot terms {s['terms']} ({s['terms_backend']})  codegen {s['codegen']}"
          f"  compile {s['compile_s'] + s['terms_compile_s']:.1f} s")
    print(f"status {s['status']}  sim {s['sim_time_s']:.2f} s  wall {s['wall_time_s']:.2f} s  realtime x{s['realtime_factor']:.2f}  setup {s['setup_s']:.1f} s")
    print(f"R {s['R']:.4f}  R_sim {s['R_sim']:.4f}  T {s['T']:.4f} m  S {s['S']:.3f}  slip {s['slip_max_m'] * 1e3:.3f} mm"
          f"  goal error {s['object_goal_error_m'] * 1e3:.1f} mm  QP failures {s['qp_failures']}  peak |q_dot| {s['peak_joint_speed']:.2f} rad/s")
    t, v = s["tick_us"], s["solve_us"]
    print(f"tick us: median {t['median']:.0f}  p99 {t['p99']:.0f}  max {t['max']:.0f}   solve us: median {v['median']:.0f}  p99 {v['p99']:.0f}")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="waiter", description="Whole-body QP control of a legged waiter: run, benchmark, compare.")
    sub = ap.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solvers", help="print the usable QP solver names, one per line")
    s.set_defaults(func=cmd_solvers)
    r = sub.add_parser("run", help="run one episode and print its summary")
    r.add_argument("config", nargs="?", help="TOML config file (defaults for every missing key)")
    r.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)")
    r.add_argument("--json", metavar="FILE", help="write the summary as JSON")
    r.add_argument("--log", metavar="FILE", help="write the run log (.npz)")
    r.add_argument("--plots", metavar="DIR", help="write the episode's figures (PNG + SVG)")
    r.add_argument("--video", metavar="FILE", help="render an MP4 offscreen (MUJOCO_GL=egl)")
    r.add_argument("--view", action="store_true", help="open the MuJoCo viewer")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.set_defaults(func=cmd_run)
    c = sub.add_parser("campaign", help="run a campaign (a grid of runs) into DIR/runs.csv; resumable")
    c.add_argument("config", help="campaign TOML file, or a shipped campaign: paper, solvers, cones, planners, quick")
    c.add_argument("--jobs", type=int, default=None, help="parallel runs (default: the number of cores)")
    c.add_argument("--executor", default="local", help="local (processes, default) | ray")
    c.add_argument("--address", default=None, help="Ray cluster address (default: start a local Ray)")
    c.add_argument("--out", default=None, help="campaign directory (default: runs/<campaign name>)")
    c.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a key in every run (repeatable)")
    c.add_argument("--export-qps", type=int, default=0, metavar="N", help="save N QPs per run (qpsolvers .npz) under DIR/qps/")
    c.add_argument("--reuse", action="append", metavar="DIR", help="copy finished runs with identical configs from another campaign directory (repeatable)")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    c.set_defaults(func=cmd_campaign)
    a = sub.add_parser("analyze", help="ANOVA, normality and pairwise tests of a campaign (Markdown + CSV)")
    a.add_argument("dir", help="campaign directory (holds runs.csv)")
    a.set_defaults(func=cmd_analyze)
    e = sub.add_parser("export-c", help="write the QP assembly (robot state -> QP data) as C sources into DIR")
    e.add_argument("config", nargs="?", help="TOML config file (defaults for every missing key)")
    e.add_argument("--out", required=True, metavar="DIR", help="directory for the .c/.h files, layout and calling note")
    e.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)")
    e.set_defaults(func=cmd_export_c)
    p = sub.add_parser("plot", help="the campaign's figures (PNG + SVG) in DIR/plots/")
    p.add_argument("dir", help="campaign directory (holds runs.csv)")
    p.set_defaults(func=cmd_plot)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except WaiterError as exc:
        print(f"waiter: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
