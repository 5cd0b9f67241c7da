"""The run configuration: TOML (or a stored JSON config) with a default for every key, and ``--set`` overrides.

Sections, each validated by the package that owns it: ``[scenario]``, ``[object]``, ``[sim]``
(:mod:`benchmarks.episode.config`), ``[controller]`` (:class:`wbc.config.ControllerConfig`),
``[planner]`` (:class:`planners.config.PlannerConfig`), ``[perturb]``
(:class:`benchmarks.episode.perturb.PerturbConfig`). Unknown sections or keys, keys that moved,
values of the wrong type and values out of range raise :class:`ConfigError` (or another
:class:`~robots.errors.WaiterError`) naming the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planners.config import PlannerConfig
from robots.errors import ParameterError, WaiterError
from wbc.config import ControllerConfig

from .episode.config import ObjectConfig, RobotConfig, ScenarioConfig, SimConfig
from .episode.perturb import PerturbConfig

MOVED = {
    "controller.min_normal_force": "planner.min_normal_force",
    "controller.normal_force_ramp_s": "planner.normal_force_ramp_s",
    "controller.fallback_solver": "controller.fallback_solvers (a list of names)",
    "controller.w_swing_slack": "controller.w_swing",
}
"""Keys of earlier versions and where their setting lives now."""
REMOVED = {
    "controller.presolve": "the QP has no variable that its bounds fix any more, so there is nothing to substitute",
    "controller.w_joint_slack": "joint limits are acceleration bounds that are always feasible, without slack variables"
                                " (controller.joint_limit_horizon, controller.joint_brake_acc)",
}
"""Keys of earlier versions that have no setting any more, and why."""
ADDED_SINCE = {
    ("planner", "footholds"): "blind",
}
"""Keys added after the first stored run configs whose default does not do what the code did before
them, with the value that does: a stored JSON config (``configs/<id>.json``, a run's summary) holds
every key of its version, so one it lacks takes this value and the run is reproduced; a TOML file
lists only what it changes and gets today's default."""


RUN_ID = re.compile(r"[0-9a-f]{12}")
"""A run's id: the first 12 hex digits of its resolved config's SHA-256 (:func:`config_digest`)."""
DIGEST_OMITS_AT_DEFAULT = ("robot",)
"""Sections whose default value is not part of a run's id (the robot: every run before it was DogBot's)."""
DIGEST_OMITS_KEYS_AT = {("planner", "mpc_worker"): False}
"""Keys added since the stored runs, at the value that does what the code did before them: left out
of a run's id while they hold it, so that adding a key does not give every stored run a new id (a
run whose config lacks a key that is in its id is still found by its stored config:
``CampaignStore.earlier_ids``)."""
DIGEST_PROFILE_NAMES = {"closed_loop": "default", "default": "backend", "low_accuracy": "low_accuracy@1e-3"}
"""The names of ``controller.solver_settings``'s profiles as a run's id spells them: the names they
had before version 0.4 (``wbc.solvers.settings.RENAMED``), so that a stored run keeps its id; a
profile whose old name meant other targets gets a name no earlier run has."""


def _daqp_compiled(ctrl: dict) -> bool:
    """DAQP with compiled functions: where ``controller.tick = "auto"`` meant the fused tick before
    version 0.4 and means the structured tick since."""
    return ctrl.get("solver") == "daqp" and ctrl.get("codegen") != "vm"


def _controller_as_in_id(ctrl: dict) -> dict:
    """``[controller]`` as a run's id spells it: a value whose meaning is that of before version 0.4
    in that version's spelling (so a stored run keeps its id), a value that means something no
    earlier run did in a spelling no earlier run had."""
    out = dict(ctrl)
    if out.get("solver_settings") in DIGEST_PROFILE_NAMES:
        out["solver_settings"] = DIGEST_PROFILE_NAMES[out["solver_settings"]]
    if _daqp_compiled(out) and out.get("tick") in ("fused", "auto"):
        out["tick"] = {"fused": "auto", "auto": "auto@structured"}[out["tick"]]
    return out


def config_digest(values: dict[str, dict[str, Any]], as_written: bool = False) -> str:
    """The run id of a config's nested values (:meth:`Config.digest`; also of a stored run config as
    it is on disk, to tell an edited ``configs/<id>.json`` from its id). ``as_written``: the values
    as they are, without :func:`_controller_as_in_id` (the id that code before 0.4 gave them)."""
    d = dict(values)
    ctrl = d.get("controller")
    if isinstance(ctrl, dict) and not as_written:
        d["controller"] = _controller_as_in_id(ctrl)
    for (sec, key), value in DIGEST_OMITS_KEYS_AT.items():
        if isinstance(d.get(sec), dict) and key in d[sec] and d[sec][key] == value:
            d[sec] = {k: v for k, v in d[sec].items() if k != key}
    for sec in DIGEST_OMITS_AT_DEFAULT:
        if sec in d and d[sec] == dataclasses.asdict(Config.__dataclass_fields__[sec].default_factory()):
            del d[sec]
    return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:12]


class ConfigError(WaiterError):
    """A configuration file, key or value is invalid."""


@dataclass
class Config:
    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    perturb: PerturbConfig = field(default_factory=PerturbConfig)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return dataclasses.asdict(self)

    def digest(self) -> str:
        """A short hash of the resolved config (for campaign tables and caches). A section added
        since the first stored campaigns (:data:`DIGEST_OMITS_AT_DEFAULT`) is left out while it holds
        its default, so a stored run keeps its id."""
        return config_digest(self.to_dict())

    def object_spec(self):
        return self.object.spec()

    def validate(self) -> "Config":
        for section in (self.scenario, self.robot, self.object, self.sim, self.planner, self.perturb, self.controller):
            section.validate()
        steps = self.sim.timestep * self.controller.rate_hz
        if abs(round(1.0 / steps) - 1.0 / steps) > 1e-9:
            raise ParameterError("controller.rate_hz", self.controller.rate_hz,
                                 f"a rate whose period is a whole number of sim.timestep = {self.sim.timestep} s")
        if 0 < self.scenario.duration < 1.0 / self.controller.rate_hz:
            raise ParameterError("scenario.duration", self.scenario.duration,
                                 f"0 (the scenario's own length) or at least one control period ({1.0 / self.controller.rate_hz:g} s)")
        return self


def _section_types(section) -> dict[str, type]:
    return {f.name: type(getattr(section, f.name)) for f in dataclasses.fields(section)}


def _number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _coerce(key: str, value: Any, target: type, default: Any) -> Any:
    if target is bool and isinstance(value, bool):
        return value
    if target is int and isinstance(value, int) and not isinstance(value, bool):
        return value
    if target is float and _number(value):
        if not math.isfinite(value):
            raise ConfigError(f"{key} = {value!r} is not allowed: expected a finite number")
        return float(value)
    if target is list and isinstance(value, list):
        if default and all(_number(x) for x in default):  # a numeric list takes numbers only
            bad = [x for x in value if not _number(x) or not math.isfinite(x)]
            if bad:
                raise ConfigError(f"{key} = {value!r} is not allowed: expected a list of finite numbers ({bad[0]!r} is not one)")
            return [float(x) for x in value]
        return value
    if target is str and isinstance(value, str):
        return value
    raise ConfigError(f"{key} = {value!r} has the wrong type: expected {target.__name__}")


def apply(config: Config, values: dict[str, Any], origin: str = "config") -> Config:
    """Apply nested ``{section: {key: value}}`` values onto ``config`` (in place), checking names/types."""
    sections = [f.name for f in dataclasses.fields(config)]
    for sec, entries in values.items():
        if sec not in sections:
            raise ConfigError(f"{origin}: unknown section [{sec}]; allowed: {', '.join(sections)}")
        if not isinstance(entries, dict):
            raise ConfigError(f"{origin}: [{sec}] must be a table of keys")
        target = getattr(config, sec)
        types = _section_types(target)
        for key, val in entries.items():
            dotted = f"{sec}.{key}"
            if dotted in MOVED:
                raise ConfigError(f"{origin}: {dotted} has moved: use {MOVED[dotted]}")
            if dotted in REMOVED:
                raise ConfigError(f"{origin}: {dotted} was removed: {REMOVED[dotted]}")
            if key not in types:
                raise ConfigError(f"{origin}: unknown key {dotted}; allowed in [{sec}]: {', '.join(types)}")
            setattr(target, key, _coerce(dotted, val, types[key], getattr(target, key)))
    return config


def parse_override(text: str) -> dict[str, dict[str, Any]]:
    """``section.key=value``: the value parses as a TOML literal, else it is a string."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise ConfigError(f"--set {text!r}: expected section.key=value")
    dotted, raw = text.split("=", 1)
    sec, key = dotted.strip().split(".", 1)
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return {sec: {key: value}}


def read_config_file(path: str | Path) -> dict[str, Any]:
    """The nested values of a config file: TOML, or JSON (a stored run config, ``configs/<id>.json``
    of a campaign, or a run's ``--json`` summary, whose ``config`` it takes)."""
    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"config file {str(p)!r} is a directory; expected a .toml or .json file")
    if not p.is_file():
        raise ConfigError(f"config file {str(p)!r} does not exist")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(f"config file {str(p)!r} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ConfigError(f"config file {str(p)!r} cannot be read: {exc.strerror}") from None
    if p.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"config file {str(p)!r} is not valid JSON: {exc}") from None
        summary = None
        if isinstance(data, dict) and isinstance(data.get("config"), dict):  # a run summary
            summary = data.get("controller") if isinstance(data.get("controller"), dict) else {}
            data = data["config"]
        if not isinstance(data, dict):
            raise ConfigError(f"config file {str(p)!r}: expected a JSON object of sections")
        run_id = p.stem if p.parent.name == "configs" and RUN_ID.fullmatch(p.stem) else None
        data = stored_config_today(data, run_id, summary, str(p))
        if run_id and config_digest(data) != run_id:
            raise ConfigError(f"config file {str(p)!r}: its content is run {config_digest(data)}, not the run {p.stem} its name says "
                              "(edited after its campaign stored it); copy it under another name to run the edited config")
        return with_keys_added_since(data)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config file {str(p)!r} is not valid TOML: {exc}") from None


def with_keys_added_since(data: dict) -> dict:
    """A stored JSON config (every key of its version) with the keys added since at the values
    that do what its version's code did (:data:`ADDED_SINCE`); a key of neither gets today's default
    when the values are applied to a :class:`Config`."""
    out = {sec: dict(v) if isinstance(v, dict) else v for sec, v in data.items()}
    for (section, key), value in ADDED_SINCE.items():
        if isinstance(out.get(section), dict):
            out[section].setdefault(key, value)
    return out


def stored_config_today(data: dict, run_id: str | None = None, summary: dict | None = None, origin: str = "config") -> dict:
    """``data`` written before version 0.4 in today's values of the same meaning: the settings
    profile under today's name (``wbc.solvers.settings.RENAMED``) and, with DAQP compiled,
    ``controller.tick = "auto"`` (the fused tick then) as ``"fused"``. A profile name that is no
    profile now is old; otherwise the run's id (``configs/<id>.json``: the id of the values as
    written, not of today's reading) or what a run summary recorded (``summary``: its ``controller``,
    the profile's targets and the tick that ran) tells; without either the values are today's."""
    from wbc.solvers.settings import PROFILES, RENAMED

    ctrl = data.get("controller")
    if not isinstance(ctrl, dict):
        return data
    name = ctrl.get("solver_settings")
    if isinstance(name, str) and name in RENAMED and name not in PROFILES:
        old = True
    elif run_id is not None:
        old = config_digest(data) != run_id and config_digest(data, as_written=True) == run_id
    elif summary is not None:
        targets = summary.get("solver_targets")
        old = (isinstance(name, str) and name in PROFILES and targets is not None and targets != PROFILES[name].describe()) \
            or (ctrl.get("tick") == "auto" and summary.get("tick") == "fused")
    else:
        old = False
    if not old:
        return data
    new = dict(ctrl)
    if isinstance(name, str) and name in RENAMED:
        if RENAMED[name] is None:
            raise ConfigError(f"{origin}: controller.solver_settings = {name!r} is a profile of before version 0.4 (1e-4 targets) that "
                              f"no profile has now; allowed: {', '.join(PROFILES)} (low_accuracy is 1e-3, mid_accuracy 1e-6)")
        new["solver_settings"] = RENAMED[name]
    if new.get("tick") == "auto" and (summary.get("tick") == "fused" if summary is not None else _daqp_compiled(new)):
        new["tick"] = "fused"
    return {**data, "controller": new}


def load_config(path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Defaults, then the config file (if any), then each ``--set`` override; validated."""
    cfg = Config()
    if path is not None:
        apply(cfg, read_config_file(path), origin=str(path))
    for text in overrides:
        apply(cfg, parse_override(text), origin=f"--set {text}")
    return cfg.validate()


def config_from_dict(values: dict[str, dict[str, Any]]) -> Config:
    """A validated Config from nested values (e.g. a campaign cell)."""
    return apply(Config(), copy.deepcopy(values)).validate()


def to_toml(cfg: Config) -> str:
    """The resolved config as TOML that :func:`load_config` reads back to the same config."""
    lines = []
    for sec, entries in cfg.to_dict().items():
        lines.append(f"[{sec}]")
        for key, val in entries.items():
            lines.append(f"{key} = {_toml_value(val)}")
        lines.append("")
    return "\n".join(lines)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "inf" if v == math.inf else ("-inf" if v == -math.inf else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")
