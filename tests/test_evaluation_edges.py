"""The evaluation on motions that are not time-symmetric, at exact limits and on tilted bases.

The bundled ``one_way`` task (pick at table height, place on a shelf, no return move) has
different start and end heights and different forward and backward speed peaks, so signs,
absolute values and the direction of gravity all show in the results.
"""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest
import yaml
from _mechanics import motor_power, potential_energy, raw_motor_data

import dynsim
from dynsim.evaluation.metrics import evaluate as _evaluate
from dynsim.spatial import pose_to_matrix

ZERO_G = (0.0, 0.0, 0.0)


def evaluate(*args, **kwargs):
    """The evaluation without the collision check: these tests are about limits, energy and
    frames (collisions: tests/test_collisions*.py; the UR5's box-shaped part on this task
    touches its forearm, which would hide what is tested here)."""
    return _evaluate(*args, collisions=False, **kwargs)


@pytest.fixture(scope="module")
def one_way():
    return dynsim.load_task("one_way")


@pytest.fixture(scope="module")
def ur5_one_way(robot_by_name, one_way):
    return evaluate(robot_by_name("ur5"), one_way, crosscheck=False)


def _with_limits(robot, **limits):
    """A copy of ``robot`` with its chain's limits replaced (as catalog overrides are)."""
    out = copy.copy(robot)
    out.chain = replace(robot.chain, **limits)
    return out


def _smooth(task):
    """``task`` with a C² (quintic) profile: no acceleration steps, so a sample that falls on
    a profile corner cannot take either side's q̈ depending on round-off."""
    return replace(task, profile="quintic")


def test_the_one_way_task_ends_elsewhere_after_a_dwell(one_way, ur5_one_way):
    start, end = one_way.waypoints[0], one_way.waypoints[-1]
    assert end[2, 3] - start[2, 3] > 0.1  # placed higher than picked [m]
    assert one_way.dwell[-1] > 0 and one_way.dwell.sum() > one_way.dwell[-1]
    assert ur5_one_way.feasible, ur5_one_way.reasons
    qd = ur5_one_way.motion.qd
    assert np.any(np.abs(qd.max(axis=0) + qd.min(axis=0)) > 0.1)  # ± peaks differ [rad/s]


def test_a_joint_overspeeding_only_backwards_is_infeasible(robot_by_name, ur5_one_way,
                                                           one_way):
    robot, qd = robot_by_name("ur5"), ur5_one_way.motion.qd
    forward, backward = np.maximum(qd.max(axis=0), 0.0), -qd.min(axis=0)
    j = int(np.argmax(backward - forward))
    assert backward[j] > 1.2 * forward[j]
    limits = 10.0 * np.abs(qd).max(axis=0)
    limits[j] = 0.5 * (forward[j] + backward[j])  # exceeded backwards only
    ev = evaluate(_with_limits(robot, velocity_limits=limits), one_way, crosscheck=False)
    assert not ev.feasible
    speed = [r for r in ev.reasons if r.kind == "speed"]
    assert len(speed) == 1 and speed[0].joint == robot.joint_names[j]
    assert speed[0].value == pytest.approx(backward[j] / limits[j], rel=1e-12)
    k = int(np.argmin(np.abs(ev.motion.t - speed[0].time_s)))
    assert ev.motion.qd[k, j] < 0  # where it overspeeds, it is moving backwards
    assert ev.peak_speed_ratio[j] == pytest.approx(backward[j] / limits[j], rel=1e-12)


def test_limits_met_exactly_are_feasible(robot_by_name, one_way):
    # without gravity (and without motor data) the torques are the motion's alone: give
    # every joint exactly its peak |τ| and peak |q̇| as limits
    robot = robot_by_name("ur5")
    first = evaluate(robot, one_way, gravity=ZERO_G, crosscheck=False)
    # (the peaks the evaluation reports: the largest sample, refined between samples)
    exact = _with_limits(robot, effort_limits=first.peak_torque_ratio * robot.effort_limits,
                         velocity_limits=first.peak_speed_ratio * robot.velocity_limits)
    ev = evaluate(exact, one_way, gravity=ZERO_G, crosscheck=False)
    assert ev.feasible and ev.reasons == ()
    np.testing.assert_allclose(ev.peak_torque_ratio, 1.0, rtol=1e-12)
    np.testing.assert_allclose(ev.peak_speed_ratio, 1.0, rtol=1e-12)
    assert ev.speed_scale == pytest.approx(1.0, rel=1e-9)
    assert ev.scaled_cycle_time_s == pytest.approx(ev.nominal_cycle_time_s, rel=1e-9)


def test_rms_torque_ratio_is_the_time_average_on_an_uneven_grid(robot_by_name, one_way):
    # a coarse sample period splits each segment and dwell into its own time step
    task = replace(one_way, sample_period=0.04)
    robot = robot_by_name("ur5")
    ev = evaluate(robot, task, crosscheck=False)
    t, ratio = ev.motion.t, ev.torques / robot.effort_limits
    assert np.ptp(np.diff(t)) > 1e-3  # the grid is uneven [s]
    mean_square = np.trapezoid(ratio**2, t, axis=0) / (t[-1] - t[0])
    np.testing.assert_allclose(ev.rms_torque_ratio, np.sqrt(mean_square), rtol=1e-12)
    plain = np.sqrt(np.mean(ratio**2, axis=0))  # what a per-sample mean would report
    assert np.abs(plain / ev.rms_torque_ratio - 1).max() > 1e-3


@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_net_work_from_rest_to_rest_is_the_potential_energy_gained(robot_by_name, one_way,
                                                                   name):
    # a C² profile, so the sampled power integrates to the exact work; no friction
    robot = robot_by_name(name)
    ev = evaluate(robot, _smooth(one_way), motor=False, crosscheck=False)
    m = ev.motion
    assert np.abs(m.qd[[0, -1]]).max() == 0.0  # from rest, to rest
    gained = np.diff(potential_energy(robot, m.q[[0, -1]], m.gravity, m.payload))[0]
    assert gained > 10.0  # lifting the part and the arm [J]
    assert ev.energy_net_J == pytest.approx(gained, rel=1e-6)
    assert ev.energy_J >= ev.energy_net_J


def test_net_work_with_friction_is_the_potential_energy_plus_the_losses(robot_by_name,
                                                                        one_way):
    robot = robot_by_name("puma560")
    ev = evaluate(robot, _smooth(one_way), motor=True, crosscheck=False)
    m = ev.motion
    gained = np.diff(potential_energy(robot, m.q[[0, -1]], m.gravity, m.payload))[0]
    # the drives' own demand (rotor energy, which returns to zero at rest, and friction)
    drives = np.trapezoid(motor_power(raw_motor_data(robot), m.qd, m.qdd).sum(axis=1), m.t)
    assert drives > 0.5 * ev.energy_net_J  # friction is most of the PUMA's work here
    assert ev.energy_net_J == pytest.approx(gained + drives, rel=1e-6)


def test_net_work_over_a_closed_cycle_vanishes(robot_by_name):
    task = _smooth(dynsim.load_task("default"))
    ev = evaluate(robot_by_name("ur5"), task, crosscheck=False)
    np.testing.assert_allclose(ev.motion.q[-1], ev.motion.q[0], atol=1e-9)
    assert abs(ev.energy_net_J) < 1e-6 * ev.energy_J


def _tilted(task, base: np.ndarray):
    """``task`` (written in the robot's base frame) placed in a cell on a tilted ``base``."""
    return replace(task, waypoints=base @ task.waypoints, base=base, bases={})


def test_a_wall_mounted_robot_feels_gravity_along_its_base_y(robot_by_name, one_way):
    # base rolled 90° about the cell x axis: its y axis points up, so g = (0, −9.81, 0) in it
    robot, task = robot_by_name("ur5"), _smooth(one_way)
    base = pose_to_matrix([0.1, 0.2, 0.6], np.radians([90.0, 0.0, 0.0]))
    ev = evaluate(robot, _tilted(task, base), crosscheck=False)
    np.testing.assert_allclose(ev.motion.gravity, [0.0, -9.81, 0.0], atol=1e-12)
    upright = evaluate(robot, task, gravity=(0.0, -9.81, 0.0), crosscheck=False)
    np.testing.assert_allclose(ev.torques, upright.torques, rtol=1e-8, atol=1e-8)


def test_a_tilted_base_sees_the_cell_gravity_in_its_own_axes(robot_by_name, one_way):
    # rolled and pitched: gravity's components along the base axes (columns of R)
    robot, task = robot_by_name("ur5"), _smooth(one_way)
    base = pose_to_matrix([-0.2, 0.1, 0.3], np.radians([25.0, -35.0, 10.0]))
    cell_gravity = np.array([0.0, 0.0, -9.81])
    in_base = np.array([base[:3, i] @ cell_gravity for i in range(3)])
    ev = evaluate(robot, _tilted(task, base), crosscheck=False)
    reference = evaluate(robot, task, gravity=in_base, crosscheck=False)
    np.testing.assert_allclose(ev.motion.q, reference.motion.q, atol=1e-9)
    np.testing.assert_allclose(ev.torques, reference.torques, rtol=1e-8, atol=1e-8)
    np.testing.assert_allclose(ev.energy_net_J, reference.energy_net_J, rtol=1e-8)


@pytest.fixture(scope="module")
def branches_task(tmp_path_factory):
    # a short lift at a PUMA pose with all eight closed-form branches within the limits
    path = tmp_path_factory.mktemp("tasks") / "branches.yaml"
    path.write_text(yaml.safe_dump({
        "name": "branches", "speed_m_s": 0.2, "accel_m_s2": 1.0,
        "waypoints": [{"position_m": [0.79, -0.29, 0.45], "rpy_deg": [-30, 20, -35]},
                      {"position_m": [0.79, -0.29, 0.50], "rpy_deg": [-30, 20, -35]}]}),
        encoding="utf-8")
    return dynsim.load_task(path)


def test_the_path_starts_on_the_ik_solution_nearest_the_default_seed(robot_by_name,
                                                                     branches_task):
    robot = robot_by_name("puma560")
    motion = dynsim.plan(robot, branches_task)
    solutions = robot.ik_solutions(motion.poses[0], robot.mid_range)  # the documented seed
    assert len(solutions) == 8
    np.testing.assert_allclose(motion.q[0], solutions[0], atol=1e-12)


def test_the_path_starts_on_the_branch_of_any_seed(robot_by_name, branches_task):
    # seeded exactly on a branch, the start is that branch, whichever it is
    robot = robot_by_name("puma560")
    pose = dynsim.plan(robot, branches_task).poses[0]
    for seed in robot.ik_solutions(pose, robot.mid_range):
        motion = dynsim.plan(robot, branches_task, seed=seed)
        np.testing.assert_allclose(motion.q[0], seed, atol=1e-12)


def test_reasons_no_timing_cures_come_first(robot_by_name):
    """A robot infeasible at any speed is headlined by a reason that holds at any speed."""
    from dynsim.evaluation.metrics import SPEED_DEPENDENT, evaluate

    task = dynsim.load_task("default")
    region = task.placement_for("kinova_gen2")  # where compare puts it: it reaches the path
    base = region.base(task.base_for("kinova_gen2"), np.array([0.15, 0.15, 0.0, 0.0]))
    ev = evaluate(robot_by_name("kinova_gen2"), task, base=base, optimal=False)
    kinds = [r.kind for r in ev.reasons]
    assert ev.min_cycle_time_s is None and any(k in SPEED_DEPENDENT for k in kinds)
    assert kinds[0] not in SPEED_DEPENDENT
    cured = [k in SPEED_DEPENDENT for k in kinds]
    assert cured == sorted(cured)  # every uncurable reason before every speed or torque one


def test_a_static_torque_within_the_solver_slack_of_its_limit_says_why_it_is_scaled(
        robot_by_name):
    """The shoulder's limit 5e-8 above its largest static torque on the path: the uniform
    scaling still finds a (very slow) timing, TOPP-RA none (its limits are shrunk by 1e-7):
    the cycle time is the scaled one and a warning says why (found by the review: a 300×
    longer cycle time, silently)."""
    robot, task = robot_by_name("ur5"), dynsim.load_task("one_way")
    motion = dynsim.plan(robot, task)
    rest = np.zeros_like(motion.q)
    static = np.abs(robot.inverse_dynamics(motion.q, rest, rest, gravity=motion.gravity,
                                           payload=motion.payload)).max(axis=0)
    j = int(np.argmax(static / robot.effort_limits))
    limits = robot.effort_limits.copy()
    limits[j] = static[j] * (1 + 5e-8)
    ev = evaluate(robot.with_limits(effort_limits=limits), task, crosscheck=False)
    assert ev.cycle_time_method == "scaled" and ev.min_cycle_time_s == ev.scaled_cycle_time_s
    assert any(w.startswith("no time-optimal timing: the static torques") for w in ev.warnings)
