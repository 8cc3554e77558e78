"""forward_kinematics' contract: its tolerances, warm start, evidence and messages."""

from __future__ import annotations

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, TABLE1, VIBRATION, general_platform

from dynsim import ConvergenceError, DynsimError
from dynsim.stewart import forward_kinematics

POSE = np.array([0.06, -0.05, 0.05, np.radians(6), np.radians(-5), np.radians(7)])


def test_both_tolerances_are_inclusive():
    """A start whose residual is exactly ``tol`` (and whose next step exactly ``step_tol``)
    has converged: no step is taken."""
    lengths = VIBRATION.leg_lengths(POSE)
    at_home = forward_kinematics(VIBRATION, lengths).history[0]  # residual at the home start
    on_tol = forward_kinematics(VIBRATION, lengths, tol=at_home, step_tol=np.inf)
    assert on_tol.iterations == 0 and on_tol.residual == at_home
    with pytest.raises(ConvergenceError) as info:  # one step from home (0 + step = step)
        forward_kinematics(VIBRATION, lengths, tol=0.0, max_iter=1)
    first_step = np.abs(info.value.last).max()
    assert first_step > 1e-3
    on_step = forward_kinematics(VIBRATION, lengths, tol=1.0, step_tol=first_step)
    assert on_step.iterations == 0
    np.testing.assert_array_equal(on_step.pose, np.zeros(6))


def test_converged_checks_the_default_tolerance_inclusively():
    loose = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(POSE), tol=1e-4, step_tol=1.0)
    assert 1e-12 < loose.residual <= 1e-4
    assert not loose.converged()  # the default: 1e-12 m, as forward_kinematics'
    assert loose.converged(loose.residual)
    assert not loose.converged(np.nextafter(loose.residual, 0.0))


def test_near_a_singularity_the_step_not_the_residual_decides_convergence():
    """Close to a singular pose the leg residual is below ``tol`` while the pose is still
    nanometres off; the step tolerance makes Newton go on to the pose."""
    truth = np.array([-0.499, 0.466, 0.345, 0.705, 0.355, 0.999])
    lengths = HEXAPOD.leg_lengths(truth)
    guess = truth + 1e-3 * np.array([1, -1, 1, -1, 1, 1])
    result = forward_kinematics(HEXAPOD, lengths, guess)
    assert result.condition > 1e4
    assert np.abs(result.pose - truth).max() < 1e-10
    residual_only = forward_kinematics(HEXAPOD, lengths, guess, step_tol=np.inf)
    assert residual_only.residual <= 1e-12
    assert np.abs(residual_only.pose - truth).max() > 1e-9


def test_the_default_cap_is_20_newton_steps():
    """A general platform's pose 21 Newton steps from home: found with one more step allowed,
    refused with the default."""
    platform = general_platform()
    truth = np.array([0.1843090107523963, -0.14235988773066488, -0.020775709728688297,
                      0.10024512400027108, 0.47275530514666375, -0.9842350831363773])
    lengths = platform.leg_lengths(truth)
    found = forward_kinematics(platform, lengths, max_iter=21)
    assert found.iterations == 21
    np.testing.assert_allclose(found.pose, truth, atol=1e-10)
    with pytest.raises(ConvergenceError, match="after 20 iterations"):
        forward_kinematics(platform, lengths)


def test_the_evidence_is_numeric_and_a_converged_sample_s_history_stops():
    """iterations are integers, residuals floats, history NaN after each sample converged:
    cold-started and warm-started batches alike."""
    poses = np.stack([POSE * s for s in (0.0, 0.5, 1.0)])
    lengths = VIBRATION.leg_lengths(poses)
    for result in (forward_kinematics(VIBRATION, lengths, warm_start=False),
                   forward_kinematics(VIBRATION, lengths, chunk=1)):
        assert np.issubdtype(result.iterations.dtype, np.integer)
        assert result.residual.dtype == result.history.dtype == np.float64
        steps = np.arange(result.history.shape[0])[:, None]
        assert np.isnan(result.history[steps > result.iterations]).all()
        assert np.isfinite(result.history[steps <= result.iterations]).all()


def test_each_chunk_starts_from_the_last_solution_of_the_chunk_before():
    """A warm-started series solves chunk c exactly as a cold batch started from the last
    pose of chunk c - 1 (no sample of this slow motion needs a retry)."""
    t = np.linspace(0.0, 1.0, 48)
    motion = np.outer(np.sin(np.pi * t), POSE)
    lengths = VIBRATION.leg_lengths(motion)
    series = forward_kinematics(VIBRATION, lengths, chunk=16)
    for lo in (16, 32):
        chunk = forward_kinematics(VIBRATION, lengths[lo:lo + 16], guess=series.pose[lo - 1],
                                   warm_start=False)
        np.testing.assert_array_equal(series.pose[lo:lo + 16], chunk.pose)
        np.testing.assert_array_equal(series.iterations[lo:lo + 16], chunk.iterations)


# Newton on the vibration simulator converges in 2 steps from ``BASE`` to a pose ``STEP``
# away and needs 3 for one twice as far: with ``max_iter=2`` a sample two steps from its
# start fails there and is reachable only from its neighbour.
DIRECTION = np.array([1.0, -0.7, 0.5, 0.8, -0.6, 0.9]) * TABLE1
BASE, STEP = 0.3 * DIRECTION, 0.003 * DIRECTION


def test_the_ramp_used_below_is_two_newton_steps_per_step_and_three_for_two():
    one = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(BASE + STEP), BASE, max_iter=9)
    two = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(BASE + 2 * STEP), BASE,
                             max_iter=9)
    assert (one.iterations, two.iterations) == (2, 3)


def test_a_failed_sample_is_retried_from_the_solution_before_it():
    """Samples 1 and 2 fail from the guess; 1 is solved from sample 0's pose, then 2 from 1's."""
    ramp = BASE + np.arange(1, 4)[:, None] * STEP
    result = forward_kinematics(VIBRATION, VIBRATION.leg_lengths(ramp), BASE, max_iter=2)
    np.testing.assert_allclose(result.pose, ramp, atol=1e-10)


def test_the_first_sample_is_solved_from_the_guess_only():
    """Sample 0 cannot be reached from the guess in the steps allowed; sample 1 can, and
    sample 0 could be from sample 1's pose, but a pose is never taken from a later sample."""
    ramp = BASE + np.arange(2)[:, None] * STEP
    with pytest.raises(ConvergenceError, match="sample 0"):
        forward_kinematics(VIBRATION, VIBRATION.leg_lengths(ramp), BASE + 2 * STEP, max_iter=2)


def test_lengths_within_the_stroke_give_a_pose_however_loose_the_tolerance():
    """The stroke is judged on the lengths asked for, not on the solution's lengths, which
    may pass the stroke end by up to ``tol``."""
    lo, hi = VIBRATION.stroke
    lengths = VIBRATION.leg_lengths(np.array([0.0, 0.0, 0.135, 0.0, 0.0, 0.0]))
    lengths[:3] = hi[:3]  # the vertical legs at the end of their stroke
    result = forward_kinematics(VIBRATION, lengths, tol=1e-6, step_tol=1.0)
    solved = VIBRATION.leg_lengths(result.pose)
    assert np.abs(solved - lengths).max() <= 1e-6
    assert (solved > hi + 1e-12).any()  # beyond the stroke, by less than tol


def test_impossible_lengths_on_a_platform_without_stroke_name_the_platform_only():
    platform = general_platform()
    assert platform.stroke is None
    with pytest.raises(DynsimError, match=r"^lengths\[0\]\[4\] = 0 m is impossible for "
                       r"general_6_6$"):
        forward_kinematics(platform, [1.0, 1.0, 1.0, 1.0, 0.0, 1.0])


@pytest.mark.parametrize(("lengths", "guess", "message"), [
    (np.ones(5), None, r"^lengths: expected shape \(6,\) or \(T, 6\), got \(5,\)$"),
    (np.full(6, np.nan), None, r"^lengths: expected finite numbers$"),
    (np.ones((2, 6)) * 1.45, np.zeros((3, 6)),
     r"^guess: expected shape \(6,\) or \(2, 6\), got \(3, 6\)$"),
    (np.ones(6) * 1.45, np.zeros(4), r"^guess: expected shape \(6,\) or \(T, 6\), got \(4,\)$"),
])
def test_a_bad_shape_is_named_with_the_shape_expected(lengths, guess, message):
    with pytest.raises(DynsimError, match=message):
        forward_kinematics(VIBRATION, lengths, guess)


def test_a_chunk_below_one_is_refused_with_its_value():
    with pytest.raises(DynsimError, match=r"^chunk must be >= 1, got 0$"):
        forward_kinematics(VIBRATION, np.stack([VIBRATION.neutral_lengths] * 2), chunk=0)
