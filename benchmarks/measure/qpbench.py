"""Run qpbenchmark on the QPs a campaign exported (``waiter campaign ... --export-qps N``).

    waiter qpbenchmark DIR/qps [--out RESULTS_DIR] [--solver NAME] [--settings default|high_accuracy|...]

Non-interactive: the results go to ``RESULTS_DIR/results.csv`` (default: ``DIR/qpbench`` beside the
QPs) and qpbenchmark's report, with the shifted geometric means of solve time and the success rates
per solver and settings, to ``RESULTS_DIR/whole_body_qps.md``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

from robots.errors import WaiterError

TEST_SET = Path(__file__).with_name("whole_body_qps.py")


def main(argv: list[str] | None = None, prog: str = "waiter qpbenchmark") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("qps", help="directory of exported QPs (a campaign's qps/ folder)")
    ap.add_argument("--out", default="", help="results directory (default: qpbench/ beside the QP directory)")
    ap.add_argument("--solver", default="", help="only this qpsolvers backend")
    ap.add_argument("--settings", default="", help="only this qpbenchmark settings group (its report needs all three:"
                    " default, high_accuracy, low_accuracy)")
    args = ap.parse_args(argv)
    qps = Path(args.qps)
    if not qps.is_dir() or not any(qps.rglob("*.npz")):
        raise WaiterError(f"{qps}: no exported QPs (*.npz); run `waiter campaign ... --export-qps N --out DIR` and pass DIR/qps")
    exe = shutil.which("qpbenchmark")
    if exe is None:
        raise WaiterError("qpbenchmark is not installed: pip install 'legged-waiter[qpbench]'")
    out = Path(args.out) if args.out else qps.parent / "qpbench"
    out.mkdir(parents=True, exist_ok=True)
    cmd = [exe, str(TEST_SET), "--results-path", str(out / "results.csv"), "run", "--author", "legged-waiter"]
    if args.solver:
        cmd += ["--solver", args.solver]
    if args.settings:
        cmd += ["--settings", args.settings]
    res = subprocess.run(cmd, env={**os.environ, "WAITER_QP_DIR": str(qps)}, stdin=subprocess.DEVNULL)
    if res.returncode == 0:
        print(f"results: {out / 'results.csv'}\nreport: {out / (TEST_SET.stem + '.md')}")
    return res.returncode


if __name__ == "__main__":
    sys.exit(main())
