"""Robot models and MuJoCo scenes of legged-waiter.

Each robot is a description (``robots/models/<name>.toml``, :mod:`robots.description`) beside its
MJCF model, the single source for MuJoCo and Pinocchio. Shipped: the paper's DogBot V4 (React
Robotics, CC-BY 4.0) with its 6-DoF arm and tray (``dogbot_arm``), and two robots imported from
example-robot-data (BSD-3-Clause) with :mod:`robots.urdf_import`: ``b1_z1`` and ``anymal_kinova``.
"""

from importlib import import_module

from .errors import ParameterError, UnknownNameError, WaiterError

_EXPORTS = {
    "course": ("Block", "Course", "Wall", "paper_course"),
    "object": ("VERTEX_SIGNS", "ObjectSpec", "bottom_vertices"),
    "description": ("DescriptionError", "RobotDescription", "find_description", "load_description", "shipped_robots"),
    "robot": ("OBJECT_FRAME", "Robot", "RobotLimits"),
    "scenes": ("SCENES", "Scene", "build_scene"),
    "start": ("start_configuration",),
    "state": ("StateMap", "quat_wxyz_to_matrix", "wxyz_to_xyzw", "xyzw_to_wxyz"),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}
__all__ = sorted(["ParameterError", "UnknownNameError", "WaiterError", *_WHERE])


def __getattr__(name: str):
    """The package's names, each imported from its module on first use (PEP 562): importing
    ``robots.errors`` (the CLI's error types) does not load MuJoCo and Pinocchio."""
    if name in _WHERE:
        value = getattr(import_module(f".{_WHERE[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
