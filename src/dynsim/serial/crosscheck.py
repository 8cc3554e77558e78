"""Hand path vs Pinocchio on seeded random states: the evidence behind every number."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from dynsim.rigid import Payload
from dynsim.serial.robot import Robot

#: Default pass threshold on every relative error.
TOLERANCE = 1e-9

#: The payload used in the check: 1.5 kg, off-centre, with its own inertia.
CHECK_PAYLOAD = Payload(1.5, (0.02, -0.01, 0.05), np.diag([4e-3, 5e-3, 3e-3]))


@dataclass(frozen=True)
class CrossCheck:
    """Worst disagreements between the hand path and Pinocchio for one robot.

    Errors are maxima over the samples. FK and Jacobian errors are absolute (entries of
    the pose in [m] and [-], of J in [m] and [-]); torque and mass-matrix errors are
    relative to the largest magnitude of the Pinocchio value in the same sample.

    Attributes:
        robot: robot name.
        samples: random states per case.
        cases: cases compared (gravity on/off, payload, motor terms).
        fk_max_error, jacobian_max_error: absolute.
        tau_max_abs_error: [N·m | N].
        tau_max_rel_error, mass_matrix_max_rel_error: relative.
        tolerance: pass threshold.
    """

    robot: str
    samples: int
    cases: tuple[str, ...]
    fk_max_error: float
    jacobian_max_error: float
    tau_max_abs_error: float
    tau_max_rel_error: float
    mass_matrix_max_rel_error: float
    tolerance: float = TOLERANCE

    @property
    def passed(self) -> bool:
        """True if every error is within the tolerance."""
        return max(self.fk_max_error, self.jacobian_max_error, self.tau_max_rel_error,
                   self.mass_matrix_max_rel_error) <= self.tolerance

    def to_dict(self) -> dict:
        """JSON-ready dict, with ``passed``."""
        out = asdict(self)
        out["cases"] = list(self.cases)
        out["passed"] = self.passed
        return out


def relative_error(a: np.ndarray, b: np.ndarray) -> float:
    """Max over samples of max|a − b| / max|b| (per sample), shape (T, ...)."""
    axes = tuple(range(1, a.ndim))
    scale = np.maximum(np.abs(b).max(axis=axes), np.finfo(float).tiny)
    return float((np.abs(a - b).max(axis=axes) / scale).max())


def cross_check(robot: Robot, samples: int = 50, seed: int = 0,
                tolerance: float = TOLERANCE) -> CrossCheck:
    """Compare FK, Jacobian, inverse dynamics and M(q) of both paths on random states.

    States: q uniform within the joint limits, q̇ and q̈ normal with the scale of the
    speed limits (1 rad/s or 1 m/s where unlimited). Cases: gravity on, gravity off, a
    payload at the flange, and (when the robot has motor data) motor terms.
    """
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(samples, seed=seed)
    speed = np.where(np.isfinite(robot.velocity_limits), robot.velocity_limits, 1.0)
    qd = rng.normal(size=q.shape) * speed
    qdd = rng.normal(size=q.shape) * 5.0 * speed

    fk = np.abs(robot.forward_kinematics(q) - robot.forward_kinematics(q, "pinocchio")).max()
    jac = np.abs(robot.jacobian(q) - robot.jacobian(q, "pinocchio")).max()
    cases = {"gravity": {}, "no gravity": {"gravity": (0.0, 0.0, 0.0)},
             "payload": {"payload": CHECK_PAYLOAD}}
    if robot.has_drive_model:
        cases["motor"] = {"motor": True}
    tau_abs = tau_rel = mass_rel = 0.0
    for kwargs in cases.values():
        hand = robot.inverse_dynamics(q, qd, qdd, backend="hand", **kwargs)
        pino = robot.inverse_dynamics(q, qd, qdd, backend="pinocchio", **kwargs)
        tau_abs = max(tau_abs, float(np.abs(hand - pino).max()))
        tau_rel = max(tau_rel, relative_error(hand, pino))
        mkw = {k: v for k, v in kwargs.items() if k in ("payload", "motor")}
        mass_rel = max(mass_rel, relative_error(robot.mass_matrix(q, "hand", **mkw),
                                      robot.mass_matrix(q, "pinocchio", **mkw)))
    return CrossCheck(robot.name, samples, tuple(cases), float(fk), float(jac), tau_abs,
                      tau_rel, mass_rel, tolerance)
