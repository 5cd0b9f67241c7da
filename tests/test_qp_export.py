"""QPs recorded in the loop by a hook, exported in qpsolvers' format, and qpbenchmark run on them."""

import shutil
import subprocess
import sys

import numpy as np
import pytest
import qpsolvers

from benchmarks.config import load_config
from benchmarks.episode import QPExporter, run_episode


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("qps") / "run0"
    hook = QPExporter(4, out)
    run_episode(load_config(None, ["scenario.name=walk", "scenario.duration=0.8"]), hooks=[hook])
    assert len(hook.written) == 4
    return out


def test_exported_qps_are_the_whole_body_qp(exported):
    files = sorted(exported.glob("*.npz"))
    assert len(files) == 4
    for f in files:
        p = qpsolvers.Problem.load(str(f))
        assert p.P.shape[0] == p.q.size == 56 and np.allclose(p.P, p.P.T)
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


@pytest.mark.slow
def test_qpbenchmark_runs_on_the_exported_problems_without_a_terminal(exported, tmp_path):
    if shutil.which("qpbenchmark") is None:
        pytest.skip("qpbenchmark is not installed")
    res = subprocess.run([sys.executable, "-m", "benchmarks", "qpbenchmark", str(exported.parent), "--out", str(tmp_path),
                          "--solver", "daqp"],
                         capture_output=True, text=True, timeout=600, stdin=subprocess.DEVNULL)
    assert res.returncode == 0, res.stderr[-2000:]
    results = (tmp_path / "results.csv").read_text()
    for f in exported.glob("*.npz"):
        assert f"run0/{f.stem}" in results
    report = (tmp_path / "whole_body_qps.md").read_text()
    assert "daqp" in report and "Shifted geometric mean" in report
