"""Collision geometry of a robot, its payload and its cell: Pinocchio's GeometryModel and coal.

The robot's collision elements are read from its URDF by ``pin.buildGeomFromUrdf``
(meshes found through ``package_dirs``) and simplified once per URDF:

- a mesh becomes its convex hull (qhull through coal): GJK/EPA on a hull of a few hundred
  points costs ~2 µs per distance, and a hull only ever adds material, so a hull that is
  clear is a mesh that is clear (the check errs on the safe side, by the hull's excess);
- a link with several boxes and meshes (Panda's fingers: four boxes each) becomes the one
  hull of them all, on the safe side in the same way, with fewer pairs to check;
- a cylinder with a sphere of its radius at each end (how ``dh_arm.urdf.xacro`` writes a
  capsule, URDF 1.0 having none) becomes one ``coal.Capsule``; spheres inside a capsule
  of the same body are dropped.

A *body* is everything rigidly attached to one Pinocchio joint (joint 0: the fixed base).
Distances are signed (negative: penetration depth, by EPA).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import zipfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin

from dynsim._io import atomic_write_bytes, file_stamp
from dynsim.compile import cache_dir
from dynsim.errors import DynsimError, ModelError
from dynsim.geometry.pairs_pinocchio_backend import allowed_body_pairs

PAYLOAD = "payload"

#: Allowed-collision matrices already sampled, by (robot geometry, samples, payload).
_ALLOWED: dict[tuple, set] = {}

#: Version of the allowed-collision matrices kept on disk (bump it when the rule changes).
ACM_CACHE_VERSION = 2


@dataclass(frozen=True)
class RobotGeometry:
    """A robot's simplified collision objects, built once per URDF.

    Attributes:
        objects: collision objects (convex hulls, capsules, primitives), placements
            relative to their parent joint.
        links: the URDF link each object belongs to.
        description: what was simplified, for reports.
        source: the URDF and mesh files it was built from, each with its size and
            modification time, and the mesh folders (a key of the allowed-collision
            matrices kept on disk).
    """

    objects: tuple[pin.GeometryObject, ...]
    links: tuple[str, ...]
    description: str
    source: str = ""


@cache
def robot_geometry(urdf: str, package_dirs: tuple[str, ...]) -> RobotGeometry:
    """The collision objects of ``urdf``, meshes as hulls, capsules fused (cached per file).

    Placements and joint ids are those of ``pin.buildModelFromUrdf(urdf)``, the model the
    robot's Pinocchio path loads.

    Raises:
        ModelError: Pinocchio cannot read the collision elements (a missing mesh).
    """
    try:
        model = pin.buildModelFromUrdf(urdf)
        gm = pin.buildGeomFromUrdf(model, urdf, pin.GeometryType.COLLISION,
                                   package_dirs=list(package_dirs))
    except (RuntimeError, ValueError) as err:
        raise ModelError(f"{urdf}: Pinocchio cannot load the collision geometry ({err})"
                         ) from err
    files = [urdf] + sorted({obj.meshPath for obj in gm.geometryObjects
                             if obj.meshPath and Path(obj.meshPath).is_file()})
    source = "|".join([*map(file_stamp, files), *package_dirs])
    objects, hulls = [], 0
    for obj in gm.geometryObjects:
        geo = obj.geometry
        if isinstance(geo, coal.BVHModelBase):
            geo.buildConvexHull(False, "Qt")
            obj.geometry = geo.convex
            hulls += 1
        objects.append(obj)
    objects, capsules = _fuse_capsules(objects)
    objects, merged = _merge_links(objects)
    for obj in objects:
        obj.geometry.computeLocalAABB()
    parts = [f"{hulls} meshes as convex hulls"] if hulls else []
    parts += [f"{capsules} capsules"] if capsules else []
    parts += [f"{merged} links' boxes and hulls as one hull each"] if merged else []
    return RobotGeometry(tuple(objects), tuple(model.frames[o.parentFrame].name for o in objects),
                         ", ".join(parts) or "primitives", source)


def _stored_pairs(key: str, compute) -> set[tuple[int, int]]:
    """``compute()``'s allowed-collision matrix, kept on disk under ``<cache>/collision_pairs``.

    Sampling 2,000 configurations takes ~0.08 s a robot, again in every process; the
    matrix depends only on what ``key`` says (the URDF and mesh files, the samples, the
    payload box, the Pinocchio and coal versions and the rule's version). An entry holds
    its key and a SHA-256 of key and pairs: one that does not match (unreadable, edited,
    another key's) is computed again; a cache that cannot be written only costs time.
    """
    stored = (cache_dir() / "collision_pairs"
              / f"{hashlib.sha256(key.encode()).hexdigest()[:20]}.npz")
    try:
        with np.load(stored, allow_pickle=False) as data:
            pairs, seal = data["pairs"], str(data["seal"])
        if pairs.dtype == np.int64 and pairs.ndim == 2 and pairs.shape[1] == 2 \
                and seal == _seal(key, pairs):
            return {(int(a), int(b)) for a, b in pairs}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):  # none, unreadable
        pass
    allowed = compute()
    pairs = np.array(sorted(allowed), dtype=np.int64).reshape(-1, 2)
    buffer = io.BytesIO()
    np.savez(buffer, pairs=pairs, seal=np.array(_seal(key, pairs)))
    with contextlib.suppress(OSError, DynsimError):
        atomic_write_bytes(stored, buffer.getvalue())
    return allowed


def _seal(key: str, pairs: np.ndarray) -> str:
    """SHA-256 of a cache entry's key and pairs."""
    return hashlib.sha256(key.encode() + b"\0" + pairs.tobytes()).hexdigest()


def _fuse_capsules(objects: list) -> tuple[list, int]:
    """Cylinders capped by spheres of their radius -> coal capsules; covered spheres dropped."""
    capsules = []
    for obj in objects:
        geo = obj.geometry
        if not isinstance(geo, coal.Cylinder):
            continue
        ends = [obj.placement.act(np.array([0.0, 0.0, s * geo.halfLength])) for s in (-1, 1)]
        capped = [any(isinstance(o.geometry, coal.Sphere) and o.parentJoint == obj.parentJoint
                      and abs(o.geometry.radius - geo.radius) < 1e-9
                      and np.linalg.norm(o.placement.translation - e) < 1e-9 for o in objects)
                  for e in ends]
        if all(capped):
            obj.geometry = coal.Capsule(geo.radius, 2 * geo.halfLength)
            capsules.append((obj.parentJoint, ends[0], ends[1], geo.radius))
    kept, seen = [], []
    for obj in objects:
        geo = obj.geometry
        if isinstance(geo, coal.Sphere):
            c = obj.placement.translation
            key = (obj.parentJoint, tuple(np.round(c, 9)), round(geo.radius, 9))
            if key in seen or any(j == obj.parentJoint and geo.radius <= r + 1e-9
                                  and _segment_distance(c, a, b) < 1e-9
                                  for j, a, b, r in capsules):
                continue
            seen.append(key)
        kept.append(obj)
    return kept, len(capsules)


def _merge_links(objects: list) -> tuple[list, int]:
    """The boxes and hulls of a link with more than one, as the one hull of them all."""
    by_frame: dict[int, list] = {}
    for obj in objects:
        by_frame.setdefault(obj.parentFrame, []).append(obj)
    out, merged = [], 0
    for group in by_frame.values():
        if len(group) < 2 or not all(isinstance(o.geometry, (coal.Box, coal.ConvexBase))
                                     for o in group):
            out += group
            continue
        points = coal.StdVec_Vec3s()
        for obj in group:
            for p in _vertices(obj.geometry):
                points.append(obj.placement.act(p))
        hull = coal.Convex.convexHull(points, False, "Qt")
        first = group[0]
        out.append(pin.GeometryObject(first.name, first.parentJoint, first.parentFrame,
                                      pin.SE3.Identity(), hull))
        merged += 1
    return out, merged


def _vertices(geo) -> np.ndarray:
    """Corner points of a box or a convex hull in its own frame, (k, 3)."""
    if isinstance(geo, coal.Box):
        corners = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
        return corners * np.asarray(geo.halfSide)
    return np.asarray(geo.points())


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    s = np.clip(np.dot(p - a, ab) / max(np.dot(ab, ab), 1e-300), 0.0, 1.0)
    return float(np.linalg.norm(p - (a + s * ab)))


@dataclass(frozen=True)
class Pair:
    """Two collision objects checked against each other.

    Attributes:
        a, b: indices into the scene's geometry model.
        names: (name of a's body, name of b's body): link, ``payload`` or obstacle name.
        kind: ``self`` (two robot links), ``payload`` (the payload and a link) or
            ``obstacle`` (a link or the payload and an obstacle).
    """

    a: int
    b: int
    names: tuple[str, str]
    kind: str


class CollisionScene:
    """A robot, its payload and the cell's obstacles in one Pinocchio GeometryModel.

    Everything is expressed in the robot's base frame. The pairs checked are: robot
    links against each other unless adjacent or "always"/"never" in contact over random
    configurations (:func:`allowed_body_pairs`); the payload against every link but its
    carrier and those "always" touching it; every moving link and the payload against
    every obstacle. The fixed links (joint 0, the base) are not checked against obstacles:
    their distance to a fixed obstacle cannot change along a path (the base stands on its
    table or floor).

    Args:
        model: the robot's Pinocchio model.
        geometry: its collision objects (:func:`robot_geometry`).
        chain_joints: names of the chain's joints (dynsim's joint order).
        flange: (parent joint id, flange placement in that joint's frame (4, 4)).
        payload: (edge lengths (3,) [m], box pose in the flange frame (4, 4)), or None.
        obstacles: (name, kind ``box``/``halfspace``, edge lengths (3,), pose in the robot
            base frame (4, 4)) per obstacle.
        configurations: Pinocchio configurations (N, nq) the allowed-collision matrix is
            sampled on.
        always_fraction: fraction of ``configurations`` in contact from which a pair is
            "always" in contact and not checked.
    """

    def __init__(self, model: pin.Model, geometry: RobotGeometry, chain_joints: tuple[str, ...],
                 flange: tuple[int, np.ndarray], payload: tuple[np.ndarray, np.ndarray] | None,
                 obstacles: list[tuple[str, str, np.ndarray, np.ndarray]],
                 configurations: np.ndarray, always_fraction: float) -> None:
        self.model = model
        self.data = model.createData()
        gm = pin.GeometryModel()
        names = list(geometry.links)
        for obj in geometry.objects:
            gm.addGeometryObject(obj)
        self.payload_index = None
        if payload is not None:
            size, pose = payload
            joint, at = flange
            self.payload_index = gm.addGeometryObject(pin.GeometryObject(
                PAYLOAD, joint, pin.SE3(np.asarray(at) @ pose), coal.Box(*np.maximum(size, 1e-6))))
            names.append(PAYLOAD)
        self.obstacle_indices = []
        for name, kind, size, pose in obstacles:
            shape = coal.Box(*size) if kind == "box" else coal.Halfspace(np.array([0, 0, 1.0]), 0)
            self.obstacle_indices.append(gm.addGeometryObject(
                pin.GeometryObject(name, 0, pin.SE3(np.asarray(pose)), shape)))
            names.append(name)
        for obj in gm.geometryObjects:
            obj.geometry.computeLocalAABB()
        self.geometry_model = gm
        self.names = names
        self.description = geometry.description
        self.chain_ids = [model.getJointId(j) for j in chain_joints]
        key = (id(geometry), hashlib.sha256(configurations.tobytes()).hexdigest(), always_fraction,
               None if payload is None else np.round(np.r_[payload[0], payload[1].ravel(),
                                                           np.ravel(flange[1]), flange[0]],
                                                     12).tobytes())
        if key not in _ALLOWED:
            _ALLOWED[key] = _stored_pairs(
                f"{ACM_CACHE_VERSION}|{pin.__version__}|{coal.__version__}|{geometry.source}|"
                f"{len(geometry.objects)}|{key[1:]}",
                lambda: allowed_body_pairs(model, gm, len(geometry.objects), self.payload_index,
                                           configurations, always_fraction))
        allowed = _ALLOWED[key]
        self.pairs = self._pairs(allowed)
        for p in self.pairs:
            gm.addCollisionPair(pin.CollisionPair(p.a, p.b))
        self.geometry_data = pin.GeometryData(gm)
        self.speed_coefficients = self._speed_coefficients()

    def _pairs(self, allowed: set[tuple[int, int]]) -> list[Pair]:
        gm, robot = self.geometry_model, range(len(self.geometry_model.geometryObjects))
        robot = [i for i in robot if i != self.payload_index and i not in self.obstacle_indices]
        joint = [o.parentJoint for o in gm.geometryObjects]
        pairs = []
        for ia, a in enumerate(robot):
            for b in robot[ia + 1:]:
                if tuple(sorted((joint[a], joint[b]))) in allowed:
                    pairs.append(Pair(a, b, (self.names[a], self.names[b]), "self"))
        if self.payload_index is not None:
            p = self.payload_index
            for a in robot:
                if (joint[a], -1) in allowed:
                    pairs.append(Pair(a, p, (self.names[a], PAYLOAD), "payload"))
        movers = [i for i in robot if joint[i] != 0]
        movers += [] if self.payload_index is None else [self.payload_index]
        for o in self.obstacle_indices:
            pairs += [Pair(a, o, (self.names[a], self.names[o]), "obstacle") for a in movers]
        return pairs

    def _speed_coefficients(self) -> np.ndarray:
        """A (P, n): a bound on the speed at which pair p's distance changes is |q̇| · A[p].

        A point of a body at most R_j from joint j's origin moves at most |q̇_j| R_j
        because of joint j (revolute; 1 per unit of q̇_j for a prismatic joint), and
        R_j <= the joint offsets from j out to the body plus the body's radius about its
        joint. Only joints below the two bodies' common ancestor move them apart.
        """
        model, gm = self.model, self.geometry_model
        column = {jid: k for k, jid in enumerate(self.chain_ids)}
        offset = np.array([np.linalg.norm(model.jointPlacements[j].translation)
                           for j in range(model.njoints)])
        prismatic = [model.joints[j].shortname().startswith("JointModelP")
                     for j in range(model.njoints)]
        slide = np.zeros(model.njoints)  # farthest a prismatic joint moves its child [m]
        for j in map(int, np.flatnonzero(prismatic)):
            travel = np.abs([model.lowerPositionLimit[model.idx_qs[j]],
                             model.upperPositionLimit[model.idx_qs[j]]])
            slide[j] = np.max(np.where(np.isfinite(travel), travel, 0.0))
        radius = [_object_radius(o) for o in gm.geometryObjects]

        def path(j: int) -> list[int]:
            out = []
            while j > 0:
                out.append(j)
                j = model.parents[j]
            return out

        # per object, for each chain joint out from it to the root: 1 (sliding) or R_j, and
        # whether the joint carries it; a pair's own joints are those carrying one, not both
        value = np.zeros((len(gm.geometryObjects), len(self.chain_ids)))
        carries = np.zeros(value.shape, dtype=bool)
        for o, obj in enumerate(gm.geometryObjects):
            reach = radius[o]
            for j in path(obj.parentJoint):  # from the body inward: R_j grows by each offset
                if j in column:
                    value[o, column[j]] = 1.0 if prismatic[j] else reach
                    carries[o, column[j]] = True
                reach += offset[j] + slide[j]
        a = np.array([p.a for p in self.pairs], dtype=int)
        b = np.array([p.b for p in self.pairs], dtype=int)
        return (value[a] + value[b]) * ~(carries[a] & carries[b])

    # -- evaluation ------------------------------------------------------------------
    def place(self, q: np.ndarray) -> None:
        """Move every object to Pinocchio configuration ``q`` (nq,)."""
        pin.updateGeometryPlacements(self.model, self.data, self.geometry_model,
                                     self.geometry_data, q)

    def distance(self, pair: int) -> float:
        """Signed distance [m] of pair ``pair`` at the last :meth:`place` (< 0: penetration)."""
        return float(pin.computeDistance(self.geometry_model, self.geometry_data, int(pair))
                     .min_distance)

    def witness(self, pair: int) -> np.ndarray:
        """Pair ``pair``'s two nearest (or deepest) points at the last :meth:`place` [m], (2, 3).

        In the robot's base frame.
        """
        result = pin.computeDistance(self.geometry_model, self.geometry_data, int(pair))
        return np.array([result.getNearestPoint1(), result.getNearestPoint2()])

    def distances(self, q: np.ndarray) -> np.ndarray:
        """Signed distances [m] of every pair at configuration ``q`` (nq,), (P,)."""
        pin.computeDistances(self.model, self.data, self.geometry_model, self.geometry_data, q)
        return np.array([r.min_distance for r in self.geometry_data.distanceResults])

    def shapes(self) -> list[tuple[str, str, np.ndarray, int, np.ndarray]]:
        """(name, kind, parameters, parent joint, placement (4, 4)) of every object.

        Kinds and parameters: ``box`` (edge lengths), ``sphere`` (radius), ``capsule`` and
        ``cylinder`` (radius, length), ``halfspace`` (none), ``convex`` (points (k, 3)).
        """
        out = []
        for name, obj in zip(self.names, self.geometry_model.geometryObjects, strict=True):
            out.append((name, *_shape(obj.geometry), obj.parentJoint, obj.placement.homogeneous))
        return out


def _shape(geo) -> tuple[str, np.ndarray]:
    if isinstance(geo, coal.Box):
        return "box", 2 * np.asarray(geo.halfSide)
    if isinstance(geo, coal.Sphere):
        return "sphere", np.array([geo.radius])
    if isinstance(geo, coal.Capsule):
        return "capsule", np.array([geo.radius, 2 * geo.halfLength])
    if isinstance(geo, coal.Cylinder):
        return "cylinder", np.array([geo.radius, 2 * geo.halfLength])
    if isinstance(geo, coal.Halfspace):
        return "halfspace", np.zeros(0)
    if isinstance(geo, coal.ConvexBase):
        return "convex", np.asarray(geo.points())
    return type(geo).__name__.lower(), np.zeros(0)


def _object_radius(obj) -> float:
    """Largest distance [m] from the parent joint's origin to a point of ``obj``."""
    geo = obj.geometry
    if isinstance(geo, coal.Halfspace):
        return 0.0
    centre = obj.placement.act(np.asarray(geo.aabb_center))
    return float(np.linalg.norm(centre) + geo.aabb_radius)


def link_placements(model: pin.Model, q: np.ndarray, links: list[str],
                    extra_frames: tuple[int, ...] = ()) -> np.ndarray:
    """World placements of URDF links, then of frames by id, at configurations q (T, nq).

    Returns:
        (T, len(links) + len(extra_frames), 4, 4).

    Raises:
        ModelError: a link is not a body frame of ``model``.
    """
    data = model.createData()
    ids = []
    for link in links:
        if not model.existFrame(link, pin.FrameType.BODY):
            raise ModelError(f"no link {link!r} in the Pinocchio model")
        ids.append(model.getFrameId(link, pin.FrameType.BODY))
    ids += list(extra_frames)
    out = np.empty((len(q), len(ids), 4, 4))
    for t, x in enumerate(q):
        pin.framesForwardKinematics(model, data, x)
        for k, i in enumerate(ids):
            out[t, k] = data.oMf[i].homogeneous
    return out
