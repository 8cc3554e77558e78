"""Rotations and homogeneous transforms, batched over leading axes (numpy only).

Conventions:
    * Angles in [rad]; lengths in [m].
    * Homogeneous transforms are ``(..., 4, 4)`` arrays; rotations ``(..., 3, 3)``.
    * Roll-pitch-yaw are X-Y-Z *fixed* angles: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``
      (the same as URDF ``rpy`` and the seed papers' convention).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dynsim._jit import compiled
from dynsim.errors import ShapeError

Array = NDArray[np.float64]


def skew(v: ArrayLike) -> Array:
    """Cross-product matrix ``[v]x`` such that ``skew(v) @ w == cross(v, w)``; shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def cross(a: ArrayLike, b: ArrayLike) -> Array:
    """Cross product over the last axis, broadcasting: (..., 3) × (..., 3) -> (..., 3).

    Same result as ``np.cross`` with less per-call overhead (it matters in per-sample loops).
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def rot_axis(axis: ArrayLike, angle: ArrayLike) -> Array:
    """Rotation by ``angle`` [rad] about the unit ``axis``: Paul's ``Rot(k, θ)`` (seed eq. 11).

    ``Rot(k, θ) = cosθ I + sinθ [k]x + versθ k kᵀ`` with ``versθ = 1 - cosθ``.

    Args:
        axis: unit vector(s), shape (..., 3).
        angle: angle(s) in [rad], shape (...); broadcast against ``axis``.

    Returns:
        Rotation matrices, shape (..., 3, 3).
    """
    k = np.asarray(axis, dtype=float)
    th = np.asarray(angle, dtype=float)
    c, s = np.cos(th)[..., None, None], np.sin(th)[..., None, None]
    kk = k[..., :, None] * k[..., None, :]
    return c * np.eye(3) + s * skew(k) + (1.0 - c) * kk


def wrap_angle(angle: ArrayLike) -> Array:
    """Angles [rad] shifted by whole turns into [−π, π] (either end at exactly ±π).

    ``x − 2π·rint(x / 2π)``: a few arithmetic passes, much cheaper than a floating-point
    remainder or a complex exponential, and exact but for the last bit of the turn.
    """
    x = np.asarray(angle, dtype=float)
    return x - TWO_PI * np.rint(x / TWO_PI)


#: A full turn [rad].
TWO_PI = 2.0 * np.pi


def rotx(angle: ArrayLike) -> Array:
    """Rotation about x by ``angle`` [rad]; shape (..., 3, 3)."""
    return _about_base_axis(angle, 0)


def roty(angle: ArrayLike) -> Array:
    """Rotation about y by ``angle`` [rad]; shape (..., 3, 3)."""
    return _about_base_axis(angle, 1)


def rotz(angle: ArrayLike) -> Array:
    """Rotation about z by ``angle`` [rad]; shape (..., 3, 3)."""
    return _about_base_axis(angle, 2)


def _about_base_axis(angle: ArrayLike, i: int) -> Array:
    """:func:`rot_axis` about base axis i (0, 1, 2: x, y, z), its four non-trivial entries only.

    With (i, j, k) cyclic: ``R_ii = 1``, ``R_jj = R_kk = cos θ``, ``R_kj = −R_jk = sin θ``.
    """
    th = np.asarray(angle, dtype=float)
    cos, sin = np.cos(th), np.sin(th)
    j, k = (i + 1) % 3, (i + 2) % 3
    out = np.zeros(th.shape + (3, 3))
    out[..., i, i] = 1.0
    out[..., j, j] = out[..., k, k] = cos
    out[..., k, j], out[..., j, k] = sin, -sin
    return out


def rpy_to_matrix(rpy: ArrayLike) -> Array:
    """X-Y-Z fixed angles ``[roll, pitch, yaw]`` [rad], shape (..., 3) -> rotation (..., 3, 3)."""
    rpy = np.asarray(rpy, dtype=float)
    return rotz(rpy[..., 2]) @ roty(rpy[..., 1]) @ rotx(rpy[..., 0])


def matrix_to_rpy(rot: ArrayLike) -> Array:
    """Rotation (..., 3, 3) -> X-Y-Z fixed angles ``[roll, pitch, yaw]`` [rad], shape (..., 3).

    Pitch is in [-π/2, π/2]; at pitch = ±π/2 (gimbal lock) roll is set to 0.
    """
    r = np.asarray(rot, dtype=float)
    pitch = np.arctan2(-r[..., 2, 0], np.hypot(r[..., 0, 0], r[..., 1, 0]))
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    lock = np.hypot(r[..., 0, 0], r[..., 1, 0]) < 1e-12
    if np.any(lock):
        roll = np.where(lock, 0.0, roll)
        yaw = np.where(lock, np.arctan2(-r[..., 0, 1], r[..., 1, 1]), yaw)
    return np.stack([roll, pitch, yaw], axis=-1)


def matrix_to_quaternion(rot: ArrayLike) -> Array:
    """Unit quaternions ``[w, x, y, z]`` of rotation matrices (..., 3, 3), with w >= 0.

    Shepperd's method: from the largest of 1 + trace and 1 + 2R_ii − trace, so every
    rotation (half-turns included) is exact to round-off.
    """
    r = np.asarray(rot, dtype=float)
    m00, m11, m22 = r[..., 0, 0], r[..., 1, 1], r[..., 2, 2]
    candidates = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22,
                           1 - m00 + m11 - m22, 1 - m00 - m11 + m22], axis=-1)
    pick = candidates.argmax(axis=-1)
    s = 2.0 * np.sqrt(np.take_along_axis(candidates, pick[..., None], axis=-1)[..., 0])
    d21, d02, d10 = r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0], \
        r[..., 1, 0] - r[..., 0, 1]
    s01, s02, s12 = r[..., 0, 1] + r[..., 1, 0], r[..., 0, 2] + r[..., 2, 0], \
        r[..., 1, 2] + r[..., 2, 1]
    options = np.stack([np.stack([s * s / 4, d21, d02, d10], axis=-1) / s[..., None],
                        np.stack([d21, s * s / 4, s01, s02], axis=-1) / s[..., None],
                        np.stack([d02, s01, s * s / 4, s12], axis=-1) / s[..., None],
                        np.stack([d10, s02, s12, s * s / 4], axis=-1) / s[..., None]], axis=-2)
    q = np.take_along_axis(options, pick[..., None, None], axis=-2)[..., 0, :]
    return np.where(q[..., :1] < 0, -q, q)


def transform(rot: ArrayLike | None = None, pos: ArrayLike | None = None) -> Array:
    """Build homogeneous transforms from rotations (..., 3, 3) and translations (..., 3) [m]."""
    rot = np.eye(3) if rot is None else np.asarray(rot, dtype=float)
    pos = np.zeros(3) if pos is None else np.asarray(pos, dtype=float)
    batch = np.broadcast_shapes(rot.shape[:-2], pos.shape[:-1])
    out = np.zeros(batch + (4, 4))
    out[..., :3, :3] = rot
    out[..., :3, 3] = pos
    out[..., 3, 3] = 1.0
    return out


def pose_to_matrix(position: ArrayLike, rpy: ArrayLike) -> Array:
    """Position [m] (..., 3) and X-Y-Z fixed angles [rad] (..., 3) -> transform (..., 4, 4)."""
    return transform(rpy_to_matrix(rpy), position)


def inverse(tf: ArrayLike) -> Array:
    """Inverse of rigid transform(s) (..., 4, 4), using ``Rᵀ`` rather than a general inverse."""
    tf = np.asarray(tf, dtype=float)
    rt = np.swapaxes(tf[..., :3, :3], -1, -2)
    return transform(rt, -(rt @ tf[..., :3, 3, None])[..., 0])


def offset_motion(pose: ArrayLike, twist: ArrayLike, accel: ArrayLike | None,
                  offset: ArrayLike) -> tuple[Array, Array, Array | None]:
    """Pose, twist and acceleration of a frame B fixed at ``offset`` in a moving frame A.

    B turns with A (same ω and α); its origin sits at ``d = R_A p_offset`` from A's, so

        v_B = v_A + ω × d,        a_B = a_A + α × d + ω × (ω × d)

    (tangential and centripetal terms). Twists ``[v; ω]`` and accelerations ``[a; α]``
    (a the classical acceleration of the origin) are in the reference frame, as in
    :class:`~dynsim.motion.cartesian.CartesianPath`. With r in place of time the same
    formulas map the path derivatives dX/dr, d²X/dr².

    Args:
        pose: A's pose(s) in the reference frame, (..., 4, 4).
        twist: A's twist(s) [m/s, rad/s], (..., 6).
        accel: A's acceleration(s) [m/s², rad/s²], (..., 6), or None.
        offset: B's pose in A's frame, (4, 4).

    Returns:
        B's poses ``pose · offset`` (..., 4, 4), twists (..., 6) and accelerations
        (..., 6) (None if ``accel`` is None).
    """
    pose, twist = np.asarray(pose, dtype=float), np.asarray(twist, dtype=float)
    offset = np.asarray(offset, dtype=float)
    d = pose[..., :3, :3] @ offset[:3, 3]
    w = twist[..., 3:]
    out_twist = np.concatenate([twist[..., :3] + cross(w, d), w], axis=-1)
    if accel is None:
        return pose @ offset, out_twist, None
    accel = np.asarray(accel, dtype=float)
    alpha = accel[..., 3:]
    lin = accel[..., :3] + cross(alpha, d) + cross(w, cross(w, d))
    return pose @ offset, out_twist, np.concatenate([lin, alpha], axis=-1)


def is_rigid(tf: ArrayLike, atol: float = 1e-9) -> NDArray[np.bool_]:
    """Whether transform(s) (..., 4, 4) are finite and rigid: ``RᵀR = I``, ``det R = +1``.

    Args:
        tf: homogeneous transforms, shape (..., 4, 4).
        atol: absolute tolerance on the orthonormality and on the last row ``[0, 0, 0, 1]``.

    Returns:
        Boolean array of shape (...).
    """
    tf = np.asarray(tf, dtype=float)
    if tf.shape[-2:] != (4, 4):
        return np.zeros(tf.shape[:-2], dtype=bool)
    flat = np.ascontiguousarray(tf.reshape(-1, 4, 4))
    ok = np.empty(len(flat), dtype=bool)
    _rigid_kernel(flat, float(atol), ok)
    return ok.reshape(tf.shape[:-2])[()]


@compiled
def _rigid_kernel(tf, atol, ok):
    """Whether each transform of tf (N, 4, 4) is finite and rigid, into ``ok`` (see is_rigid)."""
    for t in range(tf.shape[0]):
        m = tf[t]
        good = True
        for i in range(4):
            for j in range(4):
                good = good and np.isfinite(m[i, j])
        for i in range(3):
            for j in range(3):  # (RᵀR)_ij
                gram = m[0, i] * m[0, j] + m[1, i] * m[1, j] + m[2, i] * m[2, j]
                good = good and abs(gram - (1.0 if i == j else 0.0)) <= atol
        det = (m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
               - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
               + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]))
        ok[t] = (good and det > 0 and abs(m[3, 0]) <= atol and abs(m[3, 1]) <= atol
                 and abs(m[3, 2]) <= atol and abs(m[3, 3] - 1.0) <= atol)


def rotation_error(r_actual: ArrayLike, r_target: ArrayLike) -> Array:
    """Angle [rad] of the rotation taking ``r_actual`` to ``r_target``; shape (...)."""
    r = np.swapaxes(np.asarray(r_actual), -1, -2) @ np.asarray(r_target)
    cos = np.clip((np.trace(r, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    # arccos loses precision near 0; use the skew part there.
    w = np.stack([r[..., 2, 1] - r[..., 1, 2], r[..., 0, 2] - r[..., 2, 0],
                  r[..., 1, 0] - r[..., 0, 1]], axis=-1)
    sin = 0.5 * np.linalg.norm(w, axis=-1)
    return np.arctan2(sin, cos)


def log3(rot: ArrayLike) -> Array:
    """Rotation vector (axis × angle) [rad] of rotation(s) (..., 3, 3); shape (..., 3).

    Exact for angles in [0, π); at π the axis is recovered from the symmetric part.
    """
    r = np.asarray(rot, dtype=float)
    if r.shape[-2:] != (3, 3):
        raise ShapeError(f"log3: rotations must have shape (..., 3, 3), got {r.shape}")
    flat = np.ascontiguousarray(r.reshape(-1, 3, 3))
    out = np.empty((len(flat), 3))
    _log3_kernel(flat, out)
    return out.reshape(r.shape[:-2] + (3,))


@compiled
def _log3_kernel(r, out):
    """The rotation vectors (N, 3) of rotations r (N, 3, 3) into ``out`` (see log3)."""
    for t in range(r.shape[0]):
        m = r[t]
        wx, wy, wz = 0.5 * (m[2, 1] - m[1, 2]), 0.5 * (m[0, 2] - m[2, 0]), 0.5 * (m[1, 0] - m[0, 1])
        sin = np.sqrt(wx * wx + wy * wy + wz * wz)
        cos = (m[0, 0] + m[1, 1] + m[2, 2] - 1.0) / 2.0
        cos = -1.0 if cos < -1.0 else (1.0 if cos > 1.0 else cos)
        angle = np.arctan2(sin, cos)
        if not sin < 1e-9:  # (NaN included: NaN out)
            scale = angle / sin
        elif not cos < 0:  # near 0: angle / sin to second order
            scale = 1.0 + angle * angle / 6.0
        else:  # near π: the axis from the largest column of (R + I) / 2 = k kᵀ
            i = 0
            for j in (1, 2):
                if (m[j, j] + 1.0) / 2.0 > (m[i, i] + 1.0) / 2.0:
                    i = j
            cx = (m[0, i] + (1.0 if i == 0 else 0.0)) / 2.0
            cy = (m[1, i] + (1.0 if i == 1 else 0.0)) / 2.0
            cz = (m[2, i] + (1.0 if i == 2 else 0.0)) / 2.0
            size = np.sqrt(cx * cx + cy * cy + cz * cz)
            out[t, 0], out[t, 1], out[t, 2] = cx / size * np.pi, cy / size * np.pi, \
                cz / size * np.pi
            continue
        out[t, 0], out[t, 1], out[t, 2] = wx * scale, wy * scale, wz * scale


def rpy_rate_matrix(rpy: ArrayLike) -> Array:
    """Map from X-Y-Z fixed-angle rates to angular velocity: ``ω = E(rpy) @ rpy_dot``.

    For ``R = Rz(yaw) Ry(pitch) Rx(roll)`` the angular velocity in the fixed (base) frame is
    ``ω = yaw_dot z + pitch_dot Rz(yaw) y + roll_dot Rz(yaw) Ry(pitch) x``.
    ``det E = cos(pitch)``: singular at pitch = ±π/2 (gimbal lock).

    Args:
        rpy: ``[roll, pitch, yaw]`` in [rad], shape (..., 3).

    Returns:
        E, shape (..., 3, 3); columns are the roll, pitch and yaw rate axes (unitless).
    """
    rpy = np.asarray(rpy, dtype=float)
    cp, sp = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    cy, sy = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    out = np.zeros(rpy.shape[:-1] + (3, 3))
    out[..., 0, 0], out[..., 1, 0], out[..., 2, 0] = cp * cy, cp * sy, -sp
    out[..., 0, 1], out[..., 1, 1] = -sy, cy
    out[..., 2, 2] = 1.0
    return out


def rpy_rate_matrix_dot(rpy: ArrayLike, rpy_rate: ArrayLike) -> Array:
    """Time derivative of :func:`rpy_rate_matrix`, so that ``α = E ddrpy + Ė drpy``.

    Args:
        rpy: ``[roll, pitch, yaw]`` [rad], shape (..., 3).
        rpy_rate: their time derivatives [rad/s], shape (..., 3).

    Returns:
        Ė [1/s], shape (..., 3, 3).
    """
    rpy, rate = np.asarray(rpy, dtype=float), np.asarray(rpy_rate, dtype=float)
    cp, sp = np.cos(rpy[..., 1]), np.sin(rpy[..., 1])
    cy, sy = np.cos(rpy[..., 2]), np.sin(rpy[..., 2])
    dp, dy = rate[..., 1], rate[..., 2]
    out = np.zeros(np.broadcast_shapes(rpy.shape, rate.shape)[:-1] + (3, 3))
    out[..., 0, 0] = -sp * dp * cy - cp * sy * dy
    out[..., 1, 0] = -sp * dp * sy + cp * cy * dy
    out[..., 2, 0] = -cp * dp
    out[..., 0, 1], out[..., 1, 1] = -cy * dy, -sy * dy
    return out
