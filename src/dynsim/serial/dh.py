"""Standard Denavit–Hartenberg parameters of any serial chain (hand path, numpy only).

A chain read from a URDF is not a DH table, but every serial chain has one: the joint
axes at q = 0 are lines in space, and DH frame k sits on axis k+1 where the common normal
with axis k meets it (Paul 1981, ch. 2). :func:`dh_table` builds those frames and reads the
four parameters of each link from them, and accepts the table only if its forward
kinematics equals the chain's to :data:`FK_TOLERANCE` at random joint vectors, so a
closed-form solver written for DH parameters can serve a URDF robot exactly.

Axes that are parallel to the previous one are given the same direction (a joint whose
URDF axis points the other way gets ``sign = −1``), so a row of parallel axes always has
α = 0, never π: ``θ_k = sign_k q_k + θ⁰_k`` (revolute), ``d_k = sign_k q_k + d⁰_k``
(prismatic).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.serial.chain import Chain
from dynsim.serial.kinematics import forward_kinematics, joint_frames
from dynsim.spatial import inverse, rotx, rotz, transform

#: Largest difference [m, -] between the table's and the chain's flange poses (entry by
#: entry) for the table to be used.
FK_TOLERANCE = 1e-12

#: Sine of the angle between two axes below which they count as parallel [-], and the
#: distance below which two lines meet or a length is zero [m]. Loose on purpose: the table
#: is accepted or refused by its forward kinematics, not by these.
PARALLEL = 1e-9
NEAR = 1e-12


@dataclass(frozen=True, eq=False)
class DHTable:
    """A serial arm as ``base · A_1(q_1) ⋯ A_n(q_n) · tool``, ``A = Rz θ · Tz d · Tx a · Rx α``.

    Attributes:
        base: DH frame 0 in the robot base frame, (4, 4).
        tool: the flange in DH frame n, (4, 4).
        d, a: link offsets and lengths [m] at q = 0, (n,).
        alpha: link twists [rad], (n,).
        theta: joint angles [rad] at q = 0, (n,).
        sign: +1 or −1 per joint: θ (or d) moves by ``sign · q``, (n,).
        prismatic: True where the joint slides (d carries the variable), (n,).
    """

    base: np.ndarray
    tool: np.ndarray
    d: np.ndarray
    a: np.ndarray
    alpha: np.ndarray
    theta: np.ndarray
    sign: np.ndarray
    prismatic: np.ndarray

    @property
    def dof(self) -> int:
        """Number of joints n."""
        return len(self.d)

    def joint_parameters(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """DH θ and d [rad, m] at joint vectors q (..., n)."""
        move = self.sign * np.asarray(q)
        theta = self.theta + np.where(self.prismatic, 0.0, move)
        return theta, self.d + np.where(self.prismatic, move, 0.0)

    def joint_variables(self, theta: np.ndarray) -> np.ndarray:
        """Joint angles q (..., n) [rad] of a revolute arm from DH angles θ (..., n)."""
        return self.sign * (np.asarray(theta) - self.theta)

    def link_transforms(self, q: np.ndarray) -> np.ndarray:
        """``A_1 … A_n`` at q (..., n): (..., n, 4, 4)."""
        theta, d = self.joint_parameters(q)
        screw = transform(rotz(theta), np.stack([self.a * np.cos(theta),
                                                 self.a * np.sin(theta), d], axis=-1))
        return screw @ transform(rotx(self.alpha))

    def forward(self, q: np.ndarray) -> np.ndarray:
        """Flange pose (..., 4, 4) in the robot base frame."""
        links = self.link_transforms(q)
        out = self.base
        for k in range(self.dof):
            out = out @ links[..., k, :, :]
        return out @ self.tool


def dh_from_spec(spec) -> DHTable | None:
    """The DH table of a standard-convention :class:`~dynsim.specs.arm.ArmSpec` (else None)."""
    if spec is None or spec.convention != "standard":
        return None
    j = spec.joints
    return DHTable(base=np.asarray(spec.base, float), tool=np.asarray(spec.tool, float),
                   d=np.array([x.d for x in j]), a=np.array([x.a for x in j]),
                   alpha=np.array([x.alpha for x in j]), theta=np.array([x.theta for x in j]),
                   sign=np.ones(len(j)), prismatic=np.array([x.kind == "prismatic" for x in j]))


def dh_table(chain: Chain, checks: int = 16) -> DHTable | None:
    """The standard DH table of ``chain``, or None if its FK does not reproduce the chain's.

    Args:
        chain: any serial chain.
        checks: random joint vectors (within the limits, ±π where unlimited) the table's
            forward kinematics is compared with the chain's at, besides q = 0.
    """
    n = chain.dof
    frames = joint_frames(chain, np.zeros(n))
    points = frames[:, :3, 3]
    axes = (frames[:, :3, :3] @ chain.axes[:, :, None])[..., 0]
    sign = np.ones(n)
    for k in range(1, n):  # parallel axes share a direction: α is 0, not π
        if np.linalg.norm(np.cross(axes[k - 1], axes[k])) < PARALLEL and \
                axes[k - 1] @ axes[k] < 0:
            axes[k], sign[k] = -axes[k], -1.0
    z = list(axes)
    origins = [points[0] - (points[0] @ z[0]) * z[0]]  # the base origin projected on axis 1
    feet, xs = [], []
    for k in range(1, n):
        foot, origin, x = _common_normal(origins[k - 1], z[k - 1], points[k], z[k],
                                         xs[-1] if xs else None)
        feet.append(foot)
        origins.append(origin)
        xs.append(x)
    if not xs:  # a one-joint chain: any x perpendicular to the axis
        xs.append(_perpendicular(z[0]))
    x0 = xs[0]
    frames_dh = [transform(np.column_stack([x0, np.cross(z[0], x0), z[0]]), origins[0])]
    for k in range(1, n):
        frames_dh.append(transform(np.column_stack([xs[k - 1], np.cross(z[k], xs[k - 1]), z[k]]),
                                   origins[k]))
    frames_dh.append(frames_dh[-1])  # DH frame n: frame n−1 turned by the last joint
    d, a, alpha, theta = np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n)
    for k in range(1, n):
        prev, cur = frames_dh[k - 1], frames_dh[k]
        zp, xp, xc, zc = prev[:3, 2], prev[:3, 0], cur[:3, 0], cur[:3, 2]
        d[k - 1] = (feet[k - 1] - prev[:3, 3]) @ zp
        a[k - 1] = (cur[:3, 3] - feet[k - 1]) @ xc
        alpha[k - 1] = np.arctan2(np.cross(zp, zc) @ xc, zp @ zc)
        theta[k - 1] = np.arctan2(np.cross(xp, xc) @ zp, xp @ xc)
    flange = forward_kinematics(chain, np.zeros(n))
    table = DHTable(base=frames_dh[0], tool=inverse(frames_dh[n]) @ flange, d=d, a=a,
                    alpha=alpha, theta=theta, sign=sign, prismatic=np.asarray(chain.prismatic))
    lo = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    hi = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    q = np.vstack([np.zeros(n), np.random.default_rng(0).uniform(lo, hi, (checks, n))])
    error = np.abs(table.forward(q) - forward_kinematics(chain, q)).max()
    return table if error <= FK_TOLERANCE else None


def _perpendicular(z: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit ``z``."""
    helper = np.eye(3)[int(np.argmin(np.abs(z)))]
    x = np.cross(z, helper)
    return x / np.linalg.norm(x)


def _common_normal(o_prev: np.ndarray, z_prev: np.ndarray, point: np.ndarray, z: np.ndarray,
                   x_prev: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(foot on the previous axis, DH origin on this axis, x axis) of the common normal.

    Skew or intersecting axes: the shortest segment between the lines, x along
    ``z_prev × z``. Parallel axes: the normal through the previous origin; coincident
    axes keep the previous x.
    """
    normal = np.cross(z_prev, z)
    size = np.linalg.norm(normal)
    if size >= PARALLEL:
        # closest points o_prev + s z_prev and point + t z of the two lines
        w = o_prev - point
        b = z_prev @ z
        s = (b * (z @ w) - (z_prev @ w)) / (1.0 - b * b)
        t = ((z @ w) - b * (z_prev @ w)) / (1.0 - b * b)
        return o_prev + s * z_prev, point + t * z, normal / size
    origin = point + ((o_prev - point) @ z) * z  # o_prev projected onto this axis
    gap = origin - o_prev
    if np.linalg.norm(gap) > NEAR:
        return o_prev, origin, gap / np.linalg.norm(gap)
    x = _perpendicular(z) if x_prev is None else x_prev
    return o_prev, origin, x
