"""A robot doing its job in 3-D: a self-contained HTML page that plays the motion.

The scene is meshcat's (the three.js viewer Pinocchio's MeshcatVisualizer drives): the
robot's visual meshes, read with yourdfpy and trimesh (a DH arm's visuals are its
collision capsules), the task's obstacles, the payload, the path of the TCP (the
flange's, without a task tool) and the waypoints, a red ball where each contact is
deepest, and one animation clip with play, pause, reset and a time slider. meshcat's
drawing commands are recorded without its server (the page is what
``meshcat.Visualizer().static_html()`` would give, with the viewer's JavaScript and every
mesh embedded), so the page opens in a browser with no network and no server.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import zipfile
from functools import cache
from pathlib import Path

import meshcat
import meshcat.geometry as mg
import msgpack
import numpy as np
import trimesh
import umsgpack
import yourdfpy
from meshcat.animation import Animation

from dynsim._io import atomic_write_bytes, atomic_write_text, file_stamp
from dynsim.compile import cache_dir
from dynsim.errors import ModelError
from dynsim.geometry import collision_pinocchio_backend as backend
from dynsim.geometry.bodies import payload_box
from dynsim.geometry.collisions import check_motion
from dynsim.geometry.files import resolve_mesh
from dynsim.geometry.pages import viewer_page
from dynsim.motion.plan import Motion
from dynsim.serial.robot import Robot
from dynsim.spatial import matrix_to_quaternion
from dynsim.specs.task import Task

#: Frames per second of the animation clip.
FPS = 30

#: Colours (0xRRGGBB) of what is not the robot's own.
COLOURS = {"obstacle": 0x8C9BAB, "halfspace": 0xD8DCE0, "payload": 0xC8A165,
           "path": 0xD62728, "waypoint": 0x1F77B4, "robot": 0xB0B0B0, "contact": 0xFF0000}

#: Half-width [m] of the square drawn for a half-space.
PLANE_HALF_WIDTH = 1.5


class _Recorder:
    """Stands in for meshcat's server connection: keeps each command's msgpack bytes.

    Packed by msgpack's C extension, byte for byte what meshcat's pure-Python umsgpack
    gives (its typed arrays are msgpack extension types), ~13 times faster.
    """

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command) -> None:
        self.commands.append(msgpack.packb(command.lower(), default=_extension))


def _extension(value):
    """Meshcat's umsgpack extension objects (typed arrays) as msgpack's."""
    if isinstance(value, umsgpack.Ext):
        return msgpack.ExtType(value.type, value.data)
    raise TypeError(f"cannot pack {type(value).__name__}")


def animation_html(robot: Robot, motion: Motion, task: Task, fps: int = FPS) -> str:
    """The page showing ``robot`` doing ``motion`` in ``task``'s cell (see module doc)."""
    recorder = _Recorder()
    vis = meshcat.Visualizer(window=recorder)
    links = _draw_robot(vis["robot"], robot)
    frames = np.arange(0.0, motion.duration + 0.5 / fps, 1.0 / fps)
    q = np.column_stack([np.interp(frames, motion.t, motion.q[:, j])
                         for j in range(robot.dof)])
    q_pin = robot.pinocchio.to_pin_q(q)
    poses = motion.base @ backend.link_placements(robot.pinocchio.model, q_pin, links,
                                                  (robot.pinocchio.frame_id,))
    box = payload_box(motion.payload)
    if box is not None:
        vis["robot"]["payload"]["box"].set_object(mg.Box(list(box[0])),
                                                  mg.MeshPhongMaterial(color=COLOURS["payload"]))
        vis["robot"]["payload"]["box"].set_transform(box[1])
    _draw_cell(vis["cell"], motion, task)
    for i, contact in enumerate(check_motion(robot, motion, task).contacts):
        where = np.eye(4)
        where[:3, 3] = (motion.base @ np.r_[contact.point_m, 1.0])[:3]
        vis["contacts"][f"c{i}"].set_object(mg.Sphere(0.02),
                                            mg.MeshPhongMaterial(color=COLOURS["contact"]))
        vis["contacts"][f"c{i}"].set_transform(where)
    animation = Animation(default_framerate=fps)
    position = poses[..., :3, 3].tolist()
    w_xyz = matrix_to_quaternion(poses[..., :3, :3])
    quaternion = np.concatenate([w_xyz[..., 1:], w_xyz[..., :1]], axis=-1).tolist()  # x y z w
    nodes = [("robot", link) for link in links]
    nodes += [("robot", "payload")] if box is not None else []
    for i in range(len(frames)):
        with animation.at_frame(vis, i) as frame:
            for k, (group, node) in enumerate(nodes):
                frame[group][node].set_property("position", "vector3", position[i][k])
                frame[group][node].set_property("quaternion", "quaternion", quaternion[i][k])
    vis.set_animation(animation, play=True, repetitions=0)
    extent = max(1.0, float(np.abs(poses[:, :, :3, 3]).max()))
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [1.6 * extent, 1.1 * extent, 1.6 * extent])  # three.js axes: y up
    title = f"{robot.name} on {task.name}"
    facts = [f"cycle {motion.duration:.2f} s ({len(motion.t)} samples), "
             f"{len(task.obstacles)} obstacle(s): {_clearance(robot, motion, task)}",
             "drag to orbit, scroll to zoom; Open Controls → Animations: play, pause, reset, "
             "time (the slider)"]
    return viewer_page(title, task.description, facts, recorder.commands)


def _clearance(robot: Robot, motion: Motion, task: Task) -> str:
    """The collision check's verdict in a few words."""
    result = check_motion(robot, motion, task)
    if result.contacts:
        return "; ".join(c.message() for c in result.contacts)
    if result.closest is None:
        return "nothing to check for collisions"
    (a, b), when = result.closest
    return (f"collision-free, closest approach {result.min_clearance_m * 1e3:.1f} mm "
            f"({a} to {b}, t = {when:.2f} s)")


def write_animation(robot: Robot, motion: Motion, task: Task, path: str | Path) -> Path:
    """Write :func:`animation_html` to ``path`` (atomically); returns the path."""
    return atomic_write_text(path, animation_html(robot, motion, task))


def _draw_robot(vis, robot: Robot) -> list[str]:
    """Set every link's visual meshes under ``vis[link]``; returns the links drawn."""
    urdf = yourdfpy.URDF.load(str(robot.urdf_path), load_meshes=False, build_scene_graph=False,
                              load_collision_meshes=False)
    drawn = []
    for name, link in urdf.link_map.items():
        k = 0
        for visual in link.visuals:
            origin = np.eye(4) if visual.origin is None else np.asarray(visual.origin)
            colour = _urdf_colour(visual, urdf)
            for mesh, rgb in _visual_meshes(visual.geometry, robot.urdf_path, colour):
                node = vis[name][f"visual{k}"]
                node.set_object(mg.TriangularMeshGeometry(mesh.vertices, mesh.faces),
                                mg.MeshPhongMaterial(color=rgb))
                node.set_transform(origin)
                k += 1
        if k:
            drawn.append(name)
    return drawn


def _urdf_colour(visual, urdf) -> int | None:
    material = visual.material
    named = {m.name: m for m in urdf.robot.materials}
    if material is not None and material.color is None and material.name in named:
        material = named[material.name]
    if material is None or material.color is None:
        return None
    return _hex(material.color.rgba)


def _hex(rgba) -> int:
    r, g, b = (np.clip(np.asarray(rgba, dtype=float)[:3], 0, 1) * 255).round().astype(int)
    return int(r) << 16 | int(g) << 8 | int(b)


def _visual_meshes(geometry, urdf: Path, colour: int | None) -> list[tuple[trimesh.Trimesh, int]]:
    """A URDF visual geometry as triangle meshes with their colours."""
    fallback = COLOURS["robot"] if colour is None else colour
    if geometry.box is not None:
        return [(trimesh.creation.box(extents=geometry.box.size), fallback)]
    if geometry.cylinder is not None:
        return [(trimesh.creation.cylinder(radius=geometry.cylinder.radius,
                                           height=geometry.cylinder.length), fallback)]
    if geometry.sphere is not None:
        return [(trimesh.creation.icosphere(subdivisions=2, radius=geometry.sphere.radius),
                 fallback)]
    if geometry.mesh is None:
        return []
    scale = np.ones(3) if geometry.mesh.scale is None else np.broadcast_to(
        np.asarray(geometry.mesh.scale, dtype=float), (3,))
    out = []
    for mesh, rgb in _mesh_file(str(resolve_mesh(geometry.mesh.filename, urdf))):
        scaled = mesh.copy()
        scaled.apply_scale(scale)
        out.append((scaled, rgb if colour is None else colour))
    return out


#: Version of the mesh cache's files (bump it when what is stored changes).
MESH_CACHE_VERSION = 1


@cache
def _mesh_file(path: str) -> tuple[tuple[trimesh.Trimesh, int], ...]:
    """The meshes of a mesh file, in its own frame, merged by colour.

    Cached per file in this process, and on disk under ``<cache>/meshes`` (the folder of
    :func:`dynsim.compile.cache_dir`) keyed by the file's path, size and modification
    time: reading a COLLADA file and merging its vertices takes most of a page's time. An
    unreadable cache entry is computed again.
    """
    key = hashlib.sha256(f"{MESH_CACHE_VERSION}|{file_stamp(path)}".encode()).hexdigest()[:20]
    stored = cache_dir() / "meshes" / f"{key}.npz"
    try:
        with np.load(stored, allow_pickle=False) as data:
            return tuple((trimesh.Trimesh(data[f"v{i}"], data[f"f{i}"], process=False),
                          int(data["rgb"][i])) for i in range(len(data["rgb"])))
    except (OSError, ValueError, KeyError, zipfile.BadZipFile):  # none yet, or unreadable
        pass
    out = _read_mesh_file(path)
    buffer = io.BytesIO()
    arrays = {f"{kind}{i}": getattr(mesh, name) for i, (mesh, _) in enumerate(out)
              for kind, name in (("v", "vertices"), ("f", "faces"))}
    np.savez(buffer, rgb=np.array([rgb for _, rgb in out], dtype=np.int64), **arrays)
    with contextlib.suppress(OSError):  # a read-only cache only costs time
        stored.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(stored, buffer.getvalue())
    return out


def _read_mesh_file(path: str) -> tuple[tuple[trimesh.Trimesh, int], ...]:
    """The meshes of a mesh file, read with trimesh and merged by colour."""
    try:
        scene = trimesh.load(path, force="scene")
    except (OSError, ValueError) as err:
        raise ModelError(f"{path}: cannot read the mesh ({err})") from err
    groups: dict[int, list[trimesh.Trimesh]] = {}
    for mesh in scene.dump():
        groups.setdefault(_mesh_colour(mesh), []).append(mesh)
    out = []
    for rgb, meshes in groups.items():
        mesh = trimesh.util.concatenate(meshes)
        mesh.merge_vertices()  # collada repeats each vertex per face: ~5x fewer to embed
        out.append((mesh, rgb))
    return tuple(out)


def _mesh_colour(mesh: trimesh.Trimesh) -> int:
    material = getattr(mesh.visual, "material", None)
    rgba = getattr(material, "main_color", None)
    if rgba is None and mesh.visual.kind in ("face", "vertex"):
        rgba = mesh.visual.main_color
    return COLOURS["robot"] if rgba is None else _hex(np.asarray(rgba, dtype=float) / 255.0)


def _draw_cell(vis, motion: Motion, task: Task) -> None:
    """Obstacles, the TCP's path and the waypoints (TCP poses), in the cell frame."""
    for obstacle in task.obstacles:
        node = vis["obstacles"][obstacle.name]
        if obstacle.kind == "box":
            node.set_object(mg.Box(list(obstacle.size)),
                            mg.MeshPhongMaterial(color=COLOURS["obstacle"], opacity=0.7))
            node.set_transform(obstacle.pose)
        else:  # the half-space's boundary, as a thin slab just below it
            centre = np.r_[motion.base[:2, 3], obstacle.height - 0.005]
            pose = np.eye(4)
            pose[:3, 3] = centre
            node.set_object(mg.Box([2 * PLANE_HALF_WIDTH, 2 * PLANE_HALF_WIDTH, 0.01]),
                            mg.MeshPhongMaterial(color=COLOURS["halfspace"], opacity=0.6))
            node.set_transform(pose)
    path = (motion.base @ motion.poses @ task.tool)[:, :3, 3]
    vis["path"].set_object(mg.Line(mg.PointsGeometry(path.T.astype(np.float32)),
                                   mg.LineBasicMaterial(color=COLOURS["path"])))
    for i, pose in enumerate(task.waypoints):
        node = vis["waypoints"][f"w{i}"]
        node.set_object(mg.Sphere(0.012), mg.MeshPhongMaterial(color=COLOURS["waypoint"]))
        node.set_transform(pose)
