"""Values whose meaning changed in version 0.4, and stored configs of earlier versions: the solver
settings profiles (qpbenchmark's names and tolerances, the project's 1e-7 profile as the default)
and ``controller.tick = "auto"`` (the fused tick before, the structured tick now with DAQP
compiled); a stored config is read as what it meant and keeps its run id."""

import json

import pytest

from benchmarks.config import Config, ConfigError, config_digest, load_config
from wbc.solvers.settings import PROFILES, RENAMED, backend_options


def test_the_profiles_are_qpbenchmarks_and_the_projects():
    """qpbenchmark's four settings (its default leaves every tolerance to the solver) and closed_loop."""
    targets = {name: (p.primal, p.dual, p.gap) for name, p in PROFILES.items()}
    assert targets == {"default": (None, None, None), "low_accuracy": (1e-3,) * 3, "mid_accuracy": (1e-6,) * 3,
                       "high_accuracy": (1e-9,) * 3, "closed_loop": (1e-7,) * 3}
    assert Config().controller.solver_settings == "closed_loop"
    assert backend_options("daqp", "mid_accuracy")["primal_tol"] == 1e-6
    assert "primal_tol" not in backend_options("daqp", "default")  # DAQP's own tolerance


def _old(values: dict, name: str) -> dict:
    """``values`` as a config of before the renaming spelled it: profile ``name`` of that version."""
    return {**values, "controller": {**values["controller"], "solver_settings": name}}


@pytest.mark.parametrize("old, new", [("default", "closed_loop"), ("backend", "default"), ("high_accuracy", "high_accuracy")])
def test_a_config_stored_before_the_renaming_keeps_its_id_and_its_targets(tmp_path, old, new):
    """A stored ``configs/<id>.json`` written before the renaming (its id the hash of what it says)
    loads as the profile of the same targets, and that config has the stored id."""
    today = load_config(None, ["scenario.name=stand", f"controller.solver_settings={new}"]).to_dict()
    stored = _old(today, old)
    run_id = config_digest(stored, as_written=True)  # the id the old code gave it
    (tmp_path / "configs").mkdir()
    path = tmp_path / "configs" / f"{run_id}.json"
    path.write_text(json.dumps(stored))
    cfg = load_config(path)
    assert cfg.controller.solver_settings == new
    assert cfg.digest() == run_id


def test_a_config_written_today_under_a_reused_name_means_todays_profile(tmp_path):
    """``default`` written by today's code (its id says so) is the backends' own tolerances, not 1e-7."""
    cfg = load_config(None, ["scenario.name=stand", "controller.solver_settings=default"])
    (tmp_path / "configs").mkdir()
    path = tmp_path / "configs" / f"{cfg.digest()}.json"
    path.write_text(json.dumps(cfg.to_dict()))
    assert load_config(path).controller.solver_settings == "default"
    assert cfg.digest() != load_config(None, ["scenario.name=stand"]).digest()


def test_a_run_summary_of_before_the_renaming_is_read_by_its_recorded_targets(tmp_path):
    values = load_config(None, ["scenario.name=stand"]).to_dict()
    summary = {"config": _old(values, "default"), "controller": {"solver_targets": PROFILES["closed_loop"].describe()}}
    path = tmp_path / "summary.json"
    path.write_text(json.dumps(summary))
    assert load_config(path).controller.solver_settings == "closed_loop"
    summary["controller"]["solver_targets"] = PROFILES["default"].describe()  # a summary of today's "default"
    path.write_text(json.dumps(summary))
    assert load_config(path).controller.solver_settings == "default"


def test_the_old_low_accuracy_has_no_counterpart_and_says_what_is_allowed(tmp_path):
    values = _old(load_config(None, ["scenario.name=stand"]).to_dict(), "low_accuracy")
    (tmp_path / "configs").mkdir()
    path = tmp_path / "configs" / f"{config_digest(values, as_written=True)}.json"
    path.write_text(json.dumps(values))
    assert RENAMED["low_accuracy"] is None
    with pytest.raises(ConfigError, match="before version 0.4.*mid_accuracy"):
        load_config(path)


def test_an_old_or_unknown_profile_names_the_allowed_ones():
    with pytest.raises(ValueError, match="closed_loop.*mid_accuracy.*'backend' is 'default' now"):
        load_config(None, ["controller.solver_settings=backend"])
    with pytest.raises(ValueError, match="closed_loop.*mid_accuracy"):
        load_config(None, ["controller.solver_settings=medium"])


def test_auto_tick_of_before_0_4_is_read_as_the_fused_tick_with_its_id(tmp_path):
    """A stored 0.3 config (tick auto: the fused tick then, with DAQP compiled) runs the fused tick
    and keeps its id; today's auto (the structured tick) has an id no 0.3 run has."""
    today = load_config(None, ["scenario.name=stand"])
    stored = _old(today.to_dict(), "default")  # as 0.3 wrote the defaults: tick auto, profile default
    assert stored["controller"]["tick"] == "auto"
    run_id = config_digest(stored, as_written=True)
    (tmp_path / "configs").mkdir()
    path = tmp_path / "configs" / f"{run_id}.json"
    path.write_text(json.dumps(stored))
    cfg = load_config(path)
    assert cfg.controller.tick == "fused" and cfg.digest() == run_id
    assert today.digest() != run_id  # the structured tick: another run
    fused_today = load_config(None, ["scenario.name=stand", "controller.tick=fused"])
    assert fused_today.digest() == run_id  # the same run as 0.3's auto


def test_a_summary_says_which_tick_ran(tmp_path):
    values = load_config(None, ["scenario.name=stand"]).to_dict()
    path = tmp_path / "summary.json"
    for ran, expected in (("fused", "fused"), ("structured", "auto")):
        path.write_text(json.dumps({"config": values, "controller": {"tick": ran, "solver_targets": PROFILES["closed_loop"].describe()}}))
        assert load_config(path).controller.tick == expected


def test_auto_with_another_solver_meant_and_means_the_staged_tick():
    """Nothing changed for a non-DAQP solver: its id is that of before 0.4."""
    values = load_config(None, ["scenario.name=stand", "controller.solver=osqp"]).to_dict()
    assert config_digest(_old(values, "default"), as_written=True) == config_digest(values)
