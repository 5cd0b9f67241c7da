"""Robot models and MuJoCo scenes of legged-waiter.

Each robot is a description (``robots/models/<name>.toml``, :mod:`robots.description`) beside its
MJCF model, the single source for MuJoCo and Pinocchio. Shipped: the paper's DogBot V4 (React
Robotics, CC-BY 4.0) with its 6-DoF arm and tray (``dogbot_arm``), and two robots imported from
example-robot-data (BSD-3-Clause) with :mod:`robots.urdf_import`: ``b1_z1`` and ``anymal_kinova``.
"""

from .course import Block, Course, Wall, paper_course
from .errors import ParameterError, UnknownNameError, WaiterError
from .object import VERTEX_SIGNS, ObjectSpec, bottom_vertices
from .description import DescriptionError, RobotDescription, find_description, load_description, shipped_robots
from .robot import OBJECT_FRAME, Robot, RobotLimits
from .scenes import SCENES, Scene, build_scene
from .start import start_configuration
from .state import StateMap, quat_wxyz_to_matrix, wxyz_to_xyzw, xyzw_to_wxyz

__all__ = [
    "OBJECT_FRAME", "SCENES", "VERTEX_SIGNS", "DescriptionError", "RobotDescription", "find_description",
    "load_description", "shipped_robots", "Block", "Course", "ObjectSpec", "ParameterError", "Robot", "RobotLimits", "Scene", "StateMap",
    "UnknownNameError", "WaiterError", "Wall", "bottom_vertices", "build_scene", "paper_course", "quat_wxyz_to_matrix",
    "start_configuration", "wxyz_to_xyzw", "xyzw_to_wxyz",
]
