"""The examples/ folder runs as documented: a controller of one's own through the same loop and
metrics (by object and by import path in a config), and the two-solver comparison script."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from benchmarks.config import load_config
from benchmarks.episode import run_episode
from robots.errors import WaiterError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture
def examples_on_path(monkeypatch):
    monkeypatch.syspath_prepend(str(EXAMPLES))


def stand_cfg(*overrides):
    return load_config(None, ["scenario.name=stand", "scenario.duration=1.0", *overrides])


def test_a_custom_controller_named_by_import_path_stands_and_carries_the_object(examples_on_path):
    """The PD standing example (no QP) drives the stand scene through the same loop and metrics:
    the trunk stays up, the object stays on the tray, and the run records that controller."""
    result = run_episode(stand_cfg("controller.custom=pd_standing:make"), keep_log=True)
    assert result["controller"]["name"] == "pd_standing"
    assert result["success"], result["status"]
    z = result.log["base_pos"][:, 2]
    assert abs(z[-1] - z[0]) < 0.02  # sagged less than 2 cm
    assert result["slip_max_m"] < 1e-3
    assert np.isnan(result["R"]) and np.isfinite(result["R_sim"])  # no QP forces: R from the QP is undefined


def test_a_custom_controller_object_is_driven_every_tick(examples_on_path):
    from pd_standing import PDStandingController
    from robots import Robot

    class Counting(PDStandingController):
        ticks = 0

        def step(self, estimate, refs, contact):
            Counting.ticks += 1
            return super().step(estimate, refs, contact)

    cfg = stand_cfg("scenario.duration=0.2")
    result = run_episode(cfg, controller=Counting(Robot()))
    assert Counting.ticks == round(0.2 * cfg.controller.rate_hz) and result["success"]


@pytest.mark.parametrize("path, words", [("no_such_module:make", "cannot import"), ("pd_standing:nothing", "cannot import"),
                                         ("pd_standing", "package.module:factory")])
def test_a_bad_custom_controller_path_names_what_is_wrong(examples_on_path, path, words):
    with pytest.raises(WaiterError, match=words):
        run_episode(stand_cfg(f"controller.custom={path}"))


@pytest.mark.slow
def test_the_solver_comparison_example_runs_and_writes_its_table_and_figure(tmp_path):
    out = tmp_path / "cmp"
    proc = subprocess.run([sys.executable, str(EXAMPLES / "compare_solvers.py"), "--solvers", "daqp,piqp", "--scene", "stand",
                           "--seconds", "0.3", "--out", str(out)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    table = pd.read_csv(out / "comparison.csv", index_col=0)
    assert list(table.index) == ["daqp", "piqp"]
    assert (table["status"] == "success").all()
    # the same QP solved by two solvers: the same closed loop to within the solvers' tolerances
    assert table.loc["daqp", "R_sim"] == pytest.approx(table.loc["piqp", "R_sim"], rel=1e-3)
    assert (out / "comparison.png").stat().st_size > 10_000


def test_a_campaign_of_a_custom_controller_redoes_its_runs_when_its_module_changes(tmp_path, monkeypatch):
    """A campaign runs a controller of one's own like the QP (rows, metrics, provenance); the rows'
    code digest covers that controller's module, so editing it makes a resume redo the runs instead
    of keeping results of the old controller."""
    import shutil

    from benchmarks.campaign import load_campaign, run_campaign
    from benchmarks.campaign.store import _custom_digest, code_digest

    mod = tmp_path / "my_pd.py"
    shutil.copy(EXAMPLES / "pd_standing.py", mod)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setenv("PYTHONPATH", str(tmp_path))
    f = tmp_path / "mine.toml"
    f.write_text('[campaign]\nname = "mine"\nrepetitions = 2\n[base]\nscenario.name = "stand"\n'
                 'scenario.duration = 0.3\ncontroller.custom = "my_pd:make"\n')
    campaign = load_campaign(str(f))
    store = run_campaign(campaign, str(tmp_path / "out"), jobs=1, progress=False)
    df = pd.read_csv(store.dir / "runs.csv")
    assert len(df) == 2 and df["success"].all() and (df["slip_max_m"] < 1e-3).all()
    first = set(df["code_digest"])
    assert len(first) == 1 and first != {code_digest()}
    assert all(store.done(s) for s in campaign.runs())
    mod.write_text(mod.read_text() + "\n# an edit of the controller\n")
    _custom_digest.cache_clear()
    assert not any(store.done(s) for s in campaign.runs())
