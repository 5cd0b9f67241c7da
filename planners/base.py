"""The interface every planner shares: it turns the current state into references and contacts."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from wbc.references import ContactState, References


@dataclass
class PlannerState:
    """What planners may read each tick (all in {W}; quaternions wxyz)."""

    t: float
    com: np.ndarray
    com_vel: np.ndarray
    base_pos: np.ndarray
    base_quat: np.ndarray
    obj_pos: np.ndarray
    obj_quat: np.ndarray
    feet: np.ndarray  # (4, 3) foot contact points
    foot_contact: np.ndarray  # (4,) bool, touching the ground in the simulator


class Planner(ABC):
    """A planner: ``reset`` once at t = 0, then ``update`` every control tick."""

    name = "planner"

    @abstractmethod
    def reset(self, state: PlannerState) -> None: ...

    @abstractmethod
    def update(self, state: PlannerState) -> tuple[References, ContactState]: ...

    @property
    def duration(self) -> float:
        """The planned motion's length (s); the episode lasts until then plus a settling time."""
        return 0.0


class StandPlanner(Planner):
    """Hold the start: CoM, base orientation, object pose and feet where they were at t = 0."""

    name = "stand"

    def __init__(self, min_normal_force: float = 2.0) -> None:
        self.refs = References()
        self.contact = ContactState(np.ones(4, dtype=bool), np.full(4, min_normal_force))

    def reset(self, state: PlannerState) -> None:
        r = self.refs
        r.com_pos[:] = state.com
        r.base_quat[:] = state.base_quat
        r.obj_pos[:] = state.obj_pos
        r.obj_quat[:] = state.obj_quat
        r.foot_pos[:] = state.feet

    def update(self, state: PlannerState) -> tuple[References, ContactState]:
        return self.refs, self.contact
