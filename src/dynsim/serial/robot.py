"""The Robot facade: the only door into a serial arm, with both paths behind ``backend``."""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from dynsim.catalog import catalog, resolve_urdf
from dynsim.data import is_path
from dynsim.errors import (
    DynsimError,
    ModelError,
    ShapeError,
    SpecError,
    UnknownRobotError,
    UnreachableError,
)
from dynsim.rigid import GRAVITY, Payload
from dynsim.serial import ik, kinematics
from dynsim.serial.chain import Chain, chain_from_arm_spec
from dynsim.serial.hand import HandArm
from dynsim.serial.interface import ArmDynamics, TorqueParts
from dynsim.serial.kinematics import ArmState
from dynsim.serial.urdf_chain import chain_from_urdf, deepest_link
from dynsim.specs.arm import compile_arm, load_arm_spec

if TYPE_CHECKING:  # Pinocchio is loaded only when the Pinocchio path is asked for
    from dynsim.serial.pinocchio_backend import PinocchioArm

BACKENDS = ("hand", "pinocchio")


class Robot:
    """A serial arm: limits, forward kinematics, Jacobian, IK and inverse dynamics.

    Every computation is available from the hand-written path (``backend="hand"``, numpy
    only) and from Pinocchio (``backend="pinocchio"``), on the same URDF; each path has
    its own drive model (rotor inertia, friction), built from the same raw drive data.

    Attributes:
        name: robot name.
        chain: the hand path's chain (hand-path internals; other layers use the methods).
        urdf_path: the URDF both paths are built from.
        tool_frame: link of the URDF the flange is fixed to.
        tool: flange pose in ``tool_frame``, (4, 4) (identity for DH specs, whose tool
            transform is already in the chain).
        spec: the arm spec for DH robots, else None.
        drives: raw drive data per joint (gear ratio, rotor inertia, motor-side friction)
            or None per joint; empty for robots without drive data.
        payload_kg, reach_m: rated payload [kg] and reach [m] when known.
        sources: citations for the data.
        warnings: doubts about the data (from the arm spec and the catalog) that every
            result for this robot carries.
    """

    def __init__(self, chain: Chain, urdf_path: Path, tool_frame: str, spec=None,
                 payload_kg: float | None = None, reach_m: float | None = None,
                 sources: tuple[str, ...] = (), tool: np.ndarray | None = None,
                 drives: tuple = (), warnings: tuple[str, ...] = ()) -> None:
        self.chain = chain
        self.urdf_path = Path(urdf_path)
        self.tool_frame = tool_frame
        self.tool = np.eye(4) if tool is None else np.asarray(tool, float)
        self.spec = spec
        self.drives = tuple(drives)
        self.payload_kg = payload_kg
        self.reach_m = reach_m
        self.sources = sources
        self.warnings = tuple(warnings)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, dof={self.dof}, urdf={self.urdf_path.name!r})"

    # -- description ---------------------------------------------------------------
    @property
    def name(self) -> str:
        """Robot name."""
        return self.chain.name

    @property
    def dof(self) -> int:
        """Number of joints."""
        return self.chain.dof

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Joint names, base to tip."""
        return self.chain.joint_names

    @property
    def lower_limits(self) -> np.ndarray:
        """Lower joint limits [rad | m], (n,)."""
        return self.chain.lower

    @property
    def upper_limits(self) -> np.ndarray:
        """Upper joint limits [rad | m], (n,)."""
        return self.chain.upper

    @property
    def velocity_limits(self) -> np.ndarray:
        """Joint speed limits [rad/s | m/s], (n,)."""
        return self.chain.velocity_limits

    @property
    def effort_limits(self) -> np.ndarray:
        """Joint torque/force limits [N·m | N], (n,)."""
        return self.chain.effort_limits

    @property
    def has_drive_model(self) -> bool:
        """True if the robot has drive data (rotor inertia or friction) for some joint."""
        return self.chain.has_motor_data

    @property
    def characteristic_length(self) -> float:
        """Length [m] that makes the Jacobian dimensionless.

        The rated reach, else the sum of the chain's joint offsets and the flange offset
        (an upper bound of the reach).
        """
        if self.reach_m:
            return float(self.reach_m)
        offsets = np.linalg.norm(self.chain.origins[:, :3, 3], axis=1).sum()
        return float(offsets + np.linalg.norm(self.chain.flange[:3, 3]))

    @property
    def prismatic(self) -> np.ndarray:
        """True for sliding joints, (n,)."""
        return self.chain.prismatic

    def with_limits(self, **limits: np.ndarray) -> Robot:
        """A copy with some limits replaced, each (n,).

        Keywords: ``lower``, ``upper`` [rad | m], ``velocity_limits`` [rad/s | m/s],
        ``effort_limits`` [N·m | N].
        """
        for key, value in limits.items():
            if np.shape(value) != (self.dof,):
                raise ShapeError(f"{key}: expected {self.dof} values, got shape "
                                 f"{np.shape(value)}")
        robot = Robot(replace(self.chain, **{k: np.asarray(v, float) for k, v in limits.items()}),
                      self.urdf_path, self.tool_frame, self.spec, self.payload_kg, self.reach_m,
                      self.sources, self.tool, self.drives, self.warnings)
        for shared in ("pinocchio", "closed_form"):  # limits enter neither: share them
            if shared in self.__dict__:
                robot.__dict__[shared] = self.__dict__[shared]
        return robot

    # -- the two paths -----------------------------------------------------------------
    @property
    def hand(self) -> HandArm:
        """The hand-written path (:class:`~dynsim.serial.hand.HandArm`)."""
        return HandArm(self.chain)

    @cached_property
    def pinocchio(self) -> PinocchioArm:
        """The Pinocchio path (:class:`~dynsim.serial.pinocchio_backend.PinocchioArm`)."""
        from dynsim.serial.pinocchio_backend import PinocchioArm  # Pinocchio only when asked

        return PinocchioArm.from_urdf(self.urdf_path, self.tool_frame, self.joint_names,
                                      self.tool, self.drives or None)

    def backend(self, name: str = "hand") -> ArmDynamics:
        """The implementation behind ``backend=name``: ``"hand"`` or ``"pinocchio"``."""
        if name not in BACKENDS:
            raise DynsimError(f"unknown backend {name!r}; expected one of {', '.join(BACKENDS)}")
        return self.hand if name == "hand" else self.pinocchio

    # -- kinematics ------------------------------------------------------------------
    def forward_kinematics(self, q: ArrayLike, backend: str = "hand") -> np.ndarray:
        """Flange pose in the robot base frame, (4, 4) for q (n,) or (T, 4, 4) for (T, n)."""
        return self.backend(backend).forward_kinematics(self._joints(q))

    def jacobian(self, q: ArrayLike, backend: str = "hand") -> np.ndarray:
        """Geometric flange Jacobian, base-frame axes, rows [v; ω]: (6, n) or (T, 6, n)."""
        return self.backend(backend).jacobian(self._joints(q))

    def state(self, q: ArrayLike) -> ArmState:
        """Hand-path forward kinematics at q (n,) or (T, n), computed once.

        Returns an :class:`~dynsim.serial.kinematics.ArmState`: joint frames, flange pose,
        Jacobian and J̇.
        """
        return kinematics.arm_state(self.chain, self._joints(q))

    def _joints(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        return kinematics.as_joint_array(self.chain, q, name)

    def _state_arrays(self, q, qd, qdd) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        q = self._joints(q)
        return (q, self._joints(np.broadcast_to(qd, q.shape), "qd"),
                self._joints(np.broadcast_to(qdd, q.shape), "qdd"))

    # -- dynamics --------------------------------------------------------------------
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                         backend: str = "hand", gravity: ArrayLike = GRAVITY,
                         payload: Payload | None = None, motor: bool = False,
                         parallel: bool = False) -> np.ndarray:
        """Joint torques/forces [N·m | N] for the state (q, q̇, q̈), each (n,) or (T, n).

        Args:
            q: joint positions [rad | m], (n,) or (T, n).
            qd: joint velocities [rad/s | m/s], shape of q.
            qdd: joint accelerations [rad/s² | m/s²], shape of q.
            backend: ``"hand"`` (recursive Newton–Euler, numpy) or ``"pinocchio"`` (RNEA).
            gravity: gravity in the robot base frame [m/s²].
            payload: optional rigid body held at the flange.
            motor: include reflected rotor inertia G²Jm (Pinocchio: ``model.armature``) and
                viscous/Coulomb friction; off by default (rigid body only).
            parallel: Pinocchio only: use ``rneaInParallel`` for a (T, n) batch.
        """
        q, qd, qdd = self._state_arrays(q, qd, qdd)
        if backend == "pinocchio":
            return self.pinocchio.inverse_dynamics(q, qd, qdd, gravity, payload, motor, parallel)
        return self.backend(backend).inverse_dynamics(q, qd, qdd, gravity, payload, motor)

    def mass_matrix(self, q: ArrayLike, backend: str = "hand", payload: Payload | None = None,
                    motor: bool = False) -> np.ndarray:
        """Joint-space inertia M(q) [kg·m² | kg]: (n, n) or (T, n, n). Pinocchio: CRBA."""
        return self.backend(backend).mass_matrix(self._joints(q), payload, motor)

    def torque_parts(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike,
                     backend: str = "hand", gravity: ArrayLike = GRAVITY,
                     payload: Payload | None = None, motor: bool = False) -> TorqueParts:
        """τ along (q, q̇, q̈) split as static + s·viscous + s²·inertial under a speed-up s.

        See :class:`~dynsim.serial.interface.TorqueParts`; arguments as
        :meth:`inverse_dynamics`, each part (T, n).
        """
        q, qd, qdd = self._state_arrays(q, qd, qdd)
        return self.backend(backend).torque_parts(q, qd, qdd, gravity, payload, motor)

    # -- inverse kinematics ----------------------------------------------------------
    @property
    def mid_range(self) -> np.ndarray:
        """Middle of each joint's range (0 for unlimited joints) [rad | m], (n,)."""
        lo, hi = self.lower_limits, self.upper_limits
        finite = np.isfinite(lo) & np.isfinite(hi)
        return np.where(finite, (np.where(finite, lo, 0.0) + np.where(finite, hi, 0.0)) / 2, 0.0)

    def inverse_kinematics(self, pose: ArrayLike, seed: ArrayLike | None = None,
                           restarts: int = 32, tol: float = 1e-10) -> np.ndarray:
        """The joint vector within limits nearest ``seed`` that places the flange at ``pose``.

        Arms with a closed form (:attr:`closed_form`: PUMA type and UR type) pick among its
        branches; every other arm uses damped least squares from the seed and from
        ``restarts`` seeded random starts, redundancy resolved toward the seed.

        Args:
            pose: flange pose in the robot base frame, (4, 4).
            seed: joint vector to stay near (default: mid-range), (n,).
            restarts: extra random starts for the numerical solver.
            tol: accepted position [m] and rotation [rad] error.

        Raises:
            UnreachableError: no solution within limits; carries the best residuals.
        """
        return self.ik_solutions(pose, seed, restarts, tol)[0]

    def ik_solutions(self, pose: ArrayLike, seed: ArrayLike | None = None, restarts: int = 32,
                     tol: float = 1e-10) -> np.ndarray:
        """Distinct IK solutions within limits, nearest ``seed`` first: (k, n), k >= 1.

        See :meth:`inverse_kinematics`. Solutions closer than 1e-6 (max abs) are merged;
        for the numerical solver the set is what the random starts found, not a proof
        that no other branch exists.

        Raises:
            UnreachableError: no solution within limits; carries the best residuals.
        """
        pose = np.asarray(pose, dtype=float)
        if pose.shape != (4, 4) or not np.all(np.isfinite(pose)):
            raise ShapeError(f"pose must be a finite (4, 4) transform, got shape {pose.shape}")
        seed = self.mid_range if seed is None else self._joints(seed, "seed")
        lo, hi = self.lower_limits, self.upper_limits
        if self.closed_form is not None:
            q = self.closed_form.solve(pose[None])[0]
            q = q[~np.isnan(q).any(axis=1)]
            ok = np.ones(len(q), dtype=bool)
        else:
            for attempt in (restarts, 8 * restarts):  # a wider search only if the first fails
                guesses = np.vstack([seed, self.random_configurations(attempt, seed=attempt)])
                res = self.solve_ik(np.broadcast_to(pose, (len(guesses), 4, 4)), guesses,
                                    rest=np.broadcast_to(seed, guesses.shape))
                q, ok = res.q.copy(), res.converged(tol)
                if ok.any():
                    break
        turns = ~self.prismatic  # of a revolute joint's copies 2π apart, the nearest the seed
        q[:, turns] = ik.wrap_into_limits(q[:, turns], seed[turns], lo[turns], hi[turns])
        ok &= np.all((q >= lo) & (q <= hi), axis=1)
        if len(q):  # every branch checked by FK, whichever solver produced it
            ok &= ik.converged(ik.pose_error(self.forward_kinematics(q), pose), tol)
        if not np.any(ok):
            best = self.solve_ik(pose[None], seed[None], max_iter=100)
            raise UnreachableError(
                f"{self.name}: no joint vector within limits reaches the pose at position "
                f"{np.round(pose[:3, 3], 4).tolist()} m (best attempt off by "
                f"{best.position_error[0]:.3g} m, {np.degrees(best.orientation_error[0]):.3g}°)",
                pose=pose, position_error=float(best.position_error[0]),
                orientation_error=float(best.orientation_error[0]))
        q = q[ok]
        scale = np.where(np.isfinite(hi - lo), hi - lo, 2 * np.pi)
        q = q[np.argsort((((q - seed) / scale) ** 2).sum(axis=1))]
        distinct = [q[0]]
        for x in q[1:]:
            if min(np.abs(x - d).max() for d in distinct) > 1e-6:
                distinct.append(x)
        return np.array(distinct)

    @cached_property
    def closed_form(self) -> ik.ClosedForm | None:
        """The arm's closed-form IK solver (:func:`dynsim.serial.ik.closed_form`), or None."""
        return ik.closed_form(self.chain)

    def ik_branches(self, poses: np.ndarray) -> np.ndarray | None:
        """Every closed-form IK branch of flange poses (T, 4, 4) in the base frame, or None.

        Returns:
            (T, 8, n) joint vectors [rad] wrapped to [−π, π], NaN where a branch does not
            reach the pose, joint limits not applied; None if the arm has no closed form.
        """
        return None if self.closed_form is None else self.closed_form.solve(poses)

    @cached_property
    def reach_sphere(self) -> tuple[np.ndarray, float, np.ndarray]:
        """A sphere every reachable position of a flange-fixed point lies in.

        See :func:`dynsim.serial.ik.reach_sphere`: (centre [m] in the base frame, radius
        [m], the point [m] in the flange frame).
        """
        return ik.reach_sphere(self.chain)

    def solve_ik(self, targets: np.ndarray, guesses: np.ndarray,
                 rest: np.ndarray | None = None, max_iter: int = 60) -> ik.IKResult:
        """Damped least squares toward flange poses, all at once (:func:`dynsim.serial.ik.solve`).

        Args:
            targets: flange poses in the base frame, (T, 4, 4).
            guesses: starting joint vectors, (T, n).
            rest: joint vectors a redundant arm is pulled toward, (T, n).
            max_iter: iteration cap.
        """
        return ik.solve(self.chain, targets, guesses, rest=rest, max_iter=max_iter)

    def random_configurations(self, count: int, seed: int = 0) -> np.ndarray:
        """Uniform joint samples within the limits (unlimited joints in [-π, π]), (count, n)."""
        rng = np.random.default_rng(seed)
        lo = np.where(np.isfinite(self.lower_limits), self.lower_limits, -np.pi)
        hi = np.where(np.isfinite(self.upper_limits), self.upper_limits, np.pi)
        return rng.uniform(lo, hi, size=(count, self.dof))


def load_robot(name_or_path: str | Path, tool_frame: str | None = None) -> Robot:
    """A robot from the catalog (by name), an arm spec (``.yaml``) or a URDF (``.urdf``).

    Args:
        name_or_path: catalog name, or a path.
        tool_frame: for a URDF path, the flange link (default: the last link of the longest
            chain, i.e. the deepest leaf of the link tree).

    Raises:
        UnknownRobotError: an unknown name (the message lists the catalog).
        SpecError / ModelError: an invalid file.
    """
    text = str(name_or_path)
    if is_path(text):
        path = Path(text)
        if path.suffix.lower() == ".urdf":
            if not path.exists():
                raise ModelError(f"{path}: no such URDF file")
            return _from_urdf(path, tool_frame or _deepest_link(path), None)
        if path.suffix.lower() in (".yaml", ".yml"):
            return _from_spec(path)
        raise ModelError(f"{path}: expected an arm spec (.yaml) or a URDF (.urdf)")
    entries = catalog()
    if text not in entries:
        raise UnknownRobotError(text, sorted(entries))
    entry = entries[text]
    if entry.spec is not None:
        robot = _from_spec(entry.spec)
    else:
        robot = _from_urdf(resolve_urdf(entry), entry.tool_frame, entry.name, entry.tool)
    robot.chain = replace(robot.chain, **{o.attribute: _override(o, robot, entry.source)
                                          for o in entry.limits})
    if not np.all(robot.chain.lower < robot.chain.upper):
        raise SpecError(entry.source, f"robots.{entry.name}.limits",
                        "a lower position limit is not below its upper limit")
    if entry.payload_kg is not None:  # a DH arm's rated payload comes from its arm spec
        robot.payload_kg = entry.payload_kg
    robot.reach_m = entry.reach_m
    robot.warnings = entry.warnings + robot.warnings
    robot.sources = entry.sources + ((entry.limits_source,) if entry.limits_source else ()) \
        + robot.sources
    return robot


def _override(override, robot: Robot, source: str) -> np.ndarray:
    """A catalog limit override's values, checked to give one per joint of ``robot``."""
    if override.values.shape != (robot.dof,):
        raise SpecError(source, override.field,
                        f"expected {robot.dof} values, one per joint "
                        f"({', '.join(robot.joint_names)}), got {override.values.shape[0]}")
    return override.values


def _from_spec(path: Path) -> Robot:
    spec = load_arm_spec(path)
    return Robot(chain_from_arm_spec(spec), compile_arm(path), "flange", spec=spec,
                 payload_kg=spec.rated_payload_kg, sources=spec.sources,
                 drives=tuple(j.motor for j in spec.joints), warnings=spec.warnings)


def _from_urdf(path: Path, tool_frame: str, name: str | None,
               tool: np.ndarray | None = None) -> Robot:
    chain = chain_from_urdf(path, tool_frame, name)
    if tool is not None:
        chain = replace(chain, flange=chain.flange @ tool)
    return Robot(chain, path, tool_frame, tool=tool)


def _deepest_link(path: Path) -> str:
    return deepest_link(path)
