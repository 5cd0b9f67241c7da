"""The interface every planner shares: it turns this tick's state estimate into references and contacts."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from wbc.estimate import StateEstimate
from wbc.references import DEFAULT_MIN_NORMAL_FORCE, ContactState, References


class Planner(ABC):
    """A planner: ``reset`` once at t = 0, then ``update`` every control tick.

    Both get the loop's :class:`~wbc.estimate.StateEstimate` of this tick (``estimate.t`` is the
    time); ``update`` returns the planner's own :class:`References` and :class:`ContactState`,
    rewritten in place every tick.
    """

    name = "planner"
    planning_time_s = 0.0
    """Wall time (s) spent planning before the run (an offline optimisation, for instance)."""

    @abstractmethod
    def reset(self, estimate: StateEstimate) -> None: ...

    @abstractmethod
    def update(self, estimate: StateEstimate) -> tuple[References, ContactState]: ...

    @property
    def duration(self) -> float:
        """The planned motion's length (s); the episode lasts until then plus a settling time."""
        return 0.0

    def describe(self) -> dict:
        """What the run summary records about the plan."""
        return {"name": self.name, "planning_s": self.planning_time_s}


class StandPlanner(Planner):
    """Hold the start: CoM, base orientation, object pose and feet where they were at t = 0."""

    name = "stand"

    def __init__(self, min_normal_force: float = DEFAULT_MIN_NORMAL_FORCE) -> None:
        self.refs = References()
        self.contact = ContactState(np.ones(4, dtype=bool), np.full(4, min_normal_force))

    def reset(self, estimate: StateEstimate) -> None:
        r = self.refs
        r.com_pos[:] = estimate.com
        r.base_quat[:] = estimate.base_quat_wxyz()
        r.obj_pos[:] = estimate.obj_pos
        r.obj_quat[:] = estimate.obj_quat_wxyz()
        r.foot_pos[:] = estimate.feet

    def update(self, estimate: StateEstimate) -> tuple[References, ContactState]:
        return self.refs, self.contact
