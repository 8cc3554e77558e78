"""Contracts of the numerical IK solver, of its one convergence test and of the reach bound.

The oracles are the documented meanings, not the solver's formulas: an error is "below
tol" part by part and strictly; the errors a result reports are the residuals of an
independent forward kinematics (Pinocchio's); a batch is only a speed-up; a step moves no
joint farther than ``max_step``; q stays within the limits; the pull of a redundant arm
moves it toward ``rest`` along its self-motion; the reach sphere bounds every
configuration and is tight where the bound is exact; the wrapped angle is the in-range
copy nearest the reference (found by enumerating copies).
"""

import copy
from dataclasses import replace

import numpy as np
import pytest

from dynsim.serial import ik
from dynsim.serial.chain import Chain
from dynsim.serial.kinematics import forward_kinematics, joint_frames
from dynsim.spatial import rot_axis, transform

# ---------------------------------------------------------------------------------------
# the one definition of a solution


@pytest.mark.parametrize(("error", "expected"), [
    ([0.4, 0, 0, 0.4, 0, 0], True),     # each part inside, though all six together are not
    ([0, 0.3, 0.3, 0, 0.3, 0.3], True),
    ([0, 0.6, 0, 0, 0, 0], False),      # position outside
    ([0, 0, 0, 0.6, 0, 0], False),      # rotation about x outside
    ([0, 0, 0, 0, 0, -0.6], False),     # rotation about z outside
    ([0.5, 0, 0, 0, 0, 0], False),      # exactly tol is not below it
    ([0, 0, 0, 0, 0.5, 0], False),
])
def test_converged_is_each_part_strictly_below_tol(error, expected):
    tol = 0.5  # exact in binary: an error of exactly tol is representable
    assert ik.converged(np.array(error, float), tol) == expected
    position, rotation = np.linalg.norm(error[:3]), np.linalg.norm(error[3:])
    res = ik.IKResult(np.zeros((1, 6)), np.array([position]), np.array([rotation]), 1)
    assert res.converged(tol)[0] == expected


def test_converged_is_batched_over_any_leading_shape():
    errors = np.zeros((2, 3, 6))
    errors[1, 2, 4] = 1.0
    assert ik.converged(errors[0, 0], 1e-9).shape == ()
    np.testing.assert_array_equal(ik.converged(errors, 1e-9), [[True] * 3, [True, True, False]])


def test_result_converged_by_default_accepts_1e_9():
    res = ik.IKResult(np.zeros((3, 6)), np.array([1e-10, 1e-8, 1e-10]),
                      np.array([1e-10, 1e-10, 1e-8]), 1)
    np.testing.assert_array_equal(res.converged(), [True, False, False])


def test_pose_error_is_the_twist_that_corrects_the_pose():
    rng = np.random.default_rng(0)
    actual = transform(rot_axis([0.6, 0.0, 0.8], 0.7), [0.1, -0.2, 0.3])
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    shift, angle = np.array([0.01, 0.02, -0.03]), 0.3
    target = transform(rot_axis(axis, angle) @ actual[:3, :3], actual[:3, 3] + shift)
    expected = np.r_[shift, angle * axis]
    np.testing.assert_allclose(ik.pose_error(actual, target), expected, atol=1e-15)
    many = ik.pose_error(np.broadcast_to(actual, (2, 3, 4, 4)), np.broadcast_to(target,
                                                                               (2, 3, 4, 4)))
    np.testing.assert_allclose(many, np.broadcast_to(expected, (2, 3, 6)), atol=1e-15)


@pytest.mark.parametrize("shape", [(6, 5), (6, 6), (6, 7), (3, 6, 7), "singular"])
def test_pseudo_inverse_meets_the_penrose_conditions(shape):
    rng = np.random.default_rng(1)
    if shape == "singular":  # exactly rank 5: a zero row
        jac = rng.normal(size=(6, 6))
        jac[2] = 0.0
    else:
        jac = rng.normal(size=shape)
    pinv = ik.pseudo_inverse(jac)
    assert pinv.shape == jac.shape[:-2] + jac.shape[:-3:-1]
    t = lambda x: np.swapaxes(x, -1, -2)  # noqa: E731
    for lhs, rhs in [(jac @ pinv @ jac, jac), (pinv @ jac @ pinv, pinv),
                     (jac @ pinv, t(jac @ pinv)), (pinv @ jac, t(pinv @ jac))]:
        np.testing.assert_allclose(lhs, rhs, atol=1e-10)


def test_pseudo_inverse_of_a_square_jacobian_is_its_inverse_near_a_singularity():
    # condition number 1e6: J⁻¹ keeps J⁺J = I to ~cond·eps; Jᵀ(JJᵀ)⁻¹ would lose cond²·eps
    rng = np.random.default_rng(2)
    u, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    v, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    jac = u @ np.diag([1.0, 1.0, 0.5, 0.1, 1e-3, 1e-6]) @ v.T
    assert np.abs(ik.pseudo_inverse(jac) @ jac - np.eye(6)).max() < 1e-8


# ---------------------------------------------------------------------------------------
# the damped least-squares solver


def _residuals(robot, q, targets):
    """|Δp| [m] and the rotation angle [rad] of each flange against its target, by Pinocchio."""
    actual = robot.forward_kinematics(q, backend="pinocchio")
    position = np.linalg.norm(targets[:, :3, 3] - actual[:, :3, 3], axis=1)
    rel = targets[:, :3, :3] @ np.swapaxes(actual[:, :3, :3], 1, 2)
    cos = np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0)
    return position, np.arccos(cos)


@pytest.fixture(scope="module")
def ur5_problem(robot_by_name):
    robot = robot_by_name("ur5")
    q = robot.random_configurations(40, seed=3) * 0.9
    guesses = q + np.random.default_rng(3).normal(scale=0.05, size=q.shape)
    return robot, robot.forward_kinematics(q), guesses


def test_every_target_the_solver_stops_is_a_solution_by_the_one_definition(ur5_problem):
    """A loose tol stops early, but never before :func:`ik.converged` accepts the target."""
    robot, targets, guesses = ur5_problem
    for tol in (1e-3, 1e-4):
        res = ik.solve(robot.chain, targets, guesses, tol=tol)
        assert res.converged(tol).all()
        position, rotation = _residuals(robot, res.q, targets)
        assert position.max() < tol and rotation.max() < tol


def test_a_batch_is_only_a_speed_up(ur5_problem):
    robot, targets, guesses = ur5_problem
    batch = ik.solve(robot.chain, targets[:8], guesses[:8], tol=1e-4)
    for k in range(8):
        alone = ik.solve(robot.chain, targets[k:k + 1], guesses[k:k + 1], tol=1e-4)
        np.testing.assert_allclose(alone.q[0], batch.q[k], rtol=0, atol=1e-14)
        assert alone.iterations <= batch.iterations


def test_reported_errors_are_the_remaining_residuals(ur5_problem):
    robot, targets, guesses = ur5_problem
    res = ik.solve(robot.chain, targets, guesses + 0.3, max_iter=1)  # one step: far off
    position, rotation = _residuals(robot, res.q, targets)
    assert position.min() > 1e-3 and rotation.min() > 1e-3
    np.testing.assert_allclose(res.position_error, position, rtol=1e-9)
    np.testing.assert_allclose(res.orientation_error, rotation, rtol=1e-7)


def test_tol_zero_runs_every_iteration_it_is_allowed(ur5_problem):
    robot, targets, _ = ur5_problem
    q = robot.random_configurations(3, seed=5)
    exact = robot.forward_kinematics(q)
    assert ik.solve(robot.chain, exact, q, tol=0.0, max_iter=7).iterations == 7
    res = ik.solve(robot.chain, exact, q, tol=0.0)  # the documented cap, max_iter=60
    assert res.iterations == 60 and np.abs(res.q - q).max() < 1e-12


def test_integer_guesses_are_taken_as_real_numbers(ur5_problem):
    robot, _, _ = ur5_problem
    q = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.4])
    res = ik.solve(robot.chain, robot.forward_kinematics(q)[None], np.array([[0, -1, 1, -1, 1, 0]]))
    assert res.converged(1e-10).all()
    np.testing.assert_allclose(robot.forward_kinematics(res.q[0]), robot.forward_kinematics(q),
                               atol=1e-10)


@pytest.mark.parametrize("max_step", [None, 0.2])
def test_no_joint_moves_farther_than_max_step_per_iteration(ur5_problem, max_step):
    robot, targets, _ = ur5_problem
    far = robot.random_configurations(len(targets), seed=11) * 0.5  # > 0.5 rad from the limits
    kwargs = {} if max_step is None else {"max_step": max_step}
    limit = 0.5 if max_step is None else max_step  # 0.5 rad: the documented default
    one = ik.solve(robot.chain, targets, far, max_iter=1, **kwargs)
    moved = np.abs(one.q - far).max(axis=1)
    assert moved.max() <= limit * (1 + 1e-12)
    assert np.mean(np.isclose(moved, limit, rtol=1e-12, atol=0)) > 0.5  # shortened, not cut
    two = ik.solve(robot.chain, targets, far, max_iter=2, **kwargs)
    assert np.abs(two.q - one.q).max() <= limit * (1 + 1e-12)


def test_joint_limits_hold_at_every_iteration(ur5_problem):
    robot, _, _ = ur5_problem
    q = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.4])
    lower, upper = q - 0.5, q + 0.5
    lower[0], upper[1] = q[0] + 0.1, q[1] - 0.1  # the pose lies beyond both limits
    chain = replace(robot.chain, lower=lower, upper=upper)
    target = robot.forward_kinematics(q)[None]
    for iters in (1, 3, 60):
        res = ik.solve(chain, target, ((lower + upper) / 2)[None], max_iter=iters)
        assert np.all(res.q >= lower) and np.all(res.q <= upper)
    assert res.q[0, 0] == lower[0] and res.q[0, 1] == upper[1]  # held at the limits


def test_guesses_on_a_singularity_are_handled(ur5_problem):
    """The damping keeps each step's system regular where J loses rank (wrist: q5 = 0)."""
    robot, _, _ = ur5_problem
    q = robot.random_configurations(60, seed=7) * 0.9
    singular = q.copy()
    singular[:, 4] = 0.0
    targets = robot.forward_kinematics(q + np.random.default_rng(7).normal(scale=0.3,
                                                                          size=q.shape))
    res = ik.solve(robot.chain, targets, singular)
    assert np.all(np.isfinite(res.q))
    assert res.converged(1e-10).mean() > 0.9


def test_targets_on_a_singularity_are_solved_from_guesses_near_them(ur5_problem):
    """The wrist singularity (q5 = 0) as the solution, as a UR's home pose is: the last
    steps approach it where J is singular to round-off and the damping (∝ the error) is
    below the last bit of J Jᵀ; every target is still solved (and nothing raises)."""
    robot, _, _ = ur5_problem
    q = robot.random_configurations(200, seed=1)
    q[:, 4] = 0.0
    guesses = q + np.random.default_rng(0).normal(scale=0.01, size=q.shape)
    res = ik.solve(robot.chain, robot.forward_kinematics(q), guesses)
    assert res.converged(ik.TOLERANCE).all()


def _with_smallest_singular_value(robot, q, joint, lo, hi, sigma):
    """``q`` with ``joint`` moved within [lo, hi] until J's smallest singular value is
    ``sigma`` (bisection; it is below sigma at lo, above at hi)."""
    def smallest(x):
        moved = q.copy()
        moved[joint] = x
        return np.linalg.svd(robot.jacobian(moved), compute_uv=False)[-1], moved

    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if smallest(mid)[0] < sigma else (lo, mid)
    return smallest(0.5 * (lo + hi))[1]


@pytest.mark.parametrize(("name", "joint", "lo", "hi"), [
    ("ur5", 4, 0.0, 0.01),                  # six joints: the wrist near q5 = 0
    ("so100", 2, -2.8588378, -2.8488),      # five joints (n < 6): the elbow near straight
])
def test_a_step_near_a_singularity_still_descends(robot_by_name, name, joint, lo, hi):
    """The damped step minimises |J Δq − e|² + λ²|Δq|², so whatever λ it never increases
    the linearised error: eᵀJΔq > 0 and |e − J Δq| < |e|, also where J's smallest singular
    value σ lies below λ (a wrong-signed damping, JJᵀ − λ²I, would climb along that
    direction). Here σ = 5e-5 (below the solver's λ of 1e-3·|e| = 1e-4) and the error,
    |e| = 0.1, lies all along σ's direction."""
    robot = robot_by_name(name)
    q = _with_smallest_singular_value(robot, robot.mid_range + 0.2 if name == "so100" else
                                      np.array([0.3, -1.2, 1.4, -0.8, 0.0, 0.4]),
                                      joint, lo, hi, 5e-5)
    jac = robot.jacobian(q)
    u, sigma, _ = np.linalg.svd(jac)
    assert sigma[-1] == pytest.approx(5e-5, rel=1e-6)
    e = 0.1 * u[:, len(sigma) - 1]
    pose = robot.forward_kinematics(q)
    angle = np.linalg.norm(e[3:])
    target = transform(rot_axis(e[3:] / angle, angle) @ pose[:3, :3], pose[:3, 3] + e[:3])
    np.testing.assert_allclose(ik.pose_error(pose, target), e, atol=1e-15)
    step = ik.solve(robot.chain, target[None], q[None], max_iter=1).q[0] - q
    assert np.abs(step).max() > 0.1  # a long step along the weak direction
    assert e @ jac @ step > 0.0
    assert np.linalg.norm(e - jac @ step) < np.linalg.norm(e)


def test_redundancy_is_pulled_toward_rest_along_the_self_motion(robot_by_name):
    """A redundant arm's solution keeps less of its offset from ``rest`` in the null space of J
    than the same solve pulled toward its own guesses; ``rest`` defaults to the guesses."""
    robot = robot_by_name("panda")
    rng = np.random.default_rng(1)
    q = np.clip(np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.5]) + rng.normal(scale=0.3,
                                                                               size=(20, 7)),
                robot.lower_limits + 0.1, robot.upper_limits - 0.1)
    targets = robot.forward_kinematics(q)
    guesses = np.clip(q + rng.normal(scale=0.3, size=q.shape), robot.lower_limits,
                      robot.upper_limits)
    rest = np.clip(q + rng.normal(scale=0.5, size=q.shape), robot.lower_limits,
                   robot.upper_limits)

    def self_motion_offset(x):
        jac = robot.jacobian(x)
        null = np.eye(7) - np.linalg.pinv(jac) @ jac
        return np.linalg.norm((null @ (x - rest)[..., None])[..., 0], axis=1)

    pulled = ik.solve(robot.chain, targets, guesses, rest=rest)
    default = ik.solve(robot.chain, targets, guesses)
    same = ik.solve(robot.chain, targets, guesses, rest=guesses)
    assert pulled.converged(1e-12).all() and default.converged(1e-12).all()
    np.testing.assert_array_equal(default.q, same.q)
    ratio = self_motion_offset(pulled.q) / self_motion_offset(default.q)
    assert ratio.max() < 1.0 and ratio.mean() < 0.9


# ---------------------------------------------------------------------------------------
# the reach sphere


def _chain(origins, axes, prismatic=None, lower=None, upper=None, flange=None) -> Chain:
    n = len(origins)
    prismatic = np.zeros(n, bool) if prismatic is None else np.asarray(prismatic)
    zero = np.zeros(n)
    return Chain("test", tuple(f"j{i}" for i in range(n)), np.asarray(origins, float),
                 np.asarray(axes, float), prismatic, np.ones(n), np.zeros((n, 3)),
                 np.tile(np.eye(3), (n, 1, 1)), np.eye(4) if flange is None else flange,
                 np.full(n, -np.pi) if lower is None else np.asarray(lower, float),
                 np.full(n, np.pi) if upper is None else np.asarray(upper, float),
                 np.ones(n), np.ones(n), zero, zero, np.zeros((n, 2)))


def _skew_chain() -> Chain:
    """Three revolute joints, the last two axes skew, and a flange off every axis."""
    return _chain([transform(np.eye(3), [0.0, 0.0, 0.1]),
                   transform(rot_axis([1.0, 0.0, 0.0], 0.9), [0.3, 0.0, 0.0]),
                   transform(rot_axis([0.0, 1.0, 0.0], 1.1), [0.2, 0.1, 0.05])],
                  [[0, 0, 1], [0, 0, 1], [0, 0, 1]],
                  flange=transform(rot_axis([0.3, 0.4, 0.5] / np.sqrt(0.5), 0.8),
                                   [0.05, -0.07, 0.12]))


def _in_base(chain, point, q):
    return forward_kinematics(chain, q)[..., :3, :3] @ point + forward_kinematics(chain,
                                                                                  q)[..., :3, 3]


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda", "stanford_arm", "so100", "skew",
                                  "skew, two joints"])
def test_reach_point_is_on_the_last_axis_at_the_common_normal(robot_by_name, name):
    if name.startswith("skew"):
        chain = _skew_chain()
        if name == "skew, two joints":  # the last two joints alone
            chain = replace(chain, **{k: getattr(chain, k)[1:] for k in (
                "joint_names", "origins", "axes", "prismatic", "masses", "coms", "inertias",
                "lower", "upper", "velocity_limits", "effort_limits", "armature", "viscous",
                "coulomb")})
    else:
        chain = robot_by_name(name).chain
    _, _, point = ik.reach_sphere(chain)
    q = np.random.default_rng(4).uniform(-1.0, 1.0, (20, chain.dof))
    frames = joint_frames(chain, q)
    axes = (frames[..., :3, :3] @ chain.axes[..., None])[..., 0]
    p = _in_base(chain, point, q)
    z, o = axes[:, -1], frames[:, -1, :3, 3]
    assert np.abs(np.cross(p - o, z)).max() < 1e-12  # on the last joint's axis
    zp, op = axes[:, -2], frames[:, -2, :3, 3]
    foot = op + ((p - op) * zp).sum(axis=1)[:, None] * zp  # nearest point of the axis before
    skew = np.linalg.norm(np.cross(zp, z), axis=1) > 1e-9
    assert skew.all() or not skew.any()
    if skew.any():  # the segment to the axis before is the common normal: ⊥ to both axes
        assert np.abs(((p - foot) * z).sum(axis=1)).max() < 1e-12


def test_reach_sphere_of_a_puma_wrist_is_the_wrist_centre(robot_by_name):
    robot = robot_by_name("puma560")
    centre, radius, point = robot.reach_sphere
    q = robot.random_configurations(10, seed=6)
    turned = q.copy()
    turned[:, 3:] = robot.random_configurations(10, seed=7)[:, 3:]
    np.testing.assert_allclose(_in_base(robot.chain, point, turned),
                               _in_base(robot.chain, point, q), atol=1e-12)


def _assert_bound(chain, samples=3000, tight_at=None):
    centre, radius, point = ik.reach_sphere(chain)
    assert centre.shape == (3,) and np.isfinite(radius)
    lo = np.where(np.isfinite(chain.lower), chain.lower, -np.pi)
    hi = np.where(np.isfinite(chain.upper), chain.upper, np.pi)
    q = np.random.default_rng(8).uniform(lo, hi, (samples, chain.dof))
    distance = np.linalg.norm(_in_base(chain, point, q) - centre, axis=1)
    assert distance.max() <= radius + 1e-12
    if tight_at is not None:  # the bound is exact: attained at these joint vectors
        at = np.linalg.norm(_in_base(chain, point, np.asarray(tight_at, float)) - centre,
                            axis=-1)
        np.testing.assert_allclose(at, radius, rtol=1e-12)


def test_reach_sphere_of_one_joint():
    _assert_bound(_chain([transform(np.eye(3), [0.2, 0.0, 0.1])], [[0, 1, 0]],
                         flange=transform(np.eye(3), [0.3, 0.0, 0.0])))


def test_reach_sphere_of_a_planar_arm_is_its_stretched_length():
    # three parallel axes, links 0.4 and 0.3 along x: the sphere is exact at q = 0
    chain = _chain([np.eye(4), transform(np.eye(3), [0.4, 0, 0]),
                    transform(np.eye(3), [0.3, 0, 0])], [[0, 0, 1]] * 3,
                   flange=transform(np.eye(3), [0.1, 0.0, 0.0]))
    _assert_bound(chain, tight_at=[[0.0, 0.0, 0.0], [1.0, 0.0, -2.0]])
    assert ik.reach_sphere(chain)[1] == pytest.approx(0.7, abs=1e-15)


def test_reach_sphere_of_a_slide_spans_its_travel():
    # a slide along z with travel [0.5, 2.5] m, then a turn about the same axis
    chain = _chain([np.eye(4), transform(np.eye(3), [0.0, 0.0, 0.2])], [[0, 0, 1]] * 2,
                   prismatic=[True, False], lower=[0.5, -np.pi], upper=[2.5, np.pi])
    centre, radius, _ = ik.reach_sphere(chain)
    _assert_bound(chain, tight_at=[[0.5, 0.0], [2.5, 1.0]])
    assert radius == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(centre, [0.0, 0.0, 1.7], atol=1e-15)


def test_reach_sphere_of_an_unbounded_slide_is_everything():
    chain = _chain([np.eye(4), transform(np.eye(3), [0.3, 0.0, 0.0])], [[1, 0, 0], [0, 0, 1]],
                   prismatic=[True, False], lower=[0.0, -np.pi], upper=[np.inf, np.pi])
    centre, radius, point = ik.reach_sphere(chain)
    assert radius == np.inf and centre.shape == (3,) and np.all(np.isfinite(centre))
    assert point.shape == (3,)


# ---------------------------------------------------------------------------------------
# wrapping closed-form angles into the joint limits


def _nearest_copy(q, reference, lower, upper):
    """The copy q + 2πk within [lower, upper] nearest ``reference``, by enumeration (or q)."""
    copies = q + 2 * np.pi * np.arange(-8, 9)
    inside = copies[(copies >= lower) & (copies <= upper)]
    return inside[np.argmin(np.abs(inside - reference))] if len(inside) else None


def test_wrap_into_limits_takes_the_in_range_copy_nearest_the_reference():
    rng = np.random.default_rng(9)
    lower = np.array([-2 * np.pi, -np.pi, -2.0, -np.pi, 0.0, -5.0])
    upper = np.array([2 * np.pi, np.pi, 2.5, np.pi, 3 * np.pi, 9.0])
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 6)
        reference = rng.uniform(lower - 20.0, upper + 20.0)  # also turns outside the limits
        got = ik.wrap_into_limits(q[None], reference, lower, upper)[0]
        for j in range(6):
            want = _nearest_copy(q[j], reference[j], lower[j], upper[j])
            if want is not None:
                assert got[j] == pytest.approx(want, abs=1e-12)


def test_wrap_into_limits_keeps_an_angle_on_its_limit():
    # ±π limits and a closed-form angle of exactly ±π (the limits are inclusive)
    lower, upper = np.full(2, -np.pi), np.full(2, np.pi)
    got = ik.wrap_into_limits(np.array([[np.pi, -np.pi]]), np.array([3.0, -3.0]), lower, upper)
    np.testing.assert_array_equal(got, [[np.pi, -np.pi]])


def test_a_seed_in_unwrapped_angles_still_finds_the_pose(robot_by_name):
    # a seed three turns away on every joint (an unwrapped joint path): the same pose is
    # reached within the limits, on the branch the wrapped seed picks
    robot = robot_by_name("ur5")
    q = np.array([0.3, -1.2, 1.4, -0.8, 1.2, 0.4])
    sol = robot.inverse_kinematics(robot.forward_kinematics(q), seed=q + 6 * np.pi)
    assert np.all(sol >= robot.lower_limits) and np.all(sol <= robot.upper_limits)
    np.testing.assert_allclose(robot.forward_kinematics(sol), robot.forward_kinematics(q),
                               atol=1e-10)


def test_numerical_solutions_are_the_nearest_copies_as_the_closed_forms_are(robot_by_name):
    """Without its closed form a UR5 (joints of ±2π) finds the same solutions in the same
    order: each joint on the copy nearest the seed within its limits, copies merged."""
    robot = robot_by_name("ur5")
    numerical = copy.copy(robot)
    numerical.__dict__["closed_form"] = None
    pose = np.array([[0.0, 0.0, 1.0, 0.35], [0.0, -1.0, 0.0, -0.35], [1.0, 0.0, 0.0, 0.25],
                     [0.0, 0.0, 0.0, 1.0]])  # a reachable pose, tool pointing along x
    for seed in (None, robot.mid_range + 1.0):
        exact = robot.ik_solutions(pose, seed=seed)
        found = numerical.ik_solutions(pose, seed=seed)
        assert len(exact) == 8
        np.testing.assert_allclose(found, exact, atol=1e-9)
