"""Contracts of path following: every branch, continuity, turns, limits, where a path ends.

The second opinion for the closed-form follower is the knot follower (damped least squares,
the same arm without its closed form) and back; the oracles of where a path ends are the
same path followed without the limit (the first sample beyond it) and the reach sphere;
an error's message states the numbers the error carries.
"""

import copy
import re
from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import UnreachableError
from dynsim.motion.cartesian import cartesian_path
from dynsim.motion.follow import (
    COARSE_KNOT_SPACING_S,
    MAX_KNOT_DEVIATION,
    follow_path,
    path_branches,
)
from dynsim.serial.robot import Robot
from dynsim.spatial import rot_axis, rotx, rotz, transform


def _without_closed_form(robot):
    numerical = copy.copy(robot)
    numerical.__dict__["closed_form"] = None
    return numerical


@pytest.fixture(scope="module")
def one_way(robot_by_name):
    robot = robot_by_name("ur5")
    task = dynsim.load_task("one_way")
    return robot, cartesian_path(task).in_frame(task.base_for("ur5"))


@pytest.mark.parametrize("name", ["ur5", "kinova_gen2"])
def test_the_knot_follower_finds_every_closed_form_branch_in_the_same_order(robot_by_name,
                                                                            name):
    robot = robot_by_name(name)
    task = dynsim.load_task("one_way")
    path = cartesian_path(task).in_frame(task.base_for(name))
    exact = list(path_branches(robot, path.poses, path.t))
    knots = list(path_branches(_without_closed_form(robot), path.poses, path.t))
    assert len(exact) > 1
    # the same branches in the same order (Kinova's unlimited joints give the knot follower
    # a start at +π beside the one at −π, equally near the seed: one more branch)
    at = [next(i for i, b in enumerate(knots) if np.abs(b - a).max() < 1e-9) for a in exact]
    assert at == sorted(at) and len(knots) <= len(exact) + (name == "kinova_gen2")
    for a in exact:
        np.testing.assert_allclose(robot.forward_kinematics(a), path.poses, atol=1e-10)


@pytest.mark.parametrize("spacing", [0.005, 0.5, 2.0])
def test_the_knot_spacing_does_not_change_the_path(one_way, spacing):
    # 0.5 s: no quick coarse pass; 2 s: knots too sparse to pin the branch, followed again
    robot, path = one_way
    exact = follow_path(robot, path.poses, path.t)
    q = follow_path(_without_closed_form(robot), path.poses, path.t, knot_spacing=spacing)
    np.testing.assert_allclose(q, exact, atol=1e-9)


def _turning(robot, q0, turn, count=200):
    """Flange poses turning by ``turn`` [rad] about the flange's z from FK(q0), over 1 s."""
    start = robot.forward_kinematics(q0)
    poses = start @ transform(rotz(np.linspace(0.0, turn, count)))
    return poses, np.linspace(0.0, 1.0, count)


@pytest.mark.parametrize("closed", [True, False])
def test_a_joint_turning_through_pi_stays_continuous(robot_by_name, closed):
    robot = robot_by_name("ur5")
    q0 = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 2.5])
    poses, t = _turning(robot, q0, 1.5)  # joint 6 from 2.5 rad through π to 4.0 rad
    arm = robot if closed else _without_closed_form(robot)
    q = follow_path(arm, poses, t, seed=q0)
    np.testing.assert_allclose(q[0], q0, atol=1e-9)
    assert np.abs(np.diff(q, axis=0)).max() < 0.05
    assert q[-1, 5] == pytest.approx(4.0, abs=1e-9)
    np.testing.assert_allclose(robot.forward_kinematics(q), poses, atol=1e-10)


@pytest.mark.parametrize(("start", "turn", "shift"), [(5.0, 2.0, -2 * np.pi),
                                                      (-5.0, -2.0, 2 * np.pi), (5.0, -2.0, 0.0)])
def test_a_joint_that_would_leave_its_range_takes_the_copy_a_turn_away(robot_by_name, start,
                                                                       turn, shift):
    """Joint 6 of a UR5 spans ±2π: starting at ±5 rad, a path turning it 2 rad further fits
    only one turn back; turning it the other way, the copy nearest the seed is kept."""
    robot = robot_by_name("ur5")
    q0 = np.array([0.3, -1.2, 1.4, -0.8, 1.2, start])
    poses, t = _turning(robot, q0, turn)
    q = follow_path(robot, poses, t, seed=q0)
    assert q[0, 5] == pytest.approx(start + shift, abs=1e-9)
    np.testing.assert_allclose(q[0, :5], q0[:5], atol=1e-9)
    assert np.all((q >= robot.lower_limits) & (q <= robot.upper_limits))
    assert np.abs(np.diff(q, axis=0)).max() < 0.05
    np.testing.assert_allclose(robot.forward_kinematics(q), poses, atol=1e-10)


def _joint_line(qa, qb, count=200):
    """Joint vectors on the straight line qa → qb, and their times over 1 s."""
    s = np.linspace(0.0, 1.0, count)
    return qa + s[:, None] * (np.asarray(qb) - qa), s


@pytest.mark.parametrize(("name", "qa", "qb"), [
    ("ur5", [0.3, -1.2, 1.4, -0.8, 0.3, 0.4], [0.6, -1.0, 1.2, -0.5, -0.3, 0.9]),
    ("puma560", [0.3, 0.5, -0.8, 0.4, 0.3, 0.4], [0.6, 0.7, -1.0, 0.9, -0.3, 0.9]),
])
def test_a_path_through_the_wrist_singularity_keeps_its_branch(robot_by_name, name, qa, qb):
    """θ5 passes through 0, where the closed form's wrist branches meet and swap places: the
    joint path that made the poses is the one followed, by either follower."""
    robot = robot_by_name(name)
    q, t = _joint_line(np.array(qa), qb)
    poses = robot.forward_kinematics(q)
    arms = [robot] + ([_without_closed_form(robot)] if name == "ur5" else [])
    for arm in arms:
        np.testing.assert_allclose(follow_path(arm, poses, t, seed=q[0]), q, atol=1e-9)


@pytest.mark.parametrize(("name", "qa", "qb"), [
    ("ur5", [0.3, -1.2, 0.3, -0.8, 1.2, 0.4], [0.6, -1.0, -0.3, -0.5, 0.9, 0.9]),
    ("ur10", [0.3, -1.2, 0.3, -0.8, 1.2, 0.4], [0.6, -1.0, -0.3, -0.5, 0.9, 0.9]),
    ("puma560", [0.3, 0.5, -1.2237, 0.4, 0.8, 0.4], [0.6, 0.7, -1.8237, 0.9, 0.5, 0.9]),
])
def test_a_path_through_the_straight_elbow_moves_on_to_the_other_elbow_branch(robot_by_name,
                                                                               name, qa, qb):
    """The elbow passes through straight (UR: q3 = 0; PUMA: q3 = −1.52), where elbow up and
    elbow down meet: the joint path that made the poses moves on smoothly to the other
    elbow branch, and each follower keeps it (the nearest solution to the previous sample
    would bounce back onto the branch it came from, reversing the elbow's rate). Also with
    six samples, 0.12 rad apart (under MAX_KNOT_DEVIATION, though two of them are not)."""
    robot = robot_by_name(name)
    q, t = _joint_line(np.array(qa), qb)
    assert np.linalg.svd(robot.jacobian(q), compute_uv=False)[:, -1].min() < 5e-4
    coarse, tc = _joint_line(np.array(qa), qb, count=6)
    assert 0.5 * MAX_KNOT_DEVIATION < np.abs(np.diff(coarse, axis=0)).max() < MAX_KNOT_DEVIATION
    for arm in (robot, _without_closed_form(robot)):
        for path, times in ((q, t), (coarse, tc)):
            np.testing.assert_allclose(follow_path(arm, robot.forward_kinematics(path), times,
                                                   seed=path[0]), path, atol=1e-9)


def test_an_unlimited_joint_turns_as_far_as_the_path_goes(robot_by_name):
    # Kinova's sixth joint has no stop: turned by 20 rad, it reads 20 rad more at the end
    robot = robot_by_name("kinova_gen2")
    assert robot.upper_limits[5] == np.inf
    q0 = np.array([2.141, 2.139, 4.602, 0.3, 2.464, 0.57])
    q, t = _joint_line(q0, q0 + [0, 0, 0, 0, 0, 20.0], count=600)
    np.testing.assert_allclose(follow_path(robot, robot.forward_kinematics(q), t, seed=q0), q,
                               atol=1e-9)


@pytest.fixture(scope="module")
def shoulder_limited(one_way):
    """The UR5 with joint 1 in [−1, 3.5] rad: on the one-way path the left-shoulder branches
    (joint 1 from 2.76 to 4.29 rad) run into the limit, the right ones (−0.79 to 0.71) not."""
    robot, path = one_way
    lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
    lower[0], upper[0] = -1.0, 3.5
    return robot.with_limits(lower=lower, upper=upper), path


def test_branches_that_meet_a_limit_give_way_to_those_that_do_not(shoulder_limited, one_way):
    limited, path = shoulder_limited
    free = list(path_branches(one_way[0], path.poses, path.t))
    within = [q for q in free if np.all((q >= limited.lower_limits)
                                        & (q <= limited.upper_limits))]
    assert 0 < len(within) < len(free)
    for arm in (limited, _without_closed_form(limited)):
        branches = list(path_branches(arm, path.poses, path.t))  # no error: some carried
        assert len(branches) == len(within)
        for q in branches:
            assert min(np.abs(q - w).max() for w in within) < 1e-9


def _between(limited, path, weight):
    """A seed between the first right- and left-shoulder starts (joint 1 below / above 1)."""
    starts = limited.ik_solutions(path.poses[0])
    right, left = starts[starts[:, 0] < 1.0][0], starts[starts[:, 0] > 1.0][0]
    return right + weight * (left - right)


@pytest.mark.parametrize(("weight", "carried"), [(0.3, 2), (0.45, 1)])
def test_the_starts_after_the_first_are_carried_too_and_quietly(shoulder_limited, weight,
                                                                carried):
    """With the quick pass done for the first start, the second is carried through knots as
    well; one that runs into the limit is left out without an error (a branch was found)."""
    limited, path = shoulder_limited
    seed = _between(limited, path, weight)  # nearest: right, right (0.3); right, left (0.45)
    exact = list(path_branches(limited, path.poses, path.t, seed=seed, max_branches=2))
    knots = list(path_branches(_without_closed_form(limited), path.poses, path.t, seed=seed,
                               max_branches=2))
    assert len(exact) == len(knots) == carried
    for a, b in zip(exact, knots, strict=True):
        np.testing.assert_allclose(b, a, atol=1e-9)


def test_a_knot_that_fails_from_its_extrapolated_guess_is_retried_from_the_knot_before(
        one_way, monkeypatch):
    robot, path = one_way
    numerical = _without_closed_form(robot)
    solve = numerical.solve_ik
    hard = path.poses[[40, 120, 200]]  # knots of both grids (every 40 and every 10 samples)

    def flaky(targets, guesses, rest=None, max_iter=60):
        """The damped least squares, but said to fail at these knots unless given 200 steps."""
        res = solve(targets, guesses, rest=rest, max_iter=max_iter)
        if max_iter < 200 and len(targets) <= 8 and any(np.array_equal(targets[0], h)
                                                        for h in hard):
            res = replace(res, position_error=np.ones(len(targets)))
        return res

    monkeypatch.setattr(numerical, "solve_ik", flaky)
    exact = list(path_branches(robot, path.poses, path.t))
    knots = list(path_branches(numerical, path.poses, path.t))
    assert len(knots) == len(exact)
    for a, b in zip(exact, knots, strict=True):
        np.testing.assert_allclose(b, a, atol=1e-9)


def test_knots_far_too_sparse_are_refined(robot_by_name):
    # joint 6 turns there and back within one knot interval: linear interpolation between
    # the knots misses it by 1.5 rad, so the path is followed again with fine knots
    robot = robot_by_name("ur5")
    q0 = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.5])
    t = np.linspace(0.0, 1.0, 200)
    q = np.tile(q0, (len(t), 1))
    q[:, 5] += 1.5 * np.sin(np.pi * t)
    poses = robot.forward_kinematics(q)
    for spacing in (0.15, 2.0):  # with the quick pass, and without
        out = follow_path(_without_closed_form(robot), poses, t, seed=q0, knot_spacing=spacing)
        np.testing.assert_allclose(out, q, atol=1e-9)


def test_a_two_sample_path_is_followed_sample_by_sample(one_way):
    robot, path = one_way
    for q in path_branches(robot, path.poses[:2], path.t[:2]):
        assert q.shape == (2, robot.dof)
        np.testing.assert_allclose(robot.forward_kinematics(q), path.poses[:2], atol=1e-12)


def test_the_tolerance_given_decides_whether_a_start_is_a_solution(robot_by_name):
    """A 5-joint arm cannot reach a pose pushed ~1e-5 off its reachable set: a path starting
    there is followed with tol = 1e-4 and refused with the default."""
    robot = robot_by_name("so100")
    q = robot.mid_range + 0.2
    off = np.linalg.svd(robot.jacobian(q))[0][:, -1] * 1e-5  # what no joint moves
    target = robot.forward_kinematics(q)
    target[:3, 3] += off[:3]
    angle = np.linalg.norm(off[3:])
    target[:3, :3] = rot_axis(off[3:] / angle, angle) @ target[:3, :3]
    assert follow_path(robot, target[None], np.zeros(1), seed=q, tol=1e-4).shape == (1, 5)
    with pytest.raises(UnreachableError, match="at the start of the path") as err:
        follow_path(robot, target[None], np.zeros(1), seed=q)
    np.testing.assert_array_equal(err.value.pose, target)
    assert 1e-6 < err.value.position_error < 1e-4 and err.value.orientation_error > 0.0


def _message_numbers(err):
    """(time [s], flange position [m], position error [m], rotation error [°]) in a message."""
    m = re.search(r"at t = ([\d.]+) s \(flange at \[([-\d., ]+)\] m in the base frame; best IK "
                  r"within the joint limits is off by ([\d.e+-]+) m, ([\d.e+-]+)°\)", str(err))
    assert m, str(err)
    return (float(m[1]), [float(x) for x in m[2].split(",")], float(m[3]), float(m[4]))


@pytest.mark.parametrize("closed", [True, False])
def test_a_joint_limit_ends_the_branch_where_the_joint_first_leaves_its_range(robot_by_name,
                                                                            closed):
    robot = robot_by_name("ur5")
    q0 = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.5])
    poses, t = _turning(robot, q0, 1.0)
    free = follow_path(robot, poses, t, seed=q0)  # joint 6 from 0.5 to 1.5 rad
    lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
    lower[5], upper[5] = -1.0, 1.0  # less than a turn: no copy of the path fits
    limited = robot.with_limits(lower=lower, upper=upper)
    arm = limited if closed else _without_closed_form(limited)
    with pytest.raises(UnreachableError) as err:
        follow_path(arm, poses, t, seed=q0, max_branches=1)
    k = int(np.argmax(free[:, 5] > 1.0))  # the first sample beyond the limit
    tol = 0.0 if closed else 0.05 + 1e-9  # the knot follower stops at the next knot
    assert t[k] - 1e-12 <= err.value.time <= t[k] + tol
    time, flange, position, degrees = _message_numbers(err.value)
    assert time == pytest.approx(err.value.time, abs=5e-4)
    index = int(np.argmin(np.abs(t - err.value.time)))
    assert flange == np.round(poses[index, :3, 3], 3).tolist()  # to the millimetre
    np.testing.assert_allclose(err.value.pose, poses[index])
    assert err.value.position_error > 0 or err.value.orientation_error > 0
    assert position == pytest.approx(err.value.position_error, rel=5e-3)
    assert degrees == pytest.approx(np.degrees(err.value.orientation_error), rel=5e-3)


def test_a_nearly_ideal_arm_is_polished_onto_its_poses(robot_by_name, one_way):
    """Axes 1e-11 rad off square: still a UR-type closed form (to 1e-10), whose residuals
    Gauss–Newton steps remove."""
    robot, path = one_way
    origins = robot.chain.origins.copy()
    origins[3] = origins[3] @ transform(rotx(1e-11))
    bent = Robot(replace(robot.chain, origins=origins), robot.urdf_path, robot.tool_frame)
    assert bent.closed_form is not None
    raw = bent.ik_branches(path.poses)
    q = follow_path(bent, path.poses, path.t)
    error = np.abs(bent.forward_kinematics(q) - path.poses).max()
    assert error < 1e-12
    branch = np.nanargmin(np.abs(raw[0] - q[0]).max(axis=1))
    assert np.abs(bent.forward_kinematics(raw[:, branch]) - path.poses).max() > 1e-12


def test_a_path_that_never_moves_gives_each_start(one_way):
    robot, path = one_way
    branches = list(path_branches(robot, path.poses[:1], path.t[:1]))
    starts = robot.ik_solutions(path.poses[0])
    assert len(branches) == len(starts)
    for q, start in zip(branches, starts, strict=True):
        assert q.shape == (1, robot.dof)
        np.testing.assert_array_equal(q[0], start)


@pytest.mark.parametrize("closed", [True, False])
def test_a_first_pose_inside_the_sphere_but_out_of_reach_is_refused_at_the_start(one_way,
                                                                                closed):
    robot, path = one_way
    poses = path.poses.copy()
    poses[1:, :3, 3] += [0.0, 0.0, 2.0]  # the rest beyond reach: the earliest failure counts
    poses[0] = transform(np.eye(3), [0.0, 0.0, 0.05])  # at the shoulder, pointing up
    arm = robot if closed else _without_closed_form(robot)
    with pytest.raises(UnreachableError,
                       match="no joint vector within limits reaches the pose") as err:
        follow_path(arm, poses, path.t)
    assert str(err.value).endswith("at the start of the path, t = 0.000 s")
    assert err.value.time == 0.0


@pytest.mark.parametrize("closed", [True, False])
def test_a_path_leaving_the_reach_ends_no_later_than_its_first_sample_outside(one_way, closed):
    """The knot follower screens every sample first and names the first one outside the
    reach sphere; the closed form follows the path and finds where it really ends."""
    robot, path = one_way
    poses = path.poses.copy()
    k = len(poses) // 2
    poses[k:, :3, 3] *= 2.2  # the second half pushed out, by well under a metre
    centre, radius, point = robot.reach_sphere
    beyond = np.linalg.norm(poses[:, :3, :3] @ point + poses[:, :3, 3] - centre, axis=1) - radius
    assert beyond[k - 1] < 0.0 < beyond[k] < 1.0
    if closed:
        with pytest.raises(UnreachableError, match="leaves the reachable workspace") as err:
            follow_path(robot, poses, path.t)
        assert err.value.time <= path.t[k]
        return
    with pytest.raises(UnreachableError, match="leaves the arm's reach by t = ") as err:
        follow_path(_without_closed_form(robot), poses, path.t)
    assert err.value.time == path.t[k]
    assert err.value.position_error == pytest.approx(beyond[k], rel=1e-9)
    np.testing.assert_array_equal(err.value.pose, poses[k])
    m = re.search(r"by t = ([\d.]+) s \(flange at \[([-\d., ]+)\] m in the base frame, at "
                  r"least ([\d.e+-]+) m beyond the arm's reach of ([\d.]+) m from its "
                  r"shoulder\)", str(err.value))
    assert m, str(err.value)
    assert float(m[1]) == round(path.t[k], 3)
    assert [float(x) for x in m[2].split(",")] == np.round(poses[k, :3, 3], 3).tolist()
    assert float(m[3]) == pytest.approx(beyond[k], rel=5e-3)
    assert float(m[4]) == pytest.approx(radius, rel=5e-3)


def test_consecutive_samples_of_a_branch_stay_within_the_knot_deviation(one_way):
    robot, path = one_way
    for q in path_branches(robot, path.poses, path.t):
        assert np.abs(np.diff(q, axis=0)).max() < MAX_KNOT_DEVIATION


@pytest.mark.parametrize("spacing", [0.05, 0.5])
def test_knots_are_solved_one_after_the_other_about_knot_spacing_apart(one_way, spacing,
                                                                      monkeypatch):
    """KNOT_SPACING_S is the time between the samples solved one after the other: a quick
    pass every COARSE_KNOT_SPACING_S first (when the spacing is finer), then the knots at
    the spacing asked for and every sample, each level all at once."""
    robot, path = one_way
    numerical = _without_closed_form(robot)
    solve = numerical.solve_ik
    sizes = []

    def counting(targets, guesses, rest=None, max_iter=60):
        sizes.append(len(targets))
        return solve(targets, guesses, rest=rest, max_iter=max_iter)

    monkeypatch.setattr(numerical, "solve_ik", counting)
    follow_path(numerical, path.poses, path.t, max_branches=1, knot_spacing=spacing)
    duration = path.t[-1]
    after = sizes[sizes.index(1):]  # after the IK of the first pose: one start, knot by knot
    sequential = [s for s in after if s == 1]
    coarse = COARSE_KNOT_SPACING_S if spacing < COARSE_KNOT_SPACING_S else spacing
    assert abs(len(sequential) - duration / coarse) <= 1.5
    batches = [s for s in after if s > 1]
    assert batches[-1] == len(path.t)
    if spacing < COARSE_KNOT_SPACING_S:
        assert len(batches) == 2 and abs(batches[0] - duration / spacing) <= 2.5
    else:
        assert len(batches) == 1
