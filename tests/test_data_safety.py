"""Faults that could lose or clobber data, tried as a hostile but realistic user would: outputs onto
inputs or onto each other, another campaign (or a second process) in a directory, an edited stored
config, stop signals and full disks, an unsafe or unusable compile cache, a config that names code,
values that would hang, bad files given to the analysis and the log loader."""

import json
import os
import re
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from benchmarks.campaign import CampaignStore, load_campaign
from benchmarks.campaign.analysis import analyze
from benchmarks.campaign.store import StoreError, directory_lock
from benchmarks.config import ConfigError, load_config
from benchmarks.episode import load_log, save_log
from robots.errors import WaiterError
from wbc.codegen import BufferedFunction

STAND = ["--set", "scenario.name=stand", "--set", "scenario.duration=0.3", "--quiet"]
TINY = '[campaign]\nname = "tiny"\n[base]\nscenario.name = "stand"\nscenario.duration = 0.2\n[axes]\n"object.mass" = [0.2, 0.3]\n'


def _waiter(*args, timeout=600, **kw):
    return subprocess.run([sys.executable, "-m", "benchmarks", *args], capture_output=True, text=True, timeout=timeout, **kw)


def _one_error_line(res) -> str:
    lines = [ln for ln in res.stderr.splitlines() if ln.strip() and not ln.startswith("campaign ")]
    assert len(lines) == 1 and lines[0].startswith("waiter: error:"), res.stderr
    return lines[0]


# -- 1. no output overwrites an input or another output ------------------------------------------
@pytest.mark.parametrize("case", ["log onto the config", "json onto the log", "video onto the json", "log through a symlink to the config",
                                  "campaign out onto a reused directory", "compare out onto a campaign's table"])
def test_an_output_never_overwrites_an_input_or_another_output(tmp_path, case):
    cfg = tmp_path / "my.toml"
    cfg.write_text("[object]\nmass = 0.3\n")
    (tmp_path / "link.npz").symlink_to(cfg)
    camp = tmp_path / "camp"
    (camp / "runs").mkdir(parents=True)
    (camp / "runs.csv").write_text("run_index,R\n0,0.3\n")
    args = {
        "log onto the config": ["run", str(cfg), *STAND, "--log", str(cfg)],
        "json onto the log": ["run", *STAND, "--log", str(tmp_path / "x"), "--json", str(tmp_path / "x")],
        "video onto the json": ["run", *STAND, "--json", str(tmp_path / "v.mp4"), "--video", str(tmp_path / "v.mp4")],
        "log through a symlink to the config": ["run", str(cfg), *STAND, "--log", str(tmp_path / "link.npz")],
        "campaign out onto a reused directory": ["campaign", "quick", "--quiet", "--out", str(camp), "--reuse", str(camp)],
        "compare out onto a campaign's table": ["compare", f"a={camp}", f"b={camp}", "--out", str(camp / "runs.csv")],
    }[case]
    before = {p: p.read_bytes() for p in (cfg, camp / "runs.csv")}
    res = _waiter(*args)
    assert res.returncode == 2, res.stderr
    assert "same file as" in _one_error_line(res)
    assert "status" not in res.stdout  # nothing ran
    assert {p: p.read_bytes() for p in before} == before


@pytest.mark.slow
def test_a_symlinked_output_is_written_through_to_its_target(tmp_path):
    target = tmp_path / "store" / "s.json"
    target.parent.mkdir()
    target.write_text("{}")
    link = tmp_path / "s.json"
    link.symlink_to(target)
    res = _waiter("run", *STAND, "--json", str(link))
    assert res.returncode == 0, res.stderr
    assert link.is_symlink() and json.loads(target.read_text())["status"] == "success"


# -- 2. a campaign directory has one identity, one process at a time --------------------------------
@pytest.fixture()
def tiny_file(tmp_path):
    f = tmp_path / "tiny.toml"
    f.write_text(TINY)
    return f


@pytest.mark.parametrize("change, field", [(["object.friction=0.4"], "overrides"), ([], "base"), ([], "repetitions"), ([], "axes")])
def test_another_campaign_into_a_directory_is_refused_naming_what_differs(tmp_path, tiny_file, change, field):
    CampaignStore(tmp_path / "out", load_campaign(str(tiny_file)))
    text = {"base": TINY.replace("duration = 0.2", "duration = 0.25"), "repetitions": TINY.replace('"tiny"', '"tiny"\nrepetitions = 2'),
            "axes": TINY.replace("[0.2, 0.3]", "[0.2, 0.4]")}.get(field, TINY)
    other = tmp_path / "other.toml"
    other.write_text(text)
    with pytest.raises(StoreError, match=f"with a different [a-z, ]*{field}"):
        CampaignStore(tmp_path / "out", load_campaign(str(other), change))
    CampaignStore(tmp_path / "out", load_campaign(str(other), change), overwrite=True)


def test_one_campaign_process_per_directory(tmp_path, tiny_file):
    out = tmp_path / "out"
    with directory_lock(out):
        res = _waiter("campaign", str(tiny_file), "--quiet", "--out", str(out))
        assert res.returncode == 2
        assert f"pid {os.getpid()}" in _one_error_line(res)
    assert not (out / "runs.csv").exists()  # the refused process wrote nothing


def test_an_edited_stored_config_is_refused_naming_both_ids(tmp_path):
    cfg = load_config(None, ["scenario.name=stand"])
    d = tmp_path / "configs"
    d.mkdir()
    stored = d / f"{cfg.digest()}.json"
    stored.write_text(json.dumps(cfg.to_dict()))
    assert load_config(stored).digest() == cfg.digest()
    edited = cfg.to_dict()
    edited["object"]["mass"] = 0.9
    stored.write_text(json.dumps(edited))
    with pytest.raises(ConfigError, match=f"not the run {cfg.digest()}"):
        load_config(stored)


# -- 3. every way a run ends keeps what it has ------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_keep_the_summary_and_log_like_ctrl_c(tmp_path, sig):
    js, lg = tmp_path / "s.json", tmp_path / "s.npz"
    proc = subprocess.Popen([sys.executable, "-m", "benchmarks", "run", "--set", "scenario.name=stand", "--set",
                             "scenario.duration=60", "--json", str(js), "--log", str(lg)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_DFL))
    deadline, seen = time.monotonic() + 300, ""
    while time.monotonic() < deadline and "t = " not in seen:
        seen += os.read(proc.stderr.fileno(), 4096).decode(errors="replace")
    assert "t = " in seen, seen
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err
    assert "Traceback" not in err and "status interrupted" in out
    s = json.loads(js.read_text())
    assert s["status"] == "interrupted" and 0 < s["sim_time_s"] < 60
    assert len(load_log(lg)["t"]) == round(s["sim_time_s"] / 1e-3)


def _file_size_limit(limit: int):
    def apply() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit then fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


@pytest.mark.slow
def test_an_output_that_cannot_be_written_keeps_the_summary_and_the_previous_file(tmp_path):
    """The file-size limit makes every write past 2 kB fail (EFBIG) as a full disk would (ENOSPC)."""
    js, lg = tmp_path / "s.json", tmp_path / "s.npz"
    js.write_text('{"previous": true}')
    res = subprocess.run([sys.executable, "-m", "benchmarks", "run", *STAND, "--json", str(js), "--log", str(lg)],
                         capture_output=True, text=True, timeout=600, preexec_fn=_file_size_limit(2048))
    assert res.returncode == 3, res.stderr
    assert "status success" in res.stdout  # the summary is printed
    errors = [ln for ln in res.stderr.splitlines() if ln.startswith("waiter: error:")]
    assert len(errors) == 2 and str(lg) in errors[0] and str(js) in errors[1] and "File too large" in errors[1]
    assert "Traceback" not in res.stderr
    assert json.loads(js.read_text()) == {"previous": True} and not lg.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.json"]  # no temporary left behind


# -- 4. the compile cache is safe to share a machine with ---------------------------------------------
def _tiny_function(tag: float) -> ca.Function:
    x = ca.SX.sym("x", 2)
    return ca.Function(f"safety_{str(tag).replace('.', '_')}", [x], [ca.sin(x) * tag])


@pytest.mark.parametrize("case", ["a regular file", "writable by others", "not creatable"])
def test_an_unusable_or_unsafe_cache_falls_back_to_the_vm_with_a_warning(tmp_path, monkeypatch, case):
    cache = tmp_path / "cache"
    if case == "a regular file":
        cache.write_text("x")
    elif case == "writable by others":
        cache.mkdir()
        cache.chmod(0o777)
    else:
        cache = Path("/dev/null/cache")
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(cache))
    with pytest.warns(RuntimeWarning, match="compile cache") as rec:
        f = BufferedFunction(_tiny_function(1.5), "jit")
    said = [str(w.message) for w in rec if "compile cache" in str(w.message)]
    assert f.mode == "vm" and len(said) == 1 and "\n" not in said[0]
    f.inputs[0][:] = [0.3, -0.2]
    f()
    assert np.allclose(f.outputs[0], 1.5 * np.sin([0.3, -0.2]))
    if case == "writable by others":
        assert not list(cache.iterdir())  # nothing was written into it


@pytest.mark.skipif(os.getuid() != 0, reason="needs to give a file to another user (root)")
def test_a_library_another_user_could_have_replaced_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("LEGGED_WAITER_CACHE", str(tmp_path / "cache"))
    fn = _tiny_function(2.5)
    first = BufferedFunction(fn, "jit")
    assert first.mode == "jit" and not first.cache_hit
    assert BufferedFunction(fn, "jit").cache_hit
    lib = next((tmp_path / "cache").glob("*.so"))
    os.chown(lib.with_suffix(".sha256"), 65534, 65534)  # the digest now belongs to someone else
    again = BufferedFunction(fn, "jit")
    assert again.mode == "jit" and not again.cache_hit  # not trusted: rebuilt
    assert lib.with_suffix(".sha256").stat().st_uid == 0


# -- 5. a config never runs code unasked ---------------------------------------------------------------
def test_a_config_file_that_names_code_needs_allow_custom(tmp_path):
    marker = tmp_path / "imported"
    (tmp_path / "sneaky.py").write_text(f"open({str(marker)!r}, 'w').write('x')\ndef make(robot, cfg):\n    raise SystemExit(9)\n")
    cfg = tmp_path / "shared.json"
    cfg.write_text(json.dumps({"scenario": {"name": "stand", "duration": 0.3}, "controller": {"custom": "sneaky:make"}}))
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    res = _waiter("run", str(cfg), "--quiet", env=env)
    assert res.returncode == 2 and "--allow-custom" in _one_error_line(res) and "sneaky:make" in res.stderr
    assert not marker.exists()  # the module was not imported
    evil = tmp_path / "evil.toml"
    evil.write_text('[scenario]\nname = "stand"\nduration = 0.3\n[controller]\ncustom = "os:system"\n')
    res = _waiter("run", str(evil), "--quiet", "--allow-custom")
    assert res.returncode == 2 and "is not a factory(robot, cfg)" in _one_error_line(res)


# -- 6. bounds that make sense ---------------------------------------------------------------------------
def test_values_that_would_hang_are_refused():
    with pytest.raises(WaiterError, match=r"sim.timestep.*\[1e-05, 0.01\]"):
        load_config(None, ["sim.timestep=1e-8"])


def test_a_large_campaign_needs_yes_and_a_dry_run_writes_nothing(tmp_path):
    big = tmp_path / "big.toml"
    big.write_text('[campaign]\nname = "big"\nrepetitions = 30\n[base]\nscenario.name = "stand"\n[axes]\n'
                   f'"object.mass" = {[round(0.1 + 0.01 * i, 2) for i in range(70)]}\n')
    t0 = time.monotonic()
    res = _waiter("campaign", str(big), "--quiet", "--out", str(tmp_path / "out"))
    assert res.returncode == 2 and "2100 runs" in _one_error_line(res) and "--yes" in res.stderr
    assert time.monotonic() - t0 < 30
    res = _waiter("campaign", str(big), "--dry-run", "--out", str(tmp_path / "out"))
    assert res.returncode == 0, res.stderr
    assert "2100 runs" in res.stderr and re.search(r"about [\d.]+ (h|min) with --jobs", res.stderr)
    assert "and 2095 more; nothing was written" in res.stdout
    assert not (tmp_path / "out").exists()


# -- 7. analysis and loaders on bad files ------------------------------------------------------------------
def test_a_non_numeric_metric_is_named_by_file_column_and_row(tmp_path):
    d = tmp_path / "camp"
    d.mkdir()
    (d / "runs.csv").write_text("run_index,object.mass,status,success,R,slip_max_m\n0,0.2,success,True,0.37,1e-4\n"
                                "1,0.3,success,True,0.36,abc\n")
    with pytest.raises(WaiterError, match=r"runs.csv: column 'slip_max_m', row 2 \(line 3\) holds 'abc'"):
        analyze(d)


@pytest.mark.parametrize("content, words", [(b"hello", "is not a run log"), (None, "does not exist"),
                                             ("npz without t", "no 't' array")])
def test_load_log_names_a_file_that_is_not_a_run_log(tmp_path, content, words):
    p = tmp_path / "x.npz"
    if content == "npz without t":
        np.savez(p, a=np.ones(3))
    elif content is not None:
        p.write_bytes(content)
    with pytest.raises(WaiterError, match=words):
        load_log(p)
    if content is None:
        save_log({"t": np.arange(3.0)}, p)
        assert len(load_log(p)["t"]) == 3
