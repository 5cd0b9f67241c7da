"""The campaign store survives damage: torn or empty run files, torn tables, another campaign in
the same directory; failed runs can be retried; bad campaign options are refused up front."""

import json

import pandas as pd
import pytest

from benchmarks.campaign import CampaignStore, load_campaign, run_campaign
from benchmarks.campaign.analysis import analyze
from benchmarks.campaign.plots import plot_campaign
from benchmarks.campaign.store import StoreError, code_digest, summary_row
from robots.errors import ParameterError, WaiterError

CAMPAIGN = '''[campaign]
name = "tiny"
[base]
scenario.name = "stand"
scenario.duration = 0.2
[axes]
"object.mass" = [0.2, 0.3, 0.4]
'''


@pytest.fixture()
def tiny(tmp_path):
    f = tmp_path / "tiny.toml"
    f.write_text(CAMPAIGN)
    return load_campaign(str(f))


def _fake_results(store: CampaignStore, specs, status="success") -> None:
    """Rows as a finished run would store them (no episode is run: this tests the store)."""
    for spec in specs:
        row = summary_row(spec, {"status": status, "success": status == "success", "R": 0.37 + spec.index * 1e-3,
                                 "slip_max_m": 1e-4 * (spec.index + 1), "T": 1e-3, "S": 1.0})
        store.record(spec, row)
    store.write_table(specs)


@pytest.mark.parametrize("damage", ["truncated", "empty", "no row", "not an object"])
def test_a_damaged_run_file_is_named_redone_and_the_table_rebuilt(tmp_path, tiny, capsys, damage):
    store = CampaignStore(tmp_path / "out", tiny)
    specs = tiny.runs()
    _fake_results(store, specs)
    p = store.result_path(specs[1])
    text = p.read_text()
    p.write_text({"truncated": text[: len(text) // 2], "empty": "", "no row": '{"latency_hist": {}}', "not an object": "[1, 2]"}[damage])
    again = CampaignStore(tmp_path / "out", tiny)
    assert not again.done(specs[1]) and again.done(specs[0]) and again.done(specs[2])
    assert str(p) in capsys.readouterr().err  # the damaged file is named
    again.write_table(specs)
    df = pd.read_csv(tmp_path / "out" / "runs.csv")
    assert list(df["run_index"]) == [0, 2]  # the damaged run's row waits for its redo


def test_a_result_made_by_other_code_is_set_aside_and_named_not_overwritten(tmp_path, tiny):
    """A run whose process stored a result made by other code than the campaign's (the code edited
    while the campaign ran: the store takes the campaign's code when it opens) is not done; its
    result is moved out of the runs, kept whole, and the message names both codes."""
    from benchmarks.campaign.store import write_json_atomic

    store = CampaignStore(tmp_path / "out", tiny)
    spec, other = tiny.runs()[0], "0123456789ab"
    row = summary_row(spec, {"status": "success", "success": True, "R": 0.37})
    assert row["code_digest"] == store.code != other
    row["code_digest"] = other  # as a process running edited code stores it
    write_json_atomic(store.result_path(spec), {"row": row})
    assert not store.done(spec)
    message = store.set_aside(spec)
    kept = store.dir / "set_aside" / f"{spec.run_id}.{other}.json"
    assert other in message and store.code in message and "set_aside" in message
    assert json.loads(kept.read_text())["row"]["status"] == "success" and not store.result_path(spec).exists()
    assert store.set_aside(spec) == ""  # nothing more to set aside; a result of this code stays where it is
    _fake_results(store, [spec])
    assert store.done(spec) and store.set_aside(spec) == "" and store.result_path(spec).exists()


def test_an_empty_table_or_a_torn_campaign_file_is_a_clear_error(tmp_path, tiny):
    store = CampaignStore(tmp_path / "out", tiny)
    (store.dir / "runs.csv").write_text("\n")
    with pytest.raises(WaiterError, match="has no runs yet"):
        analyze(store.dir)
    _fake_results(store, tiny.runs())
    (store.dir / "campaign.json").write_text('{"name": "ti')
    with pytest.raises(WaiterError, match="campaign.json is damaged"):
        analyze(store.dir)


def test_another_campaign_into_the_same_directory_is_refused_unless_asked(tmp_path, tiny):
    CampaignStore(tmp_path / "out", tiny)
    other_file = tmp_path / "other.toml"
    other_file.write_text(CAMPAIGN.replace('"tiny"', '"other"'))
    other = load_campaign(str(other_file))
    with pytest.raises(StoreError, match=r"holds campaign 'tiny' with a different name.*--overwrite"):
        CampaignStore(tmp_path / "out", other)
    CampaignStore(tmp_path / "out", other, overwrite=True)
    assert json.loads((tmp_path / "out" / "campaign.json").read_text())["name"] == "other"
    (tmp_path / "file").write_text("x")
    with pytest.raises(StoreError, match="is a file"):
        CampaignStore(tmp_path / "file", tiny)


def test_failed_runs_are_retried_on_request_only(tmp_path, tiny):
    store = CampaignStore(tmp_path / "out", tiny)
    specs = tiny.runs()
    _fake_results(store, specs[:1], status="crashed")
    _fake_results(store, specs[1:2], status="slip")  # the robot failed: a result, not a failed run
    assert store.done(specs[0]) and store.done(specs[1])
    assert not store.done(specs[0], retry_failed=True) and store.done(specs[1], retry_failed=True)


def test_bad_campaign_options_are_refused_before_anything_runs(tmp_path, tiny):
    with pytest.raises(ParameterError, match="--jobs"):
        run_campaign(tiny, str(tmp_path / "a"), jobs=0, progress=False)
    with pytest.raises(ParameterError, match="--export-qps"):
        run_campaign(tiny, str(tmp_path / "b"), export_qps=-3, progress=False)
    with pytest.raises(ParameterError, match="--reuse"):
        run_campaign(tiny, str(tmp_path / "c"), reuse=(str(tmp_path / "missing"),), progress=False)
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists() and not (tmp_path / "c").exists()


def test_plot_says_why_nothing_is_drawn(tmp_path, tiny):
    store = CampaignStore(tmp_path / "out", tiny)
    _fake_results(store, tiny.runs()[:1])
    paths, notes = plot_campaign(store.dir)
    assert paths == [] and "no factor takes two or more values" in notes[0]


def test_rows_made_by_this_code_carry_its_digest(tmp_path, tiny):
    store = CampaignStore(tmp_path / "out", tiny)
    _fake_results(store, tiny.runs())
    df = pd.read_csv(store.dir / "runs.csv")
    assert set(df["code_digest"]) == {code_digest()}


def test_the_planners_landing_footholds_and_mpc_figures_are_columns(tiny):
    spec = tiny.runs()[0]
    planner = {"touchdown_error_median_m": 0.003, "touchdown_error_max_m": 0.009, "footholds_moved": 54,
               "footholds_unsafe": 0, "mpc_calls": 10, "stance_s": 0.15}
    row = summary_row(spec, {"status": "success", "success": True, "planner": planner})
    for key in ("touchdown_error_median_m", "touchdown_error_max_m", "footholds_moved", "footholds_unsafe", "mpc_calls"):
        assert row[f"planner.{key}"] == planner[key]
    assert "planner.stance_s" not in row


def test_relabel_marks_the_rows_that_cannot_change_and_reruns_the_qp_failure_rows(tmp_path, tiny):
    """A table of the earlier status rule: its qp_failure row is run again (a stand of 0.2 s: it
    ends as what happened), the others get the rule written in, and the analysis takes the result;
    before the relabel the analysis refuses the table and says how to fix it."""
    from benchmarks.campaign.analysis import load_runs

    out = tmp_path / "out"
    store = CampaignStore(out, tiny)
    specs = tiny.runs()
    _fake_results(store, specs[:2])
    _fake_results(store, specs[2:], status="qp_failure")
    for spec in specs:  # rows as the earlier code stored them: no status_rule
        store.save_config(spec)
        result = store.result(spec)
        result["row"].pop("status_rule", None)
        store.result_path(spec).write_text(json.dumps(result))
    store.write_table(specs)
    with pytest.raises(WaiterError, match="waiter relabel"):
        load_runs(out)
    from benchmarks.campaign.relabel import relabel

    marked, rerun = relabel(out, jobs=1)
    assert marked == 2 and rerun == [specs[2].run_id]
    df, _ = load_runs(out)
    assert set(df["status_rule"]) == {"outcome"}
    assert list(df["R"][:2]) == [0.37, 0.371]  # the marked rows are the stored ones, not re-run
    assert df["status"][2] in ("success", "timeout", "slip", "fall", "drop") and df["R"][2] != 0.372  # re-run


def test_where_runs_a_slice_and_leaves_the_rest_for_later(tmp_path, tiny):
    from benchmarks.campaign.grid import select_runs

    out = tmp_path / "out"
    run_campaign(tiny, str(out), jobs=1, progress=False, where=("object.mass=0.3",))
    df = pd.read_csv(out / "runs.csv")
    assert list(df["object.mass"]) == [0.3]
    with pytest.raises(WaiterError, match="allowed"):
        select_runs(tiny.runs(), ["object.side=0.1"])
    assert [s.swept["object.mass"] for s in select_runs(tiny.runs(), ["object.mass=0.4"])] == [0.4]


def test_wilson_intervals_hold_the_rate_even_at_zero_and_all_successes():
    from benchmarks.campaign.plots import wilson_interval

    for k, n in ((0, 4), (4, 4), (2, 4), (27, 27), (0, 1)):
        lo, hi = wilson_interval(k, n)
        assert 0.0 <= lo <= k / n + 1e-12 and k / n - 1e-12 <= hi <= 1.0
    lo, hi = wilson_interval(4, 4)
    assert lo < 0.6 < hi  # n = 4 says little: the interval is wide


def test_runs_stored_before_a_key_was_added_stay_the_campaigns_rows(tmp_path, tiny):
    """A config key added since (here ``planner.foothold_top_margin``, at the value the code behaved
    as) gives every run a new id: the stored runs are found by their stored configs, the campaign
    file of before is the same campaign, and resuming neither redoes them nor drops their rows."""
    from benchmarks.config import config_digest

    store = CampaignStore(tmp_path / "out", tiny)
    specs = tiny.runs()
    _fake_results(store, specs)
    old_ids = []
    for spec in specs:  # the directory as the version before the key wrote it
        config = json.loads(json.dumps(spec.config))
        del config["planner"]["foothold_top_margin"]
        old = config_digest(config)
        assert old != spec.run_id
        result = json.loads(store.result_path(spec).read_text())
        result["row"]["run_id"] = old
        (store.runs_dir / f"{old}.json").write_text(json.dumps(result))
        store.result_path(spec).unlink()
        (store.dir / "configs" / f"{old}.json").write_text(json.dumps(config))
        old_ids.append(old)
    meta = json.loads((store.dir / "campaign.json").read_text())
    del meta["base"]["planner"]["foothold_top_margin"]
    (store.dir / "campaign.json").write_text(json.dumps(meta))
    edited = json.loads((store.dir / "configs" / f"{old_ids[2]}.json").read_text())
    edited["object"]["mass"] = 0.25  # no longer this campaign's cell: not taken for one
    (store.dir / "configs" / f"{old_ids[2]}.json").write_text(json.dumps(edited))

    again = CampaignStore(tmp_path / "out", tiny)  # the same campaign: not refused
    assert again.earlier_ids == {specs[0].run_id: old_ids[0], specs[1].run_id: old_ids[1]}
    assert again.done(specs[0]) and again.done(specs[1]) and not again.done(specs[2])
    again.write_table(specs)
    df = pd.read_csv(tmp_path / "out" / "runs.csv")
    assert list(df["run_id"]) == old_ids[:2] and list(df["R"]) == pytest.approx([0.37, 0.371])


def test_a_key_added_at_the_value_of_before_leaves_the_id_as_it_was(tiny):
    """``planner.mpc_worker = false`` is what the code did before the key: a run's id is the one
    its config had without the key; the other value is another run."""
    from benchmarks.config import config_digest

    spec = tiny.runs()[0]
    config = json.loads(json.dumps(spec.config))
    assert config["planner"]["mpc_worker"] is False
    del config["planner"]["mpc_worker"]
    assert config_digest(config) == spec.run_id
    config["planner"]["mpc_worker"] = True
    assert config_digest(config) != spec.run_id
