"""Campaigns: resumable after a kill, failures recorded, local and Ray executors agree, bad files."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from benchmarks.campaign import CampaignStore, RunSpec, code_digest, execute_run, load_campaign, run_campaign
from benchmarks.campaign.store import is_timing_column
from benchmarks.config import ConfigError
from robots.errors import UnknownNameError

QUICK = "quick"


def _waiter(*args, **kw):
    return subprocess.run([sys.executable, "-m", "benchmarks", *args], capture_output=True, text=True, **kw)


@pytest.fixture(scope="module")
def resumed_quick(tmp_path_factory):
    """The quick campaign killed (SIGKILL, whole process group) during its second run, then resumed.
    With one job a run's config is stored as it starts, after the table of the runs before it is
    rebuilt: the kill follows the second config at once, so it falls in the second run on a host of
    any speed (a fixed wait had outlasted the whole campaign on a fast one)."""
    out = tmp_path_factory.mktemp("quick_local")
    proc = subprocess.Popen([sys.executable, "-m", "benchmarks", "campaign", QUICK, "--jobs", "1", "--quiet", "--out", str(out)],
                            start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    runs, configs = out / "runs", out / "configs"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and not (configs.is_dir() and len(list(configs.glob("*.json"))) >= 2):
        time.sleep(0.01)
    os.killpg(proc.pid, signal.SIGKILL)
    first = sorted(runs.glob("*.json"))
    assert first, "the first run never finished"
    proc.wait()
    killed_rows = len(pd.read_csv(out / "runs.csv"))
    stamps = {p.name: p.stat().st_mtime_ns for p in first}
    res = _waiter("campaign", QUICK, "--jobs", "2", "--quiet", "--out", str(out))
    assert res.returncode == 0, res.stderr
    return out, killed_rows, stamps


@pytest.mark.slow
def test_resume_after_kill_completes_without_duplicates(resumed_quick):
    out, killed_rows, stamps = resumed_quick
    camp = load_campaign(QUICK)
    df = pd.read_csv(out / "runs.csv")
    assert 1 <= killed_rows < len(camp.runs())
    assert len(df) == len(camp.runs())
    assert df["run_id"].is_unique and sorted(df["run_index"]) == list(range(len(df)))
    assert set(df["run_id"]) == {s.run_id for s in camp.runs()}
    assert df["status"].notna().all() and df["success"].all()
    for name, stamp in stamps.items():  # runs done before the kill were not run again
        assert (out / "runs" / name).stat().st_mtime_ns == stamp
    # every swept value, the seed, the config hash and its side file, versions are in the table
    for col in ("object.mass", "scenario.seed", "config_hash", "version.mujoco", "version.daqp", "version.adam-robotics",
                "env.python", "env.cpu", "env.commit", "tick_us.p99", "stage_us.solve.median"):
        assert col in df
    for h in df["config_hash"]:
        cfg = json.loads((out / "configs" / f"{h}.json").read_text())
        assert cfg["scenario"]["name"] == "walk"
    assert not list(out.glob(".*.tmp")) and not list((out / "runs").glob(".*.tmp"))


@pytest.mark.slow
def test_ray_executor_gives_identical_rows(resumed_quick, tmp_path):
    pytest.importorskip("ray")
    out_local = resumed_quick[0]
    res = _waiter("campaign", QUICK, "--executor", "ray", "--jobs", "2", "--quiet", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    a = pd.read_csv(out_local / "runs.csv").sort_values("run_index").reset_index(drop=True)
    b = pd.read_csv(tmp_path / "runs.csv").sort_values("run_index").reset_index(drop=True)
    cols = [c for c in a.columns if not is_timing_column(c)]
    assert list(a.columns) == list(b.columns)
    assert {"slip_max_m", "R", "T", "S", "status"} <= set(cols)
    pd.testing.assert_frame_equal(a[cols], b[cols])


@pytest.mark.slow
def test_repetitions_differ_and_seeds_reproduce(resumed_quick):
    df = pd.read_csv(resumed_quick[0] / "runs.csv")
    one_mass = df[df["object.mass"] == df["object.mass"].iloc[0]]
    assert one_mass["slip_max_m"].nunique() == len(one_mass)  # perturbations give each seed its own run
    assert one_mass["T"].nunique() == len(one_mass)


@pytest.mark.slow
def test_failing_run_is_a_row_and_the_campaign_goes_on(tmp_path):
    camp_file = tmp_path / "fail.toml"
    camp_file.write_text(
        '[campaign]\nname = "fail"\n[base]\nscenario.name = "walk"\nscenario.walk_length = 0.3\nplanner.ramp = 0.5\n'
        '[axes]\n"object.mass" = [20.0, 0.3]\n'
    )
    camp = load_campaign(str(camp_file))
    store = run_campaign(camp, str(tmp_path / "out"), jobs=2, progress=False)
    df = pd.read_csv(store.dir / "runs.csv").set_index("object.mass")
    res = _waiter("campaign", str(camp_file), "--quiet", "--out", str(tmp_path / "out"))  # nothing left to run
    assert res.returncode == 1 and "1 failed" in res.stdout  # a documented non-zero status
    assert len(df) == 2
    # 20 kg on a 0.7 m arm needs ~140 N m at the shoulder (limit 60): the run fails and says how and when
    assert not df.loc[20.0, "success"] and df.loc[20.0, "status"] in ("fall", "drop", "controller_stopped", "slip")
    assert df.loc[20.0, "failure_time_s"] < 1.0
    assert df.loc[0.3, "status"] == "success"


def test_an_exception_in_a_run_is_its_row():
    spec = RunSpec(0, "deadbeef", {"object.mass": 1.0}, "", {"object": {"mass": -1.0}})
    out = execute_run(spec)
    assert out["row"]["status"] == "error" and out["row"]["success"] is False
    assert "object.mass" in out["row"]["error"] and "traceback" in out


@pytest.mark.parametrize(
    "text, words",
    [
        ('[campaign]\nrepetitions = 0\n', ["repetitions", ">= 1"]),
        ('[campaign]\nspeed = 1\n', ["unknown key", "speed", "repetitions"]),
        ('[grid]\n', ["unknown table", "grid", "axes"]),
        ('[axes]\n"object.colour" = [1, 2]\n', ["object.colour", "allowed in [object]", "mass"]),
        ('[axes]\n"object.mass" = 0.3\n', ["object.mass", "non-empty list"]),
        ('[axes]\n"object.mass" = [0.3, 0.3]\n', ["repeats a level"]),
        ('[axes]\n"controller.solver" = ["daqp", "nosuchsolver"]\n', ["controller.solver", "nosuchsolver", "daqp"]),
        ('[axes]\n"object.friction" = [-0.5]\n', ["object.friction", "-0.5"]),
        ('[[variants]]\n"controller.cone" = "inner"\n', ["variant 1", "label"]),
        ('[axes\n', ["not valid TOML"]),
        ('[campaign]\nseed0 = -5\n', ["seed0", ">= 0"]),
        ('[campaign]\ntimeout_s = nan\n', ["timeout_s", "finite"]),
        ('[campaign]\nname = "../../../x"\n', ["campaign.name", "directory"]),
        ('[campaign]\nbase = [1]\n', ["campaign.base", "list"]),
        ('[campaign]\nbase = ["nosuch.toml"]\n', ["nosuch.toml", "does not exist"]),
    ],
)
def test_bad_campaign_files_give_clear_errors(tmp_path, text, words):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises((ConfigError, UnknownNameError, ValueError)) as info:
        load_campaign(str(f))
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_a_campaign_base_of_several_run_configs_applies_them_in_order(tmp_path):
    """``base = [a, b]``: b's values over a's, the campaign's own [base] over both, and a key only
    one file sets kept from it (the shipped paper campaign is perturbations.toml + paper_feet.toml)."""
    (tmp_path / "a.toml").write_text('[object]\nmass = 0.4\nfriction = 0.5\n[planner]\nfootholds = "blind"\n')
    (tmp_path / "b.toml").write_text('[object]\nmass = 0.2\n[planner]\nfootholds = "terrain"\n')
    f = tmp_path / "c.toml"
    f.write_text('[campaign]\nbase = ["a.toml", "b.toml"]\n[base]\nplanner.footholds = "blind"\n')
    cfg = load_campaign(str(f)).base
    assert (cfg["object"]["mass"], cfg["object"]["friction"], cfg["planner"]["footholds"]) == (0.2, 0.5, "blind")
    paper = load_campaign("paper").base
    assert paper["perturb"]["push_max_n"] == 15.0 and paper["planner"]["footholds"] == "blind"
    assert (paper["controller"]["kp_swing"], paper["controller"]["kd_swing"]) == (250.0, 50.0)


def test_unknown_campaign_name_lists_the_shipped_ones():
    with pytest.raises(ConfigError) as info:
        load_campaign("nosuchcampaign")
    for name in ("paper", "solvers", "cones", "planners", "quick"):
        assert name in str(info.value)


def test_shipped_campaigns_resolve():
    counts = {name: len(load_campaign(name).runs()) for name in ("paper", "solvers", "cones", "planners", "quick")}
    assert counts["paper"] == 27 * 5
    assert counts["cones"] == 7 * 2 and counts["solvers"] >= 10 and counts["planners"] == 4 * 27
    paper = load_campaign("paper").runs()
    assert paper[0].config["controller"]["solver"] == "daqp" and paper[0].config["controller"]["cone_edges"] == 4
    assert paper[0].config["perturb"]["push_max_n"] == 15.0


@pytest.mark.slow
def test_reuse_copies_runs_with_identical_configs(resumed_quick, tmp_path):
    src = resumed_quick[0]
    t0 = time.monotonic()
    store = run_campaign(load_campaign(QUICK), str(tmp_path), progress=False, reuse=(str(src),))
    assert time.monotonic() - t0 < 30  # nothing was simulated
    a = pd.read_csv(src / "runs.csv")
    b = pd.read_csv(store.dir / "runs.csv")
    assert set(a.columns) == set(b.columns)
    pd.testing.assert_frame_equal(a, b[a.columns])
    assert all("reused_from" in json.loads(p.read_text()) for p in (tmp_path / "runs").glob("*.json"))


@pytest.mark.slow
def test_runs_of_other_code_are_redone_not_reused(resumed_quick, tmp_path):
    src = resumed_quick[0]
    camp = load_campaign(QUICK)
    specs = camp.runs()
    copy = tmp_path / "copy"
    (copy / "runs").mkdir(parents=True)
    for p in (src / "runs").glob("*.json"):
        result = json.loads(p.read_text())
        assert result["row"]["code_digest"] == code_digest()
        result["row"]["code_digest"] = "other code"
        (copy / "runs" / p.name).write_text(json.dumps(result))
    assert not any(CampaignStore(copy, camp).done(s) for s in specs)
    assert CampaignStore(tmp_path / "fresh", camp).adopt(copy, specs) == 0
