"""Sampled Cartesian paths: analytic twist/accel vs finite differences, waypoints, time scaling."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import dynsim
from dynsim.motion.cartesian import CartesianPath, cartesian_path
from dynsim.spatial import inverse, log3, pose_to_matrix, rotation_error
from dynsim.specs.task import Task, load_task


def make_task(rpys_deg, positions, **kw) -> Task:
    wp = np.stack([pose_to_matrix(p, np.radians(r)) for p, r in zip(positions, rpys_deg,
                                                                      strict=True)])
    kw = {"speed": 0.5, "accel": 2.0, "angular_speed": math.radians(90),
          "angular_accel": math.radians(360), "sample_period": 0.002} | kw
    return Task(name="test", waypoints=wp, **kw)


# swing + twist, pure rotation about the approach, approach reversed, pure translation
MIXED = dict(
    positions=[[0.4, -0.2, 0.3], [0.5, 0.3, 0.2], [0.5, 0.3, 0.2], [0.3, 0.3, 0.4],
               [0.6, 0.0, 0.4]],
    rpys_deg=[[180, 0, 0], [150, 20, 60], [150, 20, 150], [-30, -20, 150], [-30, -20, 150]],
)
# a gripper's TCP 0.15 m out and off-axis, turned: the waypoints are its poses
TOOL = pose_to_matrix([0.04, -0.03, 0.15], np.radians([15, -25, 40]))
TASKS = {
    "default": load_task("default"),
    "bench_top": load_task("bench_top"),
    "mixed_trapezoidal": make_task(**MIXED, dwell=np.array([0, 0.1, 0, 0.2, 0])),
    "mixed_quintic": make_task(**MIXED, profile="quintic"),
    "mixed_tool": make_task(**MIXED, dwell=np.array([0, 0.1, 0, 0.2, 0]), tool=TOOL),
}
PATHS = {name: cartesian_path(task) for name, task in TASKS.items()}
# second differences need a finer step for an O(h²) error far below the tolerance
FINE = {name: cartesian_path(dataclasses.replace(task, sample_period=2e-4))
        for name, task in TASKS.items()}


def interior(path: CartesianPath) -> np.ndarray:
    """Samples whose two neighbours lie on the same moving segment, at distinct times."""
    seg, rest, t = path.segment, path.at_rest, path.t
    same = (seg[:-2] == seg[2:]) & ~rest[:-2] & ~rest[2:] & ~rest[1:-1] \
        & (t[2:] > t[1:-1]) & (t[1:-1] > t[:-2])
    return np.flatnonzero(same) + 1


@pytest.mark.parametrize("name", PATHS)
def test_twist_matches_finite_differences_of_poses(name):
    path, task = PATHS[name], TASKS[name]
    i = interior(path)
    h = path.t[i + 1] - path.t[i - 1]
    v_fd = (path.poses[i + 1, :3, 3] - path.poses[i - 1, :3, 3]) / h[:, None]
    rot = path.poses[:, :3, :3]
    w_fd = log3(rot[i + 1] @ np.swapaxes(rot[i - 1], 1, 2)) / h[:, None]
    # central differences: O(h²) on smooth stretches, <= (peak accel) h / 4 across a switch
    dt = h.max() / 2
    a_peak = np.linalg.norm(path.accel[:, :3], axis=1).max()
    al_peak = np.linalg.norm(path.accel[:, 3:], axis=1).max()
    assert np.abs(v_fd - path.twist[i, :3]).max() <= a_peak * dt / 2 + 1e-12
    assert np.abs(w_fd - path.twist[i, 3:]).max() <= al_peak * dt / 2 + 1e-9
    assert len(i) > 0.9 * len(path.t) - 2 * task.dwell.sum() / task.sample_period


@pytest.mark.parametrize("name", PATHS)
def test_accel_matches_finite_differences_of_twist(name):
    path = FINE[name]
    i = interior(path)
    h = path.t[i + 1] - path.t[i - 1]
    a_fd = (path.twist[i + 1] - path.twist[i - 1]) / h[:, None]
    err = np.abs(a_fd - path.accel[i]).max(axis=1)
    scale = np.abs(path.accel).max()
    good = err < 1e-4 * scale
    # only windows across a trapezoid phase switch (<= 2 switches x 2 windows per segment) differ
    n_segments = len(np.unique(path.segment[i]))
    assert (~good).sum() <= (0 if TASKS[name].profile == "quintic" else 4 * n_segments)
    # and there the difference quotient lies between the accelerations on either side
    for j in i[~good]:
        lo = np.minimum(path.accel[j - 1], path.accel[j + 1]) - 1e-4 * scale
        hi = np.maximum(path.accel[j - 1], path.accel[j + 1]) + 1e-4 * scale
        q = (path.twist[j + 1] - path.twist[j - 1]) / (path.t[j + 1] - path.t[j - 1])
        assert np.all((lo <= q) & (q <= hi))


@pytest.mark.parametrize("name", PATHS)
def test_waypoints_hit_exactly_at_their_times(name):
    path, task = PATHS[name].tcp(), TASKS[name]
    steps = np.diff(path.t)
    assert path.t[0] == 0.0 and np.all(steps >= 0)
    assert steps.max() <= task.sample_period * (1 + 1e-12)
    # a time repeats only at a phase switch: same pose and twist, the two one-sided accels
    k = np.flatnonzero(steps == 0)
    assert np.all(np.diff(k) > 1), "a switch is sampled twice, not more"
    assert np.all(np.abs(path.poses[k] - path.poses[k + 1]) < 1e-12)
    assert np.all(np.abs(path.twist[k] - path.twist[k + 1]) < 1e-12)
    assert np.all(np.abs(path.rdd[k] - path.rdd[k + 1]) > 0)
    assert len(path.waypoint_times) == len(task.waypoints) * task.cycles
    for wid, tw in zip(path.waypoint_ids, path.waypoint_times, strict=True):
        k = np.flatnonzero(path.t == tw)
        assert len(k) >= 1, "every arrival time is a sample"
        assert np.abs(path.poses[k[0]] - task.waypoints[wid]).max() < 1e-12
        assert np.abs(path.twist[k[0]]).max() < 1e-12
    ends = path.segment_times[:, 1]
    assert np.all(np.isin(ends, path.t))


@pytest.mark.parametrize("name", PATHS)
def test_limits_and_shortest_duration(name):
    path, task = PATHS[name].tcp(), TASKS[name]
    speed = np.linalg.norm(path.twist[:, :3], axis=1)
    omega = np.linalg.norm(path.twist[:, 3:], axis=1)
    assert speed.max() <= task.speed * (1 + 1e-12)
    assert omega.max() <= task.angular_speed * (1 + 1e-12)
    assert np.linalg.norm(path.accel[:, :3], axis=1).max() <= task.accel * (1 + 1e-12)
    for j, drive in enumerate(path.drives):
        on = (path.segment == j) & ~path.at_rest
        if not on.any():
            assert drive.length < 1e-12 and drive.angle < 1e-12
            continue
        # r̈ = twist · tangent: tangential linear and angular accelerations
        v_r = drive.velocity(path.r[on])
        rdd = np.einsum("ij,ij->i", path.accel[on], v_r) / np.einsum("ij,ij->i", v_r, v_r)
        lin, ang = np.abs(rdd) * drive.length, np.abs(rdd) * drive.angle
        assert lin.max() <= task.accel * (1 + 1e-9) and ang.max() <= task.angular_accel * (1 + 1e-9)
        binding = max(lin.max() / task.accel, ang.max() / task.angular_accel)
        if task.profile == "trapezoidal":  # the trapezoid always accelerates at its r-limit
            assert math.isclose(binding, 1.0, rel_tol=1e-9)


def test_pure_rotation_segment_moves():
    task = make_task(positions=[[0.4, 0, 0.3]] * 2, rpys_deg=[[180, 0, 0], [180, 0, 180]])
    path = cartesian_path(task)
    assert np.abs(path.twist[:, :3]).max() == 0.0
    expected = math.pi / task.angular_speed + task.angular_speed / task.angular_accel
    assert math.isclose(path.duration, expected, rel_tol=1e-12)
    assert math.isclose(np.linalg.norm(path.twist[:, 3:], axis=1).max(), task.angular_speed)
    assert rotation_error(path.poses[-1, :3, :3], task.waypoints[1, :3, :3]) < 1e-12


def test_dwell_samples_are_at_rest():
    path, task = PATHS["mixed_trapezoidal"], TASKS["mixed_trapezoidal"]
    rest = path.at_rest
    assert np.all(path.twist[rest] == 0) and np.all(path.accel[rest] == 0)
    dwell_time = np.diff(path.t)[rest[1:]].sum()
    assert math.isclose(dwell_time, task.dwell.sum(), rel_tol=1e-12)
    # identical consecutive poses would give an empty segment: none here, all move
    assert np.all(path.segment_times[:, 1] > path.segment_times[:, 0])


def test_time_scale_is_exact():
    base = PATHS["mixed_trapezoidal"]
    k = 1.7
    slow = cartesian_path(TASKS["mixed_trapezoidal"], time_scale=k)
    assert np.array_equal(slow.poses, base.poses)
    assert np.allclose(slow.t, k * base.t, rtol=1e-15, atol=0)
    assert np.allclose(slow.twist, base.twist / k, rtol=1e-15, atol=0)
    assert np.allclose(slow.accel, base.accel / k**2, rtol=1e-15, atol=0)
    assert np.allclose(slow.segment_times, k * base.segment_times, rtol=1e-15, atol=0)
    assert math.isclose(slow.duration, k * base.duration) and slow.time_scale == k
    # independent check: the scaled twist still matches its own poses
    i = interior(slow)
    h = slow.t[i + 1] - slow.t[i - 1]
    v_fd = (slow.poses[i + 1, :3, 3] - slow.poses[i - 1, :3, 3]) / h[:, None]
    a_peak = np.linalg.norm(slow.accel[:, :3], axis=1).max()
    assert np.abs(v_fd - slow.twist[i, :3]).max() <= a_peak * h.max() / 4 + 1e-12
    with pytest.raises(dynsim.ShapeError):
        base.time_scaled(0.0)


def test_cycles_repeat_and_closed_loops_add_no_return_segment():
    one = PATHS["default"]
    task = TASKS["default"]
    two = cartesian_path(dataclasses.replace(task, cycles=2))
    assert math.isclose(two.duration, 2 * one.duration, rel_tol=1e-12)
    assert len(two.drives) == 2 * len(one.drives) + 1
    ret = two.segment_times[len(one.drives)]
    assert ret[0] == ret[1]  # the final-to-first segment is empty
    open_task = make_task(**MIXED, cycles=2)
    p1, p2 = cartesian_path(make_task(**MIXED)), cartesian_path(open_task)
    assert p2.duration > 2 * p1.duration  # a real return move joins the cycles


def test_in_frame_expresses_the_same_motion():
    path = PATHS["mixed_quintic"]
    base = pose_to_matrix([0.2, -0.1, 0.05], np.radians([5, -10, 60]))
    local = path.in_frame(base)
    assert np.abs(local.poses - inverse(base) @ path.poses).max() < 1e-12
    for a, b in ((local.twist, path.twist), (local.accel, path.accel)):
        assert np.allclose(np.linalg.norm(a[:, :3], axis=1), np.linalg.norm(b[:, :3], axis=1))
        assert np.allclose(np.linalg.norm(a[:, 3:], axis=1), np.linalg.norm(b[:, 3:], axis=1))
    i = interior(local)
    h = local.t[i + 1] - local.t[i - 1]
    w_fd = log3(local.poses[i + 1, :3, :3] @ np.swapaxes(local.poses[i - 1, :3, :3], 1, 2))
    assert np.abs(w_fd / h[:, None] - local.twist[i, 3:]).max() < 1e-5
    assert np.isclose(local.drives[0].phi, path.drives[0].phi)
    with pytest.raises(dynsim.ShapeError, match="frame"):
        path.in_frame(np.diag([2.0, 1, 1, 1]))


def test_all_same_waypoints_give_one_sample_and_exports():
    task = make_task(positions=[[0.4, 0, 0.3]] * 3, rpys_deg=[[180, 0, 0]] * 3)
    path = dynsim.cartesian_path(task)
    assert path.t.shape == (1,) and path.duration == 0.0
    assert isinstance(path, dynsim.CartesianPath)
    with pytest.raises(ValueError):
        path.twist[0, 0] = 1.0


@pytest.mark.parametrize("name", PATHS)
def test_every_phase_switch_is_sampled_from_both_sides(name):
    """The corners of each trapezoid are samples: r̈ = +a just before the end of the
    acceleration, 0 (or −a) just after; the peak ṙ of each segment is its analytic value."""
    from dynsim.motion.cartesian import _segment_profile

    path, task = PATHS[name], TASKS[name]
    for k, drive in enumerate(path.drives):
        profile = _segment_profile(task, drive)
        if not profile.switch_times:  # smooth (quintic) or empty: nothing jumps
            continue
        on = (path.segment == k) & ~path.at_rest
        start = path.segment_times[k, 0]
        assert path.rd[on].max() == pytest.approx(profile.peak_speed, rel=1e-12)
        sides = []
        for switch in profile.switch_times:
            at = np.flatnonzero(on & (np.abs(path.t - start - switch) < 1e-12))
            assert len(at) == 2
            sides.append(path.rdd[at])
        # end of the acceleration: +a before; start of the deceleration: −a after
        assert sides[0][0] == pytest.approx(profile.a_max)
        assert sides[-1][1] == pytest.approx(-profile.a_max)
    out = np.diff(path.t[path.output])  # the task's own series: its period, no repeats
    assert np.all(out > 0) and out.max() <= task.sample_period * (1 + 1e-12)


def _off_line(points, start, end):
    """Distance [m] of points (T, 3) from the segment start -> end (both (3,))."""
    d = end - start
    u = np.clip((points - start) @ d / max(d @ d, 1e-300), 0.0, 1.0)
    return np.linalg.norm(points - start - u[:, None] * d, axis=1)


def test_a_tool_drives_its_tcp_along_the_lines_and_the_profile():
    path, task = PATHS["mixed_tool"], TASKS["mixed_tool"]
    plain = PATHS["mixed_trapezoidal"]  # the same waypoints, the flange as the TCP
    tcp = path.poses @ TOOL
    assert np.abs(path.poses - plain.poses).max() > 0.1  # the flange is elsewhere ...
    np.testing.assert_array_equal(path.t, plain.t)  # ... on the same timing
    np.testing.assert_allclose(tcp, plain.poses, atol=1e-12)  # and the TCP runs that path
    for k in range(len(path.drives)):
        on = path.segment == k
        start, end = task.waypoints[path.waypoint_ids[k:k + 2], :3, 3]
        assert _off_line(tcp[on, :3, 3], start, end).max() < 1e-12
    # the TCP profile: its twist and acceleration are those of the plain path
    back = path.tcp()
    np.testing.assert_allclose(back.twist, plain.twist, atol=1e-12)
    np.testing.assert_allclose(back.accel, plain.accel, atol=1e-11)
    np.testing.assert_array_equal(back.tool, np.eye(4))
    np.testing.assert_array_equal(path.tool, TOOL)


def test_a_tool_path_is_consistent_in_every_frame():
    path = PATHS["mixed_tool"]
    for k, drive in enumerate(path.drives):  # each drive gives the flange samples
        on = (path.segment == k) & ~path.at_rest
        np.testing.assert_allclose(drive.pose(path.r[on]), path.poses[on], atol=1e-12)
    first, second = path.path_derivatives()
    moving = ~path.at_rest
    np.testing.assert_allclose(first[moving] * path.rd[moving, None], path.twist[moving],
                               atol=1e-12)
    np.testing.assert_allclose(first * path.rdd[:, None] + second * (path.rd**2)[:, None],
                               path.accel, atol=1e-11)
    base = pose_to_matrix([0.2, -0.1, 0.05], np.radians([5, -10, 60]))
    local = path.in_frame(base)  # the tool stays in the flange frame
    np.testing.assert_allclose(local.tcp().poses, inverse(base) @ path.tcp().poses, atol=1e-12)
    np.testing.assert_allclose(local.drives[1].pose(0.3), inverse(base) @ path.drives[1].pose(0.3),
                               atol=1e-12)


def test_a_zero_tool_gives_exactly_the_plain_path():
    task = TASKS["mixed_trapezoidal"]
    zero = cartesian_path(dataclasses.replace(task, tool=pose_to_matrix([0, 0, 0], [0, 0, 0])))
    plain = PATHS["mixed_trapezoidal"]
    for name in ("t", "poses", "twist", "accel", "r", "rd", "rdd"):
        np.testing.assert_array_equal(getattr(zero, name), getattr(plain, name))
    np.testing.assert_array_equal(zero.path_derivatives()[1], plain.path_derivatives()[1])


def test_a_task_is_sampled_once_and_its_path_cannot_be_changed():
    """A placement search plans one task at many bases: the path is the same object."""
    task = dynsim.load_task("default")
    path = cartesian_path(task)
    assert cartesian_path(task) is path
    assert cartesian_path(dataclasses.replace(task)) is not path  # another task object
    slow = cartesian_path(task, time_scale=2.0)
    np.testing.assert_array_equal(slow.t, 2.0 * path.t)
    with pytest.raises(ValueError):
        path.poses[0, 0, 3] = 1.0
    arrays = {name: value for name, value in vars(path).items() if isinstance(value, np.ndarray)}
    assert {"t", "waypoint_ids", "poses", "segment_times"} <= set(arrays)
    assert [name for name, value in arrays.items() if value.flags.writeable] == []
