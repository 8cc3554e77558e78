"""Closed-form inverse dynamics of a six-leg platform by Newton–Euler (numpy only).

After the seed (Woo et al.; Do & Yang 1988): legs of two bodies (lower cylinder on a base
universal joint, upper piston on a prismatic joint, spherical platform joint), platform and
payload mass properties, gravity, viscous friction. Kinematics come from
:mod:`dynsim.stewart.leg_motion` (exact universal-joint kinematics, see there).

Per leg, with ``F`` the force of the platform on the upper body at the platform joint,
``F = F_s s + F_n``:

1. Moments of the whole leg about the base joint centre ``a``, projected on the two
   universal-joint axes ``k`` and ``ŷ`` (the joint carries no moment about them), give
   ``F_n``: ``(L s × F)·ŷ = H·ŷ``, ``(L s × F)·k = H·k`` with ``H = Σ (c − a) × m (c̈ − g)
   + I Ω̇ + Ω × I Ω − τ_f`` over both bodies.
2. The platform's Newton–Euler equations ``Σ F_i = −m(c̈ − g)``, ``Σ r_i × F_i = −(I α +
   ω × I ω + c × m(c̈ − g) − Σ C_p (Ω_i − ω))`` give ``J_tᵀ F_s = …`` (6 × 6).
3. The upper body's axial balance gives the actuator force
   ``τ = m_u (c̈_u − g)·s − F_s + c_v L̇``.

Friction: actuator viscous ``c_v L̇`` (``viscous_friction``, N·s/m) — τ is the force the
actuator must produce, friction included — and the seed's platform-joint friction
``f = C_p (W − ω)`` (``joint_friction``), taken on the exact relative angular velocity
``Ω − ω`` of leg and platform: torque ``C_p (ω − Ω)`` on the leg, the opposite on the platform.

Sign: τ > 0 pushes the platform away from the base (extends the leg), as in
:func:`dynsim.stewart.jacobian.static_forces`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import DynsimError
from dynsim.fields import gravity as check_gravity
from dynsim.rigid import GRAVITY, Payload
from dynsim.spatial import Array, cross
from dynsim.stewart.geometry import LegBody, StewartPlatform
from dynsim.stewart.leg_motion import LegMotion, check_trajectory, motions, trajectory
from dynsim.stewart.payload import platform_body

BACKENDS = ("closed_form", "pinocchio")


@dataclass(frozen=True, eq=False)
class _Body:
    """One leg body's motion: mass, inertias, COM relative to the base joint and its rates."""

    mass: float
    inertia_t: float
    inertia_a: float
    com: Array
    com_vel: Array
    com_acc: Array


def _leg_bodies(platform: StewartPlatform, lm: LegMotion) -> list[_Body]:
    """Lower and upper body motion (those that exist: ``None`` legs are massless)."""
    s, sd, sdd = lm.axis, lm.axis_rate, lm.axis_acc
    out = []
    lower, upper = platform.lower_leg, platform.upper_leg
    if lower is not None:
        d = lower.com_from_joint
        out.append(_body(lower, d * s, d * sd, d * sdd))
    if upper is not None:
        rest = (lm.length - upper.com_from_joint)[..., None]
        out.append(_body(upper, rest * s, lm.length_rate[..., None] * s + rest * sd,
                         lm.length_acc[..., None] * s + 2 * lm.length_rate[..., None] * sd
                         + rest * sdd))
    return out


def _body(leg: LegBody, com: Array, vel: Array, acc: Array) -> _Body:
    return _Body(leg.mass, leg.inertia_transverse, leg.inertia_axial, com, vel, acc)


def _inertia_times(body: _Body, s: Array, w: Array) -> Array:
    """``I w`` for a body symmetric about the leg axis s: ``I = I_t 1 + (I_a − I_t) s sᵀ``."""
    return body.inertia_t * w + (body.inertia_a - body.inertia_t) \
        * np.sum(s * w, axis=-1, keepdims=True) * s


def _friction(platform: StewartPlatform, on: bool) -> tuple[float, float]:
    if not on:
        return 0.0, 0.0
    return platform.viscous_friction or 0.0, platform.joint_friction or 0.0


@dataclass(frozen=True, eq=False)
class InverseDynamics:
    """Closed-form inverse dynamics along a trajectory, with the internal forces.

    Attributes:
        forces: actuator forces τ (T, 6) [N].
        joint_forces: force of the platform on each upper leg body at the platform joint
            (T, 6, 3) [N], base axes.
        motion: leg kinematics used.
    """

    forces: Array
    joint_forces: Array
    motion: LegMotion


def solve_closed_form(platform: StewartPlatform, pose: Array, rate: Array, acc: Array,
                      gravity: Array, payload: None | str | Payload = None,
                      friction: bool = True) -> InverseDynamics:
    """Newton–Euler on (T, 6) arrays (no checks of the workspace); see the module docstring.

    Args:
        platform: the platform; needs ``platform_mass``.
        pose: (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.
        rate: pose rates (T, 6) [m/s, rad/s].
        acc: pose accelerations (T, 6) [m/s², rad/s²].
        gravity: (3,) [m/s²] in base axes.
        payload: ``None``, ``"human"`` or a :class:`dynsim.Payload` in {B}.
        friction: include the actuator and platform-joint viscous friction.

    Returns:
        Actuator forces (T, 6) [N], joint forces and the leg motion used.
    """
    mass, com_b, inertia_b = platform_body(platform, payload)
    plat, lm = motions(platform, pose, rate, acc)
    c_v, c_p = _friction(platform, friction)
    s, length = lm.axis, lm.length
    fric = c_p * (plat.omega[:, None, :] - lm.omega)  # torque on each leg
    # 1. leg moments about the base joint -> normal part of F
    h = -fric
    bodies = _leg_bodies(platform, lm)
    for body in bodies:
        h = h + cross(body.com, body.mass * (body.com_acc - gravity)) \
            + _inertia_times(body, s, lm.alpha) + cross(lm.omega,
                                                           _inertia_times(body, s, lm.omega))
    v_y = np.sum(h * lm.y_axis, axis=-1) / length
    v_z = np.sum(h * lm.k, axis=-1) / (length * np.sum(lm.z_axis * lm.k, axis=-1))
    f_n = cross(v_y[..., None] * lm.y_axis + v_z[..., None] * lm.z_axis, s)
    # 2. platform Newton–Euler -> axial part of F
    com = np.einsum("tij,j->ti", plat.rot, com_b)
    inertia = plat.rot @ inertia_b @ np.swapaxes(plat.rot, -1, -2)
    _, com_acc = plat.point(com[:, None, :])
    w_f = mass * (com_acc[:, 0] - gravity)
    w_n = np.einsum("tij,tj->ti", inertia, plat.alpha) \
        + cross(plat.omega, np.einsum("tij,tj->ti", inertia, plat.omega)) \
        + cross(com, w_f) + fric.sum(axis=1)
    rhs = -np.concatenate([w_f + f_n.sum(axis=1),
                           w_n + cross(lm.arm, f_n).sum(axis=1)], axis=-1)
    jac_t = np.concatenate([s, cross(lm.arm, s)], axis=-1)  # (T, 6 legs, 6)
    try:
        f_s = np.linalg.solve(np.swapaxes(jac_t, -1, -2), rhs[..., None])[..., 0]
    except np.linalg.LinAlgError as err:
        raise DynsimError("actuator_forces: the Jacobian is singular on the trajectory") \
            from err
    # 3. axial balance of the upper body
    tau = -f_s + c_v * lm.length_rate
    upper = platform.upper_leg
    if upper is not None:
        up = bodies[-1]
        tau = tau + upper.mass * np.sum((up.com_acc - gravity) * s, axis=-1)
    return InverseDynamics(forces=tau, joint_forces=f_s[..., None] * s + f_n, motion=lm)


def actuator_forces(platform: StewartPlatform, pose: ArrayLike, pose_rate: ArrayLike,
                    pose_acc: ArrayLike, backend: str = "closed_form",
                    gravity: ArrayLike = GRAVITY,
                    payload: None | str | Payload = None, friction: bool = True,
                    times: ArrayLike | None = None, check_limits: bool = True) -> Array:
    """Actuator forces for a platform trajectory (inverse dynamics).

    Args:
        platform: the platform; needs ``platform_mass`` (legs may be ``None``: massless).
        pose: (6,) or (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]`` from home.
        pose_rate: time derivatives of the pose, (6,) or (T, 6) [m/s, rad/s].
        pose_acc: second derivatives, (6,) or (T, 6) [m/s², rad/s²].
        backend: ``"closed_form"`` (numpy Newton–Euler, this module) or ``"pinocchio"``
            (URDF tree + six loop closures, :mod:`dynsim.stewart.pinocchio_backend`).
        gravity: (3,) [m/s²] in base axes.
        payload: ``None``, ``"human"`` (:func:`dynsim.stewart.payload.seated_human`) or a
            :class:`dynsim.Payload` in {B}.
        friction: include the actuator and platform-joint viscous friction.
        times: optional (T,) sample times [s], only used to name the time in errors.
        check_limits: raise if a sample leaves the stroke / joint limits.

    Returns:
        τ, (6,) or (T, 6) [N]; positive extends the leg.

    Raises:
        WorkspaceError: a sample is outside the workspace (names the time and the leg).
        DynsimError: unknown backend, no mass properties, singular Jacobian.
    """
    if backend not in BACKENDS:
        raise DynsimError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    g = check_gravity(gravity)
    x, xd, xdd, single = trajectory(pose, pose_rate, pose_acc)
    if check_limits:
        legs, _, rot = platform.legs(x)
        stamps = None if times is None else np.broadcast_to(
            np.asarray(times, dtype=float).ravel(), (x.shape[0],))
        check_trajectory(platform, legs, rot, stamps)
    if backend == "closed_form":
        tau = solve_closed_form(platform, x, xd, xdd, g, payload, friction).forces
    else:
        from dynsim.stewart.pinocchio_backend import pinocchio_model

        tau = pinocchio_model(platform).actuator_forces(x, xd, xdd, g, payload, friction)
    return tau[0] if single else tau


def mechanical_energy(platform: StewartPlatform, pose: ArrayLike, pose_rate: ArrayLike,
                      gravity: ArrayLike = GRAVITY,
                      payload: None | str | Payload = None) -> tuple[Array, Array]:
    """Kinetic and potential energy of platform, payload and legs, each (T,) or () [J].

    Potential energy is ``−m g·c`` summed over the bodies (zero at the base frame origin).

    Args:
        platform: the platform; needs ``platform_mass``.
        pose: (6,) or (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.
        pose_rate: (6,) or (T, 6) [m/s, rad/s].
        gravity: (3,) [m/s²] in base axes.
        payload: ``None``, ``"human"`` or a :class:`dynsim.Payload` in {B}.

    Returns:
        ``(kinetic, potential)`` [J].
    """
    g = check_gravity(gravity)
    x, xd, _, single = trajectory(pose, pose_rate, np.zeros(6))
    mass, com_b, inertia_b = platform_body(platform, payload)
    plat, lm = motions(platform, x, xd, np.zeros_like(x))
    com = np.einsum("tij,j->ti", plat.rot, com_b)
    vel, _ = plat.point(com[:, None, :])
    inertia = plat.rot @ inertia_b @ np.swapaxes(plat.rot, -1, -2)
    kinetic = 0.5 * mass * np.sum(vel[:, 0] ** 2, axis=-1) \
        + 0.5 * np.einsum("ti,tij,tj->t", plat.omega, inertia, plat.omega)
    potential = -mass * (plat.origin + com) @ g
    for body in _leg_bodies(platform, lm):
        kinetic = kinetic + np.sum(0.5 * body.mass * np.sum(body.com_vel**2, axis=-1)
                                   + 0.5 * np.sum(lm.omega * _inertia_times(body, lm.axis,
                                                                            lm.omega), -1),
                                   axis=1)
        potential = potential - body.mass * np.sum((platform.base_anchors + body.com) @ g,
                                                   axis=1)
    if single:
        return kinetic[0], potential[0]
    return kinetic, potential


def friction_power(platform: StewartPlatform, pose: ArrayLike,
                   pose_rate: ArrayLike) -> Array:
    """Power dissipated by the viscous friction [W], (T,) or (): ``Σ c_v L̇² + C_p |Ω − ω|²``.

    Args:
        platform: the platform (``viscous_friction`` [N·s/m], ``joint_friction``
            [N·m·s/rad]; missing ones count as zero).
        pose: (6,) or (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.
        pose_rate: (6,) or (T, 6) [m/s, rad/s].
    """
    x, xd, _, single = trajectory(pose, pose_rate, np.zeros(6))
    plat, lm = motions(platform, x, xd, np.zeros_like(x))
    c_v, c_p = _friction(platform, True)
    rel = lm.omega - plat.omega[:, None, :]
    loss = np.sum(c_v * lm.length_rate**2 + c_p * np.sum(rel**2, axis=-1), axis=1)
    return loss[0] if single else loss
