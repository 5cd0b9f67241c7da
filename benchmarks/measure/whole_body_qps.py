"""qpbenchmark test set over the whole-body QPs exported by a campaign (``--export-qps N``).

Usage (``waiter qpbenchmark`` runs the second line for you, non-interactively)::

    waiter campaign quick --export-qps 5 --out runs/quick
    WAITER_QP_DIR=runs/quick/qps qpbenchmark benchmarks/measure/whole_body_qps.py --results-path runs/quick/qpbench/results.csv run --author legged-waiter

Each ``.npz`` under ``$WAITER_QP_DIR`` (default ``results/qps``) is one QP saved by
``qpsolvers.Problem.save``: min 1/2 x'Px + q'x s.t. Gx <= h, Ax = b, lb <= x <= ub, dense, the
controller's decision vector (56 variables for the inner pyramid with k = 4), named
``<run id>/<tick>``. This file is read by qpbenchmark's loader on its own (its class name must match
the file name), so it imports only qpbenchmark, qpsolvers and the standard library.
"""

import os
from pathlib import Path
from typing import Iterator

import qpsolvers
from qpbenchmark.problem import Problem
from qpbenchmark.test_set import TestSet


class WholeBodyQps(TestSet):
    """The legged waiter's whole-body QPs recorded in closed loop."""

    @property
    def description(self) -> str:
        return "Whole-body QPs of a quadruped with an arm carrying an object on a tray (legged-waiter), recorded at 1 kHz in MuJoCo."

    @property
    def title(self) -> str:
        return "legged-waiter whole-body QPs"

    @property
    def sparse_only(self) -> bool:
        return False

    def __iter__(self) -> Iterator[Problem]:
        root = Path(os.environ.get("WAITER_QP_DIR", "results/qps"))
        for path in sorted(root.rglob("*.npz")):
            qp = qpsolvers.Problem.load(str(path))
            yield Problem.from_qpsolvers(qp, f"{path.parent.name}/{path.stem}")
