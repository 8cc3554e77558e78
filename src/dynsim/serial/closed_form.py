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
    a, d, alpha = t.a, t.d, t.alpha
    s1, s4, s5 = np.sign(alpha[[0, 3, 4]])
    rot = m[:, :3, :3]
    z6 = rot[:, :, 2]
    p5 = m[:, :3, 3] - d[5] * z6  # origin of DH frame 5, on axis 6
    # axis 6's origin lies at a fixed distance along the parallel axes: p5 · z1 = d2 + d3 + d4
    offset = d[1] + d[2] + d[3]
    reach = np.hypot(p5[:, 0], p5[:, 1])
    swing = np.arcsin(_boundary(s1 * offset / np.maximum(reach, 1e-300)))
    th1 = np.arctan2(p5[:, 1], p5[:, 0])[:, None] + np.stack([swing, np.pi - swing], -1)
    z1 = s1 * np.stack([np.sin(th1), -np.cos(th1), np.zeros_like(th1)], -1)  # (T, shoulder, 3)
    # the flange axis against the parallel direction: z6 · z1 = −s4 s5 cos θ5 and
    # |z6 × z1| = |sin θ5| (both, so that θ5 keeps every digit near 0 and π)
    cos5 = -s4 * s5 * np.einsum("ti,tsi->ts", z6, z1)
    th5 = _SIGNS * np.arctan2(np.linalg.norm(np.cross(z6[:, None], z1), axis=-1),
                              cos5)[..., None]  # (T, shoulder, wrist)
    # the parallel direction in the flange frame: s4 (sin θ5 cos θ6, −sin θ5 sin θ6, ·)
    u = np.einsum("tij,tsi->tsj", rot, z1)[:, :, None, :]
    sin5 = np.sin(th5)
    turn = s4 * np.sign(sin5)
    th6 = np.where(np.abs(sin5) > SINGULAR,
                   np.arctan2(-u[..., 1] * turn, u[..., 0] * turn), 0.0)
    th1w = np.broadcast_to(th1[..., None], th5.shape)
    shoulder = inverse(_link(th1, d[0], a[0], alpha[0])) @ m[:, None]  # A1⁻¹ m, (T, 2, 4, 4)
    a2, a3 = a[1], a[2]

    def planar(at, th5_, th6_):  # A2 A3 A4 = A1⁻¹ m (A5 A6)⁻¹, and cos θ3 of the 3-link part
        # the part of A2 A3 A4 the planar problem reads: rows x, y of its x axis and origin
        m14_ = at[..., :2, :] @ inverse(_link(th5_, d[4], a[4], alpha[4])
                                        @ _link(th6_, d[5], 0.0, 0.0))[..., [0, 3]]
        # the origin of DH frame 3 in frame 1: A4's offset d4 runs along the parallel axes,
        # out of the plane of the three-link problem, so only a4 enters it
        p3_ = m14_[..., 1] - a[3] * m14_[..., 0]
        return m14_, p3_, ((p3_ ** 2).sum(-1) - a2 * a2 - a3 * a3) / (2 * a2 * a3)

    m14, p3, cos3 = planar(shoulder[:, :, None], th5, th6)
    stuck = (np.abs(sin5) <= SINGULAR) & (np.abs(cos3) > 1.0 + SLACK)
    if stuck.any():  # at the wrist singularity θ6 is free: the one nearest 0 that reaches
        t_, s_, _ = np.nonzero(stuck)
        turns = wrap_angle(np.linspace(0.0, 2 * np.pi, WRIST_TURNS, endpoint=False))
        _, _, c3 = planar(shoulder[t_, s_][:, None], th5[stuck][:, None], turns)
        fits = np.abs(c3) <= 1.0
        best = np.argmin(np.where(fits, np.abs(turns), np.inf), axis=1)
        th6 = th6.copy()
        th6[stuck] = np.where(fits.any(axis=1), turns[best], 0.0)
        m14, p3, cos3 = planar(shoulder[:, :, None], th5, th6)
    x, y = p3[..., 0, None], p3[..., 1, None]
    th3 = _SIGNS * np.arccos(_boundary(cos3[..., None]))
    th2 = np.arctan2(y, x) - np.arctan2(a3 * np.sin(th3), a2 + a3 * np.cos(th3))
    th4 = np.arctan2(m14[..., 1, 0], m14[..., 0, 0])[..., None] - th2 - th3
    shape = th3.shape
    return np.stack([np.broadcast_to(x_[..., None], shape) for x_ in (th1w, th5, th6)]
                    + [th2, th3, th4], axis=-1)[..., [0, 3, 4, 5, 1, 2]]
