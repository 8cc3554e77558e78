"""The errors dynsim raises: one base class, one child per kind of failure."""

from __future__ import annotations


class DynsimError(Exception):
    """Base of every error the library raises on purpose.

    The message is one line that names the file (where there is one), the field and
    what was expected, so the CLI can print it as it is. Every dynsim error pickles with
    its message and attributes (whatever its constructor takes), so one raised in a
    worker process arrives whole.
    """

    def __reduce__(self):
        return _restore, (type(self), self.args, dict(self.__dict__))


def _restore(cls: type, args: tuple, state: dict) -> DynsimError:
    """A dynsim error rebuilt from its pickle, without calling its constructor again."""
    error = cls.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    return error


class SpecError(DynsimError, ValueError):
    """A robot, platform or task description is malformed or physically invalid."""

    def __init__(self, source: str, field: str, problem: str) -> None:
        self.source = source
        self.field = field
        self.problem = problem
        where = f"{source}: " if source else ""
        at = f"{field}: " if field else ""
        super().__init__(f"{where}{at}{problem}")


class UnknownRobotError(DynsimError, KeyError):
    """A robot or platform name is not in the catalog; the message lists the valid ones."""

    def __init__(self, name: str, available: list[str], kind: str = "robot") -> None:
        self.name = name
        self.available = list(available)
        super().__init__(name)
        import difflib

        close = difflib.get_close_matches(str(name), self.available, n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        self._message = f"unknown {kind} {name!r}; available: {', '.join(self.available)}{hint}"

    def __str__(self) -> str:
        return self._message


class ModelError(DynsimError):
    """A URDF or xacro model cannot be read, compiled or loaded."""


class ShapeError(DynsimError, ValueError):
    """An array argument has the wrong shape or holds non-finite numbers."""


class UnreachableError(DynsimError):
    """Inverse kinematics found no joint vector for a pose.

    Attributes:
        pose: the requested pose, shape (4, 4).
        position_error: remaining position error of the best attempt in [m].
        orientation_error: remaining orientation error of the best attempt in [rad].
        time: time [s] along a motion where the pose is, or None.
    """

    def __init__(self, message: str, pose=None, position_error=None, orientation_error=None,
                 time=None):
        super().__init__(message)
        self.pose = pose
        self.position_error = position_error
        self.orientation_error = orientation_error
        self.time = time


class ConvergenceError(DynsimError):
    """An iterative solver did not converge; carries its last iterate and residual."""

    def __init__(self, message: str, last=None, residual=None, iterations=None):
        super().__init__(message)
        self.last = last
        self.residual = residual
        self.iterations = iterations


class WorkspaceError(DynsimError):
    """A platform trajectory leaves the workspace (stroke, joint limits, or a singular leg).

    Attributes:
        sample: index of the first offending sample.
        time: its time [s], when the caller gave times (else None).
        leg: index of the offending leg (0–5).
        reason: which limit, e.g. ``"stroke"``.
    """

    def __init__(self, message: str, sample: int, leg: int, reason: str,
                 time: float | None = None) -> None:
        super().__init__(message)
        self.sample = sample
        self.time = time
        self.leg = leg
        self.reason = reason


#: A best IK attempt within this distance [m] of the pose misses it in orientation.
POSITION_MET_M = 1e-6


def unreachable_miss(position_error: float) -> str:
    """How an unreachable path's best IK attempt misses, in a few words.

    Its position error [m] in mm, or "orientation off" where the position is met (to
    :data:`POSITION_MET_M`) and the attempt fails on the orientation only (the reason's
    message gives both errors).
    """
    if position_error < POSITION_MET_M:
        return "position met, orientation off"
    return f"{position_error * 1e3:.3g} mm off"
