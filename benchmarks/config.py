"""The run configuration: TOML sections with a default for every key, and ``--set`` overrides.

Sections: ``[scenario]``, ``[object]``, ``[controller]`` (:class:`wbc.config.ControllerConfig`),
``[planner]``, ``[sim]``, ``[perturb]`` (:class:`benchmarks.perturb.PerturbConfig`). Unknown sections or keys and values of the wrong type raise
:class:`ConfigError` naming the key, the value and what is allowed.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from robots.errors import ParameterError, UnknownNameError, WaiterError, require_positive
from robots.scenes import SCENES, ObjectSpec
from wbc.config import ControllerConfig

from .perturb import PerturbConfig


class ConfigError(WaiterError):
    """A configuration file, key or value is invalid."""


@dataclass
class ScenarioConfig:
    name: str = "course"
    """course (the paper's, the default) | walk (flat, no obstacles) | stand"""
    duration: float = 0.0
    """Simulated seconds; 0 means the scenario's own length (stand: 5 s)."""
    seed: int = 0
    """Seed of the perturbations (``[perturb]``); campaign repetitions use seed0, seed0 + 1, ..."""
    walk_length: float = 0.0
    """walk: the object's travel along -y (m); 0 means the course's start-to-goal distance."""


@dataclass
class ObjectConfig:
    mass: float = 0.3
    friction: float = 0.7
    side: float = 0.08


@dataclass
class PlannerConfig:
    name: str = "paper"
    """Object trajectory planner: paper | quintic | ocp."""
    speed: float = 0.15
    """Cruise speed of the object along the path (m/s)."""
    clearance: float = 0.02
    """Clearance of the object's top (and the robot) from the wall (m)."""
    start_delay: float = 0.5
    """Seconds of standing before the first step."""
    ramp: float = 2.0
    """Seconds to reach the cruise speed (and to stop)."""
    stance_time: float = 0.15
    swing_time: float = 0.115
    step_height: float = 0.05
    com_drop: float = 0.05
    """Largest CoM height drop (m) while the object dips; the arm takes the rest."""
    raibert_gain: float = 0.5
    ocp_knots: int = 80
    """ocp: grid intervals of the optimal-control problem (planners/ocp.py)."""
    ocp_duration: float = 0.0
    """ocp: fixed duration of the motion (s); 0 = free final time, traded against the other terms."""
    ocp_w_time: float = 1.0
    ocp_w_jerk: float = 1.0
    ocp_w_margin: float = 10.0
    """ocp: weight of the mean cone utilisation (the friction margin)."""
    ocp_safety: float = 0.2
    """ocp: the tray forces stay within (1 - ocp_safety) of the cone."""
    ocp_max_tilt_deg: float = 15.0
    ocp_max_acc: float = 2.0

    def ocp_options(self):
        """The ``ocp_*`` keys as :class:`planners.ocp.OCPOptions` (the speed limit is ``speed``)."""
        from planners.ocp import OCPOptions

        return OCPOptions(self.ocp_knots, self.ocp_duration, self.ocp_w_time, self.ocp_w_jerk, self.ocp_w_margin,
                          self.ocp_safety, self.ocp_max_tilt_deg, self.ocp_max_acc, self.speed)


@dataclass
class SimConfig:
    timestep: float = 0.001
    ground_friction: float = 1.0
    push_force: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """A force (N, world) applied at the trunk's origin from push_start for push_duration (s)."""
    push_start: float = 0.0
    push_duration: float = 0.0


@dataclass
class Config:
    scenario: ScenarioConfig = field(default_factory=ScenarioConfig)
    object: ObjectConfig = field(default_factory=ObjectConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    perturb: PerturbConfig = field(default_factory=PerturbConfig)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        return dataclasses.asdict(self)

    def digest(self) -> str:
        """A short hash of the resolved config (for campaign tables and caches)."""
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()[:12]

    def object_spec(self) -> ObjectSpec:
        return ObjectSpec(self.object.mass, self.object.friction, self.object.side)

    def validate(self) -> "Config":
        if self.scenario.name not in SCENES:
            raise UnknownNameError("scenario.name", self.scenario.name, SCENES)
        if self.scenario.duration < 0:
            raise ParameterError("scenario.duration", self.scenario.duration, "seconds >= 0 (0: the scenario's default)")
        if self.scenario.walk_length < 0:
            raise ParameterError("scenario.walk_length", self.scenario.walk_length, "metres >= 0 (0: the course's length)")
        self.object_spec()
        self.controller.validate()
        require_positive("sim.timestep", self.sim.timestep)
        require_positive("sim.ground_friction", self.sim.ground_friction)
        steps = self.sim.timestep * self.controller.rate_hz
        if abs(round(1.0 / steps) - 1.0 / steps) > 1e-9:
            raise ParameterError("controller.rate_hz", self.controller.rate_hz, f"a rate whose period is a whole number of sim.timestep = {self.sim.timestep} s")
        from planners.object_path import OBJECT_PLANNERS

        if self.planner.name not in OBJECT_PLANNERS:
            raise UnknownNameError("planner.name", self.planner.name, OBJECT_PLANNERS)
        for key in ("speed", "stance_time", "swing_time", "ramp"):
            require_positive(f"planner.{key}", getattr(self.planner, key))
        if self.planner.name == "ocp":
            self.planner.ocp_options().validate()
        if len(self.sim.push_force) != 3:
            raise ParameterError("sim.push_force", self.sim.push_force, "a list of 3 numbers (N)")
        self.perturb.validate()
        from wbc.solvers.registry import require_solver

        require_solver(self.controller.solver, soc=self.controller.cone == "exact")
        for name in filter(None, (n.strip() for n in self.controller.fallback_solver.split(","))):
            require_solver(name, key="controller.fallback_solver")
        return self


def _section_types(section) -> dict[str, type]:
    return {f.name: type(getattr(section, f.name)) for f in dataclasses.fields(section)}


def _coerce(key: str, value: Any, target: type) -> Any:
    if target is bool:
        if isinstance(value, bool):
            return value
    elif target is int:
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif target is float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
    elif target is list:
        if isinstance(value, list):
            return value
    elif target is str:
        if isinstance(value, str):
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
            if key not in types:
                raise ConfigError(f"{origin}: unknown key {sec}.{key}; allowed in [{sec}]: {', '.join(types)}")
            setattr(target, key, _coerce(f"{sec}.{key}", val, types[key]))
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


def load_config(path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """Defaults, then the TOML file (if any), then each ``--set`` override; validated."""
    cfg = Config()
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"config file {str(p)!r} does not exist")
        try:
            data = tomllib.loads(p.read_text())
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config file {str(p)!r} is not valid TOML: {exc}") from None
        apply(cfg, data, origin=str(p))
    for text in overrides:
        apply(cfg, parse_override(text), origin=f"--set {text}")
    return cfg.validate()


def config_from_dict(values: dict[str, dict[str, Any]]) -> Config:
    """A validated Config from nested values (e.g. a campaign cell)."""
    return apply(Config(), copy.deepcopy(values)).validate()
