"""QPs recorded in the loop, exported in qpsolvers' format, load as a qpbenchmark test set."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import qpsolvers

from benchmarks.config import load_config
from benchmarks.scenario import run_episode

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("qps") / "run0"
    cfg = load_config(None, ["scenario.name=walk", "scenario.duration=0.8"])
    run_episode(cfg, export_qps=(4, str(out)))
    return out


def test_exported_qps_are_the_whole_body_qp(exported):
    files = sorted(exported.glob("*.npz"))
    assert len(files) == 4
    for f in files:
        p = qpsolvers.Problem.load(str(f))
        assert p.P.shape[0] == p.q.size > 50 and np.allclose(p.P, p.P.T)
        x1 = qpsolvers.solve_problem(p, solver="daqp").x
        x2 = qpsolvers.solve_problem(p, solver="clarabel").x
        assert x1 is not None and x2 is not None
        assert np.all(p.G @ x1 <= p.h + 1e-6) and np.allclose(p.A @ x1, p.b, atol=1e-6)
        # two unrelated solvers (active set, interior point) agree on the optimum and on the
        # accelerations v_dot (the first 24 entries); forces are only weakly regularised (1e-4),
        # so their entries may differ along nearly flat directions of the cost
        f1, f2 = (0.5 * x @ p.P @ x + p.q @ x for x in (x1, x2))
        assert abs(f1 - f2) <= 1e-6 * max(1.0, abs(f1))
        assert np.max(np.abs(x1[:24] - x2[:24])) < 1e-3 * max(1.0, np.max(np.abs(x1[:24])))


def test_qpbenchmark_lists_the_exported_problems(exported):
    exe = shutil.which("qpbenchmark")
    if exe is None:
        pytest.skip("qpbenchmark is not installed")
    env = {**os.environ, "WAITER_QP_DIR": str(exported.parent)}
    res = subprocess.run([exe, str(ROOT / "benchmarks" / "whole_body_qps.py"), "list_problems"], capture_output=True, text=True, env=env, timeout=300)
    assert res.returncode == 0, res.stderr
    for f in exported.glob("*.npz"):
        assert f"run0/{f.stem}" in res.stdout + res.stderr
