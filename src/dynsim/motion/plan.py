"""A task sampled for one robot: base placement, inverse kinematics along the path, q̇, q̈.

The tool path of the task is put in the robot's base frame (``Z⁻¹ X``, the seed's eq. 4
with the tool folded into the flange), solved by inverse kinematics sample by sample on a
continuous branch, and differentiated through the Jacobian:

    q̇ = J⁺ v,        q̈ = J⁺ (a − J̇ q̇) + (I − J⁺J) J̇ᵀ (J Jᵀ)⁻¹ v   (the last term for n > 6)

with v = [ṗ; ω], a = [p̈; ω̇] the tool's velocity and classical acceleration. For a 6-DOF
arm J⁺ = J⁻¹; for a redundant arm q̇ is the minimum-norm rate and q̈ its exact derivative.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from dynsim.errors import ShapeError
from dynsim.motion.cartesian import CartesianPath, cartesian_path
from dynsim.motion.follow import path_branches
from dynsim.motion.redundant import NULL_SPACE_GAIN, redundant_branches
from dynsim.rigid import GRAVITY, Payload
from dynsim.serial import ik
from dynsim.serial.kinematics import ArmState, dexterity
from dynsim.serial.robot import Robot
from dynsim.specs.task import Task

#: Inverse condition number of the reach-scaled Jacobian below which a sample is reported
#: as close to a singularity.
SINGULAR_THRESHOLD = 0.01

@dataclass(frozen=True, eq=False)
class Motion:
    """A robot's joint trajectory for a task.

    Attributes:
        robot: robot name.
        task: task name.
        t: sample times [s], (T,).
        poses: commanded flange poses in the robot base frame, (T, 4, 4).
        q, qd, qdd: joint positions, velocities, accelerations, (T, n) [rad, rad/s, rad/s²
            or m, m/s, m/s²].
        conditioning: inverse condition number of the Jacobian with its linear rows divided
            by the reach (1 = isotropic, 0 = singular), (T,).
        base: robot base pose in the work cell, (4, 4).
        gravity: gravity in the robot base frame [m/s²], (3,).
        payload: the payload held at the flange, or None.
        ik_error: pose error of the IK solution per sample (max of [m] and [rad]), (T,).
        moving_time: time spent moving, without the dwells [s].
        time_scale: factor the task's timing was stretched by (1 = as specified).
        manipulability: Yoshikawa's measure of the same reach-scaled Jacobian, (T,).
        segment: index of the moving segment of each sample, −1 at rest (dwells), (T,).
        r, rd, rdd: the segment's drive parameter r ∈ [0, 1] and its time derivatives
            [-, 1/s, 1/s²], (T,).
        dq_dr, d2q_dr2: the joint path's geometric derivatives along r, (T, n): q̇ = q′ṙ,
            q̈ = q′r̈ + q″ṙ² (exact for n <= 6; for a redundant arm those of the integrated
            path, by the chain rule where ṙ > 0 and minimum-norm at the segment ends).
        output: True for the samples on the task's own ``sample_period`` grid (the output
            series); the others are extra evaluation samples (phase switches, refinement).
        segment_times: nominal [start, end] [s] of each moving segment, (K, 2).
    """

    robot: str
    task: str
    t: np.ndarray
    poses: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    conditioning: np.ndarray
    base: np.ndarray
    gravity: np.ndarray
    payload: Payload | None
    ik_error: np.ndarray
    moving_time: float | None = None
    time_scale: float = 1.0
    manipulability: np.ndarray | None = None
    segment: np.ndarray | None = None
    r: np.ndarray | None = None
    rd: np.ndarray | None = None
    rdd: np.ndarray | None = None
    dq_dr: np.ndarray | None = None
    d2q_dr2: np.ndarray | None = None
    output: np.ndarray | None = None
    segment_times: np.ndarray | None = None

    @property
    def duration(self) -> float:
        """Cycle time [s]."""
        return float(self.t[-1])

    def near_singular(self, threshold: float = SINGULAR_THRESHOLD) -> list[tuple[float, float]]:
        """(time [s], conditioning) of the worst sample of each stretch below ``threshold``."""
        low = self.conditioning < threshold
        out = []
        edges = np.flatnonzero(np.diff(np.r_[0, low.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            k = start + int(np.argmin(self.conditioning[start:stop]))
            out.append((float(self.t[k]), float(self.conditioning[k])))
        return out

    def time_scaled(self, k: float) -> Motion:
        """The same path run ``k`` times slower: t × k, q̇ ÷ k, q̈ ÷ k² (q unchanged)."""
        if not (math.isfinite(k) and k > 0):
            raise ShapeError(f"time scale must be a finite number > 0, got {k!r}")
        moving = None if self.moving_time is None else self.moving_time * k
        rates = {} if self.rd is None else {"rd": self.rd / k, "rdd": self.rdd / k**2}
        spans = {} if self.segment_times is None else {"segment_times": self.segment_times * k}
        return replace(self, t=self.t * k, qd=self.qd / k, qdd=self.qdd / k**2,
                       moving_time=moving, time_scale=self.time_scale * k, **rates, **spans)


def plan(robot: Robot, task: Task, base: np.ndarray | None = None, seed: np.ndarray | None = None,
         gravity=GRAVITY) -> Motion:
    """Sample ``task`` for ``robot``: the joint trajectory that moves its flange along the path.

    The first of :func:`plans`: on the IK branch that starts nearest ``seed``.

    Args:
        robot: a :class:`~dynsim.serial.robot.Robot`.
        task: a :class:`~dynsim.specs.task.Task`.
        base: robot base pose in the cell (default: the task's base for this robot).
        seed: joint vector the first IK solution should be near (default: mid-range).
        gravity: gravity in the work-cell frame [m/s²].

    Raises:
        UnreachableError: some sample cannot be reached within the joint limits; the
            message gives the time and the remaining error.
    """
    return next(plans(robot, task, base, seed, gravity))


def plans(robot: Robot, task: Task, base: np.ndarray | None = None,
          seed: np.ndarray | None = None, gravity=GRAVITY) -> Iterator[Motion]:
    """The motions of ``task`` on every IK branch that carries through, nearest ``seed`` first.

    Each is computed only when asked for (:func:`branches`); arguments as :func:`plan`.

    Raises:
        UnreachableError: (on the first ``next``) no branch carries through.
    """
    for branch in branches(robot, task, base, seed, gravity):
        yield branch.motion()


def branches(robot: Robot, task: Task, base: np.ndarray | None = None,
             seed: np.ndarray | None = None, gravity=GRAVITY) -> Iterator[Branch]:
    """The IK branches of ``task`` that carry through, nearest ``seed`` first, as :class:`Branch`.

    Each is solved only when asked for (:func:`~dynsim.motion.follow.path_branches`,
    :func:`~dynsim.motion.redundant.redundant_branches`); its :class:`Motion` is built only
    by :meth:`Branch.motion` (a branch dropped for a collision never needs its q̈, Jacobian
    conditioning or pose errors). Arguments as :func:`plan`.

    Raises:
        UnreachableError: (on the first ``next``) no branch carries through.
    """
    base = np.array(task.base_for(robot.name) if base is None else base, float)
    base.setflags(write=False)  # the motions' own, read-only: the caller may change theirs
    path = cartesian_path(task).in_frame(base)
    if robot.dof > 6:  # the self-motion must be the integral of the rates: integrate them
        joint_paths = redundant_branches(robot, path, seed)
    else:
        joint_paths = path_branches(robot, path.poses, path.t, seed)
    payload = (Payload(task.payload_mass, task.payload_com, task.payload_inertia)
               if task.payload_mass > 0 else None)
    setting = _Setting(robot, task, path, base, payload, gravity, *path.path_derivatives())
    for q in joint_paths:
        yield Branch(setting, q)


class _Setting(NamedTuple):
    """What the branches of one task at one base share (dX/dr, d²X/dr²: (T, 6))."""

    robot: Robot
    task: Task
    path: CartesianPath
    base: np.ndarray
    payload: Payload | None
    gravity: np.ndarray | tuple
    dx: np.ndarray
    d2x: np.ndarray


class Branch:
    """One IK branch of a task: its joint path and rates, and its :class:`Motion` on demand.

    The attributes are what a collision check reads (those of the Motion, same names).

    Attributes:
        robot, task: names.
        t: sample times [s], (T,).
        q, qd: joint positions and velocities along the path, (T, n) (q̇ by the chain rule
            in r, exactly the Motion's).
        base: robot base pose in the work cell, (4, 4).
        payload: the payload held at the flange, or None.
    """

    def __init__(self, setting: _Setting, q: np.ndarray) -> None:
        self._setting, path = setting, setting.path
        self.robot, self.task, self.t, self.q = setting.robot.name, setting.task.name, path.t, q
        self.base, self.payload = setting.base, setting.payload
        self._state = setting.robot.state(q)
        self._rates = _first_rates(self._state, q, setting.dx, rest=q[0])
        self._rest = path.at_rest[:, None]
        self._dq_dr = np.where(self._rest, 0.0, self._rates.qd)  # q′ = dq/dr, zero at rest
        self.qd = self._dq_dr * path.rd[:, None]
        self._motion: Motion | None = None

    def motion(self) -> Motion:
        """The :class:`Motion` of this branch, built once.

        q̈ by the chain rule in r, the conditioning and manipulability of the reach-scaled
        Jacobian, the IK pose errors.
        """
        if self._motion is None:
            self._motion = self._build()
        return self._motion

    def _build(self) -> Motion:
        setting, state, q = self._setting, self._state, self.q
        robot, path, jac = setting.robot, setting.path, state.jacobian
        # q′ = dq/dr and q″ = d²q/dr² of the planned joint path (zero at rest), from the
        # flange path's dX/dr and d²X/dr² (for a redundant arm with the null-space pull
        # toward the start per unit of r, the law the joint path is integrated with, so q′
        # and q″ are exact derivatives of the planned q(r))
        dq_dr = self._dq_dr
        d2q_dr2 = np.where(self._rest, 0.0, _second_rates(state, self._rates, setting.dx,
                                                          setting.d2x))
        qdd = dq_dr * path.rdd[:, None] + d2q_dr2 * (path.rd**2)[:, None]
        err = ik.pose_error(state.flange, path.poses)
        conditioning, manipulability = dexterity(jac, robot.characteristic_length)
        return Motion(robot=robot.name, task=self.task, t=path.t, poses=path.poses, q=q,
                      qd=self.qd, qdd=qdd,
                      conditioning=conditioning, manipulability=manipulability,
                      base=self.base,
                      gravity=self.base[:3, :3].T @ np.asarray(setting.gravity, float),
                      payload=self.payload, ik_error=np.abs(err).max(axis=1),
                      moving_time=float(np.sum(path.segment_times[:, 1]
                                               - path.segment_times[:, 0])),
                      segment=np.where(path.at_rest, -1, path.segment), r=path.r, rd=path.rd,
                      rdd=path.rdd, dq_dr=dq_dr, d2q_dr2=d2q_dr2, output=path.output,
                      segment_times=path.segment_times)


def joint_rates(state: ArmState, q: np.ndarray, twist: np.ndarray, accel: np.ndarray,
                rest: np.ndarray | None = None, gain: float | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
    """q̇ and q̈ (T, n) that give the flange twist [v; ω] and acceleration [a; α], (T, 6).

    The same formulas give the path derivatives q′, q″ from dX/dr and d²X/dr² (with the
    gain then per unit of r). ``q̇ = J⁺v`` (J⁻¹v for six joints, least squares for fewer).
    For a redundant arm the
    null space pulls toward ``rest``: ``q̇ = J⁺v + N z`` with ``N = I − J⁺J`` and
    ``z = k (q_rest − q)``, and ``q̈ = J̇⁺v + J⁺a + Ṅz + Nż`` is its exact derivative, with
    ``J̇⁺ = J̇ᵀY − J⁺(J̇Jᵀ + JJ̇ᵀ)Y``, ``Y = (JJᵀ)⁻¹``, ``Ṅ = −(J̇⁺J + J⁺J̇)``, ``ż = −k q̇``.

    Args:
        state: forward kinematics at q (:meth:`dynsim.Robot.state`).
        q: joint positions along the motion, (T, n).
        twist: flange twist [v; ω], base frame, (T, 6).
        accel: flange classical acceleration [a; α], base frame, (T, 6).
        rest: preferred joint vector of a redundant arm, (n,).
        gain: null-space gain k [1/s, or per unit of r] (default :data:`NULL_SPACE_GAIN`).
    """
    rates = _first_rates(state, q, twist, rest, gain)
    return rates.qd, _second_rates(state, rates, twist, accel)


class _Rates(NamedTuple):
    """q̇ of :func:`joint_rates` and what its q̈ reuses (the null-space terms None for n <= 6)."""

    qd: np.ndarray
    pinv: np.ndarray
    null: np.ndarray | None
    z: np.ndarray | None
    gain: float


def _first_rates(state: ArmState, q: np.ndarray, twist: np.ndarray,
                 rest: np.ndarray | None = None, gain: float | None = None) -> _Rates:
    pinv = ik.pseudo_inverse(state.jacobian)
    qd = (pinv @ twist[..., None])[..., 0]
    n = q.shape[-1]
    k = NULL_SPACE_GAIN if gain is None else gain
    if n <= 6:
        return _Rates(qd, pinv, None, None, k)
    null = np.eye(n) - pinv @ state.jacobian
    z = k * (np.asarray(rest, float) - q)
    return _Rates(qd + (null @ z[..., None])[..., 0], pinv, null, z, k)


def _second_rates(state: ArmState, rates: _Rates, twist: np.ndarray,
                  accel: np.ndarray) -> np.ndarray:
    jac, pinv, qd = state.jacobian, rates.pinv, rates.qd
    jac_dot = state.jacobian_dot(qd)
    if rates.null is None:
        return (pinv @ (accel - (jac_dot @ qd[..., None])[..., 0])[..., None])[..., 0]
    jt, jdt = np.swapaxes(jac, 1, 2), np.swapaxes(jac_dot, 1, 2)
    y = np.linalg.inv(jac @ jt)
    pinv_dot = jdt @ y - pinv @ (jac_dot @ jt + jac @ jdt) @ y
    null_dot = -(pinv_dot @ jac + pinv @ jac_dot)
    qdd = pinv_dot @ twist[..., None] + pinv @ accel[..., None] + null_dot @ rates.z[..., None] \
        + rates.null @ (-rates.gain * qd)[..., None]
    return qdd[..., 0]
