"""Contracts of path following where its fallbacks act: a sample failing between knots that
converged, a caller's tolerance finer than a sample's distance from the workspace, a joint
swinging faster than the finest knots, knots too sparse for some branches only, the best
IK reported where a path leaves the workspace.

The oracles: the joint path that made the poses; the least pose error found by other
least-squares solvers (MINPACK's Levenberg–Marquardt, scipy's dogbox), below what a known
joint vector misses by; the tolerance the caller gave; that each start gives at most one
branch and that only the first ``next`` raises.
"""

import copy
from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import least_squares

import dynsim
from dynsim.errors import UnreachableError
from dynsim.motion.cartesian import cartesian_path
from dynsim.motion.follow import FINE_KNOT_SPACING_S, follow_path, path_branches
from dynsim.serial import ik
from dynsim.serial.kinematics import joint_frames
from dynsim.spatial import transform

Q0 = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.5])


def _without_closed_form(robot):
    numerical = copy.copy(robot)
    numerical.__dict__["closed_form"] = None
    return numerical


@pytest.mark.parametrize("closed", [True, False])
def test_a_limit_exceeded_between_knots_ends_the_path_at_that_sample(robot_by_name, closed):
    """Joint 6 (the flange's own axis) bumps 0.15 rad up around sample 105, between the knots
    (every 10 samples) that all lie within its limit; only sample 105 passes the limit, by
    1.5e-4 rad. The path ends there, and the best IK within the limits is the least pose
    error |[Δp; Δθ]| there: below the excess (joint 6 on its limit, the rest as on the
    path, misses by exactly the excess, a rotation about the flange's z; tilting the other
    joints trades some of it for position), and equal to the minimum that scipy's dogbox
    least squares within the limits finds from that joint vector."""
    robot = robot_by_name("ur5")
    t = np.linspace(0.0, 1.0, 200)
    q = np.tile(Q0, (len(t), 1))
    q[:, 5] += 0.15 * np.exp(-((np.arange(len(t)) - 105) / 2.0) ** 2)
    lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
    lower[5], upper[5] = Q0[5] - 1.0, Q0[5] + 0.999 * 0.15  # no copy a turn away fits
    assert np.flatnonzero(q[:, 5] > upper[5]).tolist() == [105]
    limited = robot.with_limits(lower=lower, upper=upper)
    arm = limited if closed else _without_closed_form(limited)
    poses = robot.forward_kinematics(q)
    with pytest.raises(UnreachableError, match="leaves the reachable workspace") as err:
        follow_path(arm, poses, t, seed=Q0, max_branches=1)
    assert err.value.time == t[105]
    np.testing.assert_array_equal(err.value.pose, poses[105])
    on_limit = q[105].copy()
    on_limit[5] = upper[5]
    excess = q[105, 5] - upper[5]
    pos, rot = _least_error(limited, poses[105], on_limit)
    assert np.hypot(pos, rot) < 0.9 * excess
    assert err.value.position_error == pytest.approx(pos, rel=1e-6)
    assert err.value.orientation_error == pytest.approx(rot, rel=1e-6)


def _least_error(robot, pose, start):
    """|Δp|, |Δθ| where the pose error is least within the limits, dogbox from ``start``."""
    def error(x):
        return ik.pose_error(robot.forward_kinematics(x), pose)

    fit = least_squares(error, start, bounds=(robot.lower_limits, robot.upper_limits),
                        method="dogbox", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    best = error(fit.x)
    return np.linalg.norm(best[:3]), np.linalg.norm(best[3:])


def _stretched_path(robot, count=51):
    """A UR5 joint line ending with its elbow straight (q3 = 0: the edge of its reach), and
    the unit vector from the shoulder joint to the wrist there (outward at the edge)."""
    qa = np.array([0.3, -1.2, 0.3, -0.8, 1.2, 0.4])
    qb = np.array([0.6, -1.0, 0.0, -0.5, 0.9, 0.9])
    s = np.linspace(0.0, 1.0, count)
    q = qa + s[:, None] * (qb - qa)
    frames = joint_frames(robot.chain, qb)
    out = frames[3, :3, 3] - frames[1, :3, 3]
    return q, s, out / np.linalg.norm(out)


def test_the_tolerance_given_decides_whether_a_closed_form_sample_is_a_solution(robot_by_name):
    """The last pose pushed 1.5e-13 m beyond the edge of the reach: within the closed form's
    slack, so its branch reaches it to about that, which the default tolerance accepts and
    tol = 1e-13 refuses, at that sample (polishing cannot bring an unreachable pose in)."""
    robot = robot_by_name("ur5")
    q, t, out = _stretched_path(robot)
    poses = robot.forward_kinematics(q)
    poses[-1, :3, 3] += 1.5e-13 * out
    branches = list(path_branches(robot, poses, t, seed=q[0]))
    assert branches
    for b in branches:
        error = ik.pose_error(robot.forward_kinematics(b), poses)
        assert ik.converged(error, ik.TOLERANCE).all()  # within the default 1e-10 too
    np.testing.assert_allclose(branches[0][:-1], q[:-1], atol=1e-9)
    with pytest.raises(UnreachableError, match="leaves the reachable workspace") as err:
        next(path_branches(robot, poses, t, seed=q[0], tol=1e-13))
    assert err.value.time == t[-1]
    np.testing.assert_array_equal(err.value.pose, poses[-1])
    assert max(err.value.position_error, err.value.orientation_error) >= 1e-13


def test_a_joint_swinging_between_the_finest_knots_is_still_followed(robot_by_name):
    """Joint 6 swings ±1.5 rad at 50 Hz, sampled every 1 ms: every knot, even the finest
    (every FINE_KNOT_SPACING_S), falls on a zero crossing, so interpolated knots miss the
    samples by up to 1.5 rad. Finer knots are not tried; each sample's IK from the knots
    still lands on the joint path that made the poses."""
    robot = _without_closed_form(robot_by_name("ur5"))
    t = np.arange(61) * 1e-3
    q = np.tile(Q0, (len(t), 1))
    q[:, 5] += 1.5 * np.sin(2 * np.pi * 50.0 * t)
    assert FINE_KNOT_SPACING_S == pytest.approx(0.01)  # half a period: knots on the zeros
    poses = robot.forward_kinematics(q)
    for spacing in (FINE_KNOT_SPACING_S, 0.05):
        np.testing.assert_allclose(follow_path(robot, poses, t, seed=Q0, knot_spacing=spacing),
                                   q, atol=1e-9)


def test_when_every_start_fails_at_one_knot_the_best_attempt_is_reported(robot_by_name):
    """From sample 100 on the poses are out of reach (at the shoulder, pointing up, inside
    the reach sphere): every start of the knot follower fails at that knot. The error
    reported is the least pose error |[Δp; Δθ]| of those each start gives when it is
    followed alone."""
    robot = _without_closed_form(robot_by_name("ur5"))
    task = dynsim.load_task("one_way")
    path = cartesian_path(task).in_frame(task.base_for("ur5"))
    poses = path.poses.copy()
    poses[100:] = transform(np.eye(3), [0.0, 0.0, 0.05])
    alone = []
    for start in robot.ik_solutions(poses[0]):
        with pytest.raises(UnreachableError) as err:
            follow_path(robot, poses, path.t, seed=start, max_branches=1)
        alone.append((np.hypot(err.value.position_error, err.value.orientation_error),
                      err.value))
    assert len(alone) == 8 and len({e.time for _, e in alone}) == 1
    with pytest.raises(UnreachableError, match="leaves the reachable workspace") as err:
        follow_path(robot, poses, path.t)
    best = min(alone, key=lambda a: a[0])[1]
    assert err.value.time == best.time
    assert (err.value.position_error, err.value.orientation_error) == (
        best.position_error, best.orientation_error)


@pytest.mark.parametrize("case", ["line", "two samples", "turned"])
def test_the_best_ik_reported_beyond_the_reach_is_the_least_pose_error(robot_by_name, case):
    """The last pose of a joint line ending with the elbow straight is pushed 1 cm straight
    out, beyond the reach. The error reports the least pose error |[Δp; Δθ]| a joint
    vector within the limits leaves there, near the path: below 1 cm (the line's own last
    joint vector misses by exactly 1 cm, and tilting the flange trades a little rotation
    for more position), and equal to the local minimum MINPACK's Levenberg–Marquardt finds
    from that joint vector. Also for the line's last two samples only, and for a line on
    which joint 1 turns 5.5 rad within limits [−0.5, 6.5] (from the path's start the
    short way round to the last pose is blocked by the limit)."""
    robot = robot_by_name("ur5")
    q, t, _ = _stretched_path(robot)
    if case == "two samples":
        q, t = q[-2:], t[-2:]
    if case == "turned":
        t = np.linspace(0.0, 1.0, 201)
        q = q[0] + t[:, None] * (q[-1] - q[0])
        q[:, 0] = 5.5 * t
        lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
        lower[0], upper[0] = -0.5, 6.5
        robot = robot.with_limits(lower=lower, upper=upper)
    frames = joint_frames(robot.chain, q[-1])
    out = frames[3, :3, 3] - frames[1, :3, 3]  # from the shoulder to the wrist, straight
    poses = robot.forward_kinematics(q)
    poses[-1, :3, 3] += 0.01 * out / np.linalg.norm(out)
    with pytest.raises(UnreachableError, match="leaves the reachable workspace") as err:
        follow_path(robot, poses, t, seed=q[0], max_branches=1)
    assert err.value.time == t[-1]

    def error(x):
        return ik.pose_error(robot.forward_kinematics(x), poses[-1])

    fit = least_squares(error, q[-1], method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.all((fit.x > robot.lower_limits) & (fit.x < robot.upper_limits))
    best = error(fit.x)
    reported = np.hypot(err.value.position_error, err.value.orientation_error)
    assert reported < 0.01 - 1e-6
    assert reported == pytest.approx(np.linalg.norm(best), rel=1e-12)  # a minimum: stationary
    assert err.value.position_error == pytest.approx(np.linalg.norm(best[:3]), rel=1e-6)
    assert err.value.orientation_error == pytest.approx(np.linalg.norm(best[3:]), rel=1e-6)


def _near_the_other_wrist_singularity():
    """A UR5 joint line whose branches of the other shoulder pass within 0.003 rad of
    θ5 = 0, their wrist swinging up to 0.98 rad between samples 5 ms apart: knots every
    KNOT_SPACING_S are too sparse for those branches, not for the path's own."""
    qa = np.array([-0.372, -2.576, 1.312, -1.535, 2.545, 2.78])
    qb = np.array([0.097, -3.075, 1.662, -1.998, 2.448, 2.351])
    t = np.linspace(0.0, 1.0, 201)
    return qa + t[:, None] * (qb - qa), t


def test_no_branch_is_yielded_twice_when_later_starts_need_finer_knots(robot_by_name):
    """Shoulder joint capped at −0.9 rad and the seed on another branch: after the quick
    pass, three starts carry through the knots 50 ms apart and are yielded before one of
    the other shoulder needs the fine knots. That retry must not give the three again:
    each branch starts at its own IK solution of the first pose."""
    robot = robot_by_name("ur5")
    q, t = _near_the_other_wrist_singularity()
    upper = robot.upper_limits.copy()
    upper[1] = -0.9
    arm = _without_closed_form(robot.with_limits(lower=robot.lower_limits, upper=upper))
    seed = np.array([-0.37, -1.33, -1.31, -0.16, 2.54, 2.78])
    poses = robot.forward_kinematics(q)
    branches = list(path_branches(arm, poses, t, seed=seed))
    firsts = np.array([b[0] for b in branches])
    assert len(branches) >= 5
    gaps = np.abs(firsts[:, None] - firsts[None]).max(axis=2)
    assert gaps[~np.eye(len(firsts), dtype=bool)].min() > 1e-3
    assert any(np.allclose(b, q, atol=1e-9) for b in branches)


def test_the_starts_after_the_first_stay_quiet_when_finer_knots_find_nothing(robot_by_name):
    """Limits leave the other shoulder's two swinging branches only: once the path's own
    branch is yielded, those need the fine knots and fail there too. path_branches then
    simply ends (it raises only on the first next), after the path's own branch."""
    robot = robot_by_name("ur5")
    q, t = _near_the_other_wrist_singularity()
    lower, upper = robot.lower_limits.copy(), robot.upper_limits.copy()
    lower[2], lower[3], lower[4], upper[4] = 0.0, -3.0, -2.0, 2.6
    arm = _without_closed_form(robot.with_limits(lower=lower, upper=upper))
    poses = robot.forward_kinematics(q)
    assert len(arm.ik_solutions(poses[0], seed=q[0])) == 3
    branches = list(path_branches(arm, poses, t, seed=q[0]))
    assert len(branches) == 1
    np.testing.assert_allclose(branches[0], q, atol=1e-9)


def test_when_sparse_knots_show_before_any_branch_every_start_is_followed_again(
        robot_by_name, monkeypatch):
    """A solver said to fail at samples 10 and 40 of the path's own branch unless its guess
    is within 0.01 rad (the path moves 0.025 rad in 10 samples): the quick pass (first knot
    sample 40, guessed from sample 0) and the knots 50 ms apart (first knot sample 10,
    guessed from sample 0, also with 200 iterations) lose the path's own start; the
    swinging branch after it then shows those knots too sparse. Followed again with knots
    10 ms apart, every start, the path's own start comes first again."""
    robot = _without_closed_form(robot_by_name("ur5"))
    q, t = _near_the_other_wrist_singularity()
    poses = robot.forward_kinematics(q)
    solve = robot.solve_ik

    def narrow(targets, guesses, rest=None, max_iter=60):
        res = solve(targets, guesses, rest=rest, max_iter=max_iter)
        for k in (10, 40):
            on = np.all(targets == poses[k], axis=(1, 2))
            off = np.abs(guesses - q[k]).max(axis=1)
            fails = on & (off < 1.0) & (off > 0.01)
            if fails.any():
                res = replace(res, position_error=np.where(fails, 1.0, res.position_error))
        return res

    monkeypatch.setattr(robot, "solve_ik", narrow)
    np.testing.assert_allclose(follow_path(robot, poses, t, seed=q[0]), q, atol=1e-9)
