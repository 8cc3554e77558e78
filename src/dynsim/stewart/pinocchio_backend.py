"""The Pinocchio path of the platform dynamics: URDF tree plus six loop closures.

``robots/xacro/stewart.urdf.xacro`` renders the platform as a tree (see the macro's
header): per leg a universal joint (two revolutes) carrying the lower body and a prismatic
joint carrying the upper body; the platform on a ``floating`` joint (a free-flyer in
Pinocchio). The six closures, leg tip = platform anchor, are
``pin.RigidConstraintModel(CONTACT_3D, …)`` (a spherical joint each).

Inverse dynamics along a trajectory, per sample:

1. the free-flyer state from the pose (``v`` and ``a`` are Pinocchio's body-frame spatial
   velocity and its derivative);
2. the leg joint angles from the leg vectors (checked: closure residual), their rates from
   the closure Jacobians ``J_c q̇ = 0`` and their accelerations from ``J_c q̈ + γ = 0`` with
   the drift γ the tips' relative classical acceleration at ``q̈_legs = 0`` — Pinocchio
   computes both;
3. RNEA on the tree, the platform-joint friction entered as external torques;
4. ``Sᵀ τ_act + J_cᵀ λ = τ_tree`` (24 × 24), S selecting the six prismatic joints.

Nothing here shares code with the closed-form Newton–Euler except the definition of the
model (the universal-joint frames of :func:`dynsim.stewart.leg_motion.joint_frames`).
"""

from __future__ import annotations

import hashlib
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np
import pinocchio as pin
import yaml

from dynsim.compile import cache_dir, render_xacro, write_cached
from dynsim.errors import DynsimError, ModelError
from dynsim.rigid import Payload
from dynsim.spatial import Array, matrix_to_rpy, rpy_rate_matrix, rpy_rate_matrix_dot
from dynsim.stewart.geometry import LegBody, StewartPlatform
from dynsim.stewart.leg_motion import joint_frames
from dynsim.stewart.payload import platform_body

#: Closure residual [m] above which the leg joint angles are reported as wrong.
CLOSURE_TOL = 1e-9


def _inertial(mass: float, com: list[float], inertia: Array) -> dict[str, Any]:
    keys = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    idx = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
    return {"mass_kg": float(mass), "com_m": [float(c) for c in com],
            "inertia_kg_m2": {k: float(inertia[i]) for k, i in zip(keys, idx, strict=True)}}


def _leg_inertial(body: LegBody | None, com_x: float) -> dict[str, Any] | None:
    if body is None:
        return None
    return _inertial(body.mass, [com_x, 0.0, 0.0], body.inertia)


def normalised_spec(platform: StewartPlatform) -> dict[str, Any]:
    """The platform in the form the xacro macro reads: link-frame inertials, joint frames."""
    rpy = matrix_to_rpy(joint_frames(platform))
    lo_hi = platform.stroke
    legs = []
    for i in range(6):
        neutral = float(platform.neutral_lengths[i])
        upper = platform.upper_leg
        legs.append({
            "base_anchor_m": platform.base_anchors[i].tolist(),
            "joint_rpy_rad": rpy[i].tolist(),
            "neutral_length_m": neutral,
            "slide_lower_m": -neutral if lo_hi is None else float(lo_hi[0, i]) - neutral,
            "slide_upper_m": neutral if lo_hi is None else float(lo_hi[1, i]) - neutral,
            "platform_anchor_m": platform.platform_anchors[i].tolist(),
            "lower": _leg_inertial(platform.lower_leg,
                                   platform.lower_leg.com_from_joint
                                   if platform.lower_leg else 0.0),
            "upper": _leg_inertial(upper, -upper.com_from_joint if upper else 0.0),
        })
    mass, com, inertia = platform_body(platform, None)
    return {"name": platform.name, "home_height_m": float(platform.home_height),
            "platform": _inertial(mass, com.tolist(), inertia), "legs": legs}


def compile_platform(platform: StewartPlatform) -> str:
    """Render the platform's URDF (cached); returns its path."""
    text = yaml.safe_dump(normalised_spec(platform), sort_keys=True)
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    spec = cache_dir() / "specs" / f"{platform.name}-{digest}.yaml"
    if not spec.exists():
        spec = write_cached(f"specs/{spec.name}", text)
    return str(render_xacro("stewart.urdf.xacro", spec, platform.name))


@dataclass(eq=False)
class PinocchioPlatform:
    """A Pinocchio model of a platform with its six closure constraints.

    Attributes:
        platform: the dynsim platform it was built from.
        model, data: the tree and its data.
        constraints, constraint_datas: the six CONTACT_3D closures.
        ff: joint id of the platform's free-flyer.
        legs: per leg the joint ids ``(u1, u2, slide)``.
        tips, anchors: frame ids of the leg tips and platform anchors.
    """

    platform: StewartPlatform
    model: pin.Model
    data: pin.Data
    constraints: Any
    constraint_datas: Any
    ff: int
    legs: list[tuple[int, int, int]]
    tips: list[int]
    anchors: list[int]

    @classmethod
    def build(cls, platform: StewartPlatform) -> PinocchioPlatform:
        """Compile the URDF, load it and add the closures.

        Raises:
            ModelError: Pinocchio cannot load the model or a joint/frame is missing.
        """
        urdf = compile_platform(platform)
        try:
            model = pin.buildModelFromUrdf(urdf)
            ff = model.getJointId("platform_joint")
            legs = [tuple(model.getJointId(f"leg{i}_{j}") for j in ("u1", "u2", "slide"))
                    for i in range(6)]
            tips = [model.getFrameId(f"leg{i}_tip") for i in range(6)]
            anchors = [model.getFrameId(f"platform_anchor{i}") for i in range(6)]
        except (RuntimeError, ValueError) as err:
            raise ModelError(f"{urdf}: Pinocchio cannot load the platform ({err})") from err
        if ff >= model.njoints or model.nv != 24 or max(tips + anchors) >= model.nframes:
            raise ModelError(f"{urdf}: unexpected platform model (nv = {model.nv})")
        constraints = pin.StdVec_RigidConstraintModel()
        for i in range(6):
            slide = legs[i][2]
            cm = pin.RigidConstraintModel(
                pin.ContactType.CONTACT_3D, model, slide, model.frames[tips[i]].placement,
                ff, model.frames[anchors[i]].placement, pin.ReferenceFrame.LOCAL)
            cm.name = f"closure{i}"
            constraints.append(cm)
        datas = pin.StdVec_RigidConstraintData()
        for cm in constraints:
            datas.append(cm.createData())
        data = model.createData()
        pin.initConstraintDynamics(model, data, constraints, datas)
        return cls(platform, model, data, constraints, datas, ff, legs, tips, anchors)

    # -- state from the platform motion ---------------------------------------------------

    def _set_payload(self, payload: None | str | Payload) -> None:
        mass, com, inertia = platform_body(self.platform, payload)
        self.model.inertias[self.ff] = pin.Inertia(mass, com, inertia)

    def _columns(self) -> tuple[Array, Array]:
        """v-indices of the free-flyer (6,) and of the leg joints (18,), leg-major."""
        ff = self.model.joints[self.ff].idx_v
        legs = [self.model.joints[j].idx_v for leg in self.legs for j in leg]
        return np.arange(ff, ff + 6), np.array(legs)

    def _relative(self) -> Array:
        """Stacked tip − anchor translation Jacobians, world axes, (18, nv)."""
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        return np.vstack([
            pin.getFrameJacobian(self.model, self.data, t, ref)[:3]
            - pin.getFrameJacobian(self.model, self.data, a, ref)[:3]
            for t, a in zip(self.tips, self.anchors, strict=True)])

    def state(self, pose: Array, rate: Array, acc: Array) -> tuple[Array, Array, Array]:
        """Pinocchio ``(q, v, a)`` of the closed-loop system at one pose-trajectory sample.

        Args:
            pose: (6,) [m, rad].
            rate: pose rates (6,) [m/s, rad/s].
            acc: pose accelerations (6,) [m/s², rad/s²].

        Raises:
            DynsimError: the leg joint angles do not close the loops (residual > 1e-9 m).
        """
        model, data = self.model, self.data
        rot = pin.rpy.rpyToMatrix(*pose[3:])
        omega = rpy_rate_matrix(pose[3:]) @ rate[3:]
        alpha = rpy_rate_matrix(pose[3:]) @ acc[3:] \
            + rpy_rate_matrix_dot(pose[3:], rate[3:]) @ rate[3:]
        q = pin.neutral(model)
        jq = model.joints[self.ff].idx_q
        q[jq:jq + 3] = pose[:3]
        q[jq + 3:jq + 7] = pin.Quaternion(rot).coeffs()
        # leg joint angles from the leg vectors: s = R0 (c1 c2, s1 c2, -s2), L - L0
        home = np.array([0.0, 0.0, self.platform.home_height])
        frames = joint_frames(self.platform)
        for i, (u1, u2, slide) in enumerate(self.legs):
            leg = pose[:3] + home + rot @ self.platform.platform_anchors[i] \
                - self.platform.base_anchors[i]
            length = np.linalg.norm(leg)
            loc = frames[i].T @ leg / length
            q[model.joints[u1].idx_q] = np.arctan2(loc[1], loc[0])
            q[model.joints[u2].idx_q] = np.arctan2(-loc[2], np.hypot(loc[0], loc[1]))
            q[model.joints[slide].idx_q] = length - self.platform.neutral_lengths[i]
        ff_cols, leg_cols = self._columns()
        v, a = np.zeros(model.nv), np.zeros(model.nv)
        v_b = rot.T @ rate[:3]
        w_b = rot.T @ omega
        v[ff_cols] = np.concatenate([v_b, w_b])
        a[ff_cols] = np.concatenate([rot.T @ acc[:3] - np.cross(w_b, v_b), rot.T @ alpha])
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        gap = max(np.linalg.norm(data.oMf[t].translation - data.oMf[k].translation)
                  for t, k in zip(self.tips, self.anchors, strict=True))
        if gap > CLOSURE_TOL:
            raise DynsimError(f"pinocchio backend: closure residual {gap:.3g} m at pose "
                              f"{pose.tolist()}")
        jac = self._relative()
        solve = np.linalg.solve
        v[leg_cols] = solve(jac[:, leg_cols], -jac[:, ff_cols] @ v[ff_cols])
        pin.forwardKinematics(model, data, q, v, a)
        ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        drift = np.concatenate([
            pin.getFrameClassicalAcceleration(model, data, t, ref).linear
            - pin.getFrameClassicalAcceleration(model, data, k, ref).linear
            for t, k in zip(self.tips, self.anchors, strict=True)])
        a[leg_cols] = solve(jac[:, leg_cols], -drift)
        return q, v, a

    # -- dynamics ----------------------------------------------------------------------------

    def _friction_forces(self, c_p: float) -> Any:
        """External torques of the platform-joint friction (after forwardKinematics)."""
        data = self.data
        fext = pin.StdVec_Force()
        for _ in range(self.model.njoints):
            fext.append(pin.Force.Zero())
        if c_p == 0.0:
            return fext
        w_plat = data.oMi[self.ff].rotation @ data.v[self.ff].angular
        total = np.zeros(3)
        for _, _, slide in self.legs:
            rot = data.oMi[slide].rotation
            torque = c_p * (w_plat - rot @ data.v[slide].angular)  # on the leg, world axes
            fext[slide] = pin.Force(np.zeros(3), rot.T @ torque)
            total -= torque
        fext[self.ff] = pin.Force(np.zeros(3), data.oMi[self.ff].rotation.T @ total)
        return fext

    def actuator_forces(self, pose: Array, rate: Array, acc: Array, gravity: Array,
                        payload: None | str | Payload = None,
                        friction: bool = True) -> Array:
        """τ (T, 6) [N] for (T, 6) pose, pose-rate and pose-acceleration arrays.

        Args:
            pose: (T, 6) [m, rad].
            rate: (T, 6) [m/s, rad/s].
            acc: (T, 6) [m/s², rad/s²].
            gravity: (3,) [m/s²].
            payload: ``None``, ``"human"`` or a :class:`dynsim.Payload`.
            friction: include the actuator and platform-joint viscous friction.
        """
        return np.array([self._one(x, xd, xdd, gravity, payload, friction)[0]
                         for x, xd, xdd in zip(pose, rate, acc, strict=True)])

    def _one(self, pose: Array, rate: Array, acc: Array, gravity: Array,
             payload: None | str | Payload, friction: bool) -> tuple[Array, Array, tuple]:
        model, data = self.model, self.data
        self._set_payload(payload)
        model.gravity = pin.Motion(np.asarray(gravity, dtype=float), np.zeros(3))
        q, v, a = self.state(pose, rate, acc)
        c_v = (self.platform.viscous_friction or 0.0) if friction else 0.0
        c_p = (self.platform.joint_friction or 0.0) if friction else 0.0
        pin.forwardKinematics(model, data, q, v)
        tau_tree = pin.rnea(model, data, q, v, a, self._friction_forces(c_p))
        pin.computeJointJacobians(model, data, q)
        for cm, cd in zip(self.constraints, self.constraint_datas, strict=True):
            cm.calc(model, data, cd)
        jc = pin.getConstraintsJacobian(model, data, self.constraints, self.constraint_datas)
        select = np.zeros((model.nv, 6))
        slides = [model.joints[s].idx_v for _, _, s in self.legs]
        select[slides, np.arange(6)] = 1.0
        sol = np.linalg.solve(np.hstack([select, jc.T]), tau_tree)
        qd_slide = v[slides]
        return sol[:6] + c_v * qd_slide, sol[6:], (q, v, a)

    # -- stiffness and mass in small-displacement coordinates ---------------------------------

    def _leg_lengths(self, rot: Array, position: Array) -> Array:
        """Leg lengths (6,) [m] from Pinocchio's placements, the platform frame at (rot, pos).

        ``position`` is the platform frame's translation from home [m] (the free-flyer's q).
        A leg's length is the distance from its base joint (the first universal joint's
        origin) to its platform anchor frame.
        """
        model, data = self.model, self.data
        q = pin.neutral(model)
        jq = model.joints[self.ff].idx_q
        q[jq:jq + 3] = position
        q[jq + 3:jq + 7] = pin.Quaternion(rot).coeffs()
        pin.framesForwardKinematics(model, data, q)
        return np.array([np.linalg.norm(data.oMf[a].translation - data.oMi[u1].translation)
                         for a, (u1, _, _) in zip(self.anchors, self.legs, strict=True)])

    def length_jacobian(self, pose: Array, step: float = 1e-6) -> Array:
        """``∂l/∂ξ`` (6, 6) by central differences of Pinocchio's leg lengths.

        ξ is a small displacement of the platform frame: its origin moved by ``δp`` and its
        rotation by a rotation vector ``δθ`` (``R → exp(δθ) R``), both in base axes.

        Args:
            pose: (6,) [m, rad].
            step: finite-difference step [m and rad].
        """
        rot = pin.rpy.rpyToMatrix(*pose[3:])
        cols = []
        for j in range(6):
            ends = []
            for sign in (1.0, -1.0):
                d = sign * step * np.eye(6)[j]
                ends.append(self._leg_lengths(pin.exp3(d[3:]) @ rot, pose[:3] + d[:3]))
            cols.append((ends[0] - ends[1]) / (2 * step))
        return np.stack(cols, axis=1)

    def reduced_mass_matrix(self, pose: Array, payload: None | str | Payload = None) -> Array:
        """Pinocchio's mass matrix of the closed-loop mechanism at rest at ``pose``, (6, 6).

        ``Gᵀ M_tree G`` with M_tree from ``pin.crba`` and G the tree velocities (24 × 6)
        that a platform twist ``[v; ω]`` (origin of the platform frame, base axes) imposes
        through the closures ``J_c q̇ = 0``. Units [kg, kg·m, kg·m²].
        """
        model, data = self.model, self.data
        self._set_payload(payload)
        q, _, _ = self.state(pose, np.zeros(6), np.zeros(6))
        tree = pin.crba(model, data, q)
        tree = np.triu(tree) + np.triu(tree, 1).T
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        ff_cols, leg_cols = self._columns()
        rot_t = data.oMi[self.ff].rotation.T
        to_body = np.zeros((6, 6))
        to_body[:3, :3] = to_body[3:, 3:] = rot_t
        jac = self._relative()
        g = np.zeros((model.nv, 6))
        g[ff_cols] = to_body
        g[leg_cols] = np.linalg.solve(jac[:, leg_cols], -jac[:, ff_cols] @ to_body)
        return g.T @ tree @ g

    def forward_residual(self, pose: Array, rate: Array, acc: Array, gravity: Array,
                         payload: None | str | Payload = None) -> float:
        """Drive ``constraintDynamics`` with the computed forces (friction off).

        Args:
            pose: (6,) [m, rad].
            rate: (6,) [m/s, rad/s].
            acc: (6,) [m/s², rad/s²].
            gravity: (3,) [m/s²].
            payload: ``None``, ``"human"`` or a :class:`dynsim.Payload`.

        Returns:
            max |q̈_fd − q̈_commanded| over the 24 velocity coordinates.
        """
        tau, _, (q, v, a) = self._one(pose, rate, acc, gravity, payload, friction=False)
        gen = np.zeros(self.model.nv)
        gen[[self.model.joints[s].idx_v for _, _, s in self.legs]] = tau
        settings = pin.ProximalSettings(1e-14, 0.0, 1)
        ddq = pin.constraintDynamics(self.model, self.data, q, v, gen, self.constraints,
                                     self.constraint_datas, settings)
        return float(np.abs(ddq - a).max())


_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def pinocchio_model(platform: StewartPlatform) -> PinocchioPlatform:
    """The (cached) Pinocchio model of ``platform``."""
    model = _MODELS.get(platform)
    if model is None:
        model = PinocchioPlatform.build(platform)
        _MODELS[platform] = model
    return model
