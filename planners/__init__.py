"""Planners: gait scheduler, swing feet, object trajectories and the CoM reference."""

from .base import Planner, PlannerState, StandPlanner

__all__ = ["Planner", "PlannerState", "StandPlanner"]
