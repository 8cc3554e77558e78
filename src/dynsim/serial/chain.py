"""The one serial-chain abstraction of the hand-written path (numpy only, no Pinocchio).

A chain is a list of joints. Joint ``i`` places its *joint frame* relative to the joint
frame of joint ``i-1`` (the robot base frame for the first joint) by

    T_i(q_i) = origin_i · Motion(axis_i, q_i)

with ``Motion`` a rotation about ``axis_i`` (revolute) or a translation along it
(prismatic). The body moved by joint ``i`` carries its inertial in that joint frame.
The flange is ``T_n · flange``. DH tables and URDF files are two ways to fill it:

* standard DH, A = Rz(θ)·Tz(d)·Tx(a)·Rx(α): the joint moves first (axis z of the previous
  DH frame) and the fixed part Rz(θ)Tz(d)Tx(a)Rx(α) follows, so it is folded into the next
  joint's origin; the link inertial, given in DH frame i, is carried into joint frame i;
* modified DH, A = Rx(α)·Tx(a)·Rz(θ)·Tz(d): origin = Rx(α)Tx(a)Rz(θ)Tz(d), axis z;
* URDF: origin = the joint's ``<origin>`` (with fixed joints folded in), axis = ``<axis>``.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from dynsim.rigid import move_inertial
from dynsim.spatial import rot_axis, rotx, rotz, transform
from dynsim.specs.arm import ArmSpec


@dataclass(frozen=True)
class Chain:
    """A serial kinematic chain with rigid-body inertials, in SI units.

    Attributes:
        name: robot name.
        joint_names: names of the n joints.
        origins: fixed transform of each joint frame in its parent joint frame at q = 0,
            (n, 4, 4). The first is relative to the robot base frame.
        axes: unit joint axis in the joint frame, (n, 3).
        prismatic: True where the joint slides, (n,).
        masses: body masses [kg], (n,).
        coms: body centres of mass in the joint frame [m], (n, 3).
        inertias: body inertia tensors about the COM, joint-frame axes [kg·m²], (n, 3, 3).
        flange: transform of the flange (tool) frame in the last joint frame, (4, 4).
        lower, upper: joint range [rad | m], (n,); ±inf where unlimited.
        velocity_limits: [rad/s | m/s], (n,).
        effort_limits: [N·m | N], (n,).
        armature: reflected rotor inertia G²Jm [kg·m² | kg], (n,).
        viscous: joint-side viscous friction G²B [N·m·s/rad | N·s/m], (n,).
        coulomb: joint-side Coulomb friction |G|·Tc for positive and negative speed, (n, 2).
    """

    name: str
    joint_names: tuple[str, ...]
    origins: np.ndarray
    axes: np.ndarray
    prismatic: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    inertias: np.ndarray
    flange: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    velocity_limits: np.ndarray
    effort_limits: np.ndarray
    armature: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray

    def __post_init__(self) -> None:
        # Read-only arrays: results computed from a chain are kept by its identity (the
        # hand Newton–Euler's prepared constants), so a chain must not change in place;
        # derive a new one with dataclasses.replace instead.
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                value = np.array(value)  # a copy: the caller's own arrays stay writable
                value.setflags(write=False)
                object.__setattr__(self, f.name, value)

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return len(self.joint_names)

    @property
    def has_motor_data(self) -> bool:
        """True if any joint has armature or friction data."""
        return bool(np.any(self.armature) or np.any(self.viscous) or np.any(self.coulomb))


def chain_from_arm_spec(spec: ArmSpec) -> Chain:
    """Build the chain of an :class:`~dynsim.specs.arm.ArmSpec` (standard or modified DH)."""
    n = spec.dof
    origins = np.zeros((n, 4, 4))
    coms = np.zeros((n, 3))
    inertias = np.zeros((n, 3, 3))
    carry = spec.base  # fixed transform waiting to be folded into the next joint's origin
    for i, j in enumerate(spec.joints):
        if spec.convention == "standard":
            origins[i] = carry
            post = transform(rotz(j.theta) @ rotx(j.alpha),
                             [j.a * np.cos(j.theta), j.a * np.sin(j.theta), j.d])
        else:  # modified
            origins[i] = carry @ transform(rotx(j.alpha), [j.a, 0.0, 0.0]) @ transform(
                rotz(j.theta), [0.0, 0.0, j.d])
            post = np.eye(4)
        coms[i], inertias[i] = move_inertial(post, j.link.com, j.link.inertia)
        carry = post
    motors = [j.motor for j in spec.joints]
    return Chain(
        name=spec.name,
        joint_names=tuple(j.name for j in spec.joints),
        origins=origins,
        axes=np.tile([0.0, 0.0, 1.0], (n, 1)),
        prismatic=np.array([j.kind == "prismatic" for j in spec.joints]),
        masses=np.array([j.link.mass for j in spec.joints]),
        coms=coms,
        inertias=inertias,
        flange=carry @ spec.tool,
        lower=np.array([j.lower for j in spec.joints]),
        upper=np.array([j.upper for j in spec.joints]),
        velocity_limits=np.array([j.velocity for j in spec.joints]),
        effort_limits=np.array([j.effort for j in spec.joints]),
        armature=np.array([m.armature if m else 0.0 for m in motors]),
        viscous=np.array([m.gear_ratio**2 * m.viscous if m else 0.0 for m in motors]),
        coulomb=np.array([[abs(m.gear_ratio) * c for c in m.coulomb] if m else [0.0, 0.0]
                          for m in motors]),
    )


@dataclass(frozen=True)
class ZAlignedChain:
    """A chain re-expressed in joint frames whose z axis is the joint axis.

    Frame i' = frame i · A_i with A_i a fixed rotation taking z to axis_i, so the motion is
    always Rot(z, q) or Trans(z, q). Rotations, positions: origin of joint i' in joint
    (i−1)' (n, 3, 3), (n, 3); masses, coms, inertias: the bodies in the primed frames.
    """

    rotations: np.ndarray
    positions: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    inertias: np.ndarray


def _z_to(axis: np.ndarray) -> np.ndarray:
    """A rotation taking the z axis to the unit ``axis`` (identity if it already is z)."""
    z = np.array([0.0, 0.0, 1.0])
    w = np.cross(z, axis)
    sin, cos = np.linalg.norm(w), float(axis @ z)
    if sin < 1e-15:
        return np.eye(3) if cos > 0 else rotx(np.pi)
    return rot_axis(w / sin, np.arctan2(sin, cos))


def z_aligned(chain: Chain) -> ZAlignedChain:
    """Re-express ``chain`` so that every joint moves about or along its own z axis."""
    align = np.array([_z_to(a) for a in chain.axes])  # (n, 3, 3)
    before = np.concatenate([np.eye(3)[None], align[:-1]])  # A_{i-1}, identity for the base
    rotations = np.swapaxes(before, 1, 2) @ chain.origins[:, :3, :3] @ align
    positions = (np.swapaxes(before, 1, 2) @ chain.origins[:, :3, 3, None])[..., 0]
    at = np.swapaxes(align, 1, 2)
    return ZAlignedChain(rotations, positions, chain.masses, (at @ chain.coms[..., None])[..., 0],
                         at @ chain.inertias @ align)

