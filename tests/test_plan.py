"""Sampling a task for a robot: the commanded path is followed, rates are consistent."""

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import UnreachableError
from dynsim.motion.plan import Motion, plan
from dynsim.spatial import log3, pose_to_matrix


@pytest.fixture(scope="module")
def smooth_task():
    # the default palletising job with a quintic (C²) velocity distribution on every segment
    return replace(dynsim.load_task("default"), profile="quintic")


@pytest.fixture(scope="module")
def ur5_motion(robot_by_name, smooth_task):
    return plan(robot_by_name("ur5"), smooth_task)


def test_tool_follows_the_commanded_path(robot_by_name, ur5_motion):
    robot = robot_by_name("ur5")
    np.testing.assert_allclose(robot.forward_kinematics(ur5_motion.q), ur5_motion.poses,
                               atol=1e-10)
    assert ur5_motion.ik_error.max() < 1e-10


def _central(x, t):
    return (x[2:] - x[:-2]) / (t[2:] - t[:-2])[:, None], slice(1, -1)


def test_rates_match_finite_differences(ur5_motion):
    m = ur5_motion
    dt = np.diff(m.t)
    uniform = np.r_[False, np.isclose(dt[1:], dt[:-1], rtol=1e-9), False]  # skip joins
    fd_qd, inner = _central(m.q, m.t)
    fd_qdd, _ = _central(m.qd, m.t)
    ok = uniform[inner]
    scale_qd = np.abs(m.qd).max()
    scale_qdd = np.abs(m.qdd).max()
    assert np.abs(fd_qd[ok] - m.qd[inner][ok]).max() < 2e-3 * scale_qd
    assert np.abs(fd_qdd[ok] - m.qdd[inner][ok]).max() < 2e-2 * scale_qdd


def test_rates_give_the_commanded_twist(robot_by_name, ur5_motion, smooth_task):
    robot = robot_by_name("ur5")
    path = dynsim.cartesian_path(smooth_task).in_frame(smooth_task.base_for("ur5"))
    twist = np.einsum("tij,tj->ti", robot.jacobian(ur5_motion.q), ur5_motion.qd)
    np.testing.assert_allclose(twist, path.twist, atol=1e-9)


def test_redundant_arm_rates_belong_to_its_positions(robot_by_name, smooth_task):
    robot = robot_by_name("panda")
    m = plan(robot, smooth_task)
    path = dynsim.cartesian_path(smooth_task).in_frame(smooth_task.base_for("panda"))
    np.testing.assert_allclose(robot.forward_kinematics(m.q), m.poses, atol=1e-10)
    np.testing.assert_allclose(np.einsum("tij,tj->ti", robot.jacobian(m.q), m.qd), path.twist,
                               atol=1e-9)
    # the self-motion is the integral of the rates (trapezoid rule over 5 ms steps)
    dt = np.diff(m.t)[:, None]
    integral = np.cumsum(0.5 * (m.qd[1:] + m.qd[:-1]) * dt, axis=0)
    assert np.abs(m.q[1:] - m.q[0] - integral).max() < 1e-4
    fd_qd, inner = _central(m.q, m.t)
    fd_qdd, _ = _central(m.qd, m.t)
    ok = np.r_[False, np.isclose(dt[1:, 0], dt[:-1, 0], rtol=1e-9), False][inner]
    assert np.abs(fd_qd[ok] - m.qd[inner][ok]).max() < 2e-3 * np.abs(m.qd).max()
    assert np.abs(fd_qdd[ok] - m.qdd[inner][ok]).max() < 1e-2 * np.abs(m.qdd).max()


def test_no_branch_flip_between_samples(ur5_motion):
    step = np.abs(np.diff(ur5_motion.q, axis=0)).max()
    assert step < 0.05  # rad per 5 ms sample: a branch flip would be ~π


def test_time_scaling(ur5_motion):
    slow = ur5_motion.time_scaled(2.0)
    assert np.allclose(slow.t, 2 * ur5_motion.t) and np.allclose(slow.q, ur5_motion.q)
    assert np.allclose(slow.qd, ur5_motion.qd / 2) and np.allclose(slow.qdd, ur5_motion.qdd / 4)


def test_payload_and_gravity_in_base_frame(robot_by_name):
    task = dynsim.load_task("default")
    m = plan(robot_by_name("puma560"), task)
    assert m.payload is not None and m.payload.mass == task.payload_mass
    assert np.allclose(m.gravity, [0, 0, -9.81])
    tilted = pose_to_matrix([0, 0, -0.4], [0, 0, np.pi / 2])
    m2 = plan(robot_by_name("puma560"), task, base=tilted)
    assert np.allclose(m2.gravity, [0, 0, -9.81])  # yaw leaves gravity alone


def test_unreachable_task_reports_time(robot_by_name):
    with pytest.raises(UnreachableError) as err:
        plan(robot_by_name("so100"), dynsim.load_task("default"))
    assert err.value.time is not None


def test_near_singular_stretches():
    t = np.linspace(0, 1, 11)
    cond = np.array([0.5, 0.2, 0.005, 0.002, 0.004, 0.3, 0.3, 0.009, 0.3, 0.3, 0.3])
    m = Motion("r", "t", t, np.zeros((11, 4, 4)), *(np.zeros((11, 2)),) * 3, cond, np.eye(4),
               np.zeros(3), None, np.zeros(11))
    found = m.near_singular(0.01)
    assert [round(x, 3) for x, _ in found] == [0.3, 0.7]
    assert found[0][1] == 0.002
    assert m.near_singular(0.009) == [(t[3], 0.002)]  # at the threshold: not below it


def test_knot_spacing_does_not_change_a_six_axis_solution(robot_by_name, ur5_motion, smooth_task):
    from dynsim.motion.follow import follow_path

    path = dynsim.cartesian_path(smooth_task).in_frame(smooth_task.base_for("ur5"))
    dense = follow_path(robot_by_name("ur5"), path.poses, path.t, knot_spacing=0.005)
    np.testing.assert_allclose(dense, ur5_motion.q, atol=1e-9)


# a gripper's TCP 0.12 m out and off the flange axis, turned about all three axes
TOOL = pose_to_matrix([0.03, -0.02, 0.12], np.radians([10, -15, 30]))


def _tcp_motion(robot, q, qd, qdd):
    """The TCP's pose, twist and acceleration by finite differences of FK · tool along
    q(t + e) = q + e q̇ + e²/2 q̈ (the motion's own Taylor expansion, no Jacobian); the
    second difference Richardson-extrapolated (the arm turns fast near a singularity)."""
    def tcp(e):
        return robot.forward_kinematics(q + e * qd + 0.5 * e**2 * qdd) @ TOOL
    here, eps = tcp(0.0), 1e-6
    ahead, behind = tcp(eps), tcp(-eps)
    v = (ahead[:, :3, 3] - behind[:, :3, 3]) / (2 * eps)
    w = log3(ahead[:, :3, :3] @ np.swapaxes(behind[:, :3, :3], 1, 2)) / (2 * eps)

    def second(e):
        return (tcp(e)[:, :3, 3] - 2 * here[:, :3, 3] + tcp(-e)[:, :3, 3]) / e**2
    return here, np.hstack([v, w]), (4 * second(5e-4) - second(1e-3)) / 3


@pytest.mark.parametrize("name", ["ur5", "panda"])
def test_a_tool_moves_the_tcp_on_the_task_path(robot_by_name, smooth_task, name):
    robot, task = robot_by_name(name), replace(smooth_task, tool=TOOL)
    m = plan(robot, task)
    tcp_path = dynsim.cartesian_path(task).in_frame(task.base_for(name)).tcp()
    plain = dynsim.cartesian_path(smooth_task).in_frame(task.base_for(name))
    np.testing.assert_allclose(tcp_path.poses, plain.poses, atol=1e-12)  # the task's lines
    tcp, twist, accel = _tcp_motion(robot, m.q, m.qd, m.qdd)
    np.testing.assert_allclose(tcp, tcp_path.poses, atol=1e-9)  # FK · tool on the path
    np.testing.assert_allclose(twist, tcp_path.twist, atol=1e-8)  # q̇ gives the TCP twist
    scale = np.abs(tcp_path.accel[:, :3]).max()
    assert np.abs(accel - tcp_path.accel[:, :3]).max() < 1e-7 * scale  # and q̈ its accel.
    assert np.abs(m.poses @ TOOL - tcp_path.poses).max() < 1e-12  # flange = TCP · tool⁻¹


def test_a_zero_tool_plans_exactly_the_plain_motion(robot_by_name, ur5_motion, smooth_task):
    zero = plan(robot_by_name("ur5"), replace(smooth_task, tool=pose_to_matrix([0, 0, 0],
                                                                               [0, 0, 0])))
    for name in ("t", "poses", "q", "qd", "qdd"):
        np.testing.assert_array_equal(getattr(zero, name), getattr(ur5_motion, name))

