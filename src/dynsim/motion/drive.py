"""Paul's drive transform: straight-line Cartesian motion between two poses.

R. P. Paul, "Manipulator Cartesian Path Control", IEEE Trans. SMC 9(11), 1979, and
"Robot Manipulators" (1981) ch. 5; seed paper 1, eqs. 12-24. With ``P2 = P1 · D``:

* ``D = P1⁻¹ P2`` (eqs. 12-13); its rotation has entries ``(n1·n2, n1·o2, …, a1·a2)``.
* ``D(r) = Tr(r) · Ra(r) · Ro(r)``, ``r ∈ [0, 1]`` (eq. 14):

  - ``Tr(r) = Trans(r x, r y, r z)`` with ``(x, y, z) = R1ᵀ (p2 − p1)``, the move
    expressed in P1's frame, so the tool origin runs on the straight segment p1 -> p2;
  - ``Ra(r) = Rot(k, r θ)``, ``k = (−sinψ, cosψ, 0)`` in P1's n–o plane: it swings the
    approach vector a1 onto a2 along the great circle between them;
  - ``Ro(r) = Rot(z, r φ)``: a twist about the (new) approach vector.
* From the third column of ``D`` (eqs. 16-18): ``CψSθ = n1·a2``, ``SψSθ = o1·a2``,
  ``Cθ = a1·a2``, hence ``ψ = atan2(o1·a2, n1·a2)`` and
  ``θ = atan2(sqrt((n1·a2)² + (o1·a2)²), a1·a2) ∈ [0, π]``.
* ``Ro(1) = Ra(1)⁻¹ D`` (eq. 21); its (2, 1) and (2, 2) entries give (eqs. 22-24)
  ``Sφ = −SψCψVθ(n1·n2) + (Cψ²Vθ + Cθ)(o1·n2) − SψSθ(a1·n2)``,
  ``Cφ = −SψCψVθ(n1·o2) + (Cψ²Vθ + Cθ)(o1·o2) − SψSθ(a1·o2)``, ``φ = atan2(Sφ, Cφ)``.

Special cases (ψ is undefined when ``n1·a2 = o1·a2 = 0``, i.e. ``sinθ = 0``):

* ``θ = 0`` (approach vectors equal): ``ψ = 0``; the whole rotation is the twist φ about
  the approach vector.
* ``θ = π`` (approach reversed): ``D``'s rotation is then itself a half turn about an axis
  in the n–o plane at angle ``β/2`` with ``β = atan2(n1·o2, n1·n2)``. We choose
  ``ψ = β/2 − π/2`` so that ``k`` is that axis and ``φ = 0``: the smallest total rotation.

The tool's angular velocity per unit r, ``θ k + φ Ra(r) ẑ`` (in P1's frame), has the
constant magnitude ``sqrt(θ² + φ²)`` because both terms are orthogonal; that number is
the path's angular length.

A drive with a ``tool`` moves the tool centre point (TCP) from P1 to P2 as above and
describes the flange that holds it: ``P1 · D(r) · tool⁻¹``, its twist and acceleration by
:func:`~dynsim.spatial.offset_motion`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from dynsim.fields import rigid_pose
from dynsim.spatial import Array, inverse, offset_motion, rot_axis, rotz, transform

_DEGENERATE = 1e-13  # sinθ below this: approach vectors (anti)parallel, ψ undefined


@dataclass(frozen=True)
class Drive:
    """Paul's drive from ``start`` to ``end`` and its parameters (x, y, z, ψ, θ, φ).

    Attributes:
        start: start pose P1 in the reference frame, shape (4, 4) (of the TCP, with a tool).
        end: end pose P2 in the reference frame, shape (4, 4).
        tool: the TCP's pose in the flange frame, shape (4, 4); :meth:`pose`,
            :meth:`velocity` and :meth:`acceleration` describe the flange. Identity (the
            default): the flange is the frame that runs the straight line.
        x: translation along n1 [m] (the move expressed in P1's frame).
        y: translation along o1 [m].
        z: translation along a1 [m].
        psi: azimuth ψ [rad] of the swing axis k in P1's n–o plane, in (−π, π].
        theta: swing θ [rad] of the approach vector about k, in [0, π].
        phi: twist φ [rad] about the approach vector, in (−π, π].
    """

    start: Array
    end: Array
    tool: Array = field(default_factory=lambda: np.eye(4))
    x: float = field(init=False)
    y: float = field(init=False)
    z: float = field(init=False)
    psi: float = field(init=False)
    theta: float = field(init=False)
    phi: float = field(init=False)
    _flange: Array | None = field(init=False, repr=False, compare=False)  # tool⁻¹, or None

    def __post_init__(self) -> None:
        p1, p2 = rigid_pose("start_pose", self.start), rigid_pose("end_pose", self.end)
        object.__setattr__(self, "start", p1)
        object.__setattr__(self, "end", p2)
        tool = rigid_pose("tool", self.tool)
        object.__setattr__(self, "tool", tool)
        object.__setattr__(self, "_flange", None if np.array_equal(tool, np.eye(4))
                           else inverse(tool))
        r1, r2 = p1[:3, :3], p2[:3, :3]
        d = r1.T @ r2  # d[i, j] = (n1, o1, a1)[i] · (n2, o2, a2)[j]
        x, y, z = r1.T @ (p2[:3, 3] - p1[:3, 3])
        na, oa, aa = d[0, 2], d[1, 2], d[2, 2]
        s_theta = float(np.hypot(na, oa))
        if s_theta >= _DEGENERATE:
            psi, theta = _wrap(np.arctan2(oa, na)), float(np.arctan2(s_theta, aa))
        elif aa > 0.0:
            psi, theta = 0.0, 0.0
        else:
            beta = float(np.arctan2(d[0, 1], d[0, 0]))
            psi, theta = _wrap(beta / 2.0 - np.pi / 2.0), float(np.pi)
        sp, cp = np.sin(psi), np.cos(psi)
        st, ct = np.sin(theta), np.cos(theta)
        vt = 1.0 - ct
        s_phi = -sp * cp * vt * d[0, 0] + (cp**2 * vt + ct) * d[1, 0] - sp * st * d[2, 0]
        c_phi = -sp * cp * vt * d[0, 1] + (cp**2 * vt + ct) * d[1, 1] - sp * st * d[2, 1]
        values = {"x": x, "y": y, "z": z, "psi": psi, "theta": theta,
                  "phi": _wrap(np.arctan2(s_phi, c_phi))}
        for name, value in values.items():
            object.__setattr__(self, name, float(value))

    @property
    def axis(self) -> Array:
        """Swing axis ``k = (−sinψ, cosψ, 0)`` in P1's frame, shape (3,)."""
        return np.array([-np.sin(self.psi), np.cos(self.psi), 0.0])

    @property
    def length(self) -> float:
        """Straight-line distance the tool origin travels [m]."""
        return float(np.sqrt(self.x**2 + self.y**2 + self.z**2))

    @property
    def angle(self) -> float:
        """Angular length ``sqrt(θ² + φ²)`` [rad]: |angular velocity| per unit r."""
        return float(np.hypot(self.theta, self.phi))

    def relative(self, r: ArrayLike) -> Array:
        """``D(r) = Tr(r) · Ra(r) · Ro(r)`` in P1's frame; shape (4, 4) or r.shape + (4, 4)."""
        r = np.asarray(r, dtype=float)
        rot = rot_axis(self.axis, r * self.theta) @ rotz(r * self.phi)
        return transform(rot, r[..., None] * np.array([self.x, self.y, self.z]))

    def pose(self, r: ArrayLike) -> Array:
        """Pose ``P1 · D(r)`` (· tool⁻¹) in the reference frame; shape (4, 4) or r.shape + (4, 4).

        Args:
            r: path parameter(s); 0 gives ``start``, 1 gives ``end`` (values outside
                [0, 1] extrapolate along the same motion), with a tool the flange there.
        """
        tcp = self.start @ self.relative(r)
        return tcp if self._flange is None else tcp @ self._flange

    def velocity(self, r: ArrayLike) -> Array:
        """Derivative of the pose w.r.t. r as a twist ``[dp/dr; ω_r]``; shape r.shape + (6,).

        For the TCP ``dp/dr = p2 − p1`` [m] is the origin's velocity per unit r, ``ω_r``
        [rad] the angular velocity per unit r, both in the reference frame
        (``dR/dr = [ω_r]x R``); with a tool, the flange's.
        """
        return self._derivatives(r, second=False)[0]

    def acceleration(self, r: ArrayLike) -> Array:
        """Second derivative w.r.t. r: ``[d²p/dr²; dω_r/dr]``; shape r.shape + (6,).

        For the TCP ``d²p/dr² = 0`` (straight line) and ``dω_r/dr = (θ R1 k) × ω_r``
        [rad]: the swing turns the approach vector about which the twist φ acts; with a
        tool, the flange's (its origin swings about the TCP's).
        """
        return self._derivatives(r, second=True)[1]

    def _derivatives(self, r: ArrayLike, second: bool) -> tuple[Array, Array | None]:
        """dX/dr and (if ``second``) d²X/dr² of the flange, each r.shape + (6,)."""
        r = np.asarray(r, dtype=float)
        w_swing, w_twist = self._angular_terms(r)
        lin = np.broadcast_to(self.end[:3, 3] - self.start[:3, 3], r.shape + (3,))
        first = np.concatenate([lin, w_swing + w_twist], axis=-1)
        d2 = (np.concatenate([np.zeros(r.shape + (3,)), np.cross(w_swing, w_twist)], axis=-1)
              if second else None)
        if self._flange is None:
            return first, d2
        _, first, d2 = offset_motion(self.start @ self.relative(r), first, d2, self._flange)
        return first, d2

    def _angular_terms(self, r: Array) -> tuple[Array, Array]:
        """Swing ``θ R1 k`` and twist ``φ R1 Ra(r) ẑ`` parts of ω_r, each r.shape + (3,)."""
        r1 = self.start[:3, :3]
        swing = np.broadcast_to(self.theta * (r1 @ self.axis), r.shape + (3,))
        approach = rot_axis(self.axis, r * self.theta)[..., :, 2]  # Ra(r) ẑ in P1's frame
        return swing, self.phi * approach @ r1.T


def drive_transform(start_pose: ArrayLike, end_pose: ArrayLike, r: ArrayLike) -> Array:
    """Pose at r on Paul's straight-line drive from ``start_pose`` to ``end_pose``.

    Args:
        start_pose: P1, rigid transform (4, 4) in the reference frame.
        end_pose: P2, rigid transform (4, 4) in the same frame.
        r: path parameter(s) in [0, 1], scalar or shape (T,).

    Returns:
        ``P1 · D(r)``, shape (4, 4) or (T, 4, 4). See :class:`Drive` for the parameters
        and the analytic derivatives.
    """
    return Drive(np.asarray(start_pose), np.asarray(end_pose)).pose(r)


def _wrap(angle: float) -> float:
    """Angle wrapped into (−π, π] (unchanged if already inside)."""
    if -np.pi < angle <= np.pi:
        return float(angle)
    return float(np.pi - np.mod(np.pi - angle, 2.0 * np.pi))
