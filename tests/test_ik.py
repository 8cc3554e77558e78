"""Inverse kinematics: round trips on every catalog robot, closed-form branches, errors."""

import numpy as np
import pytest

from dynsim.catalog import catalog
from dynsim.errors import UnreachableError
from dynsim.serial import ik
from dynsim.spatial import pose_to_matrix, rot_axis

NAMES = sorted(catalog())


def _inner_samples(robot, count, seed):
    """Joint samples 5 % inside the limits (poses at the very limit corners are excluded)."""
    q = robot.random_configurations(count, seed=seed)
    lo = np.where(np.isfinite(robot.lower_limits), robot.lower_limits, -np.pi)
    hi = np.where(np.isfinite(robot.upper_limits), robot.upper_limits, np.pi)
    return lo + 0.05 * (hi - lo) + 0.9 * (q - lo)


@pytest.mark.parametrize("name", NAMES)
def test_round_trip(robot_by_name, name):
    robot = robot_by_name(name)
    for q in _inner_samples(robot, 6, seed=21):
        target = robot.forward_kinematics(q)
        sol = robot.inverse_kinematics(target, seed=q + 0.1)
        assert np.all(sol >= robot.lower_limits) and np.all(sol <= robot.upper_limits)
        np.testing.assert_allclose(robot.forward_kinematics(sol), target, atol=1e-10)


def test_closed_form_returns_every_branch_including_the_original(robot_by_name):
    robot = robot_by_name("puma560")
    assert ik.puma_type(robot.spec)
    for q in robot.random_configurations(50, seed=22):
        branches = ik.closed_form_branches(robot.spec, robot.forward_kinematics(q))
        assert len(branches) == 8
        np.testing.assert_allclose(robot.forward_kinematics(branches),
                                   np.broadcast_to(robot.forward_kinematics(q), (8, 4, 4)),
                                   atol=1e-12)
        wrapped = np.angle(np.exp(1j * (branches - q)))
        assert np.abs(wrapped).max(axis=1).min() < 1e-9


def test_nearest_branch_is_chosen(robot_by_name):
    robot = robot_by_name("puma560")
    q = np.radians([10, 40, -120, 20, 30, 40])
    assert np.allclose(robot.inverse_kinematics(robot.forward_kinematics(q), seed=q + 0.05), q)


def test_only_ur_like_arms_are_not_puma_type(robot_by_name):
    assert not ik.puma_type(robot_by_name("stanford_arm").spec)  # prismatic joint
    assert not ik.puma_type(robot_by_name("ur5").spec)  # a URDF robot has no DH spec


def test_numerical_solver_converges_quadratically(robot_by_name):
    robot = robot_by_name("ur5")
    q = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.4])
    target = robot.forward_kinematics(q)
    errors = []
    for iters in range(1, 7):
        res = ik.solve(robot.chain, target[None], (q + 0.05)[None], max_iter=iters, tol=0.0)
        errors.append(res.position_error[0] + res.orientation_error[0])
    # each step squares the error (roughly) until machine precision
    assert errors[3] < 1e-9 and errors[1] < errors[0] ** 1.5 * 10


def test_unreachable_pose_raises_with_residual(robot_by_name):
    robot = robot_by_name("ur3")
    far = pose_to_matrix([2.0, 0.0, 0.3], [np.pi, 0, 0])
    with pytest.raises(UnreachableError) as err:
        robot.inverse_kinematics(far)
    assert err.value.position_error > 1.0
    assert "no joint vector within limits reaches the pose" in str(err.value)


def test_redundant_arm_stays_near_seed(robot_by_name):
    robot = robot_by_name("panda")
    q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.5])
    sol = robot.inverse_kinematics(robot.forward_kinematics(q), seed=q + 0.02)
    assert np.abs(sol - q).max() < 0.1


def _max_error(robot, q, targets):
    """Largest position [m] / rotation [rad] error component, by Pinocchio's FK, (T,)."""
    actual = robot.forward_kinematics(q, backend="pinocchio")
    dp = targets[..., :3, 3] - actual[..., :3, 3]
    rel = targets[..., :3, :3] @ np.swapaxes(actual[..., :3, :3], -1, -2)
    # rotation vector of a small rotation R: vee((R - Rᵀ) / 2) = sin θ · axis
    dw = 0.5 * np.stack([rel[..., 2, 1] - rel[..., 1, 2], rel[..., 0, 2] - rel[..., 2, 0],
                         rel[..., 1, 0] - rel[..., 0, 1]], axis=-1)
    return np.maximum(np.abs(dp).max(axis=-1), np.abs(dw).max(axis=-1))


def test_numerical_solver_stops_once_within_the_requested_tolerance(robot_by_name):
    """Every returned error is below ``tol``, and a looser ``tol`` stops sooner, looser."""
    robot = robot_by_name("ur5")
    q = _inner_samples(robot, 40, seed=3)
    targets = robot.forward_kinematics(q)
    guesses = q + np.random.default_rng(3).normal(scale=0.05, size=q.shape)
    runs = {tol: ik.solve(robot.chain, targets, guesses, tol=tol) for tol in (1e-4, 1e-9)}
    runs[ik.TOLERANCE] = ik.solve(robot.chain, targets, guesses)  # the default
    assert ik.TOLERANCE == 1e-12
    for (tol, res), tighter in zip(runs.items(), (1e-9, 1e-12, None), strict=True):
        error = _max_error(robot, res.q, targets)
        assert error.max() < tol
        if tighter is not None:  # it stopped early: some errors are above the next tol
            assert error.max() > tighter
    iterations = [res.iterations for res in runs.values()]
    assert iterations == sorted(iterations) and len(set(iterations)) == 3


def test_inverse_kinematics_accepts_exactly_the_residual_it_is_told_to(robot_by_name):
    """A 5-joint arm cannot reach a pose pushed off its reachable set by ~1e-5: the error
    that remains decides, against ``tol``, between a solution and UnreachableError."""
    robot = robot_by_name("so100")
    assert robot.dof == 5
    q = robot.mid_range + 0.2
    pose = robot.forward_kinematics(q)
    # the direction of the task space no joint moves: the left null vector of J (6 × 5)
    off = np.linalg.svd(robot.jacobian(q))[0][:, -1] * 1e-5
    target = pose.copy()
    target[:3, 3] += off[:3]
    angle = np.linalg.norm(off[3:])
    target[:3, :3] = rot_axis(off[3:] / angle, angle) @ pose[:3, :3]
    floor = _max_error(robot, q, target)  # what the best joint vector leaves
    assert 1e-6 < floor < 1e-5
    sol = robot.inverse_kinematics(target, seed=q, tol=1e-4)
    assert _max_error(robot, sol, target) < 1e-4
    assert _max_error(robot, sol, target) == pytest.approx(floor, rel=1e-3)
    with pytest.raises(UnreachableError) as err:
        robot.inverse_kinematics(target, seed=q, tol=1e-6)
    assert err.value.position_error == pytest.approx(np.linalg.norm(off[:3]), rel=1e-2)
