from __future__ import annotations

import itertools

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, TABLE1, VIBRATION, general_platform, random_poses
from hypothesis import given, settings
from hypothesis import strategies as st

from dynsim import ConvergenceError, DynsimError, ForwardKinematicsResult, ShapeError
from dynsim.spatial import matrix_to_rpy, rpy_to_matrix
from dynsim.stewart import forward_kinematics


def _table1_poses(n=2000, seed=0):
    """Feasible poses in the Table 1 box: random ones plus every per-axis extreme."""
    poses = random_poses(n, TABLE1, seed=seed)
    extremes = np.concatenate([np.diag(TABLE1), -np.diag(TABLE1)])
    poses = np.concatenate([poses, extremes])
    return poses[VIBRATION.feasible(poses)]


def test_fk_inverts_ik_over_the_table1_workspace():
    poses = _table1_poses()
    assert len(poses) > 100
    result = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(poses), warm_start=False)
    assert isinstance(result, ForwardKinematicsResult)
    assert np.abs(result.pose - poses).max() < 1e-10
    assert result.residual.max() <= 1e-12
    assert result.converged()


def test_fk_needs_at_most_8_iterations_from_home_in_the_table1_ranges():
    poses = _table1_poses(4000, seed=1)
    corners = np.array(list(itertools.product(*[[-1, 0, 1]] * 6))) * TABLE1
    poses = np.concatenate([poses, corners[VIBRATION.feasible(corners)]])
    result = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(poses), warm_start=False)
    assert result.iterations.max() <= 8
    assert result.residual.max() <= 1e-12


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6))
def test_fk_round_trip_symmetric_hexapod(unit):
    pose = np.array(unit) * [0.3, 0.3, 0.3, 0.3, 0.3, 0.3]
    result = forward_kinematics(HEXAPOD, HEXAPOD.leg_lengths(pose))
    np.testing.assert_allclose(result.pose, pose, rtol=0, atol=1e-10)


def test_newton_converges_quadratically():
    pose = np.array([0.06, -0.05, 0.05, np.radians(6), np.radians(-5), np.radians(7)])
    result = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(pose))
    hist = result.history
    assert hist.shape == (result.iterations + 1,)
    assert hist[-1] <= 1e-12 and hist[0] > 1e-2
    # e_{k+1} <= C e_k² once in the basin, with a modest C: quadratic, not linear
    pairs = [(a, b) for a, b in zip(hist[:-1], hist[1:], strict=True) if a < 0.05]
    assert len(pairs) >= 3
    assert all(b <= 10.0 * a**2 for a, b in pairs)
    # the number of correct digits about doubles (above the rounding floor)
    late = [(a, b) for a, b in pairs if a < 1e-3 and b > 1e-15]
    assert late and all(np.log10(b) <= 1.8 * np.log10(a) for a, b in late)


def test_batched_series_and_single_agree():
    t = np.linspace(0, 2, 400)
    motion = np.stack([0.05 * np.sin(2 * np.pi * f * t + k) for k, f in
                       enumerate([1.0, 1.3, 0.7, 0.9, 1.1, 0.5])], axis=1) * \
        [1, 1, 1, 1.6, 1.6, 1.6]
    lengths = VIBRATION.leg_lengths(motion)
    series = forward_kinematics(VIBRATION, lengths)  # warm-started chunks
    sequential = forward_kinematics(VIBRATION, lengths, chunk=1)
    cold = forward_kinematics(VIBRATION, lengths, warm_start=False)
    for r in (series, sequential, cold):
        assert r.pose.shape == (400, 6)
        assert np.abs(r.pose - motion).max() < 1e-10
    assert sequential.iterations.mean() < cold.iterations.mean()  # warm start pays off
    single = forward_kinematics(VIBRATION, lengths[123])
    np.testing.assert_allclose(single.pose, motion[123], atol=1e-10)
    per_sample = forward_kinematics(VIBRATION, lengths, guess=motion + 1e-3)
    assert per_sample.iterations.max() <= 3


def test_general_6_6_platform_converges_to_the_nearest_assembly_mode():
    platform = general_platform()
    known = np.array([0.05, -0.1, 0.15, 0.2, -0.15, 0.3])
    lengths = platform.leg_lengths(known)
    guess = known + [0.02, -0.02, 0.02, np.radians(3), np.radians(-3), np.radians(3)]
    result = forward_kinematics(platform, lengths, guess)
    np.testing.assert_allclose(result.pose, known, atol=1e-10)


def test_planar_platform_has_a_mirror_assembly_mode_and_newton_picks_the_nearest():
    platform = general_platform(planar=True)
    known = np.array([0.05, -0.1, 0.15, 0.2, -0.15, 0.3])
    lengths = platform.leg_lengths(known)
    # the reflection of the platform through the base plane has the same leg lengths
    mirror_origin = known[:3] + [0, 0, platform.home_height]
    mirror_origin[2] *= -1
    flip = np.diag([1.0, 1.0, -1.0])
    rot = flip @ rpy_to_matrix(known[3:]) @ flip

    mirror = np.concatenate([mirror_origin - [0, 0, platform.home_height], matrix_to_rpy(rot)])
    np.testing.assert_allclose(platform.leg_lengths(mirror), lengths, atol=1e-12)
    near_known = forward_kinematics(platform, lengths, known + 0.02)
    near_mirror = forward_kinematics(platform, lengths, mirror + 0.02)
    np.testing.assert_allclose(near_known.pose, known, atol=1e-10)
    np.testing.assert_allclose(near_mirror.pose, mirror, atol=1e-10)


def test_lengths_outside_the_stroke_raise():
    lengths = VIBRATION.neutral_lengths + [0, 0, 0.2, 0, 0, 0]
    with pytest.raises(DynsimError, match=r"lengths\[0\]\[2\].*stroke"):
        forward_kinematics(VIBRATION, lengths)


def test_impossible_lengths_raise_convergence_error():
    """Legs of 1 cm cannot span a platform 1 m wide: no pose exists, none is returned."""
    platform = general_platform()
    with pytest.raises(ConvergenceError) as info:
        forward_kinematics(platform, np.full(6, 0.01))
    assert info.value.iterations is not None and info.value.residual > 1e-3


@pytest.mark.parametrize("length", [-1.0, 0.0])
def test_non_positive_lengths_raise(length):
    with pytest.raises(DynsimError, match=r"lengths\[0\]\[2\] = .* impossible"):
        forward_kinematics(HEXAPOD, [3.0, 3.0, length, 3.0, 3.0, 3.0])


def test_the_stroke_ends_are_reachable_and_a_micrometre_beyond_is_not():
    """Heave by exactly the stroke puts the vertical legs at the ends of their stroke."""
    lo, hi = VIBRATION.stroke
    for z, end in ((0.135, hi), (-0.135, lo)):
        pose = np.array([0.0, 0.0, z, 0.0, 0.0, 0.0])
        lengths = VIBRATION.leg_lengths(pose)
        np.testing.assert_allclose(lengths[:3], end[:3], rtol=0, atol=1e-15)
        lengths[:3] = end[:3]  # exactly at the end
        np.testing.assert_allclose(forward_kinematics(VIBRATION, lengths).pose, pose,
                                   atol=1e-10)
        lengths[1] += np.sign(z) * 1e-6
        with pytest.raises(DynsimError, match=r"lengths\[0\]\[1\] .* \(stroke "
                           rf"\[{lo[1]:.6g}, {hi[1]:.6g}\] m\)"):
            forward_kinematics(VIBRATION, lengths)


def test_a_sample_the_warm_start_cannot_reach_is_retried_from_its_neighbour():
    """With a tight cap, a chunk's warm start is too far for its later samples; each is
    solved again from the sample before it, and the series still comes out right."""
    t = np.linspace(0.0, 1.0, 64)
    motion = np.stack([0.08 * np.sin(2 * np.pi * t + k) for k in range(6)], axis=1) \
        * [1, 1, 1, 2, 2, 2]
    motion = motion[VIBRATION.feasible(motion)]
    lengths = VIBRATION.leg_lengths(motion)
    with pytest.raises(ConvergenceError):  # the second chunk from the first one's end
        forward_kinematics(VIBRATION, lengths[16:32], guess=motion[15], max_iter=4,
                           warm_start=False)
    result = forward_kinematics(VIBRATION, lengths, max_iter=4, chunk=16)
    np.testing.assert_allclose(result.pose, motion, atol=1e-10)
    assert result.residual.max() <= 1e-12 and result.iterations.max() <= 4
    # each sample's history ends at its residual, after its own number of steps
    final = result.history[result.iterations, np.arange(len(motion))]
    np.testing.assert_array_equal(final, result.residual)


def test_singular_solution_is_refused():
    """Lengths of the flat (singular) pose, started right there: the pose is not determined."""
    flat = np.array([0, 0, -HEXAPOD.home_height, 0, 0, 0])
    with pytest.raises(ConvergenceError, match="singular|converge"):
        forward_kinematics(HEXAPOD, HEXAPOD.leg_lengths(flat), guess=flat)


def test_iteration_cap_raises_with_the_last_iterate():
    pose = np.array([0.1, 0.0, 0.0, 0.0, 0.2, 0.0])
    with pytest.raises(ConvergenceError) as info:
        forward_kinematics(VIBRATION, VIBRATION.leg_lengths(pose), max_iter=1)
    assert info.value.iterations == 1
    assert info.value.last.shape == (6,)
    assert info.value.residual > 1e-12


@pytest.mark.parametrize(("lengths", "guess"), [
    (np.ones(5), None),
    (np.full(6, np.nan), None),
    (np.ones((2, 6)) * 1.45, np.zeros((3, 6))),
    (np.ones(6) * 1.45, np.zeros(4)),
])
def test_bad_shapes_raise(lengths, guess):
    with pytest.raises(ShapeError):
        forward_kinematics(VIBRATION, lengths, guess)


def test_fk_refuses_a_pose_outside_the_joint_cones():
    import dynsim
    from dynsim.errors import WorkspaceError

    platform = dynsim.load_platform("vibration_simulator")
    lengths = [1.57719603, 1.38616876, 1.48463604, 1.53942874, 1.36709368, 1.33006117]
    with pytest.raises(WorkspaceError, match="outside the joint limits: leg 3") as info:
        forward_kinematics(platform, lengths)
    assert (info.value.sample, info.value.leg) == (0, 3)
    assert info.value.reason == "platform joint limit"


def test_the_iteration_cap_is_the_number_of_newton_steps_allowed():
    """A cap equal to the steps the solve needs is enough; one fewer is not."""
    pose = np.array([0.06, -0.05, 0.05, np.radians(6), np.radians(-5), np.radians(7)])
    lengths = VIBRATION.leg_lengths(pose)
    needed = forward_kinematics(VIBRATION, lengths).iterations
    assert needed >= 3  # a real Newton solve, not a start at the answer
    exact = forward_kinematics(VIBRATION, lengths, max_iter=needed)
    assert exact.iterations == needed and exact.history.shape == (needed + 1,)
    np.testing.assert_allclose(exact.pose, pose, atol=1e-10)
    with pytest.raises(ConvergenceError) as info:
        forward_kinematics(VIBRATION, lengths, max_iter=needed - 1)
    assert info.value.iterations == needed - 1


@pytest.mark.parametrize("warm_start", [False, True])
def test_a_batch_converges_with_a_cap_equal_to_its_slowest_sample(warm_start):
    poses = np.concatenate([np.zeros((1, 6)), random_poses(7, 0.5 * TABLE1, seed=5)])
    lengths = VIBRATION.leg_lengths(poses)
    needed = forward_kinematics(VIBRATION, lengths, warm_start=warm_start, chunk=2).iterations
    assert needed[0] == 0 and needed.max() >= 3  # home needs no step; the others do
    cap = int(needed.max())
    exact = forward_kinematics(VIBRATION, lengths, max_iter=cap, warm_start=warm_start,
                               chunk=2)
    np.testing.assert_array_equal(exact.iterations, needed)
    np.testing.assert_allclose(exact.pose, poses, atol=1e-10)
    assert exact.history.shape == (cap + 1, len(poses))
    with pytest.raises(ConvergenceError):
        forward_kinematics(VIBRATION, lengths, max_iter=cap - 1, warm_start=warm_start,
                           chunk=2)


def test_the_result_carries_its_own_evidence():
    """residual = max |l(pose) - lengths| and condition = the normalised Jacobian's, single
    and batched."""
    from dynsim.stewart.jacobian import singularity_measures

    poses = random_poses(5, 0.5 * TABLE1, seed=9)
    lengths = VIBRATION.leg_lengths(poses)
    batch = forward_kinematics(VIBRATION, lengths)
    np.testing.assert_array_equal(
        batch.residual, np.abs(VIBRATION.leg_lengths(batch.pose) - lengths).max(axis=1))
    np.testing.assert_array_equal(batch.condition,
                                  singularity_measures(VIBRATION, batch.pose).condition)
    assert batch.history.shape == (batch.iterations.max() + 1, 5)
    single = forward_kinematics(VIBRATION, lengths[2])
    assert isinstance(single.residual, float) and isinstance(single.condition, float)
    assert single.residual == np.abs(VIBRATION.leg_lengths(single.pose) - lengths[2]).max()
    assert single.condition == pytest.approx(batch.condition[2], rel=1e-9)


def test_a_solution_worse_conditioned_than_allowed_is_refused_with_the_evidence():
    home = VIBRATION.neutral_lengths
    pose = np.array([0.05, 0.0, 0.03, 0.0, 0.2, 0.0])
    lengths = VIBRATION.leg_lengths(pose)
    ok = forward_kinematics(VIBRATION, lengths)
    best = forward_kinematics(VIBRATION, home).condition
    assert best < ok.condition  # home is better conditioned than the tilted pose
    exact = forward_kinematics(VIBRATION, lengths, max_condition=ok.condition)  # <= passes
    np.testing.assert_allclose(exact.pose, pose, atol=1e-10)
    cap = 0.5 * (best + ok.condition)
    with pytest.raises(ConvergenceError, match=r"sample 0 ended at a \(near-\)singular pose: "
                       rf"condition number .* > {cap:.3g}") as info:
        forward_kinematics(VIBRATION, lengths, max_condition=cap)
    err = info.value
    np.testing.assert_allclose(err.last, pose, atol=1e-10)
    assert err.residual <= 1e-12 and err.iterations == ok.iterations
    with pytest.raises(ConvergenceError, match="sample 1 ended") as info:  # a batch: all poses
        forward_kinematics(VIBRATION, np.stack([home, lengths]), max_condition=cap)
    assert info.value.last.shape == (2, 6)


def test_a_singular_sample_in_a_batch_is_the_one_named():
    """The flat pose of the hexapod has a singular Jacobian: only that sample fails."""
    flat = np.array([0, 0, -HEXAPOD.home_height, 0, 0, 0])
    good = np.array([0.1, -0.1, 0.2, 0.1, 0.0, -0.1])
    lengths = HEXAPOD.leg_lengths(np.stack([good, flat]))
    with pytest.raises(ConvergenceError, match="sample 1") as info:
        forward_kinematics(HEXAPOD, lengths, guess=np.stack([good + 0.01, flat]))
    np.testing.assert_allclose(info.value.last[0], good, atol=1e-10)
