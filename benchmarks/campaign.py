"""Campaigns: a grid of runs from one TOML file, executed resumably into ``DIR/runs.csv``.

A campaign file::

    [campaign]
    name = "paper"
    repetitions = 5          # seeds seed0, seed0 + 1, ... (scenario.seed)
    seed0 = 0
    base = "run.toml"        # optional run config, relative to this file
    timeout_s = 1800         # wall-clock limit of one run

    [base]                   # run-config values shared by every run (same sections as a run config)
    perturb.push_max_n = 15.0

    [axes]                   # swept keys (any run-config key) and their levels: a Cartesian grid
    "object.mass" = [0.3, 0.5, 0.7]

    [[variants]]             # optional named settings, each crossed with the grid
    label = "inner k=4"
    "controller.cone" = "inner"
    "controller.cone_edges" = 4

Every run has an id, a hash of its resolved config (seed included). A finished run is one JSON file
``DIR/runs/<id>.json``, written atomically by the process that ran it; ``runs.csv`` is rebuilt from
those files (atomically) after every run. So a campaign killed at any moment (even ``kill -9``)
loses at most the runs in flight, and running it again does only the runs without a file, or whose
file was made by other code (the row's ``code_digest``): no duplicate, torn or lost rows. A run that raises, crashes or times out is a row whose ``status``
says so and whose ``error`` says why; the campaign goes on.
"""

from __future__ import annotations

import copy
import csv
import functools
import hashlib
import itertools
import json
import math
import os
import tomllib
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any, Iterable

from .config import Config, ConfigError, apply, config_from_dict, load_config

CONFIG_DIR = Path(__file__).with_name("configs")
CAMPAIGN_KEYS = {"name", "repetitions", "seed0", "base", "timeout_s", "description"}
VERSION_PACKAGES = ("legged-waiter", "casadi", "pin", "mujoco", "qpsolvers", "numpy", "scipy")
METRIC_COLUMNS = (
    "status", "success", "error", "slip_max_m", "object_goal_error_m", "R", "R_sim", "T", "S",
    "qp_failures", "fallback_solves", "peak_joint_speed", "base_min_height_m", "base_max_tilt_deg",
    "failure_time_s", "sim_time_s", "wall_time_s", "realtime_factor", "deadline_misses",
    "setup_s", "planning_s", "peak_rss_mb",
)
TIMING_COLUMNS = ("wall_time_s", "realtime_factor", "deadline_misses", "setup_s", "planning_s", "peak_rss_mb")
"""Columns that measure this machine, not the physics: they differ between executors and runs."""


def flatten(values: dict, prefix: str = "") -> dict[str, Any]:
    """``{"object": {"mass": 1}}`` -> ``{"object.mass": 1}`` (dotted keys pass through)."""
    out: dict[str, Any] = {}
    for k, v in values.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def nest(dotted: dict[str, Any]) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for key, v in dotted.items():
        if key.count(".") != 1:
            raise ConfigError(f"{key!r}: expected section.key")
        sec, name = key.split(".")
        out.setdefault(sec, {})[name] = v
    return out


@dataclass
class RunSpec:
    """One run of a campaign: its index, id, swept values and full resolved config."""

    index: int
    run_id: str
    swept: dict[str, Any]
    variant: str
    config: dict[str, dict[str, Any]]
    export_qps: int = 0
    export_dir: str = ""
    timeout_s: float = 1800.0


@dataclass
class Campaign:
    name: str
    path: Path
    axes: dict[str, list]
    variants: list[dict[str, Any]]
    repetitions: int
    seed0: int
    base: dict[str, dict[str, Any]]
    timeout_s: float
    description: str = ""
    overrides: list[str] = field(default_factory=list)

    @property
    def factors(self) -> list[str]:
        """The columns that distinguish cells (swept keys, plus ``variant`` when there are variants)."""
        return list(self.axes) + (["variant"] if self.variants else [])

    def runs(self) -> list[RunSpec]:
        """Every run, in a stable order: variants, then the grid (first axis slowest), then seeds."""
        specs = []
        variants = self.variants or [{"label": ""}]
        grid = list(itertools.product(*self.axes.values())) if self.axes else [()]
        for var in variants:
            var_values = {k: v for k, v in var.items() if k != "label"}
            for levels in grid:
                cell = dict(zip(self.axes, levels))
                for rep in range(self.repetitions):
                    seed = self.seed0 + rep
                    values = copy.deepcopy(self.base)
                    for key, v in {**var_values, **cell, "scenario.seed": seed}.items():
                        sec, name = key.split(".")
                        values.setdefault(sec, {})[name] = v
                    cfg = config_from_dict(values)
                    swept = {**cell, **{k: v for k, v in var_values.items()}, "scenario.seed": seed}
                    specs.append(RunSpec(len(specs), cfg.digest(), swept, str(var["label"]), cfg.to_dict(), timeout_s=self.timeout_s))
        ids = [s.run_id for s in specs]
        if len(set(ids)) != len(ids):
            raise ConfigError(f"campaign {self.name!r}: two runs have the same resolved config (a variant repeats a grid value?)")
        return specs

    def to_dict(self) -> dict:
        return {
            "name": self.name, "path": str(self.path), "axes": self.axes, "variants": self.variants,
            "repetitions": self.repetitions, "seed0": self.seed0, "base": self.base,
            "timeout_s": self.timeout_s, "description": self.description, "overrides": self.overrides,
            "factors": self.factors,
        }


def resolve_campaign_path(name_or_path: str) -> Path:
    """A file path, or the name of a shipped campaign in ``benchmarks/configs/``."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    shipped = CONFIG_DIR / f"{name_or_path}.toml"
    if shipped.is_file():
        return shipped
    names = sorted(f.stem for f in CONFIG_DIR.glob("*.toml"))
    raise ConfigError(f"campaign {name_or_path!r} is neither a file nor a shipped campaign; shipped: {', '.join(names)}")


def load_campaign(name_or_path: str, overrides: Iterable[str] = ()) -> Campaign:
    """Parse and check a campaign file; ``overrides`` (``section.key=value``) apply to every run."""
    from .config import parse_override

    path = resolve_campaign_path(name_or_path)
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"campaign file {str(path)!r} is not valid TOML: {exc}") from None
    unknown = set(data) - {"campaign", "base", "axes", "variants"}
    if unknown:
        raise ConfigError(f"{path}: unknown table(s) {sorted(unknown)}; allowed: campaign, base, axes, variants")
    head = data.get("campaign", {})
    bad = set(head) - CAMPAIGN_KEYS
    if bad:
        raise ConfigError(f"{path}: unknown key(s) {sorted(bad)} in [campaign]; allowed: {', '.join(sorted(CAMPAIGN_KEYS))}")
    reps = head.get("repetitions", 1)
    if not isinstance(reps, int) or isinstance(reps, bool) or reps < 1:
        raise ConfigError(f"{path}: campaign.repetitions = {reps!r}; expected an integer >= 1")
    seed0 = head.get("seed0", 0)
    if not isinstance(seed0, int) or isinstance(seed0, bool):
        raise ConfigError(f"{path}: campaign.seed0 = {seed0!r}; expected an integer")
    timeout = head.get("timeout_s", 1800.0)
    if not isinstance(timeout, (int, float)) or timeout <= 0:
        raise ConfigError(f"{path}: campaign.timeout_s = {timeout!r}; expected seconds > 0")
    base_cfg = Config()
    if "base" in head:
        base_file = (path.parent / head["base"]).resolve()
        base_cfg = load_config(base_file)
    apply(base_cfg, data.get("base", {}), origin=f"{path} [base]")
    for text in overrides:
        apply(base_cfg, parse_override(text), origin=f"--set {text}")
    base_cfg.validate()
    base = base_cfg.to_dict()
    axes = flatten(data.get("axes", {}))
    for key, levels in axes.items():
        if not isinstance(levels, list) or not levels:
            raise ConfigError(f"{path}: axis {key!r} must be a non-empty list of levels, got {levels!r}")
        if len(set(map(repr, levels))) != len(levels):
            raise ConfigError(f"{path}: axis {key!r} repeats a level: {levels!r}")
        if key == "scenario.seed":
            raise ConfigError(f"{path}: sweep seeds with campaign.repetitions, not an axis")
        for v in levels:  # every level must be a valid value of its key
            apply(Config(), nest({key: v}), origin=f"{path} axis {key}")
    variants = data.get("variants", [])
    if not isinstance(variants, list):
        raise ConfigError(f"{path}: [[variants]] must be an array of tables")
    labels = []
    for i, var in enumerate(variants):
        var = flatten(var)
        if "label" not in var:
            raise ConfigError(f"{path}: variant {i + 1} has no label")
        labels.append(var["label"])
        apply(Config(), nest({k: v for k, v in var.items() if k != "label"}), origin=f"{path} variant {var['label']!r}")
        variants[i] = var
    if len(set(labels)) != len(labels):
        raise ConfigError(f"{path}: variant labels repeat: {labels}")
    camp = Campaign(str(head.get("name", path.stem)), path, axes, variants, reps, seed0, base, float(timeout),
                    str(head.get("description", "")), list(overrides))
    camp.runs()  # resolves and validates every run's config now, before anything starts
    return camp


CODE_PACKAGES = ("robots", "wbc", "planners")
RUN_MODULES = ("benchmarks/campaign.py", "benchmarks/config.py", "benchmarks/executors.py", "benchmarks/metrics.py",
               "benchmarks/perturb.py", "benchmarks/runlog.py", "benchmarks/scenario.py")


@functools.cache
def code_digest() -> str:
    """Hash of the code that makes a run's row (the robot, controller and planner packages with the
    robot models, and the run/row modules of ``benchmarks``; not analysis or plotting): a stored run
    counts as done (on resume or ``--reuse``) only when it was made by the same code."""
    h = hashlib.sha256()
    root = Path(__file__).resolve().parent.parent
    files = [p for pkg in CODE_PACKAGES for p in (root / pkg).rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    for path in sorted(files + [root / m for m in RUN_MODULES]):
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:12]


def package_versions() -> dict[str, str]:
    out = {}
    for name in VERSION_PACKAGES:
        try:
            out[f"version.{name}"] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[f"version.{name}"] = ""
    return out


def summary_row(spec: RunSpec, summary: dict) -> dict[str, Any]:
    """The flat ``runs.csv`` row of a finished run."""
    row: dict[str, Any] = {"run_index": spec.index, "run_id": spec.run_id, "variant": spec.variant, **spec.swept}
    for key in METRIC_COLUMNS:
        row[key] = summary.get(key, "")
    for group in ("tick_us", "solve_us"):
        for stat, v in summary.get(group, {}).items():
            row[f"{group}.{stat}"] = v
    for stage, stats in summary.get("stage_us", {}).items():
        for stat, v in stats.items():
            row[f"stage_us.{stage}.{stat}"] = v
    row["config_hash"] = spec.run_id
    row["code_digest"] = code_digest()
    row.update(package_versions())
    return row


def failure_row(spec: RunSpec, status: str, error: str) -> dict[str, Any]:
    row = summary_row(spec, {})
    row.update(status=status, success=False, error=error)
    return row


def is_timing_column(name: str) -> bool:
    return name in TIMING_COLUMNS or name.startswith(("tick_us.", "solve_us.", "stage_us.", "version."))


def write_json_atomic(path: Path, obj: Any) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as fh:
        json.dump(obj, fh, indent=1, default=_json_default)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _json_default(x):
    if hasattr(x, "tolist"):
        return x.tolist()
    raise TypeError(f"not JSON serialisable: {type(x).__name__}")


def _csv_value(v: Any) -> Any:
    if isinstance(v, float) and math.isnan(v):
        return ""
    return v


def _same_code(result: Path) -> bool:
    if not result.is_file():
        return False
    with open(result) as fh:
        return json.load(fh)["row"].get("code_digest") == code_digest()


class CampaignStore:
    """The on-disk state of a campaign directory: ``campaign.json``, ``configs/``, ``runs/``, ``runs.csv``."""

    def __init__(self, out: str | Path, campaign: Campaign) -> None:
        self.dir = Path(out)
        self.campaign = campaign
        self.runs_dir = self.dir / "runs"
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        (self.dir / "configs").mkdir(exist_ok=True)
        write_json_atomic(self.dir / "campaign.json", campaign.to_dict())

    def result_path(self, spec: RunSpec) -> Path:
        return self.runs_dir / f"{spec.run_id}.json"

    def done(self, spec: RunSpec) -> bool:
        """A result of this run made by the current code exists (older code's results are redone)."""
        return _same_code(self.result_path(spec))

    def save_config(self, spec: RunSpec) -> None:
        p = self.dir / "configs" / f"{spec.run_id}.json"
        if not p.exists():
            write_json_atomic(p, spec.config)

    def record(self, spec: RunSpec, row: dict, extra: dict | None = None) -> None:
        """Store a run's row unless its process already did (first write wins)."""
        if not self.done(spec):
            write_json_atomic(self.result_path(spec), {"row": row, **(extra or {})})

    def adopt(self, other: Path, specs: list[RunSpec]) -> int:
        """Copy the finished runs of campaign directory ``other`` that have the ids of ``specs``
        (their row's index and swept values are rewritten for this campaign); return the count."""
        n = 0
        for spec in specs:
            src = other / "runs" / f"{spec.run_id}.json"
            if self.done(spec) or not _same_code(src):
                continue
            result = json.loads(src.read_text())
            src_row = result.pop("row")
            row = summary_row(spec, {})  # this campaign's index, variant and swept columns, in order
            row.update({k: v for k, v in src_row.items() if k not in ("run_index", "variant", *spec.swept)})
            write_json_atomic(self.result_path(spec), {"row": row, **result, "reused_from": str(other)})
            n += 1
        return n

    def rows(self, specs: list[RunSpec]) -> list[dict]:
        out = []
        for spec in specs:
            p = self.result_path(spec)
            if p.is_file():
                with open(p) as fh:
                    out.append(json.load(fh)["row"])
        return out

    def write_table(self, specs: list[RunSpec]) -> Path:
        """Rebuild ``runs.csv`` from the stored runs, in run order (atomic replace)."""
        rows = self.rows(specs)
        columns: list[str] = []
        for r in rows:
            columns.extend(k for k in r if k not in columns)
        path = self.dir / "runs.csv"
        tmp = path.with_name(f".runs.csv.{os.getpid()}.tmp")
        with open(tmp, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=columns)
            w.writeheader()
            for r in rows:
                w.writerow({k: _csv_value(r.get(k, "")) for k in columns})
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        return path
