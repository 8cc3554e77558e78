"""Forward kinematics and the geometric Jacobian of a chain (hand path: numpy and numba).

All functions take q of shape (n,) or (T, n) and return matching leading shapes.
Forward kinematics is computed here once; the Jacobian and Newton–Euler read from it.

The joint frames, the Jacobian and J̇ are loops over samples and joints compiled with
numba (:func:`dynsim._jit.compiled`: on the first call, cached on disk), so one
joint vector costs microseconds and a path of a thousand samples a fraction of a millisecond.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from dynsim._jit import compiled
from dynsim.errors import ShapeError
from dynsim.serial.chain import Chain
from dynsim.specs.arm import ArmSpec


def as_joint_array(chain: Chain, q: ArrayLike, name: str = "q") -> np.ndarray:
    """``q`` as a float array of shape (n,) or (T, n), finite; else ShapeError."""
    arr = np.asarray(q, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != chain.dof:
        raise ShapeError(f"{name} must have shape ({chain.dof},) or (T, {chain.dof}), "
                         f"got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name} holds non-finite values")
    return arr


def joint_frames(chain: Chain, q: ArrayLike) -> np.ndarray:
    """Pose of every joint frame in the robot base frame, (..., n, 4, 4).

    Frame i is frame i−1 (the base for the first) · origin_i · Motion(axis_i, q_i), the
    motion a rotation ``Rot(k, q) = cos q I + sin q [k]x + (1 − cos q) k kᵀ`` (revolute) or
    the translation ``k q`` (prismatic).
    """
    q = as_joint_array(chain, q)
    flat = np.ascontiguousarray(q.reshape(-1, chain.dof), dtype=float)
    frames = np.empty(flat.shape + (4, 4))
    _frames_kernel(chain.origins, chain.axes, chain.prismatic, flat, frames)
    return frames.reshape(q.shape + (4, 4))


@compiled
def _frames_kernel(origins, axes, prismatic, q, frames):
    """Joint frames (T, n, 4, 4) of q (T, n), written into ``frames`` (see joint_frames)."""
    local = np.empty((3, 4))  # origin_i · Motion_i, its last row [0, 0, 0, 1] left out
    rot = np.empty((3, 3))
    for t in range(q.shape[0]):
        for i in range(q.shape[1]):
            o = origins[i]
            x, y, z = axes[i, 0], axes[i, 1], axes[i, 2]
            if prismatic[i]:
                for r in range(3):
                    for c in range(3):
                        local[r, c] = o[r, c]
                    local[r, 3] = o[r, 3] + q[t, i] * (o[r, 0] * x + o[r, 1] * y + o[r, 2] * z)
            else:
                cos, sin = np.cos(q[t, i]), np.sin(q[t, i])
                vers = 1.0 - cos
                rot[0, 0] = cos + vers * x * x  # Rot(k, q), k = (x, y, z)
                rot[0, 1] = vers * x * y - sin * z
                rot[0, 2] = vers * x * z + sin * y
                rot[1, 0] = vers * y * x + sin * z
                rot[1, 1] = cos + vers * y * y
                rot[1, 2] = vers * y * z - sin * x
                rot[2, 0] = vers * z * x - sin * y
                rot[2, 1] = vers * z * y + sin * x
                rot[2, 2] = cos + vers * z * z
                for r in range(3):
                    for c in range(3):
                        local[r, c] = (o[r, 0] * rot[0, c] + o[r, 1] * rot[1, c]
                                       + o[r, 2] * rot[2, c])
                    local[r, 3] = o[r, 3]
            out = frames[t, i]
            if i == 0:
                out[:3, :] = local
            else:
                before = frames[t, i - 1]
                for r in range(3):
                    for c in range(4):
                        out[r, c] = (before[r, 0] * local[0, c] + before[r, 1] * local[1, c]
                                     + before[r, 2] * local[2, c])
                    out[r, 3] += before[r, 3]
            out[3, 0], out[3, 1], out[3, 2], out[3, 3] = 0.0, 0.0, 0.0, 1.0


def flange_pose(chain: Chain, frames: np.ndarray) -> np.ndarray:
    """Flange pose (..., 4, 4) in the base frame from :func:`joint_frames`."""
    return frames[..., -1, :, :] @ chain.flange


def forward_kinematics(chain: Chain, q: ArrayLike) -> np.ndarray:
    """Flange pose in the robot base frame, (4, 4) or (T, 4, 4)."""
    return flange_pose(chain, joint_frames(chain, q))


def link_transforms(spec: ArmSpec, chain: Chain, q: ArrayLike) -> np.ndarray:
    """Paul's A-matrices ``A_1 … A_n`` of a DH arm at q, read from :func:`joint_frames`.

    ``A_i`` is DH frame i in DH frame i−1 (the seed's eq. 1 for standard DH:
    ``Rot(z, θ_i)·Trans(0, 0, d_i)·Trans(a_i, 0, 0)·Rot(x, α_i)``; modified DH:
    ``Rot(x, α)·Trans(a, 0, 0)·Rot(z, θ)·Trans(0, 0, d)``), with θ_i (revolute) or d_i
    (prismatic) carrying the joint variable. So ``spec.base · A_1 ⋯ A_n · spec.tool`` is
    the flange pose of :func:`forward_kinematics` (eq. 3 with the tool of eq. 4).

    Args:
        spec: the :class:`~dynsim.specs.arm.ArmSpec` ``chain`` was built from.
        chain: its chain (:func:`~dynsim.serial.chain.chain_from_arm_spec`).
        q: joint positions [rad | m], (n,) or (T, n).

    Returns:
        (n, 4, 4) or (T, n, 4, 4).
    """
    frames = joint_frames(chain, q)
    if spec.convention == "standard":  # DH frame i = joint frame i−1 · the fixed part of A_i
        last = frames[..., -1:, :, :] @ chain.flange @ np.linalg.inv(spec.tool)
        dh = np.concatenate([frames[..., :-1, :, :] @ chain.origins[1:], last], axis=-3)
    else:  # modified: the joint frames are the DH frames
        dh = frames
    before = np.concatenate([np.broadcast_to(spec.base, dh.shape[:-3] + (1, 4, 4)),
                             dh[..., :-1, :, :]], axis=-3)
    return np.linalg.inv(before) @ dh


def jacobian_from_frames(chain: Chain, frames: np.ndarray) -> np.ndarray:
    """Geometric Jacobian at the flange origin, base-frame axes, rows [v; ω], (..., 6, n).

    Column i is ``[z_i × (p_e − p_i); z_i]`` for a revolute joint and ``[z_i; 0]`` for a
    prismatic one, with z_i the joint axis and p_i the joint-frame origin in the base frame.
    """
    return _jacobians(chain, frames, None)[0]


def jacobian(chain: Chain, q: ArrayLike) -> np.ndarray:
    """Geometric Jacobian of the flange, base frame, rows [v; ω]: (6, n) or (T, 6, n)."""
    return jacobian_from_frames(chain, joint_frames(chain, q))


def jacobian_derivative(chain: Chain, frames: np.ndarray, qd: ArrayLike) -> np.ndarray:
    """Time derivative J̇ of the flange Jacobian (rows [v; ω]) along q̇: (..., 6, n).

    With ω_i the angular velocity of the link carrying axis i and ṗ_i the velocity of
    joint i's origin: ż_i = ω_i × z_i; a revolute column's derivative is
    ``[ż_i × (p_e − p_i) + z_i × (ṗ_e − ṗ_i); ż_i]``, a prismatic one's ``[ż_i; 0]``.
    The flange's classical acceleration is ``a = J q̈ + J̇ q̇``.
    """
    return _jacobians(chain, frames, qd)[1]


def _jacobians(chain: Chain, frames: np.ndarray, qd: ArrayLike | None
               ) -> tuple[np.ndarray, np.ndarray | None]:
    """J (..., 6, n) from joint frames (..., n, 4, 4), and J̇ along q̇ (..., n) (None: None)."""
    frames = np.asarray(frames, dtype=float)
    batch, n = frames.shape[:-3], chain.dof
    flat = np.ascontiguousarray(frames.reshape((-1, n, 4, 4)))
    jac = np.empty((len(flat), 6, n))
    if qd is None:
        rates, jac_dot = np.empty((0, n)), np.empty((0, 6, n))
    else:
        rates = np.ascontiguousarray(np.broadcast_to(np.asarray(qd, dtype=float),
                                                     batch + (n,)).reshape(-1, n))
        jac_dot = np.empty_like(jac)
    _jacobian_kernel(flat, chain.flange, chain.axes, chain.prismatic, rates, jac, jac_dot)
    return jac.reshape(batch + (6, n)), None if qd is None else jac_dot.reshape(batch + (6, n))


@compiled
def _jacobian_kernel(frames, flange, axes, prismatic, qd, jac, jac_dot):
    """J (T, 6, n) of joint frames (T, n, 4, 4) into ``jac``; J̇ along q̇ into ``jac_dot``.

    J̇ only if ``qd`` has a row per sample (none: J alone). See jacobian_derivative.
    """
    n = frames.shape[1]
    z, p = np.empty((n, 3)), np.empty((n, 3))  # axis and origin of each joint
    end, vel_end = np.empty(3), np.empty(3)  # flange origin and its velocity
    omega, vel = np.empty(3), np.empty(3)  # link i−1's angular velocity, joint i's origin's
    for t in range(frames.shape[0]):
        last = frames[t, n - 1]
        for r in range(3):
            end[r] = (last[r, 0] * flange[0, 3] + last[r, 1] * flange[1, 3]
                      + last[r, 2] * flange[2, 3] + last[r, 3])
        for i in range(n):
            f = frames[t, i]
            for r in range(3):
                z[i, r] = f[r, 0] * axes[i, 0] + f[r, 1] * axes[i, 1] + f[r, 2] * axes[i, 2]
                p[i, r] = f[r, 3]
            if prismatic[i]:
                for r in range(3):
                    jac[t, r, i], jac[t, 3 + r, i] = z[i, r], 0.0
            else:
                dx, dy, dz = end[0] - p[i, 0], end[1] - p[i, 1], end[2] - p[i, 2]
                jac[t, 0, i] = z[i, 1] * dz - z[i, 2] * dy
                jac[t, 1, i] = z[i, 2] * dx - z[i, 0] * dz
                jac[t, 2, i] = z[i, 0] * dy - z[i, 1] * dx
                for r in range(3):
                    jac[t, 3 + r, i] = z[i, r]
        if qd.shape[0] == 0:
            continue
        for r in range(3):
            vel_end[r] = 0.0
            for i in range(n):
                vel_end[r] += jac[t, r, i] * qd[t, i]
            omega[r], vel[r] = 0.0, 0.0
        for i in range(n):
            if i > 0:  # vel: from joint i−1's origin to joint i's, on link i−1
                dx, dy, dz = p[i, 0] - p[i - 1, 0], p[i, 1] - p[i - 1, 1], p[i, 2] - p[i - 1, 2]
                vel[0] += omega[1] * dz - omega[2] * dy
                vel[1] += omega[2] * dx - omega[0] * dz
                vel[2] += omega[0] * dy - omega[1] * dx
            zx, zy, zz = z[i, 0], z[i, 1], z[i, 2]
            wx = omega[1] * zz - omega[2] * zy  # ż_i = ω × z_i
            wy = omega[2] * zx - omega[0] * zz
            wz = omega[0] * zy - omega[1] * zx
            if prismatic[i]:
                jac_dot[t, 0, i], jac_dot[t, 1, i], jac_dot[t, 2, i] = wx, wy, wz
                for r in range(3):
                    jac_dot[t, 3 + r, i] = 0.0
                    vel[r] += z[i, r] * qd[t, i]
            else:
                dx, dy, dz = end[0] - p[i, 0], end[1] - p[i, 1], end[2] - p[i, 2]
                ux, uy, uz = vel_end[0] - vel[0], vel_end[1] - vel[1], vel_end[2] - vel[2]
                jac_dot[t, 0, i] = wy * dz - wz * dy + zy * uz - zz * uy
                jac_dot[t, 1, i] = wz * dx - wx * dz + zz * ux - zx * uz
                jac_dot[t, 2, i] = wx * dy - wy * dx + zx * uy - zy * ux
                jac_dot[t, 3, i], jac_dot[t, 4, i], jac_dot[t, 5, i] = wx, wy, wz
                for r in range(3):
                    omega[r] += z[i, r] * qd[t, i]


def dexterity(jac: np.ndarray, length: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Inverse condition number and Yoshikawa's measure of J, linear rows divided by ``length``.

    Dividing the linear rows by a characteristic length [m] (e.g. the reach) makes J
    dimensionless, so both compare across robots. From J's singular values σ: the inverse
    condition number σ_min / σ_max (1 = isotropic, 0 = singular) and the manipulability
    Π σ = sqrt(det(J Jᵀ)) (sqrt(det(Jᵀ J)) for n < 6).

    The σ² are the eigenvalues of the smaller Gram matrix (J Jᵀ, or Jᵀ J for n < 6), two
    thirds of the SVD's cost, whose rounding costs σ_min about eps · (σ_max / σ_min)²
    relative: ~1e-12 where the inverse condition number is at least :data:`GRAM_FLOOR`;
    below it (close to a singularity, where it is reported) the SVD of J itself is taken.

    Returns:
        (inverse condition number, manipulability), each of shape (...,) for J (..., 6, n).
    """
    j = np.array(jac, dtype=float)
    j[..., :3, :] /= length
    jt = np.swapaxes(j, -1, -2)
    gram = j @ jt if j.shape[-1] >= j.shape[-2] else jt @ j
    sv = np.sqrt(np.maximum(np.linalg.eigvalsh(gram), 0.0))[..., ::-1]  # largest first
    close = sv[..., -1] < GRAM_FLOOR * sv[..., 0]
    if np.any(close):
        sv[close] = np.linalg.svd(j[close], compute_uv=False)
    return sv[..., -1] / np.maximum(sv[..., 0], 1e-300), np.prod(sv, axis=-1)


#: Inverse condition number below which :func:`dexterity` takes the SVD of J (that of a
#: reported near-singularity, :data:`dynsim.motion.plan.SINGULAR_THRESHOLD`).
GRAM_FLOOR = 0.01


@dataclass(frozen=True, eq=False)
class ArmState:
    """Forward kinematics of an arm at q, computed once; everything else reads from it.

    Attributes:
        chain: the chain.
        frames: every joint frame in the base frame, (..., n, 4, 4).
    """

    chain: Chain
    frames: np.ndarray

    @cached_property
    def flange(self) -> np.ndarray:
        """Flange pose in the base frame, (..., 4, 4)."""
        return flange_pose(self.chain, self.frames)

    @cached_property
    def jacobian(self) -> np.ndarray:
        """Geometric flange Jacobian, base frame, rows [v; ω], (..., 6, n)."""
        return jacobian_from_frames(self.chain, self.frames)

    def jacobian_dot(self, qd: np.ndarray) -> np.ndarray:
        """J̇ along the joint rates q̇ (..., n): (..., 6, n)."""
        return jacobian_derivative(self.chain, self.frames, qd)


def arm_state(chain: Chain, q: ArrayLike) -> ArmState:
    """The :class:`ArmState` of ``chain`` at q (n,) or (T, n)."""
    return ArmState(chain, joint_frames(chain, q))
