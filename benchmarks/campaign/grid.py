"""Campaigns: a grid of runs from one TOML file (the grid itself; :mod:`benchmarks.campaign.store`
keeps the results, :mod:`benchmarks.campaign.executors` runs them).

A campaign file::

    [campaign]
    name = "paper"
    repetitions = 5          # seeds seed0, seed0 + 1, ... (scenario.seed)
    seed0 = 0
    base = "run.toml"        # optional run config, relative to this file (or a list, applied in order)
    timeout_s = 1800         # wall-clock limit of one run

    [base]                   # run-config values shared by every run (same sections as a run config)
    perturb.push_max_n = 15.0

    [axes]                   # swept keys (any run-config key) and their levels: a Cartesian grid
    "object.mass" = [0.3, 0.5, 0.7]

    [[variants]]             # optional named settings, each crossed with the grid
    label = "inner k=4"
    "controller.cone" = "inner"
    "controller.cone_edges" = 4

Every run has an id, a hash of its resolved config (seed included).
"""

from __future__ import annotations

import copy
import itertools
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from robots.errors import ParameterError, UnknownNameError

from .. import CONFIG_DIR, shipped_campaigns
from ..config import Config, ConfigError, apply, config_from_dict, read_config_file

CAMPAIGN_KEYS = {"name", "repetitions", "seed0", "base", "timeout_s", "description"}
NAME_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
"""A campaign name is a directory name under the output root: letters, digits, '_', '.', '-'."""
MAX_RUNS = 100_000
LARGE_CAMPAIGN = 2_000
"""A campaign of more runs than this (about 2.5 h on two cores for course runs) needs ``--yes``."""
WALL_PER_SIM_S = 1.0 / 3.0
"""Wall seconds per simulated second of one run (the default controller on a 2-core AMD EPYC runs
3-4x real time), for a campaign's time estimate."""
SETUP_PER_RUN_S = 1.0
"""Wall seconds a run spends starting and finishing (forked from the warmed worker server: the
scene, the controller's compiled functions and the plan; the summary and its row)."""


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
    names = shipped_campaigns()
    if name_or_path in names:
        return CONFIG_DIR / f"{name_or_path}.toml"
    raise ConfigError(f"campaign {name_or_path!r} is neither a file nor a shipped campaign; shipped: {', '.join(names)}")


def load_campaign(name_or_path: str, overrides: Iterable[str] = (), *, large_ok: bool = False) -> Campaign:
    """Parse and check a campaign file; ``overrides`` (``section.key=value``) apply to every run. A
    campaign of more than :data:`LARGE_CAMPAIGN` runs needs ``large_ok`` (``--yes``)."""
    from ..config import parse_override

    path = resolve_campaign_path(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"campaign file {str(path)!r} is not valid TOML: {exc}") from None
    except (UnicodeDecodeError, OSError) as exc:
        raise ConfigError(f"campaign file {str(path)!r} cannot be read as UTF-8 text: {exc}") from None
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
    if not isinstance(seed0, int) or isinstance(seed0, bool) or seed0 < 0:
        raise ConfigError(f"{path}: campaign.seed0 = {seed0!r}; expected an integer >= 0")
    timeout = head.get("timeout_s", 1800.0)
    if not isinstance(timeout, (int, float)) or isinstance(timeout, bool) or not (0 < timeout < math.inf):
        raise ConfigError(f"{path}: campaign.timeout_s = {timeout!r}; expected finite seconds > 0")
    name = str(head.get("name", path.stem))
    if not NAME_PATTERN.match(name):
        raise ConfigError(f"{path}: campaign.name = {name!r}; expected letters, digits, '_', '.' or '-' (it names a directory)")
    base_cfg = Config()
    files = head.get("base", [])
    for file_name in [files] if isinstance(files, str) else files:
        if not isinstance(file_name, str):
            raise ConfigError(f"{path}: campaign.base = {files!r}; expected a run config file or a list of them")
        base_file = (path.parent / file_name).resolve()
        apply(base_cfg, read_config_file(base_file), origin=str(base_file))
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
    n_runs = reps * max(1, len(variants)) * math.prod(len(v) for v in axes.values())
    if n_runs > MAX_RUNS:
        raise ConfigError(f"{path}: the campaign has {n_runs} runs; at most {MAX_RUNS} are allowed")
    if n_runs > LARGE_CAMPAIGN and not large_ok:
        raise ConfigError(f"{path}: the campaign has {n_runs} runs, more than {LARGE_CAMPAIGN}: pass --yes to run it "
                          "(--dry-run prints its plan and an estimate of its time, and writes nothing)")
    camp = Campaign(name, path, axes, variants, reps, seed0, base, float(timeout), str(head.get("description", "")), list(overrides))
    camp.runs()  # resolves and validates every run's config now, before anything starts
    return camp


def select_runs(specs: list[RunSpec], where: list[str]) -> list[RunSpec]:
    """The runs whose swept values match every ``KEY=VALUE`` of ``where`` (the value a TOML literal,
    as with ``--set``; KEY one of the campaign's swept keys, ``scenario.seed`` or ``variant``)."""
    from ..config import parse_override

    if not where:
        return specs
    keys = sorted({k for s in specs for k in s.swept} | {"variant"})
    wanted = {}
    for text in where:
        if text.split("=", 1)[0].strip() == "variant":
            wanted["variant"] = text.split("=", 1)[1].strip()
            continue
        try:
            (sec, kv), = parse_override(text).items()
        except ConfigError:
            raise ParameterError("--where", text, f"KEY=VALUE with KEY one of {', '.join(keys)}") from None
        (key, value), = kv.items()
        if f"{sec}.{key}" not in keys:
            raise UnknownNameError("--where key", f"{sec}.{key}", keys)
        wanted[f"{sec}.{key}"] = value
    return [s for s in specs if all((s.variant if k == "variant" else s.swept.get(k)) == v for k, v in wanted.items())]


SLOW_SOLVERS = {"alglib:denseaul": 75.0, "alglib:bleic": 55.0, "alglib:denseipm": 12.0, "clarabel": 12.0, "osqp": 12.0}
"""Rough wall time per simulated second relative to DAQP's, from the solvers campaign (results/solvers)."""


def estimate_wall_s(specs: list[RunSpec], jobs: int) -> float:
    """A rough wall time of ``specs`` on ``jobs`` parallel workers (s): each run's simulated length
    (``scenario.duration``, or its scenario's own: the path at the cruise speed with the ramps, the
    start delay and 2 s; stand 5 s) at :data:`WALL_PER_SIM_S`, plus :data:`SETUP_PER_RUN_S`."""
    total = 0.0
    for spec in specs:
        sc, pl = spec.config["scenario"], spec.config["planner"]
        if sc["duration"] > 0:
            sim = sc["duration"]
        elif sc["name"] == "stand":
            sim = 5.0
        else:
            length = sc["walk_length"] if sc["name"] == "walk" and sc["walk_length"] > 0 else 3.4
            sim = length / pl["speed"] + pl["ramp"] + pl["start_delay"] + 2.0
        total += sim * WALL_PER_SIM_S * SLOW_SOLVERS.get(spec.config["controller"]["solver"], 1.0) + SETUP_PER_RUN_S
    return total / max(1, min(jobs, len(specs)))
