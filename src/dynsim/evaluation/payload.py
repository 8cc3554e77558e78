"""The largest payload a robot can carry along a task, exactly (torque is linear in mass)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from dynsim.evaluation.cycle_time import LIMIT_TOL, peak_ratios, refine_least, torque_parts
from dynsim.evaluation.metrics import planned_motion
from dynsim.parallel import one_blas_thread
from dynsim.rigid import Payload
from dynsim.serial.robot import Robot
from dynsim.specs.task import Task


@dataclass(frozen=True)
class PayloadLimit:
    """Result of :func:`max_payload`.

    Attributes:
        mass_kg: the largest payload [kg] the robot may carry on the task: the smaller of
            ``torque_kg`` and the rated payload.
        torque_kg: the largest payload [kg] within every torque limit at the task's timing,
            >= 0 (0 if even an empty tool exceeds a limit somewhere: then ``feasible_empty``
            is False; inf if no torque depends on it).
        rated_kg: the manufacturer's rated payload [kg], or None if the data have none.
        binding: ``"torque"`` or ``"rating"``: which of the two sets ``mass_kg``.
        joint: name of the joint whose torque binds ``torque_kg``, or None.
        time_s: where along the motion it binds [s], or None.
        feasible_empty: whether the robot is within its torque limits with no payload, as
            the evaluation judges it (peaks refined between samples, to ``LIMIT_TOL``).
    """

    mass_kg: float
    torque_kg: float
    rated_kg: float | None
    binding: str
    joint: str | None
    time_s: float | None
    feasible_empty: bool


@one_blas_thread()
def max_payload(robot: Robot, task: Task, motor: bool = True,
                base: np.ndarray | None = None) -> PayloadLimit:
    """Largest payload mass for ``task`` (geometry of the task's payload, scaled in mass).

    At ``base`` (the robot's 4×4 base pose in the cell; default: the task's base for it,
    e.g. a placement's ``base`` to size the payload where ``compare`` put the robot), on the
    IK branch the evaluation takes (:func:`~dynsim.evaluation.metrics.planned_motion`).

    Inverse dynamics is linear in the inertial parameters, so with τ₀ the torques with no
    payload and u the torques per kilogram of payload (same centre of mass, inertia scaled
    with the mass), τ(m) = τ₀ + m u exactly; the bound per sample and joint is
    ``(τ_max − sign(u) τ₀) / |u|`` and the torque limit is its minimum (refined between
    samples as the evaluation's peaks are). Speed limits do not
    depend on the payload and are not part of this bound. The answer is the smaller of that
    and the rated payload. Torque limits are scaled by the task's ``limit_margin``.
    """
    use_motor = motor and robot.has_drive_model
    motion, _ = planned_motion(robot, task, base)  # the branch the evaluation takes
    per_kg = task.payload_inertia / task.payload_mass if task.payload_mass > 0 else np.zeros(
        (3, 3))
    empty = torque_parts(robot, replace(motion, payload=None), use_motor).at(1.0)
    unit = torque_parts(robot, replace(motion, payload=Payload(1.0, task.payload_com, per_kg)),
                        use_motor).at(1.0) - empty
    limit = robot.effort_limits * task.limit_margin
    rated = robot.payload_kg
    # the empty tool is held as the evaluation holds it: peaks refined between samples
    if np.any(peak_ratios(motion.t, motion.segment, np.abs(empty) / limit)[0] > 1.0 + LIMIT_TOL):
        return PayloadLimit(0.0, 0.0, rated, "torque", None, None, False)
    with np.errstate(divide="ignore", invalid="ignore"):
        bound = np.where(np.abs(unit) > 1e-12, (limit - np.sign(unit) * empty) / np.abs(unit),
                         np.inf)
    torque, j, k = np.inf, 0, 0
    for joint in range(bound.shape[1]):  # each joint's least bound, refined between samples
        sample = int(np.argmin(bound[:, joint]))
        if not np.isfinite(bound[sample, joint]):
            continue
        # >= 0: an empty tool on a limit (within LIMIT_TOL) has nothing to spare
        value = max(refine_least(motion.t, motion.segment, bound[:, joint], sample), 0.0)
        if value < torque:
            torque, j, k = value, joint, sample
    joint, time = ((robot.joint_names[j], float(motion.t[k])) if np.isfinite(torque)
                   else (None, None))
    if rated is not None and rated < torque:
        return PayloadLimit(float(rated), torque, rated, "rating", joint, time, True)
    return PayloadLimit(torque, torque, rated, "torque", joint, time, True)
