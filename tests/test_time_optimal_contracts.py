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
from dynsim.errors import ShapeError
from dynsim.evaluation.time_optimal import time_optimal


@pytest.fixture(scope="module")
def task():
    return dynsim.load_task("default")


@pytest.fixture(scope="module")
def repeated(robot_by_name, task):
    """The UR5 over waypoints 0, 1, 1, 2 (segment 1 does not move), dwelling 0.1 s at 1."""
    ur5 = robot_by_name("ur5")
    w = task.waypoints
    job = replace(task, waypoints=np.stack([w[0], w[1], w[1], w[2]]),
                  dwell=np.array([0.0, 0.1, 0.0, 0.0]))
    motion = dynsim.plan(ur5, job)
    return motion, time_optimal(ur5, motion, motor=True)


def test_a_task_that_does_not_move_takes_no_time(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    still = replace(task, waypoints=np.stack([task.waypoints[0]] * 3), dwell=np.zeros(3))
    best = time_optimal(ur5, dynsim.plan(ur5, still), motor=True)
    assert (best.cycle_time_s, best.moving_time_s, best.binding) == (0.0, 0.0, None)
    assert best.motion.t.tolist() == [0.0] and best.within_limits()
    assert best.motion.time_scale == 1.0 and 0.0 <= best.active_share <= 1.0
    assert best.limit_ratio == {"hand": 0.0, "pinocchio": 0.0}  # nothing checked
    assert (best.friction_iterations, best.tightenings) == (0, 0)
    assert best.torques.shape == (1, ur5.dof)
    np.testing.assert_array_equal(best.motion.segment_times, np.zeros((2, 2)))


def test_a_segment_between_equal_waypoints_takes_no_time(repeated):
    planned, best = repeated
    spans = best.motion.segment_times
    assert spans.shape == (3, 2) and spans[1, 0] == spans[1, 1] == spans[0, 1] > 0
    assert spans[2, 0] == pytest.approx(spans[0, 1] + 0.1, abs=1e-12)  # after the dwell
    assert best.moving_time_s == pytest.approx(np.sum(spans[:, 1] - spans[:, 0]), rel=1e-12)
    assert best.cycle_time_s - best.moving_time_s == pytest.approx(0.1, abs=1e-12)
    assert best.motion.t[0] == 0.0 and np.all(np.diff(best.motion.t) >= 0)
    assert best.cycle_time_s < planned.duration


def _planned_q(planned, k, r):
    """q of the planned motion on segment k at r (r = 0 of a later segment: the sample
    before it, where the arm rests)."""
    on = np.flatnonzero(planned.segment == k)
    at = on[np.abs(planned.r[on] - r) < 1e-12]
    return planned.q[at[0]] if len(at) else planned.q[on[0] - 1]


def test_the_retimed_samples_are_the_planned_path_with_its_output_series(robot_by_name,
                                                                          repeated):
    """Gridpoint 0 and N once, every other one twice (arriving, leaving), each at the
    planned q of its r; every planned output sample once among the retimed ones."""
    planned, best = repeated
    fast = best.motion
    ur5_fk = robot_by_name("ur5").forward_kinematics
    for k in (0, 2):
        on = fast.segment == k
        r, counts = np.unique(np.round(fast.r[on], 12), return_counts=True)
        assert r[0] == 0.0 and r[-1] == 1.0 and counts[0] == counts[-1] == 1
        assert np.all(counts[1:-1] == 2) and len(r) > 50
        for j in np.flatnonzero(on):
            np.testing.assert_array_equal(fast.q[j], _planned_q(planned, k, fast.r[j]))
    # the chain rule in r on the retimed clock, and every per-sample series re-indexed
    moving = fast.segment >= 0
    np.testing.assert_allclose(fast.qdd[moving], (fast.dq_dr * fast.rdd[:, None] + fast.d2q_dr2
                                                  * (fast.rd**2)[:, None])[moving], atol=1e-12)
    for name in ("poses", "conditioning", "manipulability", "ik_error", "output"):
        assert len(getattr(fast, name)) == len(fast.t), name
    np.testing.assert_allclose(fast.poses, ur5_fk(fast.q), atol=1e-10)
    assert fast.time_scale == pytest.approx(best.moving_time_s / planned.moving_time, rel=1e-12)
    for m in (planned, fast):
        assert m.output.dtype == bool
    keys = [sorted(zip(m.segment[m.output], np.round(m.r[m.output], 12), strict=True))
            for m in (planned, fast)]
    assert keys[0] == keys[1] and planned.output.sum() == fast.output.sum()


def test_both_sides_of_an_interval_carry_its_acceleration(repeated):
    """r̈ is constant on an interval: its leaving and arriving samples hold the same r̈,
    the one that takes ṙ from one to the other."""
    _, best = repeated
    fast = best.motion
    dt = np.diff(fast.t)
    pair = (fast.segment[1:] == fast.segment[:-1]) & (fast.segment[1:] >= 0) & (dt > 0)
    assert pair.sum() > 100
    np.testing.assert_array_equal(fast.rdd[1:][pair], fast.rdd[:-1][pair])
    np.testing.assert_allclose(fast.rd[1:][pair] - fast.rd[:-1][pair], fast.rdd[1:][pair]
                               * dt[pair], rtol=0, atol=1e-9)


def test_within_limits_is_inclusive_to_its_relative_tolerance(repeated):
    _, best = repeated
    assert replace(best, max_limit_ratio=1.0 + 1e-6).within_limits()  # 1e-6 by default
    assert not replace(best, max_limit_ratio=1.0 + 2e-6).within_limits()
    assert replace(best, max_limit_ratio=1.05).within_limits(tol=0.05)
    assert not replace(best, max_limit_ratio=1.06).within_limits(tol=0.05)


def test_a_motion_is_timed_as_its_moves_one_by_one(robot_by_name, task, repeated):
    """Each move runs from rest to rest, so it is retimed on its own: the moving time is the
    sum of the moves' and the share of it with a limit active their time-weighted mean."""
    ur5 = robot_by_name("ur5")
    _, both = repeated
    w = task.waypoints
    alone = [time_optimal(ur5, dynsim.plan(ur5, replace(task, waypoints=np.stack(pair),
                                                        dwell=np.zeros(2))), motor=True)
             for pair in ((w[0], w[1]), (w[1], w[2]))]
    times = np.array([a.moving_time_s for a in alone])
    shares = np.array([a.active_share for a in alone])
    assert both.moving_time_s == pytest.approx(times.sum(), rel=1e-9)
    assert both.active_share == pytest.approx(shares @ times / times.sum(), rel=1e-9)
    assert 0.5 < both.active_share <= 1.0


@pytest.mark.parametrize("name", ["ur5", "ur10"])
def test_the_binding_limit_is_the_one_active_the_longest(robot_by_name, task, name):
    """Pinocchio's torques and the speeds at the retimed samples: over each interval, the
    worst limit at its two ends, if within ACTIVE_TOL of it, is active; the binding limit
    is the one active over the most time, by a clear margin on these paths."""
    robot = robot_by_name(name)
    fast = time_optimal(robot, dynsim.plan(robot, task), motor=True)
    m = fast.motion
    tau = robot.inverse_dynamics(m.q, m.qd, m.qdd, backend="pinocchio", gravity=m.gravity,
                                 payload=m.payload, motor=robot.has_drive_model)
    ratio = np.hstack([np.abs(tau) / robot.effort_limits, np.abs(m.qd) / robot.velocity_limits])
    labels = [f"{j} {kind}" for kind in ("torque", "speed") for j in robot.joint_names]
    dt = np.diff(m.t)
    interval = (m.segment[1:] == m.segment[:-1]) & (m.segment[1:] >= 0) & (dt > 0)
    worst = np.maximum(ratio[1:], ratio[:-1])
    label = np.argmax(worst, axis=1)
    active = interval & (worst.max(axis=1) >= 1 - 1e-3)
    time = np.bincount(label[active], weights=dt[active], minlength=len(labels))
    first, second = np.sort(time)[::-1][:2]
    assert labels[int(np.argmax(time))] == fast.binding and first > 1.2 * second


@pytest.mark.parametrize(("torque", "speed", "kind"), [(1.0, 100.0, "torque"),
                                                       (100.0, 1.0, "speed")])
def test_the_backends_agree_on_the_worst_limit_whichever_kind_binds(robot_by_name, repeated,
                                                                    torque, speed, kind):
    """Speed limits out of reach leave the torques to bind, and the other way round; either
    way both backends find the worst limit at its (margin-scaled) value, and the torques
    reported are the hand path's of the retimed motion."""
    ur5 = robot_by_name("ur5")
    planned, _ = repeated
    robot = ur5.with_limits(effort_limits=torque * ur5.effort_limits,
                            velocity_limits=speed * ur5.velocity_limits)
    best = time_optimal(robot, planned, motor=True, limit_margin=0.9)
    assert best.binding.endswith(f" {kind}") and best.limit_margin == 0.9
    hand, pin = best.limit_ratio["hand"], best.limit_ratio["pinocchio"]
    assert hand == pytest.approx(pin, abs=1e-8) and 0.99 < hand <= 1.0 + 1e-9
    assert best.max_limit_ratio == max(hand, pin)
    m = best.motion
    np.testing.assert_allclose(best.torques, robot.inverse_dynamics(
        m.q, m.qd, m.qdd, gravity=m.gravity, payload=m.payload, motor=True), rtol=1e-12,
        atol=1e-9)
    assert isinstance(best.tightenings, int) and best.tightenings >= 0


def test_limits_that_are_not_finite_and_positive_are_named_in_one_line(robot_by_name,
                                                                       repeated):
    ur5 = robot_by_name("ur5")
    planned, _ = repeated
    names = ur5.joint_names
    effort = ur5.effort_limits.copy()
    effort[[0, 2]] = np.inf
    with pytest.raises(ShapeError) as err:
        time_optimal(ur5.with_limits(effort_limits=effort), planned, motor=True)
    assert str(err.value) == (f"ur5: the time-optimal timing needs a finite positive effort "
                              f"limit for every joint; none for {names[0]}, {names[2]}")
    speed = ur5.velocity_limits.copy()
    speed[4] = 0.0
    with pytest.raises(ShapeError) as err:
        time_optimal(ur5.with_limits(velocity_limits=speed), planned, motor=True)
    assert str(err.value).endswith(f"finite positive velocity limit for every joint; none "
                                   f"for {names[4]}")


def test_the_pinocchio_check_sees_a_hand_model_that_is_wrong(robot_by_name, repeated):
    """A hand model 2 % heavier than the URDF: the timing holds the heavier model's limits
    (hand ratio 1), and the Pinocchio check, on the URDF, finds the lighter robot's torques
    below them: its ratio, and PathDynamics' Pinocchio ratios, are those of the true model."""
    from dynsim.evaluation import _topp
    from dynsim.serial.robot import Robot

    ur5 = robot_by_name("ur5")
    planned, _ = repeated
    heavier = Robot(replace(ur5.chain, masses=ur5.chain.masses * 1.02), ur5.urdf_path,
                    ur5.tool_frame, tool=ur5.tool, reach_m=ur5.reach_m)
    slow = ur5.with_limits(velocity_limits=100 * ur5.velocity_limits)  # torques bind
    heavy = heavier.with_limits(velocity_limits=100 * ur5.velocity_limits)
    best = time_optimal(heavy, planned, motor=False)
    assert best.limit_ratio["hand"] == pytest.approx(1.0, abs=1e-6)
    assert best.limit_ratio["pinocchio"] < 1.0 - 1e-3
    grid = _topp.path_grids(planned)[0]
    dyn = _topp.PathDynamics(heavy, planned, False, 1.0)
    (solved,) = _topp.retime([grid], dyn.coefficients([grid]), dyn)
    (checked,) = dyn.ratios([(grid, solved.x, solved.u)], "pinocchio")
    (true,) = _topp.PathDynamics(slow, planned, False, 1.0).ratios([(grid, solved.x, solved.u)])
    for a, b in zip(checked, true, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def test_the_interval_midpoints_are_the_path_s_own(robot_by_name, task):
    """The quintic Hermite midpoints of PathGrid.points against the path itself: a plan with
    half the period has samples on the r midpoints of the coarse grid wherever r is linear
    in t (the cruise), solved by IK there; q, q′ and q″ agree to the interpolation's error
    (O(h⁶), O(h⁵), O(h⁴) in the interval h ≈ 5e-3 of r)."""
    from dynsim.evaluation import _topp

    ur5 = robot_by_name("ur5")
    coarse = dynsim.plan(ur5, task)
    fine = dynsim.plan(ur5, replace(task, sample_period=task.sample_period / 2))
    hits = 0
    for grid in _topp.path_grids(coarse):
        q, dq, d2q = (x[len(grid.r):] for x in grid.points)  # the midpoints
        mid = 0.5 * (grid.r[:-1] + grid.r[1:])
        sel = np.flatnonzero(fine.segment == grid.segment)
        at = np.clip(np.searchsorted(fine.r[sel], mid), 0, len(sel) - 1)
        hit = np.abs(fine.r[sel][at] - mid) < 1e-12
        s = sel[at[hit]]
        np.testing.assert_allclose(q[hit], fine.q[s], rtol=0, atol=1e-11)
        np.testing.assert_allclose(dq[hit], fine.dq_dr[s], rtol=0, atol=1e-8)
        np.testing.assert_allclose(d2q[hit], fine.d2q_dr2[s], rtol=0, atol=1e-5)
        hits += hit.sum()
    assert hits > 200
