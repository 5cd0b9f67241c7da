"""Planners: gait scheduler, swing feet, object trajectories and the CoM reference."""

from .base import Planner, StandPlanner
from .config import OBJECT_PLANNERS, PlannerConfig
from .factory import SETTLE_S, make_planner

__all__ = ["OBJECT_PLANNERS", "SETTLE_S", "Planner", "PlannerConfig", "StandPlanner", "make_planner"]
