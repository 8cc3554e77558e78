"""Collision checks: against geometry computed by hand, the bundled cell, and the guarantee."""

from __future__ import annotations

import io
import os
import re
import textwrap
from dataclasses import replace
from pathlib import Path

import coal
import numpy as np
import pytest
import trimesh
import yaml
import yourdfpy

import dynsim
from dynsim.data import TASKS_DIR
from dynsim.evaluation.metrics import planned_motion
from dynsim.geometry import check_motion, collision_reasons, min_clearance_m, payload_box
from dynsim.geometry.collisions import collision_scene
from dynsim.geometry.files import resolve_mesh
from dynsim.motion.plan import Motion
from dynsim.rigid import Payload
from dynsim.specs.task import parse_task

_MOTIONS: dict = {}


def default_motion(robot_by_name, name):
    if name not in _MOTIONS:
        robot = robot_by_name(name)
        task = dynsim.load_task("default")
        _MOTIONS[name] = (robot, planned_motion(robot, task)[0], task)  # as evaluated
    return _MOTIONS[name]


def still(robot, q, base=None, payload=None) -> Motion:
    """A motion that holds the configurations q (k, n), 1 s apart, at rest."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    base = np.eye(4) if base is None else base
    zeros = np.zeros_like(q)
    return Motion(robot.name, "still", np.arange(len(q), dtype=float),
                  robot.forward_kinematics(q), q, zeros, zeros, np.ones(len(q)), base,
                  np.array([0, 0, -9.81]), payload, np.zeros(len(q)))


def task_with(obstacles, **extra):
    data = {"name": "cell", "speed_m_s": 0.5, "accel_m_s2": 2.0, "obstacles": obstacles,
            "waypoints": [{"position_m": [0.4, -0.3, 0.3], "rpy_deg": [180, 0, 0]},
                          {"position_m": [0.4, 0.3, 0.3], "rpy_deg": [180, 0, 0]}], **extra}
    return parse_task(data, "cell.yaml")


PLANAR = """\
name: planar3
convention: {convention}
joints:
{rows}
"""
ROW = """\
  - name: j{i}
    type: revolute
    a_m: {a}
    alpha_deg: 0
    d_m: 0.0
    limits: {{lower_deg: -170, upper_deg: 170, velocity_deg_s: 90, effort_N_m: 50}}
    link: {{mass_kg: 1.0, com_m: [{c}, 0, 0], inertia_kg_m2: {{ixx: 0.001, ixy: 0, ixz: 0,
           iyy: 0.01, iyz: 0, izz: 0.01}}, collision_radius_m: {r}}}
"""


def planar_arm(tmp_path, lengths, radius, convention="standard"):
    """A planar arm of revolute joints about parallel z axes: capsules along its links."""
    rows = "".join(ROW.format(i=i + 1, a=a, c=-a / 2, r=radius) for i, a in enumerate(lengths))
    path = tmp_path / f"planar_{convention}.yaml"
    path.write_text(PLANAR.format(rows=rows.rstrip("\n"), convention=convention))
    return dynsim.load_robot(path)


def segment_distance(p0, p1, q0, q1, n=4001):
    """Distance between segments p0p1 and q0q1, by dense sampling (independent of coal)."""
    s = np.linspace(0, 1, n)[:, None]
    a, b = p0 + s * (p1 - p0), q0 + s * (q1 - q0)
    best = np.inf
    for chunk in np.array_split(a, 8):
        best = min(best, np.linalg.norm(chunk[:, None] - b[None], axis=2).min())
    return best


# -- hand-computed geometry --------------------------------------------------------------
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_capsule_against_a_plane_and_a_box(tmp_path, convention):
    # standard DH: row 1's a = 0.3 along x_1 on link 1; modified: row 2's a_1 on link 1
    lengths = [0.3] if convention == "standard" else [0.0, 0.3]
    robot = planar_arm(tmp_path, lengths, 0.04, convention)
    zero = np.zeros(robot.dof)
    task = task_with([{"name": "floor", "plane_z_m": 0.0},
                      {"name": "block", "box_m": [0.2, 0.2, 0.2], "position_m": [0.5, 0, 0.25]}])
    height = 0.25
    base = np.eye(4)
    base[2, 3] = height
    scene = collision_scene(robot, still(robot, [zero], base), task)
    d = {}
    for pair, dist in zip(scene.pairs, scene.distances(robot.pinocchio.to_pin_q(zero)),
                          strict=True):
        d[pair.names[1]] = min(d.get(pair.names[1], np.inf), dist)
    # the link lies along x at the base height: height - radius above the floor; its tip
    # (x = 0.3) faces the block's side (x = 0.4): 0.1 - radius
    assert d["floor"] == pytest.approx(height - 0.04, abs=1e-9)
    assert d["block"] == pytest.approx(0.4 - 0.3 - 0.04, abs=1e-9)
    down = base @ np.diag([1.0, 1, 1, 1])
    down[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # base x axis pointing down
    scene = collision_scene(robot, still(robot, [zero], down), task)
    floor = [k for k, p in enumerate(scene.pairs) if p.names[1] == "floor"]
    d = scene.distances(robot.pinocchio.to_pin_q(zero))[floor].min()
    assert d == pytest.approx(height - 0.3 - 0.04, abs=1e-9)  # the tip, one radius above


def test_self_collision_of_a_dh_arm_matches_the_capsules(tmp_path):
    robot = planar_arm(tmp_path, [0.3, 0.3, 0.3], 0.03)
    q = np.radians([0.0, 150.0, 150.0])  # link 3 folded back across link 1
    task = task_with([])
    result = check_motion(robot, still(robot, [np.zeros(3), q]), task)
    (contact,) = result.contacts
    assert set(contact.bodies) == {"link1", "link3"} and contact.kind == "self"
    angles = np.cumsum(q)
    joints = np.vstack([[0, 0, 0], np.cumsum(0.3 * np.column_stack(
        [np.cos(angles), np.sin(angles), np.zeros(3)]), axis=0)])
    gap = segment_distance(joints[0], joints[1], joints[2], joints[3])
    assert contact.penetration_m == pytest.approx(2 * 0.03 - gap, abs=2e-4)
    assert contact.time_s == pytest.approx(1.0)
    straight = check_motion(robot, still(robot, [np.zeros(3)]), task)
    assert straight.collision_free and straight.min_clearance_m == pytest.approx(0.3 - 0.06)


def test_self_collision_of_a_urdf_robot_matches_its_hulls(robot_by_name):
    robot = robot_by_name("ur5")
    q = np.array([-0.1, -2.36, 3.07, -2.28, -1.57, -1.67])  # wrist folded onto the upper arm
    task = task_with([])
    result = check_motion(robot, still(robot, [q]), task)
    bodies = {c.bodies for c in result.contacts if c.kind == "self"}
    assert ("upper_arm_link", "wrist_1_link") in bodies
    # a second opinion: yourdfpy's FK and trimesh's hulls, no Pinocchio, no coal
    urdf = yourdfpy.URDF.load(str(robot.urdf_path), load_meshes=False,
                              load_collision_meshes=False, build_scene_graph=True)
    urdf.update_cfg(dict(zip(robot.joint_names, q, strict=True)))

    def hull(link):
        (col,) = urdf.link_map[link].collisions
        mesh = trimesh.load(resolve_mesh(col.geometry.mesh.filename, robot.urdf_path),
                            force="mesh")
        return mesh.convex_hull.apply_transform(urdf.get_transform(link))

    upper, wrist = hull("upper_arm_link"), hull("wrist_1_link")
    assert upper.contains(wrist.vertices).any() or wrist.contains(upper.vertices).any()


def test_payload_box_has_the_payload_inertia():
    m, (a, b, c) = 2.0, (0.2, 0.15, 0.1)
    inertia = m / 12 * np.diag([b**2 + c**2, a**2 + c**2, a**2 + b**2])
    size, pose = payload_box(Payload(m, (0, 0, 0.06), inertia))
    assert np.allclose(np.sort(size), np.sort([a, b, c]))
    assert np.allclose(pose[:3, 3], [0, 0, 0.06])
    assert payload_box(Payload(2.0)) is None and payload_box(None) is None  # a point mass


# -- the bundled cell ---------------------------------------------------------------------
@pytest.mark.parametrize("name", ["ur5", "ur10", "puma560", "panda"])
def test_default_task_is_collision_free(robot_by_name, name):
    robot, motion, task = default_motion(robot_by_name, name)
    result = check_motion(robot, motion, task)
    assert result.collision_free and collision_reasons(robot, motion, task) == []
    assert 0 < result.min_clearance_m == min_clearance_m(robot, motion, task)
    assert result.pairs > 0 and result.evaluations < result.pairs * result.samples
    if name in ("ur5", "puma560"):  # the task puts the tray 5 mm under the carton at the pick
        assert result.min_clearance_m == pytest.approx(0.005, abs=1e-4)  # YAML: 0.1 mm steps
        assert set(result.closest[0]) == {"payload", "tray"}


def test_the_evaluation_takes_a_collision_free_branch_where_the_nearest_collides(
        robot_by_name):
    robot, chosen, task = default_motion(robot_by_name, "ur5")
    nearest = dynsim.plan(robot, task)  # UR5: the start nearest mid-range puts the arm in the table
    contacts = check_motion(robot, nearest, task).contacts
    assert contacts and {"upper_arm_link", "table"} <= set(contacts[0].bodies)
    assert check_motion(robot, chosen, task).collision_free
    assert np.abs(chosen.q[0] - nearest.q[0]).max() > 0.5  # another IK solution ...
    assert np.allclose(robot.forward_kinematics(chosen.q), nearest.poses, atol=1e-9)  # same path
    ev = dynsim.evaluate(robot, task, base=task.base_for("ur5"))
    assert ev.feasible and np.array_equal(ev.motion.q, chosen.q)
    blind = dynsim.evaluate(robot, task, base=task.base_for("ur5"), collisions=False)
    assert np.array_equal(blind.motion.q, nearest.q)  # without collisions: the nearest branch


def test_giving_up_at_a_contact_drops_only_motions_with_a_sample_in_contact(robot_by_name):
    robot, chosen, task = default_motion(robot_by_name, "ur5")
    nearest = dynsim.plan(robot, task)  # its upper arm goes through the table (test above)
    assert check_motion(robot, nearest, task, give_up_at_contact=True) is None
    assert not check_motion(robot, nearest, task).collision_free  # measured in full on request
    fresh = replace(chosen, t=chosen.t.copy())  # the same motion, not yet checked
    quick = check_motion(robot, fresh, task, give_up_at_contact=True)
    full = check_motion(robot, chosen, task)
    assert quick.collision_free and quick.min_clearance_m == full.min_clearance_m
    assert (quick.evaluations, quick.closest) == (full.evaluations, full.closest)


def test_the_collision_matrix_kept_on_disk_is_the_one_sampled(robot_by_name, tmp_path,
                                                               monkeypatch):
    from dynsim.geometry import collision_pinocchio_backend as backend

    robot, motion, task = default_motion(robot_by_name, "ur5")
    monkeypatch.setenv("DYNSIM_CACHE", str(tmp_path))
    monkeypatch.setattr(backend, "_ALLOWED", {})
    sampled = [p.names for p in collision_scene(robot, motion, task).pairs]  # sampled, stored
    (stored,) = (tmp_path / "collision_pairs").glob("*.npz")
    good = stored.read_bytes()
    monkeypatch.setattr(backend, "_ALLOWED", {})
    with monkeypatch.context() as m:  # from the disk alone: nothing is sampled
        m.setattr(backend, "allowed_body_pairs", lambda *a: pytest.fail("sampled again"))
        assert [p.names for p in collision_scene(robot, motion, task).pairs] == sampled
    with np.load(stored) as data:
        edited = io.BytesIO()  # well formed, one pair more, the seal kept: not trusted
        np.savez(edited, pairs=np.vstack([data["pairs"], [[1, 2]]]), seal=data["seal"])
    for junk in (b"", b"not an archive", good[: len(good) // 2], edited.getvalue()):
        stored.write_bytes(junk)  # such an entry is sampled again, and written again
        monkeypatch.setattr(backend, "_ALLOWED", {})
        assert [p.names for p in collision_scene(robot, motion, task).pairs] == sampled
        assert stored.read_bytes() == good
    monkeypatch.setattr(backend, "_ALLOWED", {})
    larger = replace(motion, payload=replace(motion.payload,
                                             inertia=4.0 * motion.payload.inertia_matrix))
    collision_scene(robot, larger, task)  # a payload box twice the size: another matrix
    assert len(list((tmp_path / "collision_pairs").glob("*.npz"))) == 2


def test_a_changed_mesh_file_is_another_collision_geometry(robot_by_name, tmp_path):
    """The matrices on disk are keyed by the geometry's source: the URDF and every mesh
    file it uses, with their sizes and modification times."""
    from dynsim.geometry import collision_pinocchio_backend as backend
    from dynsim.geometry.files import package_roots

    urdf = robot_by_name("ur5").urdf_path
    roots = tuple(map(str, package_roots(str(urdf))))
    text = urdf.read_text()
    meshes = sorted(set(re.findall(r'filename="(package://[^"]+/collision/[^"]+)"', text)))
    copy = tmp_path / "ur5.urdf"
    for uri in meshes:
        source = resolve_mesh(uri, urdf)
        (tmp_path / Path(source).name).write_bytes(Path(source).read_bytes())
        text = text.replace(uri, str(tmp_path / Path(source).name))
    copy.write_text(text)
    first = backend.robot_geometry(str(copy), roots).source
    assert all(str(tmp_path / Path(uri).name) in first for uri in meshes)
    mesh = tmp_path / Path(meshes[2]).name
    os.utime(mesh, ns=(mesh.stat().st_atime_ns, mesh.stat().st_mtime_ns + 10**9))
    backend.robot_geometry.cache_clear()
    assert backend.robot_geometry(str(copy), roots).source != first


def test_a_box_on_a_straight_segment_makes_the_ur5_infeasible(robot_by_name):
    robot = robot_by_name("ur5")
    clear = task_with([])
    blocked = task_with([{"name": "crate", "box_m": [0.1, 0.1, 0.1],
                          "position_m": [0.4, 0.0, 0.3]}])
    motion = dynsim.plan(robot, clear)
    assert check_motion(robot, motion, clear).collision_free
    (reason, *_) = collision_reasons(robot, motion, blocked)
    assert reason["kind"] == "collision" and "crate" in reason["message"]
    inside = np.abs(motion.poses[:, 1, 3]) < 0.05  # the flange origin inside the crate
    assert motion.t[inside].min() <= reason["time_s"] <= motion.t[inside].max()
    assert reason["value"] > 0.04  # the flange passes the crate's centre, 50 mm deep
    contact = check_motion(robot, motion, blocked).contacts[0]
    assert np.all(np.abs(np.array(contact.point_m) - [0.4, 0.0, 0.3]) <= 0.05)  # in the crate
    # the same motion without the samples in contact: the check between samples finds it
    hit = check_motion(robot, motion, blocked).contacts[0]
    keep = (motion.t < hit.start_s) | (motion.t > hit.end_s)
    gap = replace(motion, t=motion.t[keep], q=motion.q[keep], qd=motion.qd[keep],
                  qdd=motion.qdd[keep], poses=motion.poses[keep])
    coarse = check_motion(robot, gap, blocked)
    assert not coarse.collision_free and coarse.contacts[0].bodies[1] == "crate"
    assert hit.start_s <= coarse.contacts[0].time_s <= hit.end_s


def test_obstacles_are_validated(tmp_path):
    data = yaml.safe_load((TASKS_DIR / "default.yaml").read_text())
    for obstacles, field in [([{"name": "a", "box_m": [1, 1, 0], "position_m": [0, 0, 0]}],
                              "obstacles[0].box_m[2]"),
                             ([{"name": "a", "plane_z_m": 0, "box_m": [1, 1, 1]}], "obstacles[0]"),
                             ([{"name": "a", "plane_z_m": 0}, {"name": "a", "plane_z_m": 1}],
                              "obstacles[1].name"),
                             ([{"name": "a", "plane_z_m": "low"}], "obstacles[0].plane_z_m")]:
        with pytest.raises(dynsim.DynsimError) as err:
            parse_task({**data, "obstacles": obstacles}, "t.yaml")
        assert str(err.value).startswith(f"t.yaml: {field}:")
    bad = tmp_path / "bad.yaml"
    bad.write_text(textwrap.dedent("""\
        name: x
        speed_m_s: 0.5
        accel_m_s2: 2
        waypoints: [{position_m: [0.4, 0, 0.3]}, {position_m: [0.4, 0.1, 0.3]}]
        obstacles: [{name: pallet, box_m: [1, 1]}]
        """))
    from dynsim.cli import main

    assert main(["motion", "ur5", str(bad), "--out", str(tmp_path / "o")]) == 2


@pytest.mark.parametrize("name", ["ur5", "stanford_arm"])
def test_the_speed_bound_holds_between_samples(robot_by_name, name):
    """Every pair's distance changes between two samples by no more than the bound allows."""
    robot, task = robot_by_name(name), dynsim.load_task("default")
    motion = dynsim.plan(robot, task) if name != "ur5" else default_motion(robot_by_name,
                                                                          name)[1]
    scene = collision_scene(robot, motion, task)
    d = np.array([scene.distances(q) for q in robot.pinocchio.to_pin_q(motion.q)])
    travel = np.abs(np.diff(motion.q, axis=0))  # the joint path between samples: a line
    bound = travel @ scene.speed_coefficients.T
    tol = 2 * coal.DistanceRequest().gjk_tolerance  # each end's distance is GJK's, to 1e-6 m
    assert np.all(np.abs(np.diff(d, axis=0)) <= bound + tol)
    assert np.abs(np.diff(d, axis=0)).max() > 0.1 * bound.max()  # within 10x: not vacuous


def test_link_placements_pick_links_over_joints_of_the_same_name(robot_by_name):
    from dynsim.geometry.collision_pinocchio_backend import link_placements

    robot = robot_by_name("z1")  # its link and joint "gripperStator" share a name
    q = robot.mid_range
    (pose,) = link_placements(robot.pinocchio.model, robot.pinocchio.to_pin_q(q[None]),
                              [robot.tool_frame])[0]
    assert np.allclose(pose @ robot.tool, robot.forward_kinematics(q), atol=1e-9)
