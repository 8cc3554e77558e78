"""The Pinocchio path: the same URDF loaded by Pinocchio, reduced to the chain's joints.

This is the second opinion the hand path is checked against, and the fast path for long
batches (``rneaInParallel``). Joint vectors use dynsim's convention (one angle per joint);
continuous joints, which Pinocchio stores as (cos, sin), are converted here.

The drive model is this module's own, computed from the raw drive data (gear ratio G,
rotor inertia Jm, motor-side viscous B and Coulomb Tc): ``model.armature = G²Jm`` (used by
Pinocchio's RNEA and CRBA), ``model.damping = G²B`` and Coulomb ``|G|Tc`` added here.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from dynsim._io import captured_stderr
from dynsim.errors import ModelError
from dynsim.parallel import openmp_threads_kept
from dynsim.rigid import Payload
from dynsim.serial.interface import TorqueParts

#: Joint speed [rad/s | m/s] at or below which Coulomb friction is off (a joint at rest).
REST_SPEED = 1e-9


@dataclass
class PinocchioArm:
    """A Pinocchio model of a serial arm, with its flange frame and drive model.

    The full URDF model is kept; joints off the chain (fingers, grippers) are held at their
    neutral position with zero velocity and acceleration, which is exactly a locked joint.
    (``buildReducedModel`` would do the same but fails on URDFs whose joint and link share
    a name, e.g. SO-100's ``gripper``.)

    Attributes:
        model: the rigid-body ``pin.Model`` of the whole URDF (no armature).
        data: a ``pin.Data`` for single evaluations of ``model``.
        frame_id: id of the flange (operational) frame.
        joint_names: names of the chain's joints, in chain order.
        motor_model: ``model`` with ``armature = G²Jm`` and ``damping = G²B`` on the chain's
            joints.
        coulomb: joint-side Coulomb friction |G|·(Tc⁺, Tc⁻) per chain joint, (n, 2).
    """

    model: pin.Model
    data: pin.Data
    frame_id: int
    joint_names: tuple[str, ...]
    _continuous: np.ndarray
    _idx_q: np.ndarray
    _idx_v: np.ndarray
    motor_model: pin.Model | None = None
    coulomb: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    @classmethod
    def from_urdf(cls, urdf: str | Path, tool_frame: str, joint_names: tuple[str, ...],
                  tool: np.ndarray | None = None, drives: Sequence | None = None
                  ) -> PinocchioArm:
        """Load ``urdf``, find the chain's joints, add the flange frame and the drive model.

        Args:
            urdf: the URDF file.
            tool_frame: link the flange is fixed to.
            joint_names: the chain's joints, base to tip.
            tool: flange pose in ``tool_frame``, (4, 4), default identity.
            drives: per chain joint, raw drive data with ``gear_ratio`` [-],
                ``rotor_inertia`` [kg·m²], ``viscous`` [N·m·s/rad] and ``coulomb`` (Tc⁺, Tc⁻)
                [N·m] at the motor, or None for a joint without a drive model.

        Raises:
            ModelError: Pinocchio cannot read the file or a name is missing.
        """
        try:
            with captured_stderr() as urdfdom:  # its parse errors: into dynsim's one line
                model = pin.buildModelFromUrdf(str(urdf))
        except (RuntimeError, ValueError) as err:
            why = urdfdom.first_error() or err
            raise ModelError(f"{urdf}: Pinocchio cannot load the URDF ({why})") from err
        missing = [j for j in joint_names if j not in list(model.names)]
        if missing:
            raise ModelError(f"{urdf}: joints {missing} not in the Pinocchio model")
        if not model.existFrame(tool_frame, pin.FrameType.BODY):
            raise ModelError(f"{urdf}: no link frame {tool_frame!r} in the Pinocchio model")
        jids = [model.getJointId(nm) for nm in joint_names]
        if any(model.nvs[j] != 1 for j in jids):
            raise ModelError(f"{urdf}: chain joints must have one degree of freedom each")
        link = model.frames[model.getFrameId(tool_frame, pin.FrameType.BODY)]
        placement = link.placement * pin.SE3(np.eye(4) if tool is None else np.asarray(tool))
        frame_id = model.addFrame(pin.Frame("dynsim_flange", link.parentJoint,
                                            model.getFrameId(tool_frame, pin.FrameType.BODY),
                                            placement, pin.FrameType.OP_FRAME))
        arm = cls(model=model, data=model.createData(), frame_id=frame_id,
                  joint_names=tuple(joint_names),
                  _continuous=np.array([model.nqs[j] == 2 for j in jids]),
                  _idx_q=np.array([model.idx_qs[j] for j in jids]),
                  _idx_v=np.array([model.idx_vs[j] for j in jids]))
        if drives is not None and any(d is not None for d in drives):
            arm._set_drives(drives)
        return arm

    def _set_drives(self, drives: Sequence) -> None:
        """Reflect the raw motor-side drive data to the joints (gearbox power balance)."""
        ratio = np.array([d.gear_ratio if d else 0.0 for d in drives])
        rotor = np.array([d.rotor_inertia if d else 0.0 for d in drives])
        viscous = np.array([d.viscous if d else 0.0 for d in drives])
        coulomb = np.array([d.coulomb if d else (0.0, 0.0) for d in drives], dtype=float)
        motor = self.model.copy()
        motor.armature = self.to_pin_v(ratio**2 * rotor)  # motor speed G q̇: energy ½ Jm G² q̇²
        motor.damping = self.to_pin_v(ratio**2 * viscous)  # torque B G q̇ at the motor, × G
        self.motor_model = motor
        self.coulomb = np.abs(ratio)[:, None] * coulomb  # torque Tc at the motor, × |G|

    @property
    def has_drive_model(self) -> bool:
        """True if the arm has rotor inertia or friction data."""
        return self.motor_model is not None

    # -- conversions ---------------------------------------------------------------------
    def to_pin_q(self, q: np.ndarray) -> np.ndarray:
        """Dynsim joint vector(s) (..., n) -> Pinocchio configuration(s) (..., nq)."""
        q = np.asarray(q, dtype=float)
        out = np.broadcast_to(pin.neutral(self.model), q.shape[:-1] + (self.model.nq,)).copy()
        for k, (start, cont) in enumerate(zip(self._idx_q, self._continuous, strict=True)):
            if cont:
                out[..., start], out[..., start + 1] = np.cos(q[..., k]), np.sin(q[..., k])
            else:
                out[..., start] = q[..., k]
        return out

    def to_pin_v(self, v: np.ndarray) -> np.ndarray:
        """Dynsim joint velocities/accelerations (..., n) -> Pinocchio (..., nv), zero elsewhere."""
        v = np.asarray(v, dtype=float)
        out = np.zeros(v.shape[:-1] + (self.model.nv,))
        out[..., self._idx_v] = v
        return out

    def model_for(self, gravity: ArrayLike, payload: Payload | None = None,
                  motor: bool = False) -> pin.Model:
        """A copy of the model with ``gravity`` [m/s²] and the payload at the flange.

        With ``motor``, the copy carries the drive model's armature and damping.
        """
        model = (self.motor_model if motor and self.motor_model is not None
                 else self.model).copy()
        model.gravity.linear = np.asarray(gravity, dtype=float)
        if payload is not None:
            frame = model.frames[self.frame_id]
            body = frame.placement.act(pin.Inertia(payload.mass, np.asarray(payload.com, float),
                                                   payload.inertia_matrix))
            model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + body
        return model

    # -- kinematics ----------------------------------------------------------------------
    def forward_kinematics(self, q: np.ndarray) -> np.ndarray:
        """Flange pose(s) in the base frame, (4, 4) or (T, 4, 4)."""
        return self._per_sample(self.model, q, self._fk_one, (4, 4))

    def _fk_one(self, model: pin.Model, data: pin.Data, qp: np.ndarray) -> np.ndarray:
        pin.framesForwardKinematics(model, data, qp)
        return data.oMf[self.frame_id].homogeneous

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """Flange Jacobian, LOCAL_WORLD_ALIGNED, rows [v; ω]: (6, n) or (T, 6, n)."""
        return self._per_sample(self.model, q, self._jac_one, (6, len(self.joint_names)))

    def _jac_one(self, model: pin.Model, data: pin.Data, qp: np.ndarray) -> np.ndarray:
        jac = pin.computeFrameJacobian(model, data, qp, self.frame_id,
                                       pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return np.reshape(jac, (6, model.nv))[:, self._idx_v]  # eigenpy gives (6,) if nv = 1

    # -- dynamics ------------------------------------------------------------------------
    def friction(self, qd: np.ndarray, motor: bool = True) -> np.ndarray:
        """Joint-side viscous G²B q̇ and Coulomb |G|Tc(sign q̇) friction, shape of q̇."""
        qd = np.asarray(qd, dtype=float)
        if not motor or self.motor_model is None:
            return np.zeros_like(qd)
        damping = np.asarray(self.motor_model.damping)[self._idx_v]
        coulomb = np.where(qd > REST_SPEED, self.coulomb[:, 0],
                           np.where(qd < -REST_SPEED, self.coulomb[:, 1], 0.0))
        return damping * qd + coulomb

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: ArrayLike,
                         payload: Payload | None = None, motor: bool = False,
                         parallel: bool = False) -> np.ndarray:
        """τ by ``pin.rnea`` (armature included with ``motor``) + friction: (n,) or (T, n).

        A (T, n) batch goes through ``rneaInParallel`` in one C++ call, on one thread (1.8×
        a Python loop of ``pin.rnea``, the same numbers) or, with ``parallel``, one per core.
        """
        model = self.model_for(gravity, payload, motor)
        q = np.asarray(q, dtype=float)
        qp, vp, ap = self.to_pin_q(q), self.to_pin_v(qd), self.to_pin_v(qdd)
        if q.ndim == 2:
            threads = (os.cpu_count() or 1) if parallel else 1
            tau = np.zeros((model.nv, qp.shape[0]), order="F")
            with openmp_threads_kept():
                pin.rneaInParallel(threads, pin.ModelPool(model, threads),
                                   np.asfortranarray(qp.T), np.asfortranarray(vp.T),
                                   np.asfortranarray(ap.T), tau)
            tau = tau[self._idx_v].T.copy()
        else:
            tau = pin.rnea(model, model.createData(), qp, vp, ap)[self._idx_v]
        return tau + self.friction(qd, motor)

    def mass_matrix(self, q: np.ndarray, payload: Payload | None = None,
                    motor: bool = False) -> np.ndarray:
        """M(q) by CRBA (armature included with ``motor``): (n, n) or (T, n, n)."""
        n = len(self.joint_names)
        return self._per_sample(self.model_for(np.zeros(3), payload, motor), q, self._crba_one,
                                (n, n))

    def _crba_one(self, model: pin.Model, data: pin.Data, qp: np.ndarray) -> np.ndarray:
        m = np.reshape(pin.crba(model, data, qp), (model.nv, model.nv))
        m = np.triu(m) + np.triu(m, 1).T
        return m[np.ix_(self._idx_v, self._idx_v)]

    def torque_parts(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: ArrayLike,
                     payload: Payload | None = None, motor: bool = False) -> TorqueParts:
        """Static (gravity, Coulomb), viscous and inertial parts of τ, (T, n) each."""
        zero = np.zeros_like(np.asarray(q, dtype=float))
        static = self.inverse_dynamics(q, zero, zero, gravity, payload, motor=False)
        inertial = self.inverse_dynamics(q, qd, qdd, np.zeros(3), payload, motor=motor)
        friction = self.friction(qd, motor)
        viscous = np.zeros_like(static)
        if motor and self.motor_model is not None:
            viscous = np.asarray(self.motor_model.damping)[self._idx_v] * np.asarray(qd)
        return TorqueParts(static + friction - viscous, viscous, inertial - friction)

    def _per_sample(self, model: pin.Model, q, fn, shape) -> np.ndarray:
        data = model.createData()
        q = np.asarray(q, dtype=float)
        qp = self.to_pin_q(q)
        if q.ndim == 1:
            return np.array(fn(model, data, qp))
        out = np.empty((q.shape[0],) + shape)
        for t, x in enumerate(qp):
            out[t] = fn(model, data, x)
        return out
