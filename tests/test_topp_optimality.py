"""The time-optimal timing against the one answer known in closed form: a double integrator.

The UR5's last joint turning alone, without gravity or payload, is one: its inertia about
its own axis does not change as it turns and no other joint moves, so τ6 = I q̈6 and the
fastest rest-to-rest turn by L within |τ6| <= τ_max is bang-bang, T = 2 √(L I / τ_max). On
a grid with a gridpoint at the switch (mid-way) that profile is exactly representable
(r̈ constant per interval), so TOPP-RA must find T to its solver slack (1e-7 of a limit).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.evaluation import _topp

TURN = 0.2  # [rad]
ACCELERATION = 10.0  # [rad/s²] that τ_max gives: the peak speed √(L a) = 1.4 rad/s < π


def _grid(r: np.ndarray, q0: np.ndarray) -> _topp.PathGrid:
    n = len(q0)
    step = np.zeros(n)
    step[-1] = TURN
    q = q0 + r[:, None] * step
    dq = np.broadcast_to(step, q.shape).copy()
    return _topp.PathGrid(0, r, q, dq, np.zeros_like(q), np.arange(len(r)), np.arange(len(r)), 0)


@pytest.fixture(scope="module")
def setting(robot_by_name):
    robot = robot_by_name("ur5")
    task = dynsim.load_task("default")
    motion = replace(dynsim.plan(robot, task), gravity=np.zeros(3), payload=None)
    q0 = motion.q[0]
    inertia = robot.mass_matrix(q0)[-1, -1]
    limits = robot.effort_limits.copy()
    limits[-1] = inertia * ACCELERATION
    slow = robot.with_limits(effort_limits=limits)
    return slow, motion, q0, 2.0 * np.sqrt(TURN / ACCELERATION)


@pytest.mark.parametrize("spacing", ["uniform", "quintic"])
def test_a_double_integrator_is_turned_in_its_bang_bang_time(setting, spacing):
    """Uniform gridpoints, and those of a quintic profile (r ∝ t³ at the ends: the first
    interval is ~1e-6 of the path), the switch at r = 1/2 in both."""
    robot, motion, q0, exact = setting
    s = np.linspace(0.0, 1.0, 201)
    r = s if spacing == "uniform" else s**3 * (10 - 15 * s + 6 * s**2)
    grid = _grid(r, q0)
    dyn = _topp.PathDynamics(robot, motion, False, 1.0)
    (co,) = dyn.coefficients([grid])
    (sol,) = _topp.retime([grid], [co], dyn)
    assert sol.durations.sum() == pytest.approx(exact, rel=2e-7)
    torque, speed = sol.torque_ratio, sol.speed_ratio
    assert torque[..., -1].max() <= 1.0 and torque[..., -1].max() == pytest.approx(1.0, abs=2e-7)
    assert speed.max() < 1.0  # the speed limit is not what binds
    # bang-bang: r̈ = ± a / L throughout, accelerating then braking (within the limits
    # shrunk by the solver slack, 1e-7)
    np.testing.assert_allclose(np.abs(sol.u), ACCELERATION / TURN, rtol=2e-7)
    half = len(sol.u) // 2
    assert (sol.u[:half] > 0).all() and (sol.u[half:] < 0).all()


def _one_joint_optimum(r: np.ndarray, accelerate: float, brake: float, start: float,
                       stop: float) -> float:
    """The fastest rest-to-rest time on gridpoints r with r̈ constant per interval, for one
    joint with constant limits: the textbook forward and backward integration of
    x = ṙ², x_i+1 <= x_i + 2 h u_max and x_i <= x_i+1 + 2 h u_brake; ``start`` and ``stop``
    are the limits of the first and last interval (the arm at rest at their ends)."""
    h = np.diff(r)
    up = np.full(len(h), accelerate)
    down = np.full(len(h), brake)
    up[0], down[-1] = start, stop
    forward, backward = np.zeros(len(r)), np.zeros(len(r))
    for i in range(len(h)):
        forward[i + 1] = forward[i] + 2 * h[i] * up[i]
    for i in range(len(h) - 1, -1, -1):
        backward[i] = backward[i + 1] + 2 * h[i] * down[i]
    rd = np.sqrt(np.minimum(forward, backward))
    return float(np.sum(2 * h / (rd[:-1] + rd[1:])))


def test_coulomb_friction_slows_the_start_and_speeds_the_braking(setting, robot_by_name):
    """The same turn with Coulomb friction Tc on the joint (drive model): moving, it takes Tc
    from the acceleration and gives it to the braking; at rest (the two ends) it is off, so
    the last interval, which ends at rest, brakes at τ_max alone. The timing is that of the
    forward-backward integration of the one-joint problem on the same gridpoints."""
    from dynsim.serial.robot import Robot

    slow, motion, q0, _ = setting
    tc = 0.3 * slow.effort_limits[-1]
    coulomb = np.zeros((slow.dof, 2))
    coulomb[-1] = (tc, -tc)
    ur5 = robot_by_name("ur5")
    rough = Robot(replace(slow.chain, coulomb=coulomb), ur5.urdf_path, ur5.tool_frame,
                  tool=ur5.tool, reach_m=ur5.reach_m)
    assert rough.has_drive_model
    grid = _grid(np.linspace(0.0, 1.0, 201), q0)
    dyn = _topp.PathDynamics(rough, motion, True, 1.0)
    (co,) = dyn.coefficients([grid])
    (sol,) = _topp.retime([grid], [co], dyn)
    inertia, limit = rough.mass_matrix(q0)[-1, -1], rough.effort_limits[-1]
    per = inertia * TURN  # torque per unit r̈
    expected = _one_joint_optimum(grid.r, (limit - tc) / per, (limit + tc) / per,
                                  (limit - tc) / per, limit / per)
    assert sol.durations.sum() == pytest.approx(expected, rel=1e-6)
    frictionless = 2.0 * np.sqrt(TURN / ACCELERATION)
    assert sol.durations.sum() > frictionless * 1.01  # friction costs time here
