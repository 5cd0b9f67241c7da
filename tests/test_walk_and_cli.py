"""A short closed-loop walk with the object, the config contract and the command line."""

import json
import subprocess
import sys

import numpy as np
import pytest

from benchmarks.config import ConfigError, load_config, parse_override, to_toml
from benchmarks.episode import compute_metrics, load_log, run_episode


@pytest.mark.slow
def test_short_walk_holds_the_object():
    """1.5 s of the walk scene: four swings, the robot walks toward -y with the object on the tray."""
    cfg = load_config(None, ["scenario.name=walk", "scenario.duration=1.5"])
    s = run_episode(cfg, keep_log=True)
    log = s.log
    assert s["qp_failures"] == 0
    assert not s["fell"] and not s["dropped"]
    assert s["slip_max_m"] < 0.003
    lifted = (~log["stance"]).sum(axis=0) * s["config"]["sim"]["timestep"]
    assert np.all(lifted > 0.1)  # every foot swung
    swings = np.sum(np.diff((~log["stance"][:, 0]).astype(int)) == 1)
    assert swings >= 2
    assert log["object_pos"][-1, 1] < log["object_pos"][0, 1] - 0.015  # carried forward
    assert np.max(np.linalg.norm(log["object_pos"] - log["object_pos_ref"], axis=1)) < 0.01
    assert log["base_pos"][-1, 1] < log["base_pos"][0, 1] - 0.01


def test_config_errors_name_key_value_and_allowed():
    with pytest.raises(ConfigError, match="unknown key controller.solverr.*solver"):
        load_config(None, ["controller.solverr=daqp"])
    with pytest.raises(ConfigError, match=r"unknown section \[robots\]"):
        load_config(None, ["robots.mass=3"])
    with pytest.raises(ConfigError, match="unknown key robot.mass; allowed in \\[robot\\]: name, description"):
        load_config(None, ["robot.mass=3"])
    with pytest.raises(ValueError, match="unknown robot.name 'spot'; allowed: 'anymal_kinova', 'b1_z1', 'dogbot_arm'"):
        load_config(None, ["robot.name=spot"])
    with pytest.raises(ConfigError, match="object.mass = 'heavy' has the wrong type: expected float"):
        load_config(None, ["object.mass=heavy"])
    with pytest.raises(ValueError, match="object.friction = -0.5"):
        load_config(None, ["object.friction=-0.5"])
    with pytest.raises(ValueError, match="scenario.name 'moon'"):
        load_config(None, ["scenario.name=moon"])
    with pytest.raises(ConfigError, match="does not exist"):
        load_config("/nonexistent.toml")
    assert parse_override("controller.solver=casadi:qpoases") == {"controller": {"solver": "casadi:qpoases"}}
    assert parse_override("sim.push_force=[1, 2, 3]") == {"sim": {"push_force": [1, 2, 3]}}


@pytest.mark.parametrize("key, new", [("controller.min_normal_force=3.0", "planner.min_normal_force"),
                                      ("controller.normal_force_ramp_s=0.01", "planner.normal_force_ramp_s"),
                                      ("controller.fallback_solver=clarabel", "controller.fallback_solvers")])
def test_moved_keys_name_their_new_place(key, new):
    with pytest.raises(ConfigError, match=f"has moved: use {new}"):
        load_config(None, [key])
    with pytest.raises(ConfigError, match="was removed"):
        load_config(None, ["controller.presolve=fixed"])


def test_the_fallback_list_is_checked_once_with_one_rule():
    with pytest.raises(ValueError, match="controller.fallback_solvers 'nope'.*'clarabel'"):
        load_config(None, ['controller.fallback_solvers=["nope"]'])
    with pytest.raises(ValueError, match="controller.fallback_solvers = 'piqp' cannot handle controller.cone = 'exact'"):
        load_config(None, ["controller.cone=exact", "controller.solver=clarabel", 'controller.fallback_solvers=["clarabel", "piqp"]'])
    cfg = load_config(None, ['controller.fallback_solvers=["clarabel", "piqp"]', "controller.on_failure=hold"])
    assert cfg.controller.fallbacks == ()


def test_config_file_and_the_resolved_config_round_trip(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text('[object]\nmass = 0.4\n[controller]\ncone = "outer"\ncone_edges = 6\n')
    cfg = load_config(p, ["object.side=0.06"])
    assert (cfg.object.mass, cfg.object.side, cfg.controller.cone, cfg.controller.cone_edges) == (0.4, 0.06, "outer", 6)
    resolved = tmp_path / "resolved.toml"
    resolved.write_text(to_toml(cfg))
    assert load_config(resolved).to_dict() == cfg.to_dict()
    js = tmp_path / "stored.json"
    js.write_text(json.dumps(cfg.to_dict()))
    assert load_config(js).to_dict() == cfg.to_dict()
    summary = tmp_path / "summary.json"
    summary.write_text(json.dumps({"status": "success", "config": cfg.to_dict()}))
    assert load_config(summary).digest() == cfg.digest()
    bad = tmp_path / "bad.toml"
    bad.write_text("[object\nmass = 1")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(bad)


def test_a_stored_config_older_than_a_key_gets_the_older_behaviour(tmp_path):
    """A stored JSON config holds every key of its version: one written before ``planner.footholds``
    existed (the controller was blind then) loads as ``blind``, also with the blind rule's own height
    key, which the default terrain rule refuses; a TOML file without the key gets today's default."""
    old = load_config(None, ["planner.footholds=blind", "planner.foothold_height=lowest_stance"]).to_dict()
    del old["planner"]["footholds"]
    js = tmp_path / "old.json"
    js.write_text(json.dumps(old))
    cfg = load_config(js)
    assert (cfg.planner.footholds, cfg.planner.foothold_height) == ("blind", "lowest_stance")
    toml = tmp_path / "mine.toml"
    toml.write_text("[object]\nmass = 0.4\n")
    assert load_config(toml).planner.footholds == "terrain"


def _waiter(*args, **kw):
    return subprocess.run([sys.executable, "-m", "benchmarks", *args], capture_output=True, text=True, **kw)


def test_cli_solvers_prints_bare_names():
    out = _waiter("solvers")
    assert out.returncode == 0
    names = out.stdout.split("\n")
    assert names[-1] == "" and all(n and " " not in n for n in names[:-1])
    assert {"daqp", "clarabel", "casadi:qpoases"} <= set(names)


def test_cli_run_json_and_log(tmp_path):
    js, lg = tmp_path / "s.json", tmp_path / "s.log"
    out = _waiter("run", "--set", "scenario.name=stand", "--set", "scenario.duration=0.5", "--json", str(js), "--log", str(lg), "--quiet")
    assert out.returncode == 0, out.stderr
    s = json.loads(js.read_text())
    for key in ("status", "success", "sim_time_s", "wall_time_s", "realtime_factor", "slip_max_m", "object_goal_error_m",
                "R", "R_sim", "T", "S", "qp_failures", "peak_joint_speed", "tick_us", "solve_us", "setup_s", "config"):
        assert key in s, key
    assert set(s["tick_us"]) >= {"median", "p99", "max"} and set(s["solve_us"]) >= {"median", "p99"}
    assert lg.is_file() and not (tmp_path / "s.log.npz").exists()  # exactly the path asked for
    log = load_log(lg)
    again = compute_metrics(log)  # the summary is recomputable from the (float32) log
    assert again["R"] == pytest.approx(s["R"], rel=1e-5) and again["slip_max_m"] == pytest.approx(s["slip_max_m"], abs=1e-6)
    assert again["T"] == pytest.approx(s["T"], abs=1e-6) and again["status"] == s["status"]
    bad = _waiter("run", "--set", "scenario.name=stand", "--set", "controller.solver=nope")
    assert bad.returncode == 2 and "controller.solver 'nope'" in bad.stderr and "daqp" in bad.stderr
