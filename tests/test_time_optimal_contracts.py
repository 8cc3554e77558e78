"""time_optimal's contract at the edges of a task: a task that does not move, a segment
between equal waypoints, dwells, and the tolerance of ``within_limits``.

Oracles: the task's own timing (a still task takes no time; an empty segment neither; dwells
are kept as planned) and the documented meaning of ``within_limits`` (every limit held to
``tol``, relative, inclusive).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.evaluation.time_optimal import time_optimal


@pytest.fixture(scope="module")
def task():
    return dynsim.load_task("default")


@pytest.fixture(scope="module")
def repeated(robot_by_name, task):
    """The UR5 over waypoints 0, 1, 1 (segment 1 does not move), dwelling 0.1 s at 1."""
    ur5 = robot_by_name("ur5")
    w = task.waypoints
    job = replace(task, waypoints=np.stack([w[0], w[1], w[1]]), dwell=np.array([0.0, 0.1, 0.0]))
    motion = dynsim.plan(ur5, job)
    return motion, time_optimal(ur5, motion, motor=True)


def test_a_task_that_does_not_move_takes_no_time(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    still = replace(task, waypoints=np.stack([task.waypoints[0]] * 3), dwell=np.zeros(3))
    best = time_optimal(ur5, dynsim.plan(ur5, still), motor=True)
    assert (best.cycle_time_s, best.moving_time_s, best.binding) == (0.0, 0.0, None)
    assert best.motion.t.tolist() == [0.0] and best.within_limits()
    np.testing.assert_array_equal(best.motion.segment_times, np.zeros((2, 2)))


def test_a_segment_between_equal_waypoints_takes_no_time(repeated):
    planned, best = repeated
    spans = best.motion.segment_times
    assert spans.shape == (2, 2) and spans[1, 0] == spans[1, 1] == spans[0, 1] > 0
    assert best.moving_time_s == pytest.approx(np.sum(spans[:, 1] - spans[:, 0]), rel=1e-12)
    assert best.cycle_time_s - best.moving_time_s == pytest.approx(0.1, abs=1e-12)
    assert best.motion.t[0] == 0.0 and np.all(np.diff(best.motion.t) >= 0)
    assert best.cycle_time_s < planned.duration


def test_within_limits_is_inclusive_to_its_relative_tolerance(repeated):
    _, best = repeated
    assert replace(best, max_limit_ratio=1.0 + 1e-6).within_limits()  # 1e-6 by default
    assert not replace(best, max_limit_ratio=1.0 + 2e-6).within_limits()
    assert replace(best, max_limit_ratio=1.05).within_limits(tol=0.05)
    assert not replace(best, max_limit_ratio=1.06).within_limits(tol=0.05)
