"""The measurement tools' arguments, in one place and on one convention (``--out FILE`` for what a
tool writes, comma-separated lists in plural options: ``--solvers``, ``--scenes``, ``--planners``;
``--set`` as in ``waiter run``; every option's default in its help), used by the ``waiter``
subcommands and by each tool's own ``main``. Light: nothing heavy is imported here, so the
command line's help and ``--version`` stay fast."""

from __future__ import annotations

import argparse


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Examples kept as written; every option's default shown (when it has one worth saying)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if "%(default)" in text or default in (None, False, "", []) or default is argparse.SUPPRESS or not action.option_strings:
            return text
        return f"{text} (default: %(default)s)"


def _set(ap: argparse.ArgumentParser, example: str = "planner.com=mpc") -> None:
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help=f"a config key for every run (repeatable), e.g. {example}")


def latency(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--solvers", default="daqp", help="comma-separated solver names (all: every usable one)")
    ap.add_argument("--scenes", default="stand,walk", help="comma-separated scenes (stand, walk, course)")
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated seconds per configuration and scene")
    ap.add_argument("--codegen", default="jit", help="comma-separated evaluation modes: jit, vm")
    ap.add_argument("--terms", default="symbolic", help="comma-separated robot-term backends: numeric, symbolic")
    ap.add_argument("--tick", default="auto", help="comma-separated ticks: auto, fused, structured, staged")
    ap.add_argument("--repeat", type=int, default=1, help="interleaved repetitions of every row, pooled")
    ap.add_argument("--fresh-cache", action="store_true", help="compile into an empty cache (first-start compile times)")
    _set(ap)
    ap.add_argument("--replay", type=float, default=0.0, metavar="SECONDS",
                    help="also time the robot terms + controller.step alone on this many seconds of recorded course"
                         " states (3 shuffled passes; the --set keys apply); 0: off")
    ap.add_argument("--out", default="", metavar="FILE", help="also write the table to this Markdown file")


def qp_reduction(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--scenes", default="walk", help="comma-separated scenes to record the QPs from (stand, walk, course), pooled")
    ap.add_argument("--seconds", type=float, default=2.0, help="simulated seconds to record per scene")
    ap.add_argument("--every", type=int, default=3, help="keep every k-th tick's QP")
    ap.add_argument("--out", default="", metavar="FILE", help="also write the table to this Markdown file")


def hard_case(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("--out", required=True, metavar="PATH", help="output path without extension (PATH.png, .svg, .csv)")
    ap.add_argument("--planners", default="paper,quintic,ocp,paper+mpc",
                    help="comma-separated object planners; +mpc takes the CoM reference from the MPC")
    _set(ap, "object.friction=0.4")


def qpbenchmark(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("qps", help="directory of exported QPs (a campaign's qps/ folder)")
    ap.add_argument("--out", default="", metavar="DIR", help="results directory (default: qpbench/ beside the QP directory)")
    ap.add_argument("--solvers", default="", help="comma-separated qpsolvers backends (default: all qpbenchmark finds)")
    ap.add_argument("--settings", default="", help="only this qpbenchmark settings group (its report needs all four:"
                    " default, low_accuracy, mid_accuracy, high_accuracy; controller.solver_settings has the same four)")


def phases(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("config", nargs="?", help="config file (TOML or JSON; default: the default course)")
    _set(ap)
    ap.add_argument("--seconds", type=float, default=0.0, help="simulated seconds (0: the scenario's whole length)")
    ap.add_argument("--repeat", type=int, default=1, help="runs, one table each")
    ap.add_argument("--out", default="", metavar="FILE", help="also write the tables to this Markdown file")


TOOLS = {
    "latency": ("tick_latency", "tick latency per stage and solver, against the solver's own time", latency),
    "phases": ("loop_phases", "where a `waiter run` tick's time goes: each part of the loop timed over an episode", phases),
    "qp-reduction": ("qp_reduction", "does a smaller form of the QP solve faster? (recorded QPs, DAQP)", qp_reduction),
    "hard-case": ("hard_case", "one case under several planners: tray tilt and force angles over time", hard_case),
    "qpbenchmark": ("qpbench", "run qpbenchmark on QPs exported by a campaign (--export-qps)", qpbenchmark),
}
"""subcommand: (module under benchmarks.measure, one line of help, its arguments)."""


def parser(command: str, prog: str, description: str, epilog: str = "") -> argparse.ArgumentParser:
    """A tool's own parser (``python -m benchmarks.measure.<module>``), the same as its subcommand's."""
    ap = argparse.ArgumentParser(prog=prog, description=description, epilog=epilog, formatter_class=HelpFormatter)
    TOOLS[command][2](ap)
    return ap
