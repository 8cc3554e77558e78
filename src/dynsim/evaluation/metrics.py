"""Evaluate one robot on one task: feasibility with reasons, metrics, minimum cycle time."""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from dynsim.errors import ConvergenceError, UnreachableError
from dynsim.evaluation._topp import SOLVER_SLACK
from dynsim.evaluation.cycle_time import (
    LIMIT_TOL,
    ScaleBound,
    max_speed_scale,
    peak_ratios,
    torque_parts,
)
from dynsim.evaluation.time_optimal import TimeOptimal, time_optimal
from dynsim.geometry.collisions import PathClearance, check_motion, remember
from dynsim.motion.cartesian import cartesian_path
from dynsim.motion.plan import SINGULAR_THRESHOLD, Motion, branches
from dynsim.parallel import one_blas_thread
from dynsim.rigid import GRAVITY
from dynsim.serial.robot import Robot
from dynsim.specs.task import Task


@dataclass(frozen=True)
class Reason:
    """Why a robot fails the task as specified.

    Attributes:
        kind: ``unreachable``, ``torque``, ``static torque``, ``speed``, ``singularity``,
            ``payload`` (above the rated payload), ``collision`` (two bodies touch along
            the path), ``model disagreement`` (the two dynamics
            paths disagree by more than :data:`CROSSCHECK_GATE`),
            ``unknown limits`` (the model has no limit to hold a joint against) or
            ``invalid`` (non-finite torques).
        message: one readable sentence.
        time_s: where along the motion [s], or None.
        joint: joint name, or None.
        value: the offending ratio (e.g. peak |τ|/τ_max) or distance, or None.
    """

    kind: str
    message: str
    time_s: float | None = None
    joint: str | None = None
    value: float | None = None

    def to_dict(self) -> dict:
        """JSON-ready dict."""
        return dict(kind=self.kind, message=self.message, time_s=self.time_s, joint=self.joint,
                    value=self.value)


@dataclass(frozen=True, eq=False)
class Evaluation:
    """A robot held against a task. Ratios are |value| / limit (<= 1 is within the limit).

    Attributes:
        robot: robot name.
        task: task name.
        feasible: True if the robot does the task as specified (timing included).
        reasons: why not, each with where it occurs; those no timing cures first.
        nominal_cycle_time_s: the task's cycle time as specified [s].
        min_cycle_time_s: fastest cycle time within every torque and speed limit [s]
            (dwells kept): the time-optimal traversal of the planned joint path, or None if
            the robot cannot do the task at any speed.
        cycle_time_method: how ``min_cycle_time_s`` was found: ``"time-optimal"``, or
            ``"scaled"`` where the time-optimal parameterisation was off or failed (a
            warning says why), None without a cycle time.
        scaled_cycle_time_s: the fastest by uniform scaling of the task's own profile [s]
            (``speed_scale`` faster or slower), never shorter than ``min_cycle_time_s``.
        binding: the joint and limit that set ``min_cycle_time_s`` (active the longest).
        scaled_binding: the joint and limit that set ``scaled_cycle_time_s``.
        time_optimal: the time-optimal motion and its evidence, or None.
        min_clearance_m: the least distance between checked bodies along the path [m]
            (< 0: they touch), or None if nothing was checked.
        speed_scale: how much faster than specified it could run (> 1) or must slow (< 1).
        peak_torque_ratio, rms_torque_ratio, peak_speed_ratio: per joint, (n,).
        energy_J: ∫ Σ|τ_j q̇_j| dt over the cycle [J] (mechanical work the drives deliver).
        energy_net_J: ∫ Σ τ_j q̇_j dt [J] (net work; the rest is recoverable).
        min_manipulability: least Yoshikawa measure along the path (reach-scaled J).
        min_conditioning: least inverse condition number of the reach-scaled J.
        joint_limit_margin: least distance to a joint limit as a fraction of the range.
        crosscheck_tau_rel_error: max |τ_hand − τ_Pinocchio| / max |τ_Pinocchio|.
        motion: the joint trajectory (None if unreachable).
        torques: hand-path torques along the motion, (T, n), or None.
        drive_model: "rigid body" or "rigid body + drive (rotor inertia, friction)".
        warnings: doubts about the data and missing ratings, to be shown with the results.
        limit_margin: fraction of every torque and speed limit the robot was held to.
    """

    robot: str
    task: str
    feasible: bool
    reasons: tuple[Reason, ...]
    nominal_cycle_time_s: float
    min_cycle_time_s: float | None = None
    cycle_time_method: str | None = None
    scaled_cycle_time_s: float | None = None
    speed_scale: float | None = None
    binding: str | None = None
    scaled_binding: str | None = None
    joint_names: tuple[str, ...] = ()
    peak_torque_ratio: np.ndarray | None = None
    rms_torque_ratio: np.ndarray | None = None
    peak_speed_ratio: np.ndarray | None = None
    energy_J: float | None = None
    energy_net_J: float | None = None
    min_manipulability: float | None = None
    min_conditioning: float | None = None
    joint_limit_margin: float | None = None
    crosscheck_tau_rel_error: float | None = None
    motion: Motion | None = field(default=None, repr=False)
    torques: np.ndarray | None = field(default=None, repr=False)
    drive_model: str = "rigid body"
    warnings: tuple[str, ...] = ()
    limit_margin: float = 1.0
    time_optimal: TimeOptimal | None = field(default=None, repr=False)
    min_clearance_m: float | None = None

    def to_dict(self) -> dict:
        """The ranking row: scalars and per-joint lists, JSON-ready (no time series)."""

        def scalar(x):
            return None if x is None else float(np.max(x))

        def per_joint(x):
            return None if x is None else dict(zip(self.joint_names, map(float, x), strict=True))

        return {
            "name": self.robot,
            "feasible": self.feasible,
            "reasons": [r.to_dict() for r in self.reasons],
            "nominal_cycle_time_s": self.nominal_cycle_time_s,
            "min_cycle_time_s": self.min_cycle_time_s,
            "cycle_time_method": self.cycle_time_method,
            "scaled_cycle_time_s": self.scaled_cycle_time_s,
            "speed_scale": self.speed_scale,
            "binding": self.binding,
            "scaled_binding": self.scaled_binding,
            "time_optimal_limit_ratio": (None if self.time_optimal is None
                                         else self.time_optimal.max_limit_ratio),
            "peak_torque_ratio": scalar(self.peak_torque_ratio),
            "rms_torque_ratio": scalar(self.rms_torque_ratio),
            "peak_speed_ratio": scalar(self.peak_speed_ratio),
            "energy_J": self.energy_J,
            "energy_net_J": self.energy_net_J,
            "min_manipulability": self.min_manipulability,
            "min_conditioning": self.min_conditioning,
            "joint_limit_margin": self.joint_limit_margin,
            "min_clearance_m": self.min_clearance_m,
            "crosscheck_tau_rel_error": self.crosscheck_tau_rel_error,
            "drive_model": self.drive_model,
            "warnings": list(self.warnings),
            "limit_margin": self.limit_margin,
            "per_joint": {
                "peak_torque_ratio": per_joint(self.peak_torque_ratio),
                "rms_torque_ratio": per_joint(self.rms_torque_ratio),
                "peak_speed_ratio": per_joint(self.peak_speed_ratio),
            },
        }


def _nominal_duration(task: Task) -> float:
    return cartesian_path(task).duration


#: Largest relative disagreement between the hand and the Pinocchio torques a ranked robot
#: may show; above it the model is not trusted ("model disagreement").
CROSSCHECK_GATE = 1e-6

#: Reason kinds a slower run can cure (the others hold at any speed).
SPEED_DEPENDENT = ("torque", "speed")


#: IK branches (start configurations) tried for a collision-free motion.
MAX_BRANCHES = 8


def planned_motion(robot: Robot, task: Task, base: np.ndarray | None = None,
                   gravity=GRAVITY, collisions: bool = True
                   ) -> tuple[Motion, PathClearance | None]:
    """The motion of ``task`` an engineer would program: collision-free where a branch is.

    The IK branch that starts nearest the seed (:func:`dynsim.motion.plan.plan`) unless it
    collides; then the next branches, nearest first (up to :data:`MAX_BRANCHES`), and the
    first collision-free one; if every branch collides, the nearest, with its contacts.

    Returns:
        (the motion, its collision check or None when ``collisions`` is False).

    Raises:
        UnreachableError: no branch carries through the path.
    """
    candidates = branches(robot, task, base=base, gravity=gravity)
    first = next(candidates)
    if not collisions:
        return first.motion(), None
    for branch in itertools.chain([first], itertools.islice(candidates, MAX_BRANCHES - 1)):
        check = check_motion(robot, branch, task, give_up_at_contact=True)
        if check is not None and check.collision_free:
            motion = branch.motion()
            remember(robot, motion, task, check)
            return motion, check
    motion = first.motion()
    return motion, check_motion(robot, motion, task)


@one_blas_thread()
def evaluate(robot: Robot, task: Task, motor: bool = True, base: np.ndarray | None = None,
             crosscheck: bool = True, gravity: np.ndarray | tuple = GRAVITY,
             optimal: bool = True, collisions: bool = True) -> Evaluation:
    """Plan ``task`` for ``robot`` and hold the motion against the robot's limits.

    Limits are the robot's torque and speed limits times the task's ``limit_margin``, held
    at every evaluation sample (trapezoid corners included); the rated payload is a limit
    too. The cross-check with Pinocchio gates the verdict (:data:`CROSSCHECK_GATE`).
    The minimum cycle time is the time-optimal traversal of the planned joint path
    (:func:`~dynsim.evaluation.time_optimal.time_optimal`); the uniformly scaled cycle time
    of the task's own profile is reported beside it.

    Args:
        robot: a :class:`~dynsim.serial.robot.Robot`.
        task: a :class:`~dynsim.specs.task.Task`.
        motor: include drive-train terms where the robot has motor data.
        base: robot base pose in the cell (default: the task's, per robot), (4, 4).
        crosscheck: also compute the Pinocchio torques, report the residual and gate on it.
        gravity: gravity in the work-cell frame [m/s²].
        optimal: also compute the time-optimal cycle time (off: ``min_cycle_time_s`` is the
            scaled one, for quick screening).
        collisions: check the path for collisions with the robot itself, its payload and the
            task's obstacles (:mod:`dynsim.geometry.collisions`), on the IK branch nearest
            the seed or, where that one collides, the nearest that does not
            (:func:`planned_motion`).
    """
    use_motor = motor and robot.has_drive_model
    drive = "rigid body + drive (rotor inertia, friction)" if use_motor else "rigid body"
    warnings = _warnings(robot)
    try:
        motion, check = planned_motion(robot, task, base, gravity, collisions)
    except UnreachableError as err:
        message = str(err).removeprefix(f"{robot.name}: ")
        reason = Reason("unreachable", message, err.time, None, err.position_error)
        return Evaluation(robot.name, task.name, False, (reason,), _nominal_duration(task),
                          joint_names=robot.joint_names, drive_model=drive, warnings=warnings)
    names = robot.joint_names
    parts = torque_parts(robot, motion, motor=use_motor)
    tau = parts.at(1.0)
    limit = robot.effort_limits * task.limit_margin
    vlimit = robot.velocity_limits * task.limit_margin
    torque_ratio = np.abs(tau) / limit
    speed_ratio = np.abs(motion.qd) / vlimit
    bound = max_speed_scale(parts, motion.qd, limit, vlimit, motion.t, motion.segment)
    residual = None
    if crosscheck:
        ref = robot.inverse_dynamics(motion.q, motion.qd, motion.qdd, backend="pinocchio",
                                     gravity=motion.gravity, payload=motion.payload,
                                     motor=use_motor)
        residual = float(np.abs(tau - ref).max() / max(np.abs(ref).max(), 1e-300))
    reasons = _model_reasons(robot, tau, residual)
    if not any(r.kind in ("unknown limits", "invalid") for r in reasons):
        reasons += _limit_reasons(motion, names, parts, limit, torque_ratio, speed_ratio, bound,
                                  use_motor, task.limit_margin)
        reasons += _payload_reasons(robot, task)
    clearance = None
    if check is not None and not any(r.kind == "invalid" for r in reasons):
        reasons += [Reason(**contact) for contact in check.reasons()]
        clearance = check.min_clearance_m
    power = np.sum(tau * motion.qd, axis=1)
    lo, hi = robot.lower_limits, robot.upper_limits
    finite = np.isfinite(hi - lo)
    margin = np.minimum(motion.q - lo, hi - motion.q)[:, finite] / (hi - lo)[finite]
    # a cycle time exists only if no reason holds at every timing (payload, collision, ...)
    untrusted = any(r.kind not in SPEED_DEPENDENT for r in reasons)
    # the reasons no timing cures first (they decide the verdict), each kind worst first
    reasons.sort(key=lambda r: r.kind in SPEED_DEPENDENT)
    scaled = None if untrusted else _cycle_time(motion, bound)
    scaled_binding = None if bound.joint < 0 else f"{names[bound.joint]} {bound.limit}"
    best, binding, method = scaled, scaled_binding, None if scaled is None else "scaled"
    fastest = None
    if optimal and scaled is not None:
        fastest, note = _time_optimal(robot, motion, use_motor, task.limit_margin)
        if note:
            warnings = (*warnings, note)
        if fastest is not None:
            best, binding, method = fastest.cycle_time_s, fastest.binding, "time-optimal"
    return Evaluation(
        robot=robot.name,
        task=task.name,
        feasible=not reasons,
        reasons=tuple(reasons),
        nominal_cycle_time_s=motion.duration,
        min_cycle_time_s=best,
        cycle_time_method=method,
        scaled_cycle_time_s=scaled,
        speed_scale=bound.speed_scale,
        binding=binding,
        scaled_binding=scaled_binding,
        joint_names=names,
        peak_torque_ratio=peak_ratios(motion.t, motion.segment, torque_ratio)[0],
        rms_torque_ratio=np.sqrt(_time_average(motion.t, torque_ratio**2)),
        peak_speed_ratio=peak_ratios(motion.t, motion.segment, speed_ratio)[0],
        energy_J=float(_integrate(motion.t, np.abs(tau * motion.qd).sum(axis=1))),
        energy_net_J=float(_integrate(motion.t, power)),
        min_manipulability=float(motion.manipulability.min()),
        min_conditioning=float(motion.conditioning.min()),
        joint_limit_margin=float(margin.min()) if margin.size else None,
        crosscheck_tau_rel_error=residual,
        motion=motion,
        torques=tau,
        drive_model=drive,
        warnings=warnings,
        limit_margin=task.limit_margin,
        time_optimal=fastest,
        min_clearance_m=clearance,
    )


def _time_optimal(robot: Robot, motion: Motion, motor: bool,
                  margin: float) -> tuple[TimeOptimal | None, str | None]:
    """The time-optimal timing and a warning if it could not be had or does not check."""
    try:
        fastest = time_optimal(robot, motion, motor, margin)
    except ConvergenceError as err:
        return None, f"time-optimal timing not found ({err}); the cycle time is the scaled one"
    if fastest is None:  # a static torque at a limit, between samples or within the slack
        return None, (f"no time-optimal timing: the static torques (gravity, payload, "
                      f"Coulomb friction) reach or come within {SOLVER_SLACK:g} of a limit "
                      "on the path (at a sample or between two); the cycle time is the "
                      "scaled one")
    if not fastest.within_limits():
        return fastest, (f"the time-optimal timing exceeds a limit by "
                         f"{fastest.max_limit_ratio - 1:.2g} (relative) at a check sample")
    return fastest, None


def _warnings(robot: Robot) -> tuple[str, ...]:
    """What a user must read beside this robot's numbers: doubtful data, missing ratings."""
    out = list(robot.warnings)
    if robot.payload_kg is None:
        out.append("no rated payload in the data: the payload is held against the torque "
                   "limits only")
    return tuple(out)


def _payload_reasons(robot: Robot, task: Task) -> list[Reason]:
    rated = robot.payload_kg
    if rated is None or task.payload_mass <= rated * (1 + 1e-12):
        return []
    return [Reason("payload", f"payload {task.payload_mass:g} kg exceeds the rated "
                   f"{rated:g} kg", None, None, task.payload_mass / rated)]


def _cycle_time(motion: Motion, bound: ScaleBound) -> float | None:
    if bound.speed_scale == 0.0:
        return None
    dwell = motion.duration - (motion.moving_time or motion.duration)
    if not np.isfinite(bound.speed_scale):
        return dwell
    return (motion.duration - dwell) / bound.speed_scale + dwell


def _limit_reasons(motion: Motion, names, parts, limits, torque_ratio, speed_ratio, bound,
                   motor: bool, margin: float = 1.0) -> list[Reason]:
    """Every joint over a limit (each joint's worst sample), the worst first; singularities."""
    reasons = []
    if bound.limit == "static torque":
        j, k = bound.joint, bound.sample
        value = float(abs(parts.static[k, j]) / limits[j])
        cause = "gravity, payload and Coulomb friction" if motor else "gravity and payload"
        reasons.append(Reason(
            "static torque",
            f"{cause} alone need {value:.1%} of {names[j]}'s torque limit at "
            f"t = {motion.t[k]:.2f} s: infeasible at any speed", float(motion.t[k]), names[j],
            value))
    over = []
    for kind, ratio in (("torque", torque_ratio), ("speed", speed_ratio)):
        peaks, worst = peak_ratios(motion.t, motion.segment, ratio)  # each joint's worst
        for j in np.flatnonzero(peaks > 1.0 + LIMIT_TOL):
            k = worst[j]
            allowed = "" if margin == 1.0 else f" ({margin:.0%} of it allowed)"
            over.append(Reason(
                kind, f"{names[j]} needs {peaks[j] * margin:.1%} of its {kind} limit"
                f"{allowed} at t = {motion.t[k]:.2f} s", float(motion.t[k]), names[j],
                float(peaks[j])))
    reasons += sorted(over, key=lambda r: -r.value)
    for time, value in motion.near_singular(SINGULAR_THRESHOLD):
        reasons.append(Reason(
            "singularity", f"the path passes close to a singularity at t = {time:.2f} s "
            f"(inverse condition number {value:.2g} < {SINGULAR_THRESHOLD})", time, None, value))
    return reasons


def _model_reasons(robot: Robot, tau: np.ndarray, residual: float | None) -> list[Reason]:
    """Reasons the evaluation itself cannot be trusted.

    Unknown limits, non-finite torques, the two dynamics paths disagreeing.
    """
    reasons = []
    for what, values in (("effort", robot.effort_limits), ("velocity", robot.velocity_limits)):
        unknown = [n for n, v in zip(robot.joint_names, values, strict=True) if not np.isfinite(v)]
        if unknown:
            reasons.append(Reason("unknown limits", f"no {what} limit for {', '.join(unknown)} "
                                  "in the model: the robot cannot be held against it"))
    if not np.all(np.isfinite(tau)):
        reasons.append(Reason("invalid", "the torques are not finite (check the payload and "
                              "the model's inertials)"))
    elif residual is not None and not residual <= CROSSCHECK_GATE:
        reasons.append(Reason("model disagreement", f"the hand and Pinocchio torques differ by "
                              f"{residual:.2g} (relative) > {CROSSCHECK_GATE:g}: the model "
                              "cannot be trusted", None, None, residual))
    return reasons


def _integrate(t: np.ndarray, y: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t), axis=0))


def _time_average(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    duration = t[-1] - t[0]
    if duration <= 0:
        return y.mean(axis=0)
    return np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)[:, None], axis=0) / duration
