"""Run one scenario with two QP solvers, compare them in a table and plot them.

    python examples/compare_solvers.py                         # the walk scene, 3 s, daqp vs osqp
    python examples/compare_solvers.py --solvers daqp,piqp --scene stand --seconds 1 --out cmp/

Prints a table of the run metrics (paper V.B: R, T, S; slip, goal error) and the controller tick
per solver, writes ``comparison.csv`` and ``comparison.png`` (the normal force the tray exerts on
the object in MuJoCo, and the tick time, over time) into ``--out``. Everything goes through the public API: a config from
``load_config``, ``run_episode`` and the run log as a DataFrame (``EpisodeResult.log_frame``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

from benchmarks.config import load_config  # noqa: E402
from benchmarks.episode import run_episode  # noqa: E402

METRICS = ["status", "R", "R_sim", "T", "S", "slip_max_m", "object_goal_error_m", "qp_failures"]


def compare(solvers: list[str], scene: str, seconds: float, out: Path) -> pd.DataFrame:
    """One run per solver (same config, same seed); the table of their metrics, and the figure."""
    out.mkdir(parents=True, exist_ok=True)
    rows, frames = {}, {}
    for solver in solvers:
        # the fused compiled tick embeds DAQP; every other solver goes through the staged tick
        cfg = load_config(None, [f"scenario.name={scene}", f"scenario.duration={seconds}",
                                 f"controller.solver={solver}", "controller.tick=auto"])
        result = run_episode(cfg, keep_log=True)
        rows[solver] = {**{m: result[m] for m in METRICS},
                        "tick_median_us": result["tick_us"]["median"], "tick_p99_us": result["tick_us"]["p99"]}
        frames[solver] = result.log_frame()
    table = pd.DataFrame(rows).T
    table.to_csv(out / "comparison.csv")
    fig, (ax_r, ax_t) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    for solver, frame in frames.items():
        ax_r.plot(frame["t"], frame["tray_wrench_sim.fz"], label=solver)
        ax_t.plot(frame["t"], frame["tick_us"], label=solver, lw=0.6)
    ax_r.set_ylabel("tray normal force (N)")
    ax_t.set_ylabel("controller tick (us)")
    ax_t.set_xlabel("t (s)")
    ax_r.legend()
    fig.tight_layout()
    fig.savefig(out / "comparison.png", dpi=120)
    plt.close(fig)
    return table


def main(argv: list[str] | None = None) -> pd.DataFrame:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--solvers", default="daqp,osqp", help="comma-separated solver names (waiter solvers lists them)")
    ap.add_argument("--scene", default="walk", help="stand, walk or course")
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per run")
    ap.add_argument("--out", type=Path, default=Path("comparison"), help="directory for the CSV and the figure")
    args = ap.parse_args(argv)
    table = compare(args.solvers.split(","), args.scene, args.seconds, args.out)
    print(table.to_string())
    return table


if __name__ == "__main__":
    main()
