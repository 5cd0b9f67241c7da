"""Faults and bad input: outputs checked before a run, atomic result files, interrupts, values that
cannot be right, a controller that keeps failing."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from benchmarks.config import ConfigError, load_config
from benchmarks.episode import load_log, save_log
from benchmarks.episode.stop import FAILING_TICKS_STOP, FAILING_WALL_S, StopRule
from robots.errors import ParameterError, WaiterError

STAND = ["--set", "scenario.name=stand", "--set", "scenario.duration=0.3", "--quiet"]


def _waiter(*args, timeout=600, **kw):
    return subprocess.run([sys.executable, "-m", "benchmarks", *args], capture_output=True, text=True, timeout=timeout, **kw)


@pytest.fixture()
def a_file(tmp_path):
    f = tmp_path / "a_file"
    f.write_text("x")
    return f


@pytest.mark.parametrize("case", ["log under a file", "json onto a directory", "plots onto a file", "video onto a directory",
                                  "export-c out onto a file", "campaign out onto a file"])
def test_every_output_path_is_checked_before_anything_runs(tmp_path, a_file, case):
    args = {
        "log under a file": ["run", *STAND, "--log", str(a_file / "run.npz")],
        "json onto a directory": ["run", *STAND, "--json", str(tmp_path)],
        "plots onto a file": ["run", *STAND, "--plots", str(a_file)],
        "video onto a directory": ["run", *STAND, "--video", str(tmp_path)],
        "export-c out onto a file": ["export-c", "--out", str(a_file)],
        "campaign out onto a file": ["campaign", "quick", "--quiet", "--out", str(a_file)],
    }[case]
    t0 = time.monotonic()
    res = _waiter(*args)
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("waiter: error:"), res.stderr
    assert str(a_file) in lines[0] or str(tmp_path) in lines[0]
    assert "status" not in res.stdout  # no episode ran
    assert time.monotonic() - t0 < 60


def test_a_log_is_replaced_atomically_or_not_at_all(tmp_path, monkeypatch):
    path = tmp_path / "run.log"
    good = {"t": np.arange(5.0), "x": np.ones((5, 3))}
    save_log(good, path)
    assert path.is_file() and not (tmp_path / "run.log.npz").exists()  # exactly the path asked for

    def boom(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        save_log({"t": np.arange(9.0)}, path)
    monkeypatch.undo()
    assert np.array_equal(load_log(path)["t"], good["t"])  # the previous log is intact
    assert [p.name for p in tmp_path.iterdir()] == ["run.log"]  # no torn file, no temporary left


@pytest.mark.slow
def test_ctrl_c_keeps_the_summary_and_log_of_what_ran(tmp_path):
    js, lg = tmp_path / "s.json", tmp_path / "s.npz"
    # Ctrl-C's default action in the child even when the suite runs as a background job (a shell
    # starts those with SIGINT ignored, and Python keeps an ignored SIGINT ignored)
    proc = subprocess.Popen([sys.executable, "-m", "benchmarks", "run", "--set", "scenario.name=stand", "--set",
                             "scenario.duration=60", "--json", str(js), "--log", str(lg)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300
    seen = ""
    while time.monotonic() < deadline and "t = " not in seen:
        seen += os.read(proc.stderr.fileno(), 4096).decode(errors="replace")
    assert "t = " in seen, seen
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    s = json.loads(js.read_text())
    assert s["status"] == "interrupted" and not s["success"] and 0 < s["sim_time_s"] < 60
    log = load_log(lg)
    assert len(log["t"]) == round(s["sim_time_s"] / 1e-3)


def _descendants(pid: int) -> set[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    children = {int(x) for x in out.split()}
    return children.union(*(_descendants(c) for c in children))


def _cmdline(pid: int) -> bytes:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return b""


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split()[2] != "Z"
    except OSError:
        return False


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc")
@pytest.mark.parametrize("when", ["warming", "running"])
def test_campaign_workers_end_with_their_parent(tmp_path, when):
    """The run processes (forked from the campaign's worker server) and the server itself end when
    the campaign's process is killed without a chance to clean up: with its runs going, and while
    the server is still warming up (the runs it was asked for are then never started: a run forked
    after its campaign died would run to its end and write its result into the directory)."""
    proc = subprocess.Popen([sys.executable, "-m", "benchmarks", "campaign", "quick", "--jobs", "2", "--quiet", "--out", str(tmp_path)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 120
    workers: set[int] = set()
    while time.monotonic() < deadline:
        workers = _descendants(proc.pid)
        servers = [w for w in workers if b"forkserver" in _cmdline(w)]
        if (servers if when == "warming" else len(workers) >= 3):  # the server (and the resource tracker);
            break                                                  # or the server and two runs (without fork: two spawned runs)
        time.sleep(0.05)
    if when == "warming":
        assert servers, "no worker server started"
        assert not _descendants(servers[0]) and not list(tmp_path.glob("runs/*.json")), "the runs started before the kill"
    else:
        assert len(workers) >= 2, "no worker started"
    proc.kill()  # the parent only, not its process group
    proc.wait()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.2)
    assert not any(_alive(w) for w in workers)
    if when == "warming":  # nothing was left to fork a run and write its result
        time.sleep(5.0)
        assert not list(tmp_path.glob("runs/*.json"))


@pytest.mark.parametrize("override, words", [
    ("object.mass=nan", ["object.mass", "finite"]),
    ("scenario.duration=inf", ["scenario.duration", "finite"]),
    ("scenario.duration=1e6", ["scenario.duration", "600"]),
    ("scenario.walk_length=1e5", ["scenario.walk_length", "20"]),
    ("planner.speed=50.0", ["planner.speed", "1.0"]),
    ("scenario.duration=0.0001", ["scenario.duration", "control period"]),
    ("scenario.seed=-1", ["scenario.seed", "[0, 2^63)"]),
    ('controller.kp_com=[1.0, "x", 2.0]', ["controller.kp_com", "'x'"]),
    ("controller.cone_edges=1000", ["controller.cone_edges", "64"]),
    ("sim.push_force=[1.0, nan, 0.0]", ["sim.push_force", "finite"]),
    ("perturb.joint_pos_noise=-1.0", ["perturb.joint_pos_noise", ">= 0"]),
    ("controller.observer_gain=0.0", ["controller.observer_gain", "> 0"]),
    ("planner.min_normal_force=nan", ["planner.min_normal_force", "finite"]),
    ('planner.foothold_height="ground"', ["planner.foothold_height", "lift_off", "lowest_stance"]),
    ('planner.footholds="map"', ["planner.footholds", "blind", "terrain"]),
    ("planner.foothold_margin=0.0", ["planner.foothold_margin", "> 0"]),
    ("planner.foothold_top_margin=-0.01", ["planner.foothold_top_margin", "> 0"]),
])
def test_values_that_cannot_be_right_name_key_value_and_what_is_allowed(override, words):
    with pytest.raises((ConfigError, ParameterError, WaiterError)) as info:
        load_config(None, [override])
    for w in words:
        assert w in str(info.value), (w, str(info.value))


def test_terrain_footholds_refuse_a_blind_height_rule():
    """The default terrain rule refuses the blind height rule, naming the key that allows it; with
    ``planner.footholds = blind`` the same value loads."""
    with pytest.raises(ParameterError) as info:
        load_config(None, ['planner.foothold_height="lowest_stance"'])
    for w in ("planner.foothold_height", "lowest_stance", "lift_off", "terrain", "blind"):
        assert w in str(info.value), (w, str(info.value))
    blind = load_config(None, ['planner.footholds="blind"', 'planner.foothold_height="lowest_stance"'])
    assert blind.planner.foothold_height == "lowest_stance"


def test_bad_config_files_are_one_line_errors(tmp_path):
    latin = tmp_path / "latin.toml"
    latin.write_bytes("[object]\nmass = 0.3 # caf\xe9\n".encode("latin-1"))
    with pytest.raises(ConfigError, match="not UTF-8"):
        load_config(latin)
    with pytest.raises(ConfigError, match="is a directory"):
        load_config(tmp_path)
    broken = tmp_path / "broken.json"
    broken.write_text('{"object": ')
    with pytest.raises(ConfigError, match="not valid JSON"):
        load_config(broken)
    res = _waiter("run", str(latin))
    assert res.returncode == 2 and res.stderr.count("\n") == 1


def test_the_stop_rule_ends_a_controller_that_keeps_failing_by_ticks_or_by_wall_time():
    rule = StopRule(0.08, "course")
    assert not any(rule.failed_tick(True, 0.0) for _ in range(FAILING_TICKS_STOP - 1))
    assert rule.failed_tick(True, 0.0).startswith("controller_stopped")
    slow = StopRule(0.08, "course")
    assert not slow.failed_tick(True, 0.0)
    assert not slow.failed_tick(False, 1.0)  # a success resets the streak
    assert not slow.failed_tick(True, 2.0)
    assert slow.failed_tick(True, 2.0 + FAILING_WALL_S).startswith("controller_stopped")  # 2 failed ticks, but slow ones


@pytest.mark.slow
def test_a_qp_that_can_never_be_solved_ends_the_episode_soon():
    """A stance foot may carry at most less than its minimum normal force: every QP is infeasible;
    the fallback fails too and the episode stops after the failure streak, not at its end."""
    from benchmarks.episode import run_episode

    cfg = load_config(None, ["scenario.name=stand", "scenario.duration=20", "controller.codegen=vm", "planner.min_normal_force=500.0"])
    t0 = time.monotonic()
    s = run_episode(cfg)
    assert s["status"] == "controller_stopped" and s["stop_reason"].startswith("controller_stopped")
    assert s["qp_failures"] >= FAILING_TICKS_STOP
    assert s["sim_time_s"] <= (FAILING_TICKS_STOP + 1) * 1e-3
    assert time.monotonic() - t0 < 120
