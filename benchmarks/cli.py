"""The ``waiter`` command line.

Exit status: 0 success; 1 the episode did not succeed (``run``) or some runs of a campaign failed
(``campaign``); 2 bad input (a config key, value, solver name, file or output path), with a one-line
message naming it; 3 the run ended but an output could not be written (a full disk: the summary is
printed, the previous file kept); 128 + the signal's number when SIGINT (130), SIGTERM (143) or
SIGHUP (129) stopped it, after keeping what ran.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

def offscreen_gl() -> str | None:
    """The OpenGL back end MuJoCo should render with offscreen, chosen by platform: EGL on a Linux
    machine without a display (a server, CI), nothing forced elsewhere (macOS renders with its own
    CGL, and forcing EGL there makes MuJoCo refuse to start; Windows uses WGL) or when the user set
    ``MUJOCO_GL``."""
    if os.environ.get("MUJOCO_GL") or not sys.platform.startswith("linux"):
        return None
    return None if (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) else "egl"


if offscreen_gl():
    os.environ["MUJOCO_GL"] = offscreen_gl()  # MuJoCo reads it when first imported: before anything below imports it

from robots.errors import WaiterError  # noqa: E402

from .atomic import atomic_open  # noqa: E402
from .measure.args import TOOLS, HelpFormatter  # noqa: E402  (light: the tools' argument definitions)
from .outputs import output_dir, output_file, refuse_clashes, write_text_atomic  # noqa: E402

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_OUTPUT, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")
"""Each ends a run as Ctrl-C does: what ran is kept, the exit status is 128 + the signal's number."""
_received: list[int] = []


def _stop_on_signal(signum, frame) -> None:
    """The first stop signal raises KeyboardInterrupt where the program is (the episode loop keeps
    what ran); the ones after it are ignored while the summary and the log are written."""
    if not _received:
        _received.append(signum)
        raise KeyboardInterrupt
    print("waiter: still saving what ran (SIGKILL stops at once)", file=sys.stderr)


def install_stop_signals() -> dict:
    """Handle the stop signals (not those ignored, as ``nohup`` ignores SIGHUP); returns the handlers
    replaced, for :func:`main` to put back."""
    import signal

    _received.clear()
    previous = {}
    for name in STOP_SIGNALS:
        sig = getattr(signal, name, None)
        if sig is not None and signal.getsignal(sig) is not signal.SIG_IGN:
            previous[sig] = signal.signal(sig, _stop_on_signal)
    return previous


def _interrupted_status() -> int:
    return 128 + _received[0] if _received else EXIT_INTERRUPTED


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
    return EXIT_OK


def cmd_config(args) -> int:
    from .config import load_config, to_toml

    print(to_toml(load_config(args.config, args.set or [])), end="")
    return EXIT_OK


def refuse_custom_from_files(customs: set[str], args) -> None:
    """A ``controller.custom`` that a file names (not ``--set`` on this command line) is imported and
    run only with ``--allow-custom``: a config shared with you cannot run code unasked."""
    from .config import parse_override

    typed = {parse_override(s).get("controller", {}).get("custom") for s in args.set or []}
    unasked = sorted(c for c in customs if c and c not in typed)
    if unasked and not args.allow_custom:
        raise WaiterError(f"{args.config} names controller.custom = {unasked[0]!r}: importing it runs that module's code; "
                          "pass --allow-custom to run it (or give it with --set controller.custom=...)")


def cmd_run(args) -> int:
    from .config import load_config

    cfg = load_config(args.config, args.set or [])
    refuse_custom_from_files({cfg.controller.custom}, args)
    js, lg = output_file(args.json, "--json"), output_file(args.log, "--log")
    video = output_file(args.video, "--video")
    refuse_clashes([("the config", args.config)], [("--json", js), ("--log", lg), ("--video", video)])
    plots = output_dir(args.plots, "--plots")
    if video is not None:
        from .episode.video import check_rendering

        check_rendering()
    from .episode import run_episode

    summary = run_episode(cfg, log_path=str(lg) if lg else None, progress=not args.quiet, keep_log=bool(plots),
                          video=str(video) if video else None, view=args.view)
    if plots is not None and summary.log is not None:
        from .episode.plots import plot_episode

        for p in plot_episode(summary.log, plots):
            print(f"plot: {p}", file=sys.stderr)
    _print_summary(summary)
    failed_outputs = [f"--log {summary['log_error']}"] if "log_error" in summary else []
    if lg is not None and not failed_outputs:
        print(f"log: {lg}", file=sys.stderr)
    if js is not None:
        try:
            write_text_atomic(js, json.dumps(_jsonable(dict(summary)), indent=2))
        except OSError as exc:
            failed_outputs.append(f"--json {js}: {exc.strerror or exc}")
    for f in failed_outputs:
        print(f"waiter: error: cannot write {f} (the previous file, if any, is kept; the summary is above)", file=sys.stderr)
    if summary["status"] == "interrupted":
        print("waiter: interrupted; the summary and log above cover the ticks that ran", file=sys.stderr)
        return _interrupted_status()
    if failed_outputs:
        return EXIT_OUTPUT
    return EXIT_OK if summary["success"] else EXIT_FAILED


DRY_RUN_SAMPLE = 5


def cmd_campaign(args) -> int:
    if args.executor == "local" and not args.dry_run:  # its imports beside this process's (.campaign.server)
        from .campaign.server import start_worker_server

        start_worker_server()
    from .campaign import load_campaign, run_campaign
    from .campaign.executors import default_jobs
    from .campaign.grid import estimate_wall_s, select_runs

    camp = load_campaign(args.config, args.set or [], large_ok=args.yes or args.dry_run)
    out = args.out or str(Path("runs") / camp.name)
    refuse_clashes([("--reuse", r) for r in args.reuse or ()], [("--out", out)])
    if not args.dry_run:
        output_dir(out, "--out")
    elif Path(out).exists() and not Path(out).is_dir():
        raise WaiterError(f"--out {out!r} is a file; expected a directory")
    specs = select_runs(camp.runs(), args.where or [])
    refuse_custom_from_files({spec.config["controller"]["custom"] for spec in specs}, args)
    jobs = args.jobs or default_jobs()
    est = estimate_wall_s(specs, jobs)
    est_text = f"{est / 3600.0:.1f} h" if est >= 3600 else f"{max(1, round(est / 60.0))} min"
    print(f"campaign {camp.name}: {len(specs)} runs into {out}, about {est_text} with --jobs {jobs} (a rough estimate from "
          "each run's simulated length; runs already done or reused are skipped)", file=sys.stderr)
    if args.dry_run:
        print(f"factors: {', '.join(camp.factors) or '(none)'}; repetitions {camp.repetitions} from seed {camp.seed0}")
        for spec in specs[:DRY_RUN_SAMPLE]:
            print(f"  run {spec.index} {spec.run_id} {spec.variant + ' ' if spec.variant else ''}{json.dumps(spec.swept)}")
        if len(specs) > DRY_RUN_SAMPLE:
            print(f"  ... and {len(specs) - DRY_RUN_SAMPLE} more; nothing was written")
        return EXIT_OK
    store = run_campaign(camp, out, jobs=args.jobs, executor=args.executor, address=args.address,
                         export_qps=args.export_qps, progress=not args.quiet, reuse=tuple(args.reuse or ()),
                         overwrite=args.overwrite, retry_failed=args.retry_failed,
                         where=tuple(args.where or ()))
    rows = store.rows(camp.runs())
    ok = sum(str(r.get("success")).lower() == "true" for r in rows)
    print(f"campaign {camp.name}: {len(rows)} runs in {store.dir / 'runs.csv'}, {ok} successful, {len(rows) - ok} failed")
    for r in rows:
        if str(r.get("success")).lower() != "true":
            print(f"  run {r['run_index']} ({r['run_id']}): {r['status']} {r.get('error') or ''}".rstrip())
    return EXIT_OK if ok == len(rows) else EXIT_FAILED


def cmd_analyze(args) -> int:
    from .campaign.analysis import analyze

    print(analyze(args.dir))
    return EXIT_OK


def cmd_compare(args) -> int:
    from .campaign.analysis import compare

    out = output_file(args.out, "--out")
    campaigns = {}
    for item in args.campaigns:
        label, sep, directory = item.partition("=")
        if not sep or not label or not directory:
            raise WaiterError(f"compare: {item!r} is not LABEL=DIR or LABEL=DIR:VARIANT (e.g. consistent=results/paper)")
        variant = None
        head, colon, tail = directory.rpartition(":")
        if colon and not Path(directory).is_dir() and head and tail:
            directory, variant = head, tail
        campaigns[label] = (directory, variant)
    if out:
        inputs = [(f"{label}'s {name}", Path(d) / name) for label, (d, _) in campaigns.items()
                  for name in ("runs.csv", "campaign.json")]
        refuse_clashes(inputs, [("--out", out), ("--out's table", out.with_suffix(".csv"))])
    table, text = compare(campaigns)
    if out:
        write_text_atomic(out, text + "\n")
        with atomic_open(out.with_suffix(".csv")) as fh:
            table.to_csv(fh, index=False)
    print(text)
    return EXIT_OK


def cmd_plot(args) -> int:
    from .campaign.plots import plot_campaign

    paths, notes = plot_campaign(args.dir)
    for p in paths:
        print(p)
    for n in notes:
        print(f"waiter: {n}", file=sys.stderr)
    return EXIT_OK


def cmd_relabel(args) -> int:
    from .campaign.relabel import relabel

    marked, rerun = relabel(args.dir, args.jobs)
    print(f"{args.dir}: {marked} rows marked with the current status rule, {len(rerun)} qp_failure runs made again"
          + (f" ({', '.join(rerun)})" if rerun else ""))
    return EXIT_OK


def cmd_report(args) -> int:
    from .campaign.report import write_report

    print(write_report(args.dir, output_file(args.out, "--out")))
    return EXIT_OK


def cmd_export_c(args) -> int:
    from robots import Robot
    from wbc.controller import WholeBodyController
    from wbc.state_function import export_c

    from .config import load_config

    cfg = load_config(args.config, [*(args.set or []), "controller.codegen=vm", "controller.tick=staged"])
    out = output_dir(args.out, "--out")
    obj = cfg.object_spec()
    ctrl = WholeBodyController(Robot(object_side=obj.side, description=cfg.robot.load()), cfg.controller, obj)
    files = export_c(ctrl, out)
    for kind, path in files.items():
        print(f"{kind}: {path}")
    print(f"robot terms: {json.loads(files['layout'].read_text())['robot_terms']}")
    print(f"how to call it: {files['source'].parent / 'README.md'}")
    return EXIT_OK


def cmd_tool(args) -> int:
    """The measurement tools: their own argument parsers, run as subcommands."""
    import importlib

    module = importlib.import_module(f"benchmarks.measure.{TOOLS[args.command][0]}")
    return module.main(args.rest, prog=f"waiter {args.command}")


def _print_summary(s: dict) -> None:
    c = s["config"]
    ctrl = s.get("controller", {})
    print(f"scenario {c['scenario']['name']}  solver {c['controller']['solver']}  cone {c['controller']['cone']}"
          f" k={c['controller']['cone_edges']}  object m={c['object']['mass']} mu={c['object']['friction']} d={c['object']['side']}")
    print(f"robot terms {s['terms']} ({s['terms_backend']})  tick {ctrl.get('tick', '-')}  codegen {ctrl.get('codegen', '-')}"
          f"  compile {s.get('compile_s', 0.0) + s['terms_compile_s']:.1f} s")
    print(f"status {s['status']}  sim {s['sim_time_s']:.2f} s  wall {s['wall_time_s']:.2f} s  realtime x{s['realtime_factor']:.2f}  setup {s['setup_s']:.1f} s")
    if "R" in s:
        print(f"R {s['R']:.4f}  R_sim {s['R_sim']:.4f}  T {s['T']:.4f} m  S {s['S']:.3f}  slip {s['slip_max_m'] * 1e3:.3f} mm"
              f"  goal error {s['object_goal_error_m'] * 1e3:.1f} mm  QP failures {s['qp_failures']}  peak |q_dot| {s['peak_joint_speed']:.2f} rad/s")
    t, v = s["tick_us"], s["solve_us"]
    print(f"tick us: median {t['median']:.0f}  p99 {t['p99']:.0f}  max {t['max']:.0f}   solve us: median {v['median']:.0f}  p99 {v['p99']:.0f}")


def cmd_robot(args) -> int:
    """``waiter robot list | check DESC | import SOURCE``."""
    from robots.check import check_robot
    from robots.description import find_description, load_description, shipped_robots

    if args.action == "list":
        for name, path in shipped_robots().items():
            d = load_description(path)
            print(f"{name}\t{d.model.name}\t{d.license}")
        return EXIT_OK
    if not args.target:
        raise WaiterError(f"waiter robot {args.action}: name a description file or a shipped robot ({', '.join(shipped_robots())})")
    if args.action == "check":
        desc, problems = check_robot(args.target)
        for p in problems:
            print(f"problem: {p}")
        if not problems:
            from robots import Robot

            r = Robot(description=desc)
            print(f"ok: {desc.name}: {r.mass:.3f} kg, {r.nj} joints ({len(desc.leg_joints)} legs, {len(desc.arm.joints)} arm), "
                  f"feet {', '.join(desc.foot_frames)}, tray {desc.tray.site}; the course's lintel at {desc.lintel_height:.3f} m")
        return EXIT_OK if not problems else EXIT_FAILED
    from robots.urdf_import import PACKAGE_PREFIX, import_description, resolve_urdf

    target = Path(args.target)
    if target.suffix == ".urdf" or args.target.startswith(PACKAGE_PREFIX):
        return _import_bare_urdf(resolve_urdf(args.target), args, args.target if args.target.startswith(PACKAGE_PREFIX) else None)
    if args.tray_link:
        raise WaiterError("waiter robot import: --tray-link is for a bare URDF; a description names its tray link in [import]")
    desc = load_description(target) if target.suffix == ".toml" else find_description(args.target)
    out = output_dir(args.out, "--out")
    path = import_description(desc, out / desc.model.name if out is not None else None)
    print(f"wrote {path}")
    return EXIT_OK


def _import_bare_urdf(urdf: Path, args, source: str | None) -> int:
    """A draft description (legs, feet, arm, locks from the URDF's tree; TODOs for the rest) and its MJCF."""
    from robots.description import load_description
    from robots.urdf_draft import draft_description
    from robots.urdf_import import import_description

    if not args.tray_link:
        raise WaiterError(f"waiter robot import {args.target}: a bare URDF needs --tray-link LINK (the link the tray is fixed to)")
    out = output_dir(args.out or ".", "--out")
    name, text = draft_description(urdf, args.tray_link, out, source)
    desc_path = out / f"{name}.toml"
    if desc_path.exists():
        raise WaiterError(f"{desc_path} exists (a description, perhaps edited): remove it or choose another --out")
    write_text_atomic(desc_path, text)
    model = import_description(load_description(desc_path))
    print(f"wrote {desc_path} (a draft: fill in its TODOs) and {model}")
    print(f"next: waiter robot check {desc_path}")
    return EXIT_OK


EXAMPLES = {
    "run": ["waiter run", "waiter run --set controller.cone=exact --set controller.solver=clarabel --json out.json --log out.npz",
            "waiter run runs/paper/configs/<id>.json        # reproduce a campaign run", "waiter run out.json   # a run's --json summary"],
    "campaign": ["waiter campaign quick --jobs 2", "waiter campaign paper --jobs 2 --out results/paper",
                 "waiter campaign quick --retry-failed --out runs/quick"],
    "config": ["waiter config --set planner.name=ocp > my.toml && waiter run my.toml"],
    "analyze": ["waiter analyze results/paper"],
    "compare": ["waiter compare consistent=results/paper paper=results/paper_formulation --out results/formulations.md",
                "waiter compare daqp=results/paper_controller:daqp aul=results/paper_controller:aul"],
    "plot": ["waiter plot results/paper"],
    "solvers": ["waiter solvers", "waiter run --set controller.solver=$(waiter solvers | sed -n 2p)   # the second usable one"],
    "latency": ["waiter latency --solvers daqp,clarabel --scenes walk,course --seconds 4",
                "waiter latency --scenes course --seconds 2 --replay 6 --out latency.md   # + terms and controller.step alone",
                "waiter latency --set planner.com=mpc --scenes course"],
    "phases": ["waiter phases", "waiter phases --set planner.com=mpc --seconds 10 --repeat 3 --out phases.md"],
    "qp-reduction": ["waiter qp-reduction --scenes walk,course --seconds 3 --out reduction.md"],
    "hard-case": ["waiter hard-case --out build/hard_case --set object.friction=0.4 --set planner.speed=0.3"],
    "qpbenchmark": ["waiter campaign quick --export-qps 5 --out runs/quick && waiter qpbenchmark runs/quick/qps",
                    "waiter qpbenchmark runs/quick/qps --solvers daqp,osqp --settings default"],
    "relabel": ["waiter relabel results/paper_formulation"],
    "report": ["waiter report results/paper                  # results/paper/report.html",
               "waiter report runs/quick --out quick.html"],
    "export-c": ["waiter export-c --out build/wbc_c"],
    "robot": ["waiter robot list", "waiter robot check b1_z1", "waiter robot check my_robot.toml",
              "waiter robot import robots/models/b1_z1.toml --out build/models   # URDF -> MJCF from its [import] table",
              "waiter robot import my_robot.urdf --tray-link wrist_link --out my_robot/   # a draft description + its MJCF"],
}


def _epilog(name: str) -> str:
    examples = EXAMPLES.get(name, [])
    return "examples:\n" + "\n".join(f"  {e}" for e in examples) if examples else ""


def build_parser() -> argparse.ArgumentParser:
    from importlib import metadata

    from . import shipped_campaigns

    shipped = ", ".join(shipped_campaigns())
    ap = argparse.ArgumentParser(prog="waiter", description="Whole-body QP control of a legged waiter: run, benchmark, compare.",
                                 epilog="exit status: 0 success, 1 a run (or a campaign's run) failed, 2 bad input, 3 an output could not be written, "
                                        "128 + N stopped by signal N (130 Ctrl-C, 143 SIGTERM, 129 SIGHUP)",
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    try:
        version = metadata.version("legged-waiter")
    except metadata.PackageNotFoundError:  # pragma: no cover - running from a checkout without installing
        version = "unknown"
    ap.add_argument("--version", action="version", version=f"waiter (legged-waiter) {version}")
    sub = ap.add_subparsers(dest="command", required=True)
    fmt = HelpFormatter

    def add(name: str, help_: str):
        return sub.add_parser(name, help=help_, description=help_, epilog=_epilog(name), formatter_class=fmt)

    s = add("solvers", "print the usable QP solver names, one per line")
    s.set_defaults(func=cmd_solvers)
    r = add("run", "run one episode and print its summary")
    r.add_argument("config", nargs="?", help="config file: TOML, a stored run config (JSON) or a run's --json summary")
    r.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)")
    r.add_argument("--json", metavar="FILE", help="write the summary as JSON")
    r.add_argument("--log", metavar="FILE", help="write the run log (.npz, compressed) at exactly FILE")
    r.add_argument("--plots", metavar="DIR", help="write the episode's figures (PNG + SVG)")
    r.add_argument("--video", metavar="FILE", help="render an MP4 offscreen (needs the 'video' extra)")
    r.add_argument("--view", action="store_true", help="open the MuJoCo viewer, paced to real time")
    r.add_argument("--quiet", action="store_true", help="no progress line")
    r.add_argument("--allow-custom", action="store_true", help="let the config file's controller.custom import and run its module")
    r.set_defaults(func=cmd_run)
    g = add("config", "print the resolved config as TOML (every key; `waiter run` reads it back)")
    g.add_argument("config", nargs="?", help="config file (TOML or JSON)")
    g.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)")
    g.set_defaults(func=cmd_config)
    c = add("campaign", "run a campaign (a grid of runs) into DIR/runs.csv; resumable")
    c.add_argument("config", help=f"campaign TOML file, or a shipped campaign: {shipped}")
    c.add_argument("--jobs", type=int, default=None, help="parallel runs (default: the number of cores)")
    c.add_argument("--executor", default="local", help="local (processes, default) | ray")
    c.add_argument("--address", default=None, help="Ray cluster address (default: start a local Ray)")
    c.add_argument("--out", default=None, help="campaign directory (default: runs/<campaign name>)")
    c.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a key in every run (repeatable)")
    c.add_argument("--export-qps", type=int, default=0, metavar="N", help="save N QPs per run (qpsolvers .npz) under DIR/qps/")
    c.add_argument("--reuse", action="append", metavar="DIR", help="copy finished runs with identical configs from another campaign directory (repeatable)")
    c.add_argument("--retry-failed", action="store_true", help="redo the runs that did not finish (status error, crashed or timeout_wall)")
    c.add_argument("--where", action="append", metavar="KEY=VALUE",
                   help="run only the runs with this swept value (repeatable; e.g. scenario.seed=0); the rest stay for a later call")
    c.add_argument("--overwrite", action="store_true", help="let this campaign take over a directory that holds another one")
    c.add_argument("--quiet", action="store_true", help="no progress bar")
    c.add_argument("--dry-run", action="store_true", help="print the plan (runs, a sample, a time estimate) and write nothing")
    c.add_argument("--yes", action="store_true", help="run a campaign of more than 2,000 runs")
    c.add_argument("--allow-custom", action="store_true", help="let the campaign's controller.custom import and run its module")
    c.set_defaults(func=cmd_campaign)
    rl = add("relabel", "bring a stored campaign table to the current status rule (a run's status is its physical "
                        "outcome): rows that cannot change are marked, qp_failure runs are made again from their stored configs")
    rl.add_argument("dir", help="campaign directory (holds runs/ and configs/)")
    rl.add_argument("--jobs", type=int, default=None, help="parallel runs (default: the number of cores)")
    rl.set_defaults(func=cmd_relabel)
    rp = add("report", "one self-contained HTML page of a campaign (outcomes, statistics, every figure, the runs, "
                       "the campaign and the versions) to open in a browser")
    rp.add_argument("dir", help="campaign directory (holds runs.csv)")
    rp.add_argument("--out", metavar="FILE", help="where to write the page (default: DIR/report.html)")
    rp.set_defaults(func=cmd_report)
    a = add("analyze", "ANOVA, normality and pairwise tests of a campaign (Markdown + CSV in DIR/analysis/)")
    a.add_argument("dir", help="campaign directory (holds runs.csv)")
    a.set_defaults(func=cmd_analyze)
    m = add("compare", "the ANOVAs of campaigns over the same factors side by side (F, p, direction per source)")
    m.add_argument("campaigns", nargs="+", metavar="LABEL=DIR[:VARIANT]",
                   help="a label and a campaign directory, two or more; DIR:VARIANT takes the runs of one of its variants")
    m.add_argument("--out", metavar="FILE", help="also write the table as Markdown at FILE and as CSV beside it")
    m.set_defaults(func=cmd_compare)
    p = add("plot", "the campaign's figures (PNG + SVG) in DIR/plots/")
    p.add_argument("dir", help="campaign directory (holds runs.csv)")
    p.set_defaults(func=cmd_plot)
    e = add("export-c", "write the QP assembly (robot state -> QP data) as C sources into DIR")
    e.add_argument("config", nargs="?", help="config file (TOML or JSON)")
    e.add_argument("--out", required=True, metavar="DIR", help="directory for the .c/.h files, layout and calling note")
    e.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE", help="override a config key (repeatable)")
    e.set_defaults(func=cmd_export_c)
    rb = add("robot", "robot descriptions: list the shipped robots, check a description, import a URDF into MJCF")
    rb.add_argument("action", choices=("list", "check", "import"))
    rb.add_argument("target", nargs="?", help="a description file (robot.toml) or a shipped robot's name")
    rb.add_argument("--out", metavar="DIR", help="import: write the MJCF into DIR (default: the description's model path; "
                    "a bare URDF: the draft description and its MJCF, default the current directory)")
    rb.add_argument("--tray-link", metavar="LINK", help="import of a bare URDF: the link the tray is fixed to")
    rb.set_defaults(func=cmd_robot)
    for name, (_, help_, arguments) in TOOLS.items():
        arguments(add(name, help_))
        sub.choices[name].set_defaults(func=cmd_tool)
    return ap


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command in TOOLS:  # checked here; the tool parses the same arguments with the same definitions
        args.rest = argv[argv.index(args.command) + 1:]
    import signal

    previous = install_stop_signals()
    try:
        return args.func(args)
    except WaiterError as exc:
        print(f"waiter: error: {exc}", file=sys.stderr)
        return EXIT_INPUT
    except KeyboardInterrupt:
        print("waiter: interrupted", file=sys.stderr)
        return _interrupted_status()
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


if __name__ == "__main__":
    sys.exit(main())
