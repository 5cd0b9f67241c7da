"""The QP's pieces: each cost or constraint of the paper's QP (4)-(14) is one small task."""

from .base import QPTask, Symbols, TickContext
from .centroidal import CentroidalWrench
from .feet import FootContacts
from .floating_base import FloatingBaseDynamics
from .friction_cones import FrictionCones
from .joint_limits import JointLimitBounds
from .object_task import OBJECT_TASKS, ObjectTask
from .posture import PostureTask
from .regularization import Regularization
from .torque_limits import TorqueLimits

__all__ = [
    "OBJECT_TASKS", "CentroidalWrench", "FloatingBaseDynamics", "FootContacts", "FrictionCones",
    "JointLimitBounds", "ObjectTask", "PostureTask", "QPTask", "Regularization", "Symbols", "TickContext",
    "TorqueLimits",
]
