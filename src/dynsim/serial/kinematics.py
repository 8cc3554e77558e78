"""Forward kinematics and the geometric Jacobian of a chain (hand path, numpy only).

All functions take q of shape (n,) or (T, n) and return matching leading shapes.
Forward kinematics is computed here once; the Jacobian and Newton–Euler read from it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import ShapeError
from dynsim.serial.chain import Chain, joint_motion
from dynsim.spatial import cross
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
    """Pose of every joint frame in the robot base frame, (..., n, 4, 4)."""
    q = as_joint_array(chain, q)
    local = chain.origins @ joint_motion(chain, q)  # (..., n, 4, 4)
    frames = np.empty_like(local)
    frames[..., 0, :, :] = local[..., 0, :, :]
    for i in range(1, chain.dof):
        frames[..., i, :, :] = frames[..., i - 1, :, :] @ local[..., i, :, :]
    return frames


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
    z = (frames[..., :3, :3] @ chain.axes[:, :, None])[..., 0]  # (..., n, 3)
    p = frames[..., :3, 3]
    p_end = flange_pose(chain, frames)[..., None, :3, 3]
    linear = np.where(chain.prismatic[:, None], z, cross(z, p_end - p))
    angular = np.where(chain.prismatic[:, None], 0.0, z)
    return np.swapaxes(np.concatenate([linear, angular], axis=-1), -1, -2)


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
    qd = np.asarray(qd, dtype=float)
    jac = jacobian_from_frames(chain, frames)
    z = (frames[..., :3, :3] @ chain.axes[:, :, None])[..., 0]  # (..., n, 3)
    p = frames[..., :3, 3]
    p_end = flange_pose(chain, frames)[..., :3, 3]
    omega = np.zeros(qd.shape[:-1] + (3,))  # angular velocity of the link before joint i
    vel = np.zeros(qd.shape[:-1] + (3,))  # velocity of joint i's origin
    vel_end = (jac[..., :3, :] @ qd[..., None])[..., 0]
    out = np.zeros_like(jac)
    for i in range(chain.dof):
        if i > 0:  # omega, vel: link i-1's angular velocity and joint i-1's origin velocity
            vel = vel + cross(omega, p[..., i, :] - p[..., i - 1, :])
        z_dot = cross(omega, z[..., i, :])
        if chain.prismatic[i]:
            out[..., :3, i] = z_dot
            vel = vel + z[..., i, :] * qd[..., i, None]
        else:
            out[..., :3, i] = (cross(z_dot, p_end - p[..., i, :])
                               + cross(z[..., i, :], vel_end - vel))
            out[..., 3:, i] = z_dot
            omega = omega + z[..., i, :] * qd[..., i, None]
    return out


def manipulability(jac: np.ndarray, length: float = 1.0) -> np.ndarray:
    """Yoshikawa's measure sqrt(det(J Jᵀ)) with the linear rows divided by ``length`` [m].

    Dividing the linear rows by a characteristic length (e.g. the reach) makes J
    dimensionless, so the measure compares across robots. Shape (...,) for J (..., 6, n);
    for n < 6 the measure uses JᵀJ instead.
    """
    j = np.array(jac, dtype=float)
    j[..., :3, :] /= length
    gram = j @ np.swapaxes(j, -1, -2) if j.shape[-1] >= 6 else np.swapaxes(j, -1, -2) @ j
    return np.sqrt(np.maximum(np.linalg.det(gram), 0.0))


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
