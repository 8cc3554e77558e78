"""Closed-form inverse kinematics of two six-revolute families, all branches of many poses at once.

Both solvers work on the standard DH table of a chain (:func:`~dynsim.serial.dh.dh_table`),
so DH specs and URDF robots are treated alike, and both return every branch of every target
as one array (T, 8, 6), NaN where a branch does not exist:

* ``"puma"`` — a spherical wrist on a shoulder whose second and third axes are parallel
  (PUMA 560, Kinova Gen2): Paul's decomposition (Paul 1981, ch. 3). The wrist centre fixes
  θ1 (shoulder left/right), then θ2, θ3 as a planar two-link problem (elbow up/down); the
  wrist rotation gives θ4, θ5, θ6 (flip / no flip).
* ``"ur"`` — three parallel axes 2, 3, 4 and no spherical wrist (Universal Robots, Unitree
  Z1). Axis 6's origin keeps a fixed offset along the parallel axes, which fixes θ1 (two
  shoulder branches); the flange axis against the parallel direction fixes θ5 (wrist
  up/down), the parallel direction seen from the flange fixes θ6, and θ2, θ3, θ4 are a
  planar three-link problem (elbow up/down).

Angles are joint variables wrapped to [−π, π]. At a wrist singularity (sin θ5 = 0) the
PUMA form puts the free sum or difference of the two wrist rolls into θ6 (θ4 = 0); the UR
form takes θ6 = 0 and solves θ2, θ3, θ4 for it, which reaches every such pose when
a4 = d5 = 0 (a pure roll) but not always otherwise (a UR5 at θ5 = 0 exactly can be left
without a branch although another θ6 reaches the pose).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim._jit import compiled
from dynsim.serial.chain import Chain
from dynsim.serial.dh import DHTable, dh_table
from dynsim.spatial import inverse, wrap_angle

#: Tolerance [rad, m] of the structural conditions (zero lengths, right or zero twists).
STRUCTURE = 1e-10

#: |sin θ5| below which the wrist is singular [-].
SINGULAR = 1e-12

#: θ6 values tried at an exact UR wrist singularity, a full turn (see :func:`_ur`).
WRIST_TURNS = 720

#: Slack on |cos| and |sin| beyond 1 still taken as the boundary of the workspace [-].
SLACK = 1e-12

_SIGNS = np.array([1.0, -1.0])


@dataclass(frozen=True, eq=False)
class ClosedForm:
    """A closed-form IK solver for one arm.

    Attributes:
        table: the arm's standard DH table.
        family: ``"puma"`` or ``"ur"`` (see the module docstring).
    """

    table: DHTable
    family: str

    def solve(self, targets: np.ndarray) -> np.ndarray:
        """Every branch of every flange pose (T, 4, 4) in the base frame: (T, 8, 6) [rad].

        Angles are wrapped to [−π, π].

        Branch order: shoulder, then (PUMA) elbow and wrist flip, or (UR) wrist and elbow,
        each + before −. NaN where the branch does not reach the pose; joint limits are
        not applied.
        """
        t = self.table
        last = _link(0.0, 0.0, t.a[5], t.alpha[5])  # A6 = Rz θ6 · Tz d6 · last
        m = inverse(t.base) @ np.asarray(targets, float) @ inverse(last @ t.tool)
        with np.errstate(invalid="ignore"):
            theta = _puma(t, m) if self.family == "puma" else _ur(t, m)
        q = wrap_angle(t.joint_variables(theta.reshape(len(m), 8, 6)))
        return np.where(np.isnan(q).any(axis=-1, keepdims=True), np.nan, q)


def closed_form(chain: Chain) -> ClosedForm | None:
    """The closed-form solver of ``chain``, or None if it belongs to neither family."""
    if chain.dof != 6 or np.any(chain.prismatic):
        return None
    table = dh_table(chain)
    if table is None:
        return None
    family = arm_family(table)
    return None if family is None else ClosedForm(table, family)


def arm_family(table: DHTable) -> str | None:
    """``"puma"``, ``"ur"`` or None for a six-revolute DH table (see the module docstring)."""
    if table.dof != 6 or np.any(table.prismatic):
        return None
    a, d, alpha = table.a, table.d, table.alpha

    def zero(x: float) -> bool:
        return abs(x) < STRUCTURE

    def right(x: float) -> bool:
        return abs(abs(x) - np.pi / 2) < STRUCTURE

    shoulder = zero(a[0]) and right(alpha[0]) and zero(alpha[1]) and not zero(a[1])
    if not (shoulder and right(alpha[4]) and zero(a[4])):
        return None
    if right(alpha[2]) and zero(a[3]) and right(alpha[3]) and zero(d[4]) \
            and not zero(np.hypot(a[2], d[3])):
        return "puma"
    if zero(alpha[2]) and right(alpha[3]) and not zero(a[2]):
        return "ur"
    return None


def _link(theta: np.ndarray, d: float, a: float, alpha: float) -> np.ndarray:
    """A = Rz θ · Tz d · Tx a · Rx α for angles θ (...): (..., 4, 4), entry by entry.

    ``[[cθ, −sθ cα, sθ sα, a cθ], [sθ, cθ cα, −cθ sα, a sθ], [0, sα, cα, d], [0, 0, 0, 1]]``.
    """
    c, s = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    out = np.zeros(np.shape(theta) + (4, 4))
    out[..., 0, 0], out[..., 0, 1], out[..., 0, 2], out[..., 0, 3] = c, -s * ca, s * sa, a * c
    out[..., 1, 0], out[..., 1, 1], out[..., 1, 2], out[..., 1, 3] = s, c * ca, -c * sa, a * s
    out[..., 2, 1], out[..., 2, 2], out[..., 2, 3], out[..., 3, 3] = sa, ca, d, 1.0
    return out


def _turn(theta: np.ndarray, alpha: float) -> np.ndarray:
    """The rotation Rz θ · Rx α of :func:`_link`, (..., 3, 3)."""
    return _link(theta, 0.0, 0.0, alpha)[..., :3, :3]


def _boundary(x: np.ndarray) -> np.ndarray:
    """``x`` clipped to [−1, 1], NaN where it lies beyond by more than :data:`SLACK`."""
    return np.where(np.abs(x) > 1.0 + SLACK, np.nan, np.clip(x, -1.0, 1.0))


def _puma(t: DHTable, m: np.ndarray) -> np.ndarray:
    """DH angles (T, 2, 2, 2, 6) of the PUMA family for m = A1 ⋯ A5 · Rz θ6 · Tz d6 (T, 4, 4)."""
    a, d, alpha = t.a, t.d, t.alpha
    s1, s3, s4, s5 = np.sign(alpha[[0, 2, 3, 4]])
    rot6 = m[:, :3, :3]
    px, py, pz = (m[:, :3, 3] - d[5] * rot6[:, :, 2]).T  # the wrist centre
    h = d[1] + d[2]  # offset along the parallel axes z1, z2
    a2, a3, d4 = a[1], a[2], d[3]
    l3, phi3 = np.hypot(a3, d4), np.arctan2(-s3 * d4, a3)
    y = (s1 * (pz - d[0]))[:, None]
    rad2 = px * px + py * py - h * h
    x = _SIGNS * np.sqrt(rad2)[:, None]  # (T, shoulder); NaN: the wrist inside the offset
    th1 = np.arctan2(py, px)[:, None] - np.arctan2(-s1 * h, x)
    cos_b = _boundary((x * x + y * y - a2 * a2 - l3 * l3) / (2 * a2 * l3))
    beta = _SIGNS * np.arccos(cos_b)[..., None]  # (T, shoulder, elbow)
    th2 = np.arctan2(y, x)[..., None] - np.arctan2(l3 * np.sin(beta), a2 + l3 * np.cos(beta))
    th3 = beta - phi3
    th1 = np.broadcast_to(th1[..., None], th2.shape)
    r03 = _turn(th1, alpha[0]) @ _turn(th2, alpha[1]) @ _turn(th3, alpha[2])
    w = np.swapaxes(r03, -1, -2) @ rot6[:, None, None]  # = Rz θ4 Rx α4 Rz θ5 Rx α5 Rz θ6
    ax, ay, az = (w[..., k, 2, None] for k in range(3))
    sin5 = _SIGNS * np.hypot(ax, ay)  # (T, shoulder, elbow, flip)
    th5 = np.arctan2(sin5, -s4 * s5 * az)
    th4 = np.where(np.abs(sin5) > SINGULAR, np.arctan2(s5 * sin5 * ay, s5 * sin5 * ax), 0.0)
    rest = np.swapaxes(_turn(th4, alpha[3]) @ _turn(th5, alpha[4]), -1, -2) @ w[..., None, :, :]
    th6 = np.arctan2(rest[..., 1, 0], rest[..., 0, 0])
    shape = th4.shape
    return np.stack([np.broadcast_to(x_[..., None], shape) for x_ in (th1, th2, th3)]
                    + [th4, th5, th6], axis=-1)


def _ur(t: DHTable, m: np.ndarray) -> np.ndarray:
    """DH angles (T, 2, 2, 2, 6) of the UR family for m = A1 ⋯ A5 · Rz θ6 · Tz d6 (T, 4, 4)."""
    out = np.empty((len(m), 2, 2, 2, 6))
    turns = wrap_angle(np.linspace(0.0, 2 * np.pi, WRIST_TURNS, endpoint=False))
    _ur_kernel(t.a, t.d, t.alpha, np.ascontiguousarray(m, dtype=float), turns, out)
    return out


@compiled
def _ur_kernel(a, d, alpha, m, turns, out):
    """The UR family's branches of every pose m (T, 4, 4) into ``out`` (T, 2, 2, 2, 6).

    Pose by pose: shoulder (θ1), wrist (θ5, then θ6), elbow (θ3, then θ2, θ4), each + before
    −; ``turns`` are the θ6 values tried at an exact wrist singularity (see the module).
    """
    s1, s4, s5 = np.sign(alpha[0]), np.sign(alpha[3]), np.sign(alpha[4])
    offset, a2, a3 = d[1] + d[2] + d[3], a[1], a[2]
    ca1, sa1, ca5, sa5 = np.cos(alpha[0]), np.sin(alpha[0]), np.cos(alpha[4]), np.sin(alpha[4])
    a1, a5, a6, b = np.empty((3, 4)), np.empty((3, 4)), np.empty((3, 4)), np.empty((3, 4))
    shoulder = np.empty((2, 4))  # rows x, y of A1⁻¹ m
    part = np.empty((2, 2))  # rows x, y of the x axis and the origin of A2 A3 A4

    def boundary(x):  # x clipped to [−1, 1], NaN where beyond by more than SLACK
        if abs(x) > 1.0 + SLACK:
            return np.nan
        return -1.0 if x < -1.0 else (1.0 if x > 1.0 else x)

    def link(c, s, ca, sa, d_, a_, res):  # rows 0–2 of A = Rz θ · Tz d · Tx a · Rx α
        res[0, 0], res[0, 1], res[0, 2], res[0, 3] = c, -s * ca, s * sa, a_ * c
        res[1, 0], res[1, 1], res[1, 2], res[1, 3] = s, c * ca, -c * sa, a_ * s
        res[2, 0], res[2, 1], res[2, 2], res[2, 3] = 0.0, sa, ca, d_

    def planar(c6, s6):  # A2 A3 A4 = A1⁻¹ m (A5 A6)⁻¹ into part; DH frame 3's origin, cos θ3
        link(c6, s6, 1.0, 0.0, d[5], 0.0, a6)  # at θ6 of cos c6, sin s6
        for r in range(3):  # b = A5 A6
            for c in range(4):
                b[r, c] = a5[r, 0] * a6[0, c] + a5[r, 1] * a6[1, c] + a5[r, 2] * a6[2, c]
            b[r, 3] += a5[r, 3]
        for r in range(2):  # (A5 A6)⁻¹ has the x axis b[0, :3] and the origin −bᵀ b[:, 3]
            part[r, 0], part[r, 1] = 0.0, shoulder[r, 3]
            for k in range(3):
                part[r, 0] += shoulder[r, k] * b[0, k]
                part[r, 1] -= shoulder[r, k] * (b[0, k] * b[0, 3] + b[1, k] * b[1, 3]
                                                + b[2, k] * b[2, 3])
        # the origin of DH frame 3 in frame 1: A4's offset d4 runs along the parallel axes,
        # out of the plane of the three-link problem, so only a4 enters it
        x, y = part[0, 1] - a[3] * part[0, 0], part[1, 1] - a[3] * part[1, 0]
        return x, y, (x * x + y * y - a2 * a2 - a3 * a3) / (2 * a2 * a3)

    for t in range(m.shape[0]):
        zx, zy, zz = m[t, 0, 2], m[t, 1, 2], m[t, 2, 2]  # the flange axis z6
        px, py = m[t, 0, 3] - d[5] * zx, m[t, 1, 3] - d[5] * zy  # DH frame 5's origin, on z6
        # axis 6's origin lies at a fixed distance along the parallel axes: p5 · z1 = d2 + d3 + d4
        swing = np.arcsin(boundary(s1 * offset / max(np.hypot(px, py), 1e-300)))
        heading = np.arctan2(py, px)
        for shoulder_side in range(2):
            th1 = heading + (swing if shoulder_side == 0 else np.pi - swing)
            c1, s1_ = np.cos(th1), np.sin(th1)
            ux, uy = s1 * s1_, -s1 * c1  # the parallel direction z1 (its z is 0)
            # the flange axis against it: z6 · z1 = −s4 s5 cos θ5 and |z6 × z1| = |sin θ5|
            # (both, so that θ5 keeps every digit near 0 and π)
            cos5 = -s4 * s5 * (zx * ux + zy * uy)
            sin5 = np.sqrt((zz * uy) ** 2 + (zz * ux) ** 2 + (zx * uy - zy * ux) ** 2)
            th5_up, norm5 = np.arctan2(sin5, cos5), np.hypot(sin5, cos5)
            # z1 in the flange frame: s4 (sin θ5 cos θ6, −sin θ5 sin θ6, ·)
            fx = m[t, 0, 0] * ux + m[t, 1, 0] * uy
            fy = m[t, 0, 1] * ux + m[t, 1, 1] * uy
            link(c1, s1_, ca1, sa1, d[0], a[0], a1)
            for r in range(2):  # A1⁻¹ = [R1ᵀ, −R1ᵀ p1]: its rows x, y times m
                back = -(a1[0, r] * a1[0, 3] + a1[1, r] * a1[1, 3] + a1[2, r] * a1[2, 3])
                for c in range(4):
                    shoulder[r, c] = (a1[0, r] * m[t, 0, c] + a1[1, r] * m[t, 1, c]
                                      + a1[2, r] * m[t, 2, c] + back * m[t, 3, c])
            for wrist in range(2):
                th5 = th5_up if wrist == 0 else -th5_up
                sin_th5 = sin5 / norm5 if wrist == 0 else -sin5 / norm5
                link(cos5 / norm5, sin_th5, ca5, sa5, d[4], a[4], a5)
                singular = abs(sin_th5) <= SINGULAR
                turn = s4 * np.sign(sin_th5)
                th6, c6, s6 = 0.0, 1.0, 0.0
                if not singular:
                    th6, norm6 = np.arctan2(-fy * turn, fx * turn), np.hypot(fx, fy)
                    c6, s6 = fx * turn / norm6, -fy * turn / norm6
                x, y, cos3 = planar(c6, s6)
                if singular and abs(cos3) > 1.0 + SLACK:  # θ6 is free: the one nearest 0
                    best = -1  # that reaches
                    for k in range(len(turns)):
                        if abs(planar(np.cos(turns[k]), np.sin(turns[k]))[2]) <= 1.0 and (
                                best < 0 or abs(turns[k]) < abs(turns[best])):
                            best = k
                    th6 = turns[best] if best >= 0 else 0.0
                    x, y, cos3 = planar(np.cos(th6), np.sin(th6))
                toward, roll = np.arctan2(y, x), np.arctan2(part[1, 0], part[0, 0])
                c3 = boundary(cos3)
                bend, s3 = np.arccos(c3), np.sqrt(1.0 - c3 * c3)  # θ3 = ±bend
                for elbow in range(2):
                    th3 = bend if elbow == 0 else -bend
                    th2 = toward - np.arctan2(a3 * (s3 if elbow == 0 else -s3), a2 + a3 * c3)
                    angles = out[t, shoulder_side, wrist, elbow]
                    angles[0], angles[1], angles[2] = th1, th2, th3
                    angles[3], angles[4], angles[5] = roll - th2 - th3, th5, th6
