"""dynsim: kinematics and dynamics of serial arms and parallel platforms, to choose a robot.

Every quantity is computed by a hand-written numpy path (DH / Newton–Euler) and by
Pinocchio; the two are cross-checked.
"""

from __future__ import annotations

from importlib.metadata import version

from dynsim.errors import (
    ConvergenceError,
    DynsimError,
    ModelError,
    ShapeError,
    SpecError,
    UnknownRobotError,
    UnreachableError,
    WorkspaceError,
)
from dynsim.evaluation import Comparison, Evaluation, compare, evaluate, max_payload
from dynsim.motion import (
    CartesianPath,
    Drive,
    Quintic,
    Trapezoidal,
    cartesian_path,
    drive_transform,
)
from dynsim.motion.plan import Motion, plan
from dynsim.rigid import Payload
from dynsim.serial.crosscheck import CrossCheck, cross_check
from dynsim.serial.robot import Robot, load_robot
from dynsim.specs.platform import load_platform
from dynsim.specs.requirements import load_requirements
from dynsim.specs.task import Task, load_task
from dynsim.stewart import ForwardKinematicsResult, LegBody, Requirements, StewartPlatform
from dynsim.stewart.envelope import Envelope, vibration_envelope
from dynsim.stewart.payload import seated_human
from dynsim.stewart.spec_sheet import SpecRow, spec_sheet
from dynsim.sweep import SweepResult, SweepSpec, sweep

__version__ = version("dynsim")

__all__ = [
    "CartesianPath",
    "Comparison",
    "ConvergenceError",
    "CrossCheck",
    "Drive",
    "DynsimError",
    "Envelope",
    "Evaluation",
    "ForwardKinematicsResult",
    "LegBody",
    "ModelError",
    "Motion",
    "Payload",
    "Quintic",
    "Requirements",
    "Robot",
    "ShapeError",
    "SpecRow",
    "SpecError",
    "StewartPlatform",
    "SweepResult",
    "SweepSpec",
    "Task",
    "Trapezoidal",
    "UnknownRobotError",
    "UnreachableError",
    "WorkspaceError",
    "__version__",
    "cartesian_path",
    "compare",
    "cross_check",
    "drive_transform",
    "evaluate",
    "load_platform",
    "load_requirements",
    "load_robot",
    "load_task",
    "max_payload",
    "plan",
    "seated_human",
    "spec_sheet",
    "sweep",
    "vibration_envelope",
]
