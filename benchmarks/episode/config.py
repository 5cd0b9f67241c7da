"""The episode's own config sections, ``[scenario]``, ``[robot]``, ``[object]`` and ``[sim]``, validated here."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from robots.errors import ParameterError, UnknownNameError, require_positive
from robots.object import ObjectSpec
from robots.scenes import SCENES

MAX_DURATION_S = 600.0
"""The longest episode a config may ask for (s of simulated time): ten times the course."""
MIN_TIMESTEP_S = 1e-5
"""The shortest physics step a config may ask for (s): 100 steps per 1 kHz control tick (a course
run is then about 50 minutes; below it a run would take hours)."""
MAX_WALK_LENGTH_M = 20.0
"""The longest ``walk`` a config may ask for (m)."""


def _finite(name: str, value, allowed: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, value, allowed)
    return float(value)


@dataclass
class ScenarioConfig:
    name: str = "course"
    """course (the paper's, the default) | walk (flat, no obstacles) | stand"""
    duration: float = 0.0
    """Simulated seconds; 0 means the scenario's own length (the plan plus 2 s; stand: 5 s)."""
    seed: int = 0
    """Seed of the perturbations (``[perturb]``); campaign repetitions use seed0, seed0 + 1, ..."""
    walk_length: float = 0.0
    """walk: the object's travel along -y (m); 0 means the course's start-to-goal distance."""

    def validate(self) -> "ScenarioConfig":
        if self.name not in SCENES:
            raise UnknownNameError("scenario.name", self.name, SCENES)
        d = _finite("scenario.duration", self.duration, f"seconds in [0, {MAX_DURATION_S:g}] (0: the scenario's own length)")
        if not 0.0 <= d <= MAX_DURATION_S:
            raise ParameterError("scenario.duration", self.duration, f"seconds in [0, {MAX_DURATION_S:g}] (0: the scenario's own length)")
        w = _finite("scenario.walk_length", self.walk_length, f"metres in [0, {MAX_WALK_LENGTH_M:g}] (0: the course's length)")
        if not 0.0 <= w <= MAX_WALK_LENGTH_M:
            raise ParameterError("scenario.walk_length", self.walk_length, f"metres in [0, {MAX_WALK_LENGTH_M:g}] (0: the course's length)")
        if not 0 <= self.seed < 2**63:
            raise ParameterError("scenario.seed", self.seed, "an integer in [0, 2^63)")
        return self


@dataclass
class RobotConfig:
    name: str = "dogbot_arm"
    """A shipped robot (``waiter robot list`` lists them): dogbot_arm (the paper's DogBot V4 + arm), b1_z1,
    anymal_kinova."""
    description: str = ""
    """A robot description file of one's own (``robot.toml``, see docs/robots.md); it wins over ``name``."""

    def validate(self) -> "RobotConfig":
        self.load()
        return self

    def load(self):
        """The :class:`~robots.description.RobotDescription` this section names."""
        from robots.description import find_description

        return find_description(self.name, self.description)


@dataclass
class ObjectConfig:
    mass: float = 0.3
    """The object's mass (kg); the paper's grid: 0.2, 0.3, 0.4."""
    friction: float = 0.7
    """Coulomb friction coefficient mu between the tray and the object (the true cone of R); the paper's grid: 0.4, 0.7, 1.0."""
    side: float = 0.08
    """Edge length d of the cubic object (m); the paper's grid: 0.06, 0.08, 0.1."""

    def validate(self) -> "ObjectConfig":
        self.spec()
        return self

    def spec(self) -> ObjectSpec:
        return ObjectSpec(self.mass, self.friction, self.side)


@dataclass
class SimConfig:
    timestep: float = 0.001
    """MuJoCo's time step (s); the controller runs every 1 / (timestep x controller.rate_hz) steps."""
    ground_friction: float = 1.0
    """Friction coefficient of the floor and the blocks in the simulator (the controller assumes controller.ground_friction)."""
    push_force: list = field(default_factory=lambda: [0.0, 0.0, 0.0])
    """A force (N, world) applied at the trunk's origin from push_start for push_duration (s)."""
    push_start: float = 0.0
    """Start of the push_force (s of simulated time)."""
    push_duration: float = 0.0
    """Length of the push_force (s); 0: no push."""

    def validate(self) -> "SimConfig":
        require_positive("sim.timestep", self.timestep)
        if not MIN_TIMESTEP_S <= self.timestep <= 0.01:
            raise ParameterError("sim.timestep", self.timestep, f"a time step in [{MIN_TIMESTEP_S:g}, 0.01] s")
        require_positive("sim.ground_friction", self.ground_friction)
        if (len(self.push_force) != 3
                or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in self.push_force)):
            raise ParameterError("sim.push_force", self.push_force, "a list of 3 finite numbers (N)")
        for key in ("push_start", "push_duration"):
            v = _finite(f"sim.{key}", getattr(self, key), "seconds >= 0")
            if v < 0:
                raise ParameterError(f"sim.{key}", v, "seconds >= 0")
        return self
