"""The Motion a plan returns, field by field, and its time scaling.

Oracles: the task (its cycle, dwells and sample period), the Cartesian path it samples, the
chain rule in the drive parameter r (q̇ = q′ṙ, q̈ = q′r̈ + q″ṙ², the Motion's own contract),
the singular values of the reach-scaled Jacobian, and minimum-norm least squares.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import ShapeError
from dynsim.motion.plan import Motion, joint_rates
from dynsim.spatial import pose_to_matrix

#: A base turned about x: gravity in the robot's frame is no longer along its z axis.
BASE = pose_to_matrix([0.1, -0.05, 0.0], np.radians([8.0, 0.0, 20.0]))


@pytest.fixture(scope="module")
def task():
    return dynsim.load_task("default")  # dwells at the waypoints


@pytest.fixture(scope="module")
def planned(robot_by_name, task):
    robot = robot_by_name("ur5")
    return robot, dynsim.plan(robot, task, base=task.base_for("ur5") @ BASE)


def test_a_motion_names_its_robot_task_base_and_gravity(planned, task):
    robot, m = planned
    assert (m.robot, m.task) == ("ur5", task.name)
    np.testing.assert_array_equal(m.base, task.base_for("ur5") @ BASE)
    np.testing.assert_allclose(m.base[:3, :3] @ m.gravity, [0.0, 0.0, -9.81], atol=1e-12)
    assert m.payload is not None and m.payload.mass == task.payload_mass


def test_the_samples_are_the_path_s_and_the_rates_follow_the_chain_rule_in_r(planned, task):
    _, m = planned
    path = dynsim.cartesian_path(task).in_frame(m.base)
    np.testing.assert_array_equal(m.t, path.t)
    np.testing.assert_array_equal(m.poses, path.poses)
    np.testing.assert_array_equal(m.r, path.r)
    np.testing.assert_allclose(m.qd, m.dq_dr * m.rd[:, None], rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.qdd, m.dq_dr * m.rdd[:, None]
                               + m.d2q_dr2 * (m.rd**2)[:, None], rtol=0, atol=1e-9)
    assert np.abs(m.rdd).max() > 0 and np.abs(m.d2q_dr2).max() > 0


def test_dwells_are_at_rest_and_the_moving_time_is_the_cycle_without_them(planned, task):
    _, m = planned
    rest = m.segment == -1
    assert rest.any() and set(np.unique(m.segment[~rest])) == set(range(len(m.segment_times)))
    for name in ("qd", "qdd", "dq_dr", "d2q_dr2"):
        assert np.all(getattr(m, name)[rest] == 0), name
    assert m.moving_time == pytest.approx(m.duration - task.dwell.sum(), rel=1e-12)
    spans = m.segment_times
    assert spans.shape == (len(task.waypoints) - 1, 2)
    assert np.sum(spans[:, 1] - spans[:, 0]) == pytest.approx(m.moving_time, rel=1e-12)
    for k, (start, end) in enumerate(spans):
        t = m.t[m.segment == k]
        assert start - 1e-12 <= t.min() and t.max() <= end + 1e-12


def test_the_output_samples_are_the_task_s_period(planned, task):
    _, m = planned
    assert m.output.dtype == bool and m.output.shape == m.t.shape
    steps = np.diff(m.t[m.output])
    assert m.output[0] and m.output[-1] and len(m.output) > m.output.sum()
    # each stretch divided evenly in steps of at most the period: one per period, give or
    # take one at each segment's end
    assert steps.max() <= task.sample_period * (1 + 1e-9)
    per_period = m.duration / task.sample_period
    assert per_period <= len(steps) <= per_period + 2 * len(task.waypoints)


def test_conditioning_and_manipulability_are_those_of_the_reach_scaled_jacobian(planned):
    robot, m = planned
    jac = robot.jacobian(m.q)
    jac[:, :3, :] /= robot.characteristic_length
    sv = np.linalg.svd(jac, compute_uv=False)
    assert robot.characteristic_length != 1.0
    np.testing.assert_allclose(m.conditioning, sv[:, -1] / sv[:, 0], rtol=1e-9)
    np.testing.assert_allclose(m.manipulability, np.prod(sv, axis=1), rtol=1e-9)
    assert m.ik_error.shape == m.t.shape and m.ik_error.max() < 1e-10


def test_time_scaling_keeps_the_path_and_stretches_every_clock(planned):
    _, m = planned
    for k in (2.5, 0.5):
        s = m.time_scaled(k)
        np.testing.assert_array_equal(s.q, m.q)
        np.testing.assert_array_equal(s.r, m.r)
        np.testing.assert_array_equal(s.dq_dr, m.dq_dr)
        np.testing.assert_allclose(s.t, k * m.t, rtol=1e-15)
        np.testing.assert_allclose(s.segment_times, k * m.segment_times, rtol=1e-15)
        assert s.moving_time == pytest.approx(k * m.moving_time, rel=1e-15)
        assert s.time_scale == k
        # the rates of the scaled clock still follow the chain rule on the same path
        np.testing.assert_allclose(s.qd, s.dq_dr * s.rd[:, None], rtol=0, atol=1e-12)
        np.testing.assert_allclose(s.qdd, s.dq_dr * s.rdd[:, None]
                                   + s.d2q_dr2 * (s.rd**2)[:, None], rtol=0, atol=1e-9)
        np.testing.assert_allclose(s.qd, m.qd / k, rtol=1e-15)
    assert m.time_scaled(2.0).time_scaled(1.5).time_scale == 3.0


@pytest.mark.parametrize("k", [0.0, -1.0, float("inf"), float("nan")])
def test_a_time_scale_must_be_finite_and_positive(planned, k):
    _, m = planned
    with pytest.raises(ShapeError, match=f"^time scale must be a finite number > 0, got {k!r}$"):
        m.time_scaled(k)


def test_a_motion_without_path_data_scales_its_clock_alone():
    t = np.linspace(0.0, 1.0, 3)
    m = Motion("r", "t", t, np.zeros((3, 4, 4)), *(np.ones((3, 2)),) * 3, np.ones(3),
               np.eye(4), np.zeros(3), None, np.zeros(3))
    s = m.time_scaled(2.0)
    np.testing.assert_array_equal(s.t, 2 * t)
    assert (s.rd, s.rdd, s.segment_times, s.moving_time) == (None, None, None, None)


def test_joint_rates_of_a_redundant_arm_without_pull_are_the_minimum_norm_rates(
        robot_by_name):
    """gain = 0: q̇ = J⁺v, the least-squares rate of least norm; with the pull the flange
    twist is the same and the difference lies in the null space."""
    panda = robot_by_name("panda")
    q = panda.random_configurations(4, seed=2)
    twist = np.random.default_rng(2).normal(size=(4, 6))
    state = panda.state(q)
    free, _ = joint_rates(state, q, twist, np.zeros((4, 6)), rest=q + 0.3, gain=0.0)
    pulled, _ = joint_rates(state, q, twist, np.zeros((4, 6)), rest=q + 0.3)
    for k in range(4):
        np.testing.assert_allclose(free[k], np.linalg.lstsq(state.jacobian[k], twist[k])[0],
                                   rtol=0, atol=1e-10)
    np.testing.assert_allclose(np.einsum("tij,tj->ti", state.jacobian, pulled), twist,
                               atol=1e-10)
    assert np.abs(pulled - free).max() > 1e-3  # the pull acts


def test_an_isotropic_gantry_is_perfectly_conditioned_at_any_reach():
    """Three orthogonal slides (no angular rows): inverse condition number 1 whatever the
    reach the linear rows are divided by."""
    from dynsim.serial.kinematics import dexterity

    jac = np.zeros((2, 6, 3))
    jac[:, :3, :] = np.eye(3)
    for length in (0.5, 2.0):
        np.testing.assert_allclose(dexterity(jac, length)[0], 1.0, rtol=1e-15)


def test_a_redundant_arm_s_path_derivatives_are_zero_at_rest_too(robot_by_name, task):
    """The null-space pull acts per unit of r, and r does not move in a dwell."""
    m = dynsim.plan(robot_by_name("panda"), task)
    rest = m.segment == -1
    assert rest.sum() > 10 and np.abs(m.q[rest] - m.q[0]).max() > 1e-3  # away from the start
    assert np.all(m.dq_dr[rest] == 0) and np.all(m.d2q_dr2[rest] == 0)


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_the_motion_starts_on_the_branch_nearest_the_seed(robot_by_name, task, name):
    robot = robot_by_name(name)
    first = dynsim.plan(robot, task)
    start = dynsim.cartesian_path(task).in_frame(task.base_for(name)).poses[0]
    others = [q for q in robot.ik_solutions(start, seed=first.q[0])[1:]
              if np.abs(q - first.q[0]).max() > 0.5]
    assert others
    for seed in others[:2]:
        try:
            m = dynsim.plan(robot, task, seed=seed)
        except dynsim.DynsimError:  # that branch leaves the limits along the path
            continue
        assert np.abs(m.q[0] - seed).max() < np.abs(m.q[0] - first.q[0]).max()
        break
    else:
        pytest.fail("no other branch carries through")


def test_gravity_and_the_payload_are_the_given_ones(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    light = replace(task, payload_mass=0.5, payload_inertia=np.diag([1e-3, 2e-3, 3e-3]))
    m = dynsim.plan(ur5, light, gravity=(0.0, 0.0, -3.7))  # on Mars
    np.testing.assert_allclose(m.base[:3, :3] @ m.gravity, [0.0, 0.0, -3.7], atol=1e-12)
    assert m.payload.mass == 0.5
    np.testing.assert_array_equal(m.payload.com, light.payload_com)
    np.testing.assert_array_equal(m.payload.inertia, light.payload_inertia)
    assert dynsim.plan(ur5, replace(task, payload_mass=0.0)).payload is None
