"""Six-leg parallel platforms: the value types and inverse kinematics (seed paper 2, eqs. 1–3).

Frames and conventions:
    * Base frame {A}: fixed; base joint centres ``a_i`` (6, 3) [m] are given in it.
    * Platform frame {B}: moves with the platform; platform joint centres ``b_i`` (6, 3) [m]
      are given in it. At home {B} sits ``home_height`` [m] above {A}, axes parallel.
    * Pose ``X = [x, y, z, roll, pitch, yaw]``: translation [m] of {B} from its home position,
      in {A}, and X-Y-Z fixed angles [rad], ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
    * Leg vector ``L_i = p + R b_i - a_i`` with ``p = [x, y, z + home_height]``; leg length
      ``l_i = |L_i|``.
    * Joint angle of a universal joint: the angle [rad] between the leg axis and the joint's
      neutral axis, which is the leg direction at home (fixed in {A} for a base joint, in {B}
      for a platform joint). A limit is the largest such angle (a cone).

The workspace check is written once, here (:meth:`StewartPlatform.limit_violations`):
a leg length may pass its stroke by :data:`LIMIT_TOL` [m] and a joint angle its cone by
:data:`LIMIT_TOL` [rad], so that a pose computed exactly at a limit counts as inside.
:meth:`StewartPlatform.feasible`, the workspace, forward kinematics and the trajectory
check of the dynamics (:func:`dynsim.stewart.leg_motion.check_trajectory`) all read it.

This is the core of :mod:`dynsim.stewart`: it imports only the bottom layer and
:mod:`dynsim.stewart.requirements`. The Jacobian, forward kinematics and dynamics are
functions of the modules above it (``dynsim.stewart.jacobian(platform, pose)``, …).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import SpecError
from dynsim.fields import batch, frozen_array, number
from dynsim.rigid import check_inertia
from dynsim.spatial import Array, rpy_to_matrix
from dynsim.stewart.requirements import Requirements

#: Two anchors closer than this [m] count as coincident.
COINCIDENT_TOL = 1e-6

#: Slack of every limit check: [m] past the stroke, [rad] past a joint cone.
LIMIT_TOL = 1e-12


def _positive(owner: str, name: str, value: Any, allow_zero: bool = False) -> float:
    """A finite scalar > 0 (>= 0 with ``allow_zero``), or a SpecError naming the attribute."""
    x = float(frozen_array(owner, name, value, ()))
    if allow_zero:
        return number(owner, name, x, minimum=0.0)
    return number(owner, name, x, exclusive_minimum=0.0)


@dataclass(frozen=True)
class LegBody:
    """One rigid body of a leg (the lower cylinder or the upper piston), symmetric about its axis.

    Attributes:
        mass: mass in [kg], > 0.
        com_from_joint: distance [m] of the centre of mass from the body's own joint, along the
            leg axis (lower body: from the base joint; upper body: from the platform joint).
        inertia_transverse: moment of inertia [kg·m²] about an axis through the COM
            perpendicular to the leg axis.
        inertia_axial: moment of inertia [kg·m²] about the leg axis.
    """

    mass: float
    com_from_joint: float
    inertia_transverse: float
    inertia_axial: float

    def __post_init__(self) -> None:
        owner = "LegBody"
        object.__setattr__(self, "mass", _positive(owner, "mass", self.mass))
        object.__setattr__(self, "com_from_joint",
                           _positive(owner, "com_from_joint", self.com_from_joint, True))
        it = _positive(owner, "inertia_transverse", self.inertia_transverse, True)
        ia = _positive(owner, "inertia_axial", self.inertia_axial, True)
        # principal moments (it, it, ia) must satisfy the triangle inequality: ia <= 2 it
        check_inertia(owner, "inertia_axial", np.diag([it, it, ia]))
        object.__setattr__(self, "inertia_transverse", it)
        object.__setattr__(self, "inertia_axial", ia)

    @property
    def inertia(self) -> Array:
        """Inertia tensor about the COM in a frame whose x axis is the leg axis, (3, 3) [kg·m²]."""
        return np.diag([self.inertia_axial, self.inertia_transverse, self.inertia_transverse])


@dataclass(frozen=True, eq=False)
class StewartPlatform:
    """A six-leg parallel platform (Gough–Stewart type), validated on construction.

    Only the anchors and the home height are required; stroke, joint limits and mass
    properties are optional (``None``: not checked / not available).

    Attributes:
        base_anchors: base joint centres in {A}, (6, 3) [m].
        platform_anchors: platform joint centres in {B}, (6, 3) [m].
        home_height: height [m] of {B} over {A} at home, > 0.
        stroke: ``(min_length, max_length)`` of the legs [m], each a scalar or (6,); stored
            as a (2, 6) array. See :meth:`about_neutral` for neutral ± stroke.
        base_joint_limit: largest base joint angle [rad], in (0, π].
        platform_joint_limit: largest platform joint angle [rad], in (0, π].
        platform_mass: platform mass [kg].
        platform_com: platform centre of mass in {B}, (3,) [m].
        platform_inertia: platform inertia about its COM in {B} axes, (3, 3) [kg·m²].
        lower_leg: body hinged at the base joint.
        upper_leg: body hinged at the platform joint.
        viscous_friction: axial viscous friction of each actuator [N·s/m].
        joint_friction: viscous friction of the platform joints, the seed's ``C_p``
            [N·m·s/rad].
        leg_stiffness: axial stiffness of each actuator [N/m], a number or (6,); stored as
            (6,). Feeds :func:`dynsim.stewart.stiffness`.
        name, description, sources, assumptions: provenance (text).
        requirements: the requirement sheet the platform is checked against.
    """

    base_anchors: Array
    platform_anchors: Array
    home_height: float
    stroke: Array | None = None
    base_joint_limit: float | None = None
    platform_joint_limit: float | None = None
    platform_mass: float | None = None
    platform_com: Array | None = None
    platform_inertia: Array | None = None
    lower_leg: LegBody | None = None
    upper_leg: LegBody | None = None
    viscous_friction: float | None = None
    joint_friction: float | None = None
    leg_stiffness: Array | None = None
    name: str = "platform"
    description: str = ""
    sources: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()
    requirements: Requirements | None = None
    _neutral: Array = field(init=False, repr=False)
    _home_axes: Array = field(init=False, repr=False)

    def __post_init__(self) -> None:
        owner = self.name or "StewartPlatform"
        put = object.__setattr__
        put(self, "base_anchors", frozen_array(owner, "base_anchors", self.base_anchors, (6, 3)))
        put(self, "platform_anchors",
            frozen_array(owner, "platform_anchors", self.platform_anchors, (6, 3)))
        for name in ("base_anchors", "platform_anchors"):
            pts = getattr(self, name)
            dist = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1)
            i, j = np.nonzero(np.triu(dist < COINCIDENT_TOL, k=1))
            if i.size:
                raise SpecError(owner, name, f"anchors {i[0]} and {j[0]} coincide")
        put(self, "home_height", _positive(owner, "home_height", self.home_height))
        legs = home_leg_vectors(self.base_anchors, self.platform_anchors, self.home_height)
        neutral = np.linalg.norm(legs, axis=1)
        if neutral.min() < COINCIDENT_TOL:
            raise SpecError(owner, "home_height",
                            f"leg {int(neutral.argmin())} has zero length at home")
        neutral.setflags(write=False)
        axes = legs / neutral[:, None]
        axes.setflags(write=False)
        put(self, "_neutral", neutral)
        put(self, "_home_axes", axes)
        if self.stroke is not None:
            lo_hi = _stroke_array(owner, self.stroke)
            if np.any(lo_hi[0] <= 0) or np.any(lo_hi[0] >= lo_hi[1]):
                raise SpecError(owner, "stroke", "need 0 < min_length < max_length per leg")
            lo_hi.setflags(write=False)
            put(self, "stroke", lo_hi)
            bad = np.nonzero(self.outside_stroke(neutral))[0]
            if bad.size:
                k = int(bad[0])
                raise SpecError(owner, "stroke", f"leg {k} length at home {neutral[k]:.6g} m "
                                f"is outside [{lo_hi[0, k]:.6g}, {lo_hi[1, k]:.6g}] m")
        for name in ("base_joint_limit", "platform_joint_limit"):
            value = getattr(self, name)
            if value is not None:
                limit = _positive(owner, name, value)
                if limit > np.pi:
                    raise SpecError(owner, name, f"must be <= π rad, got {limit:g}")
                put(self, name, limit)
        if self.platform_mass is not None:
            put(self, "platform_mass", _positive(owner, "platform_mass", self.platform_mass))
        if self.platform_com is not None:
            put(self, "platform_com", frozen_array(owner, "platform_com", self.platform_com, (3,)))
        if self.platform_inertia is not None:
            tensor = frozen_array(owner, "platform_inertia", self.platform_inertia, (3, 3))
            if not np.allclose(tensor, tensor.T, rtol=0, atol=1e-12 * np.abs(tensor).max()):
                raise SpecError(owner, "platform_inertia", "inertia must be symmetric")
            check_inertia(owner, "platform_inertia", tensor)
            put(self, "platform_inertia", tensor)
        for name in ("lower_leg", "upper_leg"):
            value = getattr(self, name)
            if value is not None and not isinstance(value, LegBody):
                raise SpecError(owner, name, f"expected a LegBody, got {type(value).__name__}")
        for name in ("viscous_friction", "joint_friction"):
            value = getattr(self, name)
            if value is not None:
                put(self, name, _positive(owner, name, value, allow_zero=True))
        if self.leg_stiffness is not None:
            shape = np.shape(self.leg_stiffness)
            if shape not in ((), (6,)):
                raise SpecError(owner, "leg_stiffness",
                                f"expected one number or 6 [N/m], got shape {shape}")
            k = np.array(np.broadcast_to(
                frozen_array(owner, "leg_stiffness", self.leg_stiffness, shape), (6,)))
            if np.any(k <= 0):
                raise SpecError(owner, "leg_stiffness", "must be > 0 [N/m]")
            k.setflags(write=False)
            put(self, "leg_stiffness", k)
        put(self, "sources", tuple(self.sources))
        put(self, "assumptions", tuple(self.assumptions))

    @staticmethod
    def about_neutral(neutral: ArrayLike, stroke: ArrayLike) -> Array:
        """Stroke limits ``(neutral - stroke, neutral + stroke)`` as a (2, 6) array [m]."""
        n = np.broadcast_to(np.asarray(neutral, dtype=float), (6,))
        s = np.broadcast_to(np.asarray(stroke, dtype=float), (6,))
        return np.stack([n - s, n + s])

    # -- geometry -------------------------------------------------------------------------

    @property
    def neutral_lengths(self) -> Array:
        """Leg lengths at home, (6,) [m]."""
        return self._neutral

    @property
    def home_axes(self) -> Array:
        """Unit leg directions at home, the joints' neutral axes, (6, 3)."""
        return self._home_axes

    @property
    def characteristic_length(self) -> float:
        """Length scale [m] that makes rotations comparable with translations.

        The mean distance of the platform anchors from the platform frame origin; used by
        :func:`dynsim.stewart.jacobian.singularity_measures` to normalise the Jacobian.
        """
        return float(np.linalg.norm(self.platform_anchors, axis=1).mean())

    @property
    def footprint(self) -> float:
        """Floor area [m²]: the convex hull of every joint at home, projected on base xy."""
        top = self.platform_anchors + [0.0, 0.0, self.home_height]
        return convex_area(np.vstack([self.base_anchors, top])[:, :2])

    @property
    def home_pose(self) -> Array:
        """The home pose, zeros (6,)."""
        return np.zeros(6)

    def legs(self, pose: ArrayLike) -> tuple[Array, Array, Array]:
        """Leg geometry for a batch of poses (the one inverse-kinematics evaluation).

        Args:
            pose: (6,) or (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.

        Returns:
            ``(legs, arms, rot)``: leg vectors ``L_i`` (T, 6, 3) [m]; platform anchors in base
            axes relative to the platform origin ``R b_i`` (T, 6, 3) [m]; rotations (T, 3, 3).
        """
        x, _ = batch(pose, 6, "pose")
        rot = rpy_to_matrix(x[:, 3:])
        arms = self.platform_anchors @ np.swapaxes(rot, -1, -2)  # R b_i, (T, 6, 3)
        origin = x[:, :3] + [0.0, 0.0, self.home_height]
        return origin[:, None, :] + arms - self.base_anchors, arms, rot

    def leg_vectors(self, pose: ArrayLike) -> Array:
        """Leg vectors ``L_i = O_A B_i - O_A A_i`` in {A} (eq. 1): (6, 3) or (T, 6, 3) [m]."""
        legs = self.legs(pose)[0]
        return legs[0] if np.ndim(pose) == 1 else legs

    def leg_lengths(self, pose: ArrayLike) -> Array:
        """Leg lengths ``l_i = |L_i|`` (eqs. 2–3): (6,) or (T, 6) [m]."""
        return np.linalg.norm(self.leg_vectors(pose), axis=-1)

    def joint_angles(self, pose: ArrayLike) -> tuple[Array, Array]:
        """Deflection of each universal joint from its neutral axis (the home leg direction).

        Returns:
            ``(base, platform)`` angles [rad], each (6,) or (T, 6).
        """
        legs, _, rot = self.legs(pose)
        axis = legs / np.linalg.norm(legs, axis=-1, keepdims=True)
        base = _angle_between(axis, self._home_axes[None])
        neutral_b = self._home_axes @ np.swapaxes(rot, -1, -2)  # platform axes in {A}
        plat = _angle_between(axis, neutral_b)
        if np.ndim(pose) == 1:
            return base[0], plat[0]
        return base, plat

    # -- limits (the one workspace check) ---------------------------------------------------

    def outside_stroke(self, lengths: ArrayLike) -> Array:
        """Which leg lengths [m], (…, 6), leave the stroke by more than :data:`LIMIT_TOL`.

        Returns:
            bool array of the shape of ``lengths``; all False when the platform has no stroke.
        """
        lengths = np.asarray(lengths, dtype=float)
        if self.stroke is None:
            return np.zeros(lengths.shape, dtype=bool)
        return (lengths < self.stroke[0] - LIMIT_TOL) | (lengths > self.stroke[1] + LIMIT_TOL)

    def limit_violations(self, legs: Array, rot: Array) -> dict[str, Array]:
        """Which leg breaks which limit, for leg vectors and rotations from :meth:`legs`.

        The stroke and each joint cone are met to :data:`LIMIT_TOL` (see the module docstring).

        Args:
            legs: leg vectors ``L_i`` (T, 6, 3) [m].
            rot: platform rotations (T, 3, 3).

        Returns:
            ``{reason: (T, 6) bool}`` for ``"stroke"``, ``"base joint limit"`` and
            ``"platform joint limit"``, in that order, for the limits the platform gives.
        """
        lengths = np.linalg.norm(legs, axis=-1)
        out: dict[str, Array] = {}
        if self.stroke is not None:
            out["stroke"] = self.outside_stroke(lengths)
        if self.base_joint_limit is None and self.platform_joint_limit is None:
            return out
        axis = legs / lengths[..., None]
        if self.base_joint_limit is not None:
            cos = np.einsum("tki,ki->tk", axis, self._home_axes)
            out["base joint limit"] = cos < _cos_limit(self.base_joint_limit)
        if self.platform_joint_limit is not None:
            local = axis @ rot  # Rᵀ s, in {B}
            cos = np.einsum("tki,ki->tk", local, self._home_axes)
            out["platform joint limit"] = cos < _cos_limit(self.platform_joint_limit)
        return out

    def feasible(self, pose: ArrayLike) -> Array | bool:
        """Whether each pose respects the stroke and the joint-angle limits that are given.

        Args:
            pose: (6,) or (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.

        Returns:
            bool, or (T,) bool array for a batch. Without stroke and limits: all True.
        """
        legs, _, rot = self.legs(pose)
        ok = np.ones(legs.shape[0], dtype=bool)
        for mask in self.limit_violations(legs, rot).values():
            ok &= ~mask.any(axis=1)
        return bool(ok[0]) if np.ndim(pose) == 1 else ok


def first_violation(violations: Mapping[str, Array]) -> tuple[int, int, str] | None:
    """The earliest sample that breaks a limit, as ``(sample, leg, reason)``, or None.

    Args:
        violations: ``{reason: (T, 6) bool}`` as from
            :meth:`StewartPlatform.limit_violations`; at one sample, the first reason in
            the mapping's order and then the lowest leg index wins.
    """
    first = None
    for reason, mask in violations.items():
        hits = np.argwhere(mask)
        if hits.size and (first is None or hits[0, 0] < first[0]):
            first = (int(hits[0, 0]), int(hits[0, 1]), reason)
    return first


def home_leg_vectors(base_anchors: ArrayLike, platform_anchors: ArrayLike,
                     home_height: float) -> Array:
    """Leg vectors at home, ``b_i + [0, 0, home_height] - a_i``, (6, 3) [m] (eq. 1 at X = 0).

    Args:
        base_anchors: ``a_i`` in {A}, (6, 3) [m].
        platform_anchors: ``b_i`` in {B}, (6, 3) [m].
        home_height: height of {B} over {A} at home [m].
    """
    return (np.asarray(platform_anchors, dtype=float) + [0.0, 0.0, float(home_height)]
            - np.asarray(base_anchors, dtype=float))


def convex_area(points: ArrayLike) -> float:
    """Area [m²] of the convex hull of 2-D points (N, 2) [m] (Andrew's monotone chain)."""
    pts = np.unique(np.asarray(points, dtype=float), axis=0)  # sorted by x, then y
    if pts.shape[0] < 3:
        return 0.0

    def half(seq: Array) -> list[Array]:
        hull: list[Array] = []
        for p in seq:
            while len(hull) >= 2 and _turn(hull[-2], hull[-1], p) <= 0:
                hull.pop()
            hull.append(p)
        return hull

    ring = np.array(half(pts)[:-1] + half(pts[::-1])[:-1])
    x, y = ring[:, 0], ring[:, 1]
    return float(0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))


def _turn(o: Array, a: Array, b: Array) -> float:
    """The z component of ``(a − o) × (b − o)``: > 0 for a left turn o → a → b."""
    return float((a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]))


def _cos_limit(limit: float) -> float:
    """Cosine of a cone half-angle [rad] widened by :data:`LIMIT_TOL` (capped at π)."""
    return float(np.cos(min(limit + LIMIT_TOL, np.pi)))


def _stroke_array(owner: str, stroke: Any) -> Array:
    """``(min_length, max_length)``, each a number or (6,), as a (2, 6) float array."""
    if isinstance(stroke, np.ndarray) and stroke.shape == (2, 6):
        stroke = (stroke[0], stroke[1])
    if not isinstance(stroke, (tuple, list)) or len(stroke) != 2:
        raise SpecError(owner, "stroke", "expected (min_length, max_length) [m]")
    rows = []
    for bound in stroke:
        arr = frozen_array(owner, "stroke", bound, np.shape(bound))
        if arr.shape not in ((), (6,)):
            raise SpecError(owner, "stroke", f"each bound must be a number or 6 numbers, "
                            f"got shape {arr.shape}")
        rows.append(np.broadcast_to(arr, (6,)))
    return np.array(rows)


def _angle_between(u: Array, v: Array) -> Array:
    """Angle [rad] between unit vectors along the last axis, accurate near 0 and π."""
    return np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.sum(u * v, axis=-1))
