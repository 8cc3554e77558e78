"""cartesian_path's contract: the sampling grid, the output series, the identities between
the path's own derivatives, time scaling, frames, and the guards with their messages."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dynsim.errors import ShapeError, SpecError
from dynsim.motion.cartesian import MIN_SEGMENT_STEPS, cartesian_path
from dynsim.spatial import pose_to_matrix
from dynsim.specs.task import Task

A = pose_to_matrix([0.4, -0.2, 0.3], np.radians([180, 0, 0]))
B = pose_to_matrix([0.5, 0.3, 0.2], np.radians([150, 20, 60]))
C = pose_to_matrix([0.3, 0.3, 0.4], np.radians([-30, -20, 150]))


def task_through(*poses, **kw) -> Task:
    """A trapezoidal task through ``poses``, with limits that give ~0.5 s moves."""
    kw = {"speed": 0.5, "accel": 2.0, "angular_speed": math.radians(90),
          "angular_accel": math.radians(360), "sample_period": 0.01, "source": "cell.yaml"} | kw
    return Task(name="contract", waypoints=np.stack(poses), **kw)


SWINGS = task_through(A, B, C, dwell=np.array([0.0, 0.25, 0.0]))


def _moving_grid(path, k):
    """Times and output flags of segment k's grid samples (its switch pairs left out)."""
    on = (path.segment == k) & ~path.at_rest
    t, out = path.t[on], path.output[on]
    repeated = np.isin(t, t[1:][np.diff(t) == 0])
    return t[~repeated], out[~repeated]


@pytest.mark.parametrize(("period", "parts"), [(0.005, 1), (0.01, 2), (0.0101, 3)])
def test_the_period_is_split_into_the_fewest_equal_steps_of_at_most_5_ms(period, parts):
    path = cartesian_path(dataclasses.replace(SWINGS, sample_period=period))
    assert path.output.dtype == bool
    for k, (start, end) in enumerate(path.segment_times):
        t, out = _moving_grid(path, k)
        steps = np.diff(t)
        assert steps.max() <= 0.005 * (1 + 1e-9)  # the evaluation step
        np.testing.assert_allclose(steps, steps[0], rtol=1e-9)  # uniform on the segment
        # the output series: every `parts`-th sample, the end included, at most a period
        # apart and no more of them than that needs
        n_out = math.ceil((end - start) / period - 1e-9)
        assert out[-1] and t[-1] == end
        np.testing.assert_array_equal(np.flatnonzero(out[::-1]) % parts, 0)
        assert out.sum() == n_out + (k == 0)  # the very first sample is output too
        assert len(t) == n_out * parts + (k == 0)


@pytest.mark.parametrize(("period", "outputs"), [(0.012, 1), (0.0025, 3)])
def test_a_short_move_has_at_least_min_segment_steps(period, outputs):
    """1 mm at 100 m/s² takes 6.3 ms: at a 12 ms period one output step (its end) after the
    start, at 2.5 ms three; each split into equal evaluation steps, at least
    MIN_SEGMENT_STEPS in all (5 ms would allow one to three, but a segment's samples are
    its time-optimal gridpoints too)."""
    end = A.copy()
    end[:3, 3] += [0.001, 0.0, 0.0]
    path = cartesian_path(task_through(A, end, accel=100.0, sample_period=period))
    assert 0.005 < path.duration < 0.012
    moving = (path.segment == 0) & ~path.at_rest
    out = path.output[moving]  # the output flags of every sample, switch pairs included
    assert out[0] and out.sum() == outputs + 1 and path.t[moving][-1] == path.duration
    steps = np.diff(np.unique(path.t[moving]))
    assert len(steps) >= MIN_SEGMENT_STEPS
    assert steps.max() <= path.duration / MIN_SEGMENT_STEPS * (1 + 1e-9)


def test_the_output_series_skips_the_switch_samples():
    """A phase switch adds two samples (one per one-sided acceleration), not output ones."""
    path = cartesian_path(SWINGS)
    pairs = np.flatnonzero(np.diff(path.t) == 0)
    moving_pairs = pairs[~path.at_rest[pairs]]
    assert len(moving_pairs) >= 4  # two switches on each of the two trapezoids
    assert not path.output[moving_pairs].any() and not path.output[moving_pairs + 1].any()


def test_a_switch_on_a_grid_point_is_sampled_twice_and_stays_in_the_output_series():
    """0.3 m at 1 m/s and 10 m/s²: switches at 0.1 s and 0.3 s, on the 5 ms grid of a
    0.4 s move. The grid point there gives way to the switch pair and hands it its output
    flag: each switch time is sampled exactly twice and the output series stays uniform."""
    end = A.copy()
    end[:3, 3] += [0.3, 0.0, 0.0]
    path = cartesian_path(task_through(A, end, speed=1.0, accel=10.0))
    assert path.duration == pytest.approx(0.4, abs=1e-15)
    times, counts = np.unique(path.t, return_counts=True)
    switch = times[counts > 1]
    np.testing.assert_allclose(switch, [0.1, 0.3], atol=1e-15)
    assert counts.max() == 2
    out = path.t[path.output]
    np.testing.assert_allclose(np.diff(out), 0.01, rtol=1e-9)
    for s in switch:
        assert path.output[path.t == s].sum() == 1


def test_the_path_derivatives_give_its_twist_and_accel_in_any_frame_and_timing():
    """twist = dX/dr ṙ and accel = dX/dr r̈ + d²X/dr² ṙ² (zero at rest), for the path, the
    same path in another frame, and the path run slower or faster."""
    path = cartesian_path(SWINGS)
    frame = pose_to_matrix([0.2, -0.1, 0.05], np.radians([5, -10, 60]))
    for p in (path, path.in_frame(frame), path.time_scaled(1.7), path.time_scaled(0.5)):
        first, second = p.path_derivatives()
        assert first.shape == second.shape == (len(p.t), 6)
        np.testing.assert_allclose(first * p.rd[:, None], p.twist, rtol=0, atol=1e-12)
        np.testing.assert_allclose(first * p.rdd[:, None] + second * (p.rd**2)[:, None],
                                   p.accel, rtol=0, atol=1e-11)
        assert not first[p.at_rest].any() and not second[p.at_rest].any()
        assert p.at_rest.any() and np.abs(first[~p.at_rest]).max() > 0.1


def test_the_waypoints_are_visited_at_the_waypoint_times_at_any_timing():
    for k in (1.0, 1.7, 0.5):
        path = cartesian_path(SWINGS, time_scale=k)
        assert path.waypoint_times[0] == 0.0 and path.time_scale == k
        for visit, when in zip(path.waypoint_ids, path.waypoint_times, strict=True):
            at = np.flatnonzero(path.t == when)
            assert at.size
            np.testing.assert_allclose(path.poses[at[0]], SWINGS.waypoints[visit], atol=1e-12)
    np.testing.assert_allclose(cartesian_path(SWINGS, time_scale=2.0).t,
                               2.0 * cartesian_path(SWINGS).t, rtol=1e-15)


def test_a_bad_time_scale_is_refused_with_its_value():
    with pytest.raises(ShapeError, match=r"^time_scale: must be a finite number > 0, got 0\.0$"):
        cartesian_path(SWINGS).time_scaled(0.0)


def test_sample_bookkeeping_has_integer_segments_and_boolean_flags():
    path = cartesian_path(SWINGS)
    assert np.issubdtype(path.segment.dtype, np.integer)
    assert path.at_rest.dtype == path.output.dtype == bool
    np.testing.assert_array_equal(np.unique(path.segment[~path.at_rest]), [0, 1])
    np.testing.assert_array_equal(np.unique(path.segment[path.at_rest]), [0])  # B's dwell


def test_all_same_waypoints_give_one_sample_on_the_first_segment():
    path = cartesian_path(task_through(A, A, A))
    assert len(path.t) == 1 and path.t[0] == 0.0
    np.testing.assert_array_equal(path.poses[0], A)
    assert path.segment.tolist() == [0] and path.segment.dtype.kind == "i"
    assert path.output.tolist() == [True] and path.output.dtype == bool
    assert path.at_rest.tolist() == [True]


def test_an_empty_segment_adds_no_dwell():
    """B -> B takes no time, so the dwell after it is not spent."""
    plain = cartesian_path(task_through(A, B))
    repeated = cartesian_path(task_through(A, B, B, dwell=np.array([0.0, 0.0, 0.5])))
    assert repeated.duration == plain.duration
    assert not repeated.at_rest[1:].any()


def test_a_malformed_path_is_refused_naming_what_is_wrong():
    path = cartesian_path(SWINGS)
    n = len(path.t)
    with pytest.raises(ShapeError, match=rf"^CartesianPath\.twist: expected shape \({n}, 6\), "
                       rf"got \({n - 1}, 6\)$"):
        dataclasses.replace(path, twist=path.twist[:-1])
    with pytest.raises(ShapeError, match="^CartesianPath: need one more waypoint visit than "
                       "segments$"):
        dataclasses.replace(path, waypoint_ids=path.waypoint_ids[:-1],
                            waypoint_times=path.waypoint_times[:-1])
    with pytest.raises(ShapeError, match="^CartesianPath.t: must be non-empty and "
                       "non-decreasing$"):
        dataclasses.replace(path, t=path.t[::-1])
    with pytest.raises(ShapeError, match="^frame: expected a finite rigid"):
        path.in_frame(np.diag([2.0, 1, 1, 1]))


def _refusal(task: Task) -> str:
    """The message of the SpecError that sampling ``task`` raises."""
    with pytest.raises(SpecError) as info:
        cartesian_path(task)
    return str(info.value)


def test_a_move_too_short_to_sample_is_refused_naming_its_waypoint():
    near = A.copy()
    near[:3, 3] += [1e-10, 0.0, 0.0]  # 0.1 nm at 1e12 m/s²: a move of 2e-11 s
    task = task_through(A, near, B, speed=1e6, accel=1e12)
    assert _refusal(task) == (
        "cell.yaml: waypoints[1]: the move there takes 2e-11 s, too short to sample at "
        "t = 0 s; expected a speed_m_s and accel_m_s2 (and angular limits) that make each "
        "move last a measurable time")


def test_a_path_of_too_many_samples_is_refused_before_it_is_sampled():
    """A 1e8 s dwell at 5 ms per sample: 2e10 samples, refused by the estimate (sampling
    it would need terabytes)."""
    task = task_through(A, B, dwell=np.array([0.0, 1e8]))
    assert _refusal(task) == (
        "cell.yaml: sample_period_s: the path lasts 1e+08 s: at 0.005 s per sample that is "
        "more than 2,000,000 samples (check the period, the accelerations, the dwells and "
        "the cycles)")


def test_too_many_waypoint_visits_are_refused_naming_the_cycles():
    task = task_through(A, B, cycles=1_000_001)  # 2,000,002 visits
    assert _refusal(task) == ("cell.yaml: cycles: 1000001 cycles of 2 waypoints: at most "
                              "2,000,000 samples are allowed")
