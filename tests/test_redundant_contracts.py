"""Contracts of the redundant-arm path: the fallbacks give the same law, failures say where.

The oracles: the joint path integrated with the default settings (windows halved until
Picard settles, or stepped sample by sample, must give the same law to their own
accuracy); the commanded poses (forward kinematics); the same path integrated with the
joint limits lifted (it shows when and where a joint first leaves its range); and each
start integrated on its own (which carry through, and how far the others get).
"""

import warnings
from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import UnreachableError
from dynsim.motion import redundant
from dynsim.motion.cartesian import cartesian_path
from dynsim.spatial import pose_to_matrix, rot_axis, transform


@pytest.fixture(scope="module")
def handover(robot_by_name):
    """A path on which some IK starts run into a joint limit (see test_redundant.py)."""
    robot = robot_by_name("panda")
    task = dynsim.load_task("one_way")
    base = pose_to_matrix([0.1081, -0.016, -0.0102], [0.0, 0.0, np.radians(13.209)])
    return robot, cartesian_path(task).in_frame(base)


def _outcome(robot, path, start):
    """The joint path, or the UnreachableError, of one start integrated on its own."""
    try:
        return redundant.integrate_redundant(robot, path, start)
    except UnreachableError as err:
        return err


@pytest.fixture(scope="module")
def outcomes(handover):
    """Every IK start of the first pose (nearest mid-range first) and its outcome."""
    robot, path = handover
    starts = robot.ik_solutions(path.poses[0])
    return starts, [_outcome(robot, path, s) for s in starts]


def test_halving_windows_until_picard_settles_changes_nothing(handover, outcomes,
                                                              monkeypatch):
    # 10 iterations per window are too few for whole segments: they are halved, some of
    # them all the SPLITS = 4 times allowed, and nothing is left to the sample-by-sample steps
    robot, path = handover
    start, q_ref = next((s, q) for s, q in zip(*outcomes, strict=True)
                        if not isinstance(q, UnreachableError))
    monkeypatch.setattr(redundant, "ITERATIONS", 10)
    q = redundant.integrate_redundant(robot, path, start)
    assert np.abs(q - q_ref).max() < 1e-10


def test_stepping_sample_by_sample_follows_the_same_law(handover, outcomes, monkeypatch):
    """Where Picard never settles, Heun steps (each put onto its pose) take over: the same
    path to their second-order accuracy, on the commanded poses, still at rest in dwells."""
    robot, path = handover
    start, q_ref = next((s, q) for s, q in zip(*outcomes, strict=True)
                        if not isinstance(q, UnreachableError))
    monkeypatch.setattr(redundant, "ITERATIONS", 1)  # no window settles
    monkeypatch.setattr(redundant, "SPLITS", 2)  # quarters, each stepped through to its end
    q = redundant.integrate_redundant(robot, path, start)
    assert np.abs(q - q_ref).max() < 5e-5
    np.testing.assert_allclose(robot.forward_kinematics(q), path.poses, atol=1e-10)
    rest = np.flatnonzero(path.at_rest)
    assert len(rest) and np.all(q[rest] == q[rest - 1])


def test_a_window_is_halved_at_most_splits_times(handover, outcomes, monkeypatch):
    """Where Picard never settles, each segment's window is tried whole, then halved SPLITS
    times (widths 1, 1/2, …, 2^−SPLITS of the segment's r), and only the narrowest are
    stepped through: 2^(SPLITS+1) − 1 windows per segment."""
    robot, path = handover
    start = next(s for s, q in zip(*outcomes, strict=True) if not isinstance(q, UnreachableError))
    monkeypatch.setattr(redundant, "ITERATIONS", 1)  # no window settles
    monkeypatch.setattr(redundant, "SPLITS", 2)
    tried, window = [], redundant._window

    def recording(robot, drive, r0, r1, here, start):
        tried.append(r1 - r0)
        return window(robot, drive, r0, r1, here, start)

    monkeypatch.setattr(redundant, "_window", recording)
    redundant.integrate_redundant(robot, path, start)
    moving = sum(1 for k in range(len(path.drives))
                 if np.any((path.segment == k) & ~path.at_rest))
    widths, counts = np.unique(np.round(tried, 12), return_counts=True)
    np.testing.assert_array_equal(widths, [0.25, 0.5, 1.0])
    np.testing.assert_array_equal(counts, [4 * moving, 2 * moving, moving])


def test_the_tolerance_given_is_the_one_the_samples_are_put_onto_their_poses_to(handover,
                                                                             outcomes,
                                                                             monkeypatch):
    """Stepped sample by sample (Heun, then Newton onto each pose), the samples land within
    the tolerance asked for: 1e-4 leaves them looser than the default does."""
    robot, path = handover
    start = next(s for s, q in zip(*outcomes, strict=True) if not isinstance(q, UnreachableError))
    monkeypatch.setattr(redundant, "ITERATIONS", 1)
    monkeypatch.setattr(redundant, "SPLITS", 0)
    errors = {}
    for tol in (1e-4, None):
        kwargs = {} if tol is None else {"tol": tol}
        q = redundant.follow_redundant(robot, path, seed=start, **kwargs)
        np.testing.assert_allclose(q[0], start, atol=1e-9)
        errors[tol] = np.abs(robot.forward_kinematics(q) - path.poses).max()
    assert errors[None] < 1e-10 < errors[1e-4] < 1e-4


def test_a_joint_limit_is_reported_where_the_joint_first_leaves_its_range(handover, outcomes):
    robot, path = handover
    free = robot.with_limits(lower=np.full(7, -10.0), upper=np.full(7, 10.0))
    failing = [s for s, q in zip(*outcomes, strict=True) if isinstance(q, UnreachableError)]
    joints_seen = set()
    for start in failing[:1] + failing[-1:]:  # they leave by different joints
        with pytest.raises(UnreachableError) as err:
            redundant.integrate_redundant(robot, path, start)
        q = redundant.integrate_redundant(free, path, start)
        outside = (q < robot.lower_limits) | (q > robot.upper_limits)
        k = int(np.argmax(outside.any(axis=1)))
        joint = robot.joint_names[int(np.argmax(outside[k]))]
        joints_seen.add(joint)
        assert err.value.time == path.t[k]
        np.testing.assert_array_equal(err.value.pose, path.poses[k])
        assert str(err.value) == (
            f"panda: following the path, joint {joint} reaches its limit at t = {path.t[k]:.3f}"
            " s (redundancy resolved by minimum-norm rates pulled toward the start "
            "configuration)")
    assert len(joints_seen) == 2


def test_every_branch_is_yielded_and_only_the_first_max_branches_are_tried(handover, outcomes):
    robot, path = handover
    starts, results = outcomes
    assert len(starts) > 8
    carried = [s for s, q in zip(starts[:8], results[:8], strict=True)
               if not isinstance(q, UnreachableError)]
    assert 0 < len(carried) < 8
    branches = list(redundant.redundant_branches(robot, path))  # no error once one carried
    assert len(branches) == len(carried)  # 8 starts at most, by default
    for q, start in zip(branches, carried, strict=True):
        np.testing.assert_allclose(q[0], start, rtol=0, atol=1e-12)


def test_a_seed_chooses_the_start(handover, outcomes):
    robot, path = handover
    last = next(s for s, q in list(zip(*outcomes, strict=True))[::-1]
                if not isinstance(q, UnreachableError))
    q = redundant.follow_redundant(robot, path, seed=last)
    np.testing.assert_allclose(q[0], last, atol=1e-9)


@pytest.mark.parametrize("count", [1, 3])
def test_when_no_start_carries_through_the_farthest_failure_is_raised(handover, outcomes,
                                                                      count):
    robot, path = handover
    seed = outcomes[0][12]  # the three starts nearest it fail, the first one latest
    starts = robot.ik_solutions(path.poses[0], seed=seed)[:count]
    failures = [_outcome(robot, path, s) for s in starts]
    assert all(isinstance(f, UnreachableError) for f in failures)
    times = [f.time for f in failures]
    assert count == 1 or max(times) not in times[1:]
    with pytest.raises(UnreachableError, match="reaches its limit") as err:
        redundant.follow_redundant(robot, path, seed=seed, max_branches=count)
    assert err.value.time == max(times)


@pytest.mark.parametrize(("position", "message"), [
    ([0.0, 0.0, -0.3], "no joint vector within limits reaches the pose"),  # in the sphere
    ([0.0, 0.0, 1.2], "leaves the arm's reach"),  # beyond it
])
def test_a_first_pose_out_of_reach_is_refused_at_the_start(handover, position, message):
    """The earliest failure is the one reported, though every later pose is out of reach."""
    robot, path = handover
    poses = path.poses.copy()
    poses[1:, :3, 3] += [0.0, 0.0, 2.0]  # all the others beyond the reach sphere
    poses[0] = pose_to_matrix(position, [np.pi, 0.0, 0.0])
    with pytest.raises(UnreachableError, match=message) as err:
        redundant.follow_redundant(robot, replace(path, poses=poses))
    assert "at the start of the path, t = 0.000 s" in str(err.value)
    assert err.value.time == 0.0


def test_a_path_that_leaves_the_reach_later_is_refused_before_integrating(handover):
    robot, path = handover
    poses = path.poses.copy()
    k = len(poses) // 2
    poses[k:, :3, 3] += [0.0, 0.0, 1.5]  # the second half lifted out of reach
    with pytest.raises(UnreachableError, match="leaves the arm's reach by t = ") as err:
        redundant.follow_redundant(robot, replace(path, poses=poses))
    assert err.value.time == path.t[k]


def test_leaving_the_workspace_raises_without_numerical_warnings(robot_by_name):
    task = dynsim.load_task("default")
    path = cartesian_path(task).in_frame(task.base_for("xarm7"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(UnreachableError, match="leaves the reachable workspace"):
            redundant.follow_redundant(robot_by_name("xarm7"), path)


def test_of_the_samples_still_off_their_poses_the_first_that_stays_off_is_reported(handover,
                                                                                  outcomes):
    """Two poses of the first segment moved off the path: sample 27's turned 0.5 rad and
    shifted 0.4 m (reachable, but the minimum-norm Newton steps need all NEWTON_STEPS = 6 of
    them: 2e-7 off after five), sample 54's to the base (out of reach, inside the reach
    sphere). Both still miss after five steps; the error names sample 54, the one that
    cannot be reached, not the first of those still being corrected."""
    robot, path = handover
    start = next(s for s, q in zip(*outcomes, strict=True) if not isinstance(q, UnreachableError))
    assert redundant.NEWTON_STEPS == 6
    poses = path.poses.copy()
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    poses[27] = poses[27] @ transform(rot_axis(axis, 0.5), [0.4, 0.0, 0.0])
    poses[54] = pose_to_matrix([0.0, 0.0, -0.3], [np.pi, 0.0, 0.0])
    assert path.segment[27] == path.segment[54] == 0 and not path.at_rest[[27, 54]].any()
    with pytest.raises(UnreachableError, match="leaves the reachable workspace") as err:
        redundant.integrate_redundant(robot, replace(path, poses=poses), start)
    assert err.value.time == path.t[54]
    np.testing.assert_array_equal(err.value.pose, poses[54])
    assert err.value.position_error > 1e-6


def test_the_tolerance_given_decides_whether_a_first_pose_has_a_start(handover, outcomes):
    """Every joint held within 1e-9 rad of a start of the first pose, joint 4 just beside it
    (1e-6 rad off): that pose is out of the joints' reach by less than 1e-4 but more than the
    default tolerance. With tol = 1e-4 it has a start (the path then meets a limit at once,
    putting the first sample onto its pose); with the default it is refused at the start."""
    robot, path = handover
    start = outcomes[0][0]
    lower, upper = start - 1e-9, start + 1e-9
    lower[3], upper[3] = start[3] + 1e-6, start[3] + 1e-6 + 1e-9
    boxed = robot.with_limits(lower=lower, upper=upper)
    with pytest.raises(UnreachableError, match="reaches its limit at t = 0.000 s"):
        redundant.follow_redundant(boxed, path, seed=start, tol=1e-4)
    with pytest.raises(UnreachableError, match="no joint vector within limits reaches") as err:
        redundant.follow_redundant(boxed, path, seed=start)
    assert str(err.value).endswith("at the start of the path, t = 0.000 s")
