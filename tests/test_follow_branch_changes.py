"""Contracts of the closed-form follower where the branch index changes: a singularity crossed
between the first two samples, two crossings two samples apart, a crossing sampled coarser
than MAX_KNOT_DEVIATION.

The oracle is the joint path that made the poses (a straight joint line through the
singularity, sampled finely enough to be followed) or, for the coarse one, the rule that a
joint path jumping more than MAX_KNOT_DEVIATION between consecutive samples is not a
continuous path.
"""

import numpy as np
import pytest

from dynsim.errors import UnreachableError
from dynsim.motion.follow import MAX_KNOT_DEVIATION, follow_path, path_branches


def _line(qa, qb, count):
    s = np.linspace(0.0, 1.0, count)
    return np.asarray(qa) + s[:, None] * (np.asarray(qb) - np.asarray(qa)), s


def test_a_wrist_singularity_crossed_between_the_first_two_samples_keeps_the_branch(
        robot_by_name):
    """UR5 θ5 goes from +0.001 to −0.0005 between samples 0 and 1: the closed form's wrist
    branches swap indices there, so the branch the start lies on at sample 0 is another
    index at sample 1. The path followed is the one that made the poses, from its start."""
    robot = robot_by_name("ur5")
    q, t = _line([0.3, -1.2, 1.4, -0.8, 0.001, 0.4], [0.6, -1.0, 1.2, -0.5, -0.3, 0.9], 201)
    assert q[0, 4] > 0.0 > q[1, 4]
    out = follow_path(robot, robot.forward_kinematics(q), t, seed=q[0])
    np.testing.assert_allclose(out, q, atol=1e-9)


def test_a_change_of_branch_while_a_joint_passes_a_half_turn_keeps_the_path(robot_by_name):
    """As above, and q1 passes π between the same two samples, where the closed form's
    angles (wrapped to [−π, π]) jump by a full turn: the change of index is judged on the
    angles modulo 2π (a step of 0.0015 rad), so the path carries on, unwrapped past π."""
    robot = robot_by_name("ur5")
    q, t = _line([np.pi - 0.001, -1.2, 1.4, -0.8, 0.001, 0.4],
                 [np.pi + 0.3, -1.0, 1.2, -0.5, -0.3, 0.9], 201)
    assert q[0, 0] < np.pi < q[1, 0] and q[0, 4] > 0.0 > q[1, 4]
    out = follow_path(robot, robot.forward_kinematics(q), t, seed=q[0])
    np.testing.assert_allclose(out, q, atol=1e-9)


def test_the_wrist_then_the_elbow_crossed_two_samples_apart_keep_the_path(robot_by_name):
    """θ5 crosses 0 between samples 99 and 100 (a change of branch index), the elbow goes
    straight (q3 = 0) between samples 101 and 102. Right after the first change the
    prediction must extrapolate the last step, not two: one step too far and, at sample
    101, the other elbow branch (q3 = −0.3 step) is nearer than the path (q3 = +0.3 step)."""
    robot = robot_by_name("ur5")
    i = np.arange(200)
    t = i / 199.0
    q = np.stack([0.3 + 0.3 * t, -1.2 + 0.2 * t, 0.6 / 199 * (101.3 - i), -0.8 + 0.3 * t,
                  0.6 / 199 * (99.5 - i), 0.4 + 0.5 * t], axis=1)
    assert q[99, 4] > 0.0 > q[100, 4] and q[101, 2] > 0.0 > q[102, 2]
    out = follow_path(robot, robot.forward_kinematics(q), t, seed=q[0])
    np.testing.assert_allclose(out, q, atol=1e-9)


def test_a_change_of_branch_sampled_coarser_than_the_knot_deviation_is_not_followed(
        robot_by_name):
    """The straight elbow crossed in four samples 0.3 rad apart (q3 0.45 → −0.45): every
    joint path through these poses that changes elbow branch jumps by more than
    MAX_KNOT_DEVIATION between two samples, which no continuous path is known to do, so
    none is reported followed (the same line with 200 samples is, see
    test_follow_contracts)."""
    robot = robot_by_name("ur5")
    q, t = _line([0.3, -1.2, 0.45, -0.8, 1.2, 0.4], [0.6, -1.0, -0.45, -0.5, 0.9, 0.9], 4)
    assert np.abs(np.diff(q, axis=0)).max() > MAX_KNOT_DEVIATION
    poses = robot.forward_kinematics(q)
    followed = []
    with pytest.raises(UnreachableError):
        followed.extend(path_branches(robot, poses, t, seed=q[0]))
    assert followed == []
