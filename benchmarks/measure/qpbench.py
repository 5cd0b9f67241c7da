"""Run qpbenchmark on the QPs a campaign exported (``waiter campaign ... --export-qps N``).

    waiter qpbenchmark DIR/qps [--out RESULTS_DIR] [--solvers NAME,...] [--settings default|high_accuracy|...]

Non-interactive: the results go to ``RESULTS_DIR/results.csv`` (default: ``DIR/qpbench`` beside the
QPs) and qpbenchmark's report, with the shifted geometric means of solve time and the success rates
per solver and settings, to ``RESULTS_DIR/whole_body_qps.md``.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

from robots.errors import WaiterError

TEST_SET = Path(__file__).with_name("whole_body_qps.py")


def main(argv: list[str] | None = None, prog: str = "waiter qpbenchmark") -> int:
    from .args import parser

    args = parser("qpbenchmark", prog, __doc__.split("\n\n")[0]).parse_args(argv)
    qps = Path(args.qps)
    if not qps.is_dir() or not any(qps.rglob("*.npz")):
        raise WaiterError(f"{qps}: no exported QPs (*.npz); run `waiter campaign ... --export-qps N --out DIR` and pass DIR/qps")
    exe = shutil.which("qpbenchmark")
    if exe is None:
        raise WaiterError("qpbenchmark is not installed: pip install 'legged-waiter[qpbench]'")
    out = Path(args.out) if args.out else qps.parent / "qpbench"
    out.mkdir(parents=True, exist_ok=True)
    base = [exe, str(TEST_SET), "--results-path", str(out / "results.csv"), "run", "--author", "legged-waiter"]
    if args.settings:
        base += ["--settings", args.settings]
    solvers = [x for x in args.solvers.split(",") if x] or [""]
    env = {**os.environ, "WAITER_QP_DIR": str(qps)}
    for solver in solvers:  # qpbenchmark takes one --solver; its results file accumulates the runs
        res = subprocess.run(base + (["--solver", solver] if solver else []), env=env, stdin=subprocess.DEVNULL)
        if res.returncode != 0:
            break
    if res.returncode == 0:
        print(f"results: {out / 'results.csv'}\nreport: {out / (TEST_SET.stem + '.md')}")
    return res.returncode


if __name__ == "__main__":
    sys.exit(main())
