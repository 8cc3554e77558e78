"""Motion of the platform and of every leg body from the pose trajectory (numpy only).

This is the one place the platform dynamics computes its kinematics; the Newton–Euler
solver, the energy and the envelope read from it.

Leg model (U–P–S): a universal joint at the base carries the lower body (cylinder), a
prismatic joint along the leg axis carries the upper body (piston), and the platform joint
is spherical. The universal joint's first axis ``k`` is fixed in the base and perpendicular
to the leg at home (:func:`universal_axes`); its second axis is fixed in the lower body.
The actuator frame is the seed's ``x̂ = s``, ``ŷ = (k × s)/|k × s|``, ``ẑ = x̂ × ŷ``
(at home ``ẑ = k``), i.e. ``R_leg = R0 · Rz(q1) · Ry(q2)`` with ``R0 = [s0, ŷ0, k]``.

Leg angular velocity: the seed takes ``W = s × S / L`` (``S = ω × r + ṗ`` the platform
joint velocity), the part perpendicular to the leg. A universal joint also turns the leg
about its own axis at ``(k·s) q̇1`` whenever the joint is deflected (``q2 ≠ 0``) — the
legs cannot spin *freely*, but they are not spin-free either. Both backends keep that
exact universal-joint kinematics: ``Ω = q̇1 k + q̇2 ŷ = W + (k·s) q̇1 s``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import ShapeError, WorkspaceError
from dynsim.fields import batch
from dynsim.spatial import Array, cross, rpy_rate_matrix, rpy_rate_matrix_dot
from dynsim.stewart.geometry import StewartPlatform, first_violation

#: ``|cos q2|`` below this: the universal joint is at its gimbal lock (leg along ``k``).
GIMBAL_TOL = 1e-6


def universal_axes(platform: StewartPlatform) -> Array:
    """First (base-fixed) axis ``k`` of each base universal joint, (6, 3) unit vectors.

    Rule: the base axis least aligned with the home leg direction ``s0`` (first of x, y, z
    on a tie), made perpendicular to ``s0``. Vertical legs get ``k = x``; legs along x get
    ``k = y``; legs along y get ``k = x``.
    """
    s0 = platform.home_axes
    pick = np.eye(3)[np.argmin(np.abs(s0), axis=1)]
    k = pick - np.sum(pick * s0, axis=1, keepdims=True) * s0
    return k / np.linalg.norm(k, axis=1, keepdims=True)


def joint_frames(platform: StewartPlatform) -> Array:
    """Orientation ``R0 = [s0, ŷ0, k]`` of each base universal joint at home, (6, 3, 3)."""
    s0, k = platform.home_axes, universal_axes(platform)
    return np.stack([s0, cross(k, s0), k], axis=-1)


@dataclass(frozen=True, eq=False)
class PlatformMotion:
    """Platform frame motion in base axes, (T, …) arrays.

    Attributes:
        rot: rotation R (T, 3, 3).
        origin: platform origin ``p`` (T, 3) [m].
        velocity, acceleration: of the origin (T, 3) [m/s, m/s²].
        omega, alpha: angular velocity and acceleration (T, 3) [rad/s, rad/s²].
    """

    rot: Array
    origin: Array
    velocity: Array
    acceleration: Array
    omega: Array
    alpha: Array

    def point(self, arm: Array) -> tuple[Array, Array]:
        """Velocity and acceleration of points at ``arm = R·b`` (T, …, 3) from the origin."""
        w = self.omega.reshape(self.omega.shape[:1] + (1,) * (arm.ndim - 2) + (3,))
        al = self.alpha.reshape(w.shape)
        v = self.velocity.reshape(w.shape) + cross(w, arm)
        a = self.acceleration.reshape(w.shape) + cross(al, arm) \
            + cross(w, cross(w, arm))
        return v, a


@dataclass(frozen=True, eq=False)
class LegMotion:
    """Kinematics of the six legs, (T, 6, …) arrays, base axes.

    Attributes:
        axis: unit leg axis ``s`` (T, 6, 3).
        axis_rate, axis_acc: ``ṡ``, ``s̈`` (T, 6, 3).
        length, length_rate, length_acc: ``L``, ``L̇ = s·S``, ``L̈`` (T, 6) [m, m/s, m/s²].
        arm: platform anchor from the platform origin ``r = R b`` (T, 6, 3) [m].
        joint_velocity: platform joint velocity ``S = ṗ + ω × r`` (T, 6, 3) [m/s].
        u_angles, u_rates, u_accs: universal joint angles ``(q1, q2)`` and their rates
            (T, 6, 2) [rad, rad/s, rad/s²].
        k, y_axis, z_axis: the actuator frame's ``k`` (base-fixed), ``ŷ``, ``ẑ`` (T, 6, 3).
        omega, alpha: leg angular velocity ``Ω`` and acceleration (T, 6, 3).
    """

    axis: Array
    axis_rate: Array
    axis_acc: Array
    length: Array
    length_rate: Array
    length_acc: Array
    arm: Array
    joint_velocity: Array
    u_angles: Array
    u_rates: Array
    u_accs: Array
    k: Array
    y_axis: Array
    z_axis: Array
    omega: Array
    alpha: Array


def _dot(a: Array, b: Array) -> Array:
    return np.einsum("...i,...i->...", a, b)


def motions(platform: StewartPlatform, pose: Array, rate: Array,
            acc: Array) -> tuple[PlatformMotion, LegMotion]:
    """Platform and leg motion along a trajectory, from one inverse-kinematics evaluation.

    Args:
        platform: the platform.
        pose: (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.
        rate: (T, 6) [m/s, rad/s].
        acc: (T, 6) [m/s², rad/s²].

    Returns:
        ``(platform motion, leg motion)``.
    """
    legs, arms, rot = platform.legs(pose)
    plat = _platform_motion(platform, pose, rate, acc, rot)
    return plat, leg_motion(platform, plat, legs, arms)


def _platform_motion(platform: StewartPlatform, pose: Array, rate: Array, acc: Array,
                     rot: Array) -> PlatformMotion:
    """Platform motion from (T, 6) poses, rates and accelerations and the (T, 3, 3) rotations."""
    e = rpy_rate_matrix(pose[:, 3:])
    omega = np.einsum("tij,tj->ti", e, rate[:, 3:])
    alpha = np.einsum("tij,tj->ti", e, acc[:, 3:]) \
        + np.einsum("tij,tj->ti", rpy_rate_matrix_dot(pose[:, 3:], rate[:, 3:]), rate[:, 3:])
    return PlatformMotion(rot=rot, origin=pose[:, :3] + [0.0, 0.0, platform.home_height],
                          velocity=rate[:, :3], acceleration=acc[:, :3], omega=omega,
                          alpha=alpha)


def leg_motion(platform: StewartPlatform, plat: PlatformMotion, legs: Array,
               arms: Array) -> LegMotion:
    """Leg kinematics from the platform motion and the leg vectors ``L = p + R b - a``.

    Args:
        platform: the platform.
        plat: its motion (as from :func:`motions`).
        legs: leg vectors (T, 6, 3) [m], from
            :meth:`~dynsim.stewart.geometry.StewartPlatform.legs` at the same poses.
        arms: platform anchors from the platform origin ``R b`` (T, 6, 3) [m], from the
            same call.
    """
    length = np.linalg.norm(legs, axis=-1)
    s = legs / length[..., None]
    vel, accel = plat.point(arms)
    ldot = _dot(s, vel)
    sdot = (vel - ldot[..., None] * s) / length[..., None]
    lddot = _dot(s, accel) + length * _dot(sdot, sdot)
    sddot = (accel - lddot[..., None] * s - 2.0 * ldot[..., None] * sdot) / length[..., None]
    # universal joint: s = R0 (c1 c2, s1 c2, -s2) in the joint's home frame R0
    r0 = joint_frames(platform)
    loc, dloc, ddloc = ((v[:, :, None, :] @ r0)[:, :, 0, :] for v in (s, sdot, sddot))  # R0ᵀ v
    q1 = np.arctan2(loc[..., 1], loc[..., 0])
    q2 = np.arctan2(-loc[..., 2], np.hypot(loc[..., 0], loc[..., 1]))
    c1, s1, c2, s2 = np.cos(q1), np.sin(q1), np.cos(q2), np.sin(q2)
    zero = np.zeros_like(q1)
    d1 = np.stack([-s1 * c2, c1 * c2, zero], axis=-1)  # ∂s/∂q1, |d1| = c2
    d2 = np.stack([-c1 * s2, -s1 * s2, -c2], axis=-1)  # ∂s/∂q2, unit, ⊥ d1
    qd1, qd2 = _dot(d1, dloc) / c2**2, _dot(d2, dloc)
    quad = (qd1**2)[..., None] * np.stack([-c1 * c2, -s1 * c2, zero], axis=-1) \
        + (2 * qd1 * qd2)[..., None] * np.stack([s1 * s2, -c1 * s2, zero], axis=-1) \
        + (qd2**2)[..., None] * np.stack([-c1 * c2, -s1 * c2, s2], axis=-1)
    qdd1, qdd2 = _dot(d1, ddloc - quad) / c2**2, _dot(d2, ddloc - quad)
    ez = np.broadcast_to([0.0, 0.0, 1.0], loc.shape)
    u2 = np.stack([-s1, c1, zero], axis=-1)
    du2 = np.stack([-c1, -s1, zero], axis=-1)
    w_loc = qd1[..., None] * ez + qd2[..., None] * u2
    a_loc = qdd1[..., None] * ez + qdd2[..., None] * u2 + (qd1 * qd2)[..., None] * du2
    world = [(r0 @ v[..., None])[..., 0] for v in (ez, u2, w_loc, a_loc)]  # R0 v
    return LegMotion(axis=s, axis_rate=sdot, axis_acc=sddot, length=length, length_rate=ldot,
                     length_acc=lddot, arm=arms, joint_velocity=vel,
                     u_angles=np.stack([q1, q2], axis=-1),
                     u_rates=np.stack([qd1, qd2], axis=-1),
                     u_accs=np.stack([qdd1, qdd2], axis=-1),
                     k=world[0], y_axis=world[1], z_axis=cross(s, world[1]),
                     omega=world[2], alpha=world[3])


def check_trajectory(platform: StewartPlatform, legs: Array, rot: Array,
                     times: Array | None = None) -> None:
    """Raise :class:`~dynsim.errors.WorkspaceError` at the first sample outside the limits.

    Checks the stroke and the joint-angle cones (when the platform gives them, by
    :meth:`~dynsim.stewart.geometry.StewartPlatform.limit_violations`) and the universal
    joints' gimbal lock (:data:`GIMBAL_TOL`). The message names the sample, its time and
    the leg.

    Args:
        platform: the platform.
        legs: leg vectors (T, 6, 3) [m], from
            :meth:`~dynsim.stewart.geometry.StewartPlatform.legs`.
        rot: platform rotations (T, 3, 3), from the same call.
        times: (T,) sample times [s], only used in the message.
    """
    violations = platform.limit_violations(legs, rot)
    length = np.linalg.norm(legs, axis=-1)
    s = legs / length[..., None]
    k = universal_axes(platform)
    violations["universal joint gimbal lock"] = \
        np.linalg.norm(cross(k[None], s), axis=-1) < GIMBAL_TOL
    hit = first_violation(violations)
    if hit is None:
        return
    t, leg, reason = hit
    when = f"t = {times[t]:.6g} s (sample {t})" if times is not None else f"sample {t}"
    detail = f"; length {length[t, leg] * 1e3:.3f} mm" if reason == "stroke" else ""
    raise WorkspaceError(f"{platform.name}: the trajectory leaves the workspace at {when}: "
                         f"leg {leg} violates the {reason}{detail}", sample=t, leg=leg,
                         reason=reason, time=None if times is None else float(times[t]))


def trajectory(pose: ArrayLike, pose_rate: ArrayLike,
               pose_acc: ArrayLike) -> tuple[Array, Array, Array, bool]:
    """Check and broadcast a pose trajectory to (T, 6) arrays; the flag is "one sample".

    Args:
        pose: (6,) or (T, 6) [m, rad].
        pose_rate: (6,) or (T, 6) [m/s, rad/s].
        pose_acc: (6,) or (T, 6) [m/s², rad/s²].

    Raises:
        ShapeError: a wrong shape, non-finite numbers or differing sample counts.
    """
    x, single = batch(pose, 6, "pose")
    xd, sd = batch(pose_rate, 6, "pose_rate")
    xdd, sdd = batch(pose_acc, 6, "pose_acc")
    n = {x.shape[0], xd.shape[0], xdd.shape[0]} - {1}
    if len(n) > 1:
        raise ShapeError(f"pose, pose_rate, pose_acc: sample counts differ "
                         f"({x.shape[0]}, {xd.shape[0]}, {xdd.shape[0]})")
    count = n.pop() if n else 1
    x, xd, xdd = (np.broadcast_to(a, (count, 6)) for a in (x, xd, xdd))
    return x, xd, xdd, single and sd and sdd
