"""Robot models and MuJoCo scenes of legged-waiter.

The DogBot V4 model (React Robotics, CC-BY 4.0) with the paper's 6-DoF arm and tray lives in
``robots/models/dogbot_arm.xml``, the single source for MuJoCo and Pinocchio.
"""

from .course import Block, Course, Wall, paper_course
from .errors import ParameterError, UnknownNameError, WaiterError
from .object import VERTEX_SIGNS, ObjectSpec, bottom_vertices
from .robot import ARM_JOINTS, FOOT_FRAMES, LEG_JOINTS, LEGS, OBJECT_FRAME, TRAY_FRAME, Robot, RobotLimits
from .scenes import SCENES, Scene, build_scene
from .start import start_configuration
from .state import StateMap, quat_wxyz_to_matrix, wxyz_to_xyzw, xyzw_to_wxyz

__all__ = [
    "ARM_JOINTS", "FOOT_FRAMES", "LEG_JOINTS", "LEGS", "OBJECT_FRAME", "SCENES", "TRAY_FRAME",
    "VERTEX_SIGNS", "Block", "Course", "ObjectSpec", "ParameterError", "Robot", "RobotLimits", "Scene", "StateMap",
    "UnknownNameError", "WaiterError", "Wall", "bottom_vertices", "build_scene", "paper_course", "quat_wxyz_to_matrix",
    "start_configuration", "wxyz_to_xyzw", "xyzw_to_wxyz",
]
