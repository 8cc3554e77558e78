"""The evaluation's physics, on cases whose answer is known."""

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.evaluation.cycle_time import (
    PEAK_TIE,
    max_speed_scale,
    peak_ratios,
    torque_parts,
)
from dynsim.evaluation.metrics import evaluate
from dynsim.serial.robot import Robot


@pytest.fixture(scope="module")
def task():
    base = dynsim.load_task("default")
    return replace(base, dwell=np.zeros(len(base.waypoints)))  # no dwell: cycle = moving time


def _with_limits(robot, effort_scale=1.0, fast=False):
    chain = replace(robot.chain, effort_limits=robot.effort_limits * effort_scale,
                    velocity_limits=robot.velocity_limits * (1e6 if fast else 1.0))
    return Robot(chain, robot.urdf_path, robot.tool_frame, robot.spec, tool=robot.tool,
                 reach_m=robot.reach_m)


def test_doubling_torque_limits_without_gravity_shortens_by_sqrt2(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    zero_g = (0.0, 0.0, 0.0)
    one = evaluate(_with_limits(ur5, 1.0, fast=True), task, gravity=zero_g, crosscheck=False)
    two = evaluate(_with_limits(ur5, 2.0, fast=True), task, gravity=zero_g, crosscheck=False)
    assert one.scaled_binding.endswith("torque") and two.scaled_binding.endswith("torque")
    assert two.scaled_cycle_time_s / one.scaled_cycle_time_s == pytest.approx(2**-0.5,
                                                                              rel=1e-12)


@pytest.mark.parametrize("name", ["ur5", "puma560", "panda"])
def test_limits_are_exactly_met_at_the_minimum_cycle_time(robot_by_name, task, name):
    robot = robot_by_name(name)
    ev = evaluate(robot, task, crosscheck=False)
    assert ev.min_cycle_time_s is not None
    fast = ev.motion.time_scaled(1.0 / ev.speed_scale)
    motor = robot.chain.has_motor_data
    # an independent evaluation: full inverse dynamics of the re-timed motion, by Pinocchio
    tau = robot.inverse_dynamics(fast.q, fast.qd, fast.qdd, backend="pinocchio",
                                 gravity=fast.gravity, payload=fast.payload, motor=motor)
    torque = np.abs(tau) / robot.effort_limits
    speed = np.abs(fast.qd) / robot.velocity_limits
    worst = max(torque.max(), speed.max())
    assert worst <= 1.0 + 1e-9  # no sample over a limit
    joint, limit = ev.scaled_binding.rsplit(" ", 1)
    j = robot.joint_names.index(joint)
    ratio = torque if limit == "torque" else speed
    # the binding joint meets its limit, at a sample or between two (refined peak)
    assert ratio[:, j].max() == pytest.approx(1.0, abs=1e-5)
    peak = peak_ratios(fast.t, fast.segment, ratio)[0][j]
    assert peak == pytest.approx(1.0, abs=1e-7)
    assert fast.duration == pytest.approx(ev.scaled_cycle_time_s, rel=1e-12)


def test_heavy_payload_is_infeasible_at_any_speed(robot_by_name, task):
    heavy = replace(task, payload_mass=40.0)
    ev = evaluate(robot_by_name("ur5"), heavy, crosscheck=False)
    assert not ev.feasible and ev.min_cycle_time_s is None
    assert ev.reasons[0].kind == "static torque"
    assert "infeasible at any speed" in ev.reasons[0].message


def test_torque_split_recombines(robot_by_name, task):
    robot = robot_by_name("puma560")
    ev = evaluate(robot, task, crosscheck=False)
    m = ev.motion
    parts = torque_parts(robot, m, motor=True)
    for s in (0.5, 1.0, 1.7):
        fast = m.time_scaled(1 / s)
        full = robot.inverse_dynamics(fast.q, fast.qd, fast.qdd, gravity=m.gravity,
                                      payload=m.payload, motor=True)
        np.testing.assert_allclose(parts.at(s), full, rtol=1e-10, atol=1e-9)


def test_speed_scale_on_a_constructed_case():
    class P:  # τ = 1 + 2 s + 3 s² against a limit of 10 -> s = (-2 + sqrt(4 + 108)) / 6
        static, viscous, inertial = (np.array([[1.0]]), np.array([[2.0]]), np.array([[3.0]]))

    bound = max_speed_scale(P, np.array([[0.1]]), np.array([10.0]), np.array([100.0]))
    assert bound.limit == "torque"
    assert bound.speed_scale == pytest.approx((-2 + np.sqrt(112)) / 6, rel=1e-14)
    bound = max_speed_scale(P, np.array([[1.0]]), np.array([10.0]), np.array([0.5]))
    assert bound.limit == "speed" and bound.speed_scale == 0.5


def test_metrics_are_what_they_say(robot_by_name, task):
    robot = robot_by_name("ur10")
    ev = evaluate(robot, task)
    m, tau = ev.motion, ev.torques
    # peaks over the motion: at least the largest sample, refined between samples
    for peak, sampled in ((ev.peak_torque_ratio, np.abs(tau).max(axis=0) / robot.effort_limits),
                          (ev.peak_speed_ratio, np.abs(m.qd).max(axis=0) / robot.velocity_limits)):
        assert np.all(peak >= sampled)
        np.testing.assert_allclose(peak, sampled, rtol=1e-3)
    power = np.abs(tau * m.qd).sum(axis=1)
    assert ev.energy_J == pytest.approx(np.trapezoid(power, m.t), rel=1e-12)
    assert ev.crosscheck_tau_rel_error < 1e-9
    assert 0 < ev.joint_limit_margin < 0.5


def test_max_payload_is_exact(robot_by_name, task):
    from dynsim.evaluation.payload import max_payload

    robot = robot_by_name("ur10")
    limit = max_payload(robot, task)
    assert limit.feasible_empty and limit.joint in robot.joint_names
    # the torque bound is exact; the answer is the smaller of it and the rating
    assert limit.mass_kg == min(limit.torque_kg, robot.payload_kg)
    assert limit.binding == ("rating" if robot.payload_kg < limit.torque_kg else "torque")
    at_limit = evaluate(robot, replace(task, payload_mass=limit.torque_kg,
                                       payload_inertia=task.payload_inertia * limit.torque_kg
                                       / task.payload_mass), crosscheck=False)
    assert at_limit.peak_torque_ratio.max() == pytest.approx(1.0, abs=1e-9)
    j = robot.joint_names.index(limit.joint)
    assert at_limit.peak_torque_ratio[j] == pytest.approx(1.0, abs=1e-9)
    assert "payload" in [r.kind for r in at_limit.reasons]  # over the rating as well
    rated = evaluate(robot, replace(task, payload_mass=limit.mass_kg,
                                    payload_inertia=task.payload_inertia * limit.mass_kg
                                    / task.payload_mass), crosscheck=False)
    assert rated.feasible


def test_a_payload_over_the_rating_is_refused(robot_by_name, task):
    robot = robot_by_name("ur5")  # rated 5 kg
    ev = evaluate(robot, replace(task, payload_mass=7.0), crosscheck=False)
    (reason,) = [r for r in ev.reasons if r.kind == "payload"]
    assert reason.message == "payload 7 kg exceeds the rated 5 kg"
    assert reason.value == pytest.approx(7.0 / 5.0)
    assert ev.to_dict()["feasible"] is False
    ok = evaluate(robot, replace(task, payload_mass=5.0), crosscheck=False)
    assert not [r for r in ok.reasons if r.kind == "payload"]


def test_a_robot_without_a_rating_is_warned(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    bare = Robot(ur5.chain, ur5.urdf_path, ur5.tool_frame, tool=ur5.tool, reach_m=ur5.reach_m)
    ev = evaluate(bare, task, crosscheck=False)
    assert any("no rated payload" in w for w in ev.warnings)
    assert not any("no rated payload" in w for w in evaluate(ur5, task).warnings)


def test_model_disagreement_gates_the_verdict(robot_by_name, task):
    from dynsim.evaluation.metrics import CROSSCHECK_GATE

    ur5 = robot_by_name("ur5")
    heavier = replace(ur5.chain, masses=ur5.chain.masses * 1.01)  # hand model 1 % off
    ev = evaluate(Robot(heavier, ur5.urdf_path, ur5.tool_frame, tool=ur5.tool,
                        reach_m=ur5.reach_m, payload_kg=5.0), task)
    assert ev.crosscheck_tau_rel_error > CROSSCHECK_GATE
    assert not ev.feasible and ev.reasons[0].kind == "model disagreement"
    assert evaluate(ur5, task).crosscheck_tau_rel_error < CROSSCHECK_GATE


def test_a_robot_without_limits_cannot_win(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    unlimited = replace(ur5.chain, effort_limits=np.full(6, np.inf))
    ev = evaluate(Robot(unlimited, ur5.urdf_path, ur5.tool_frame, tool=ur5.tool,
                        reach_m=ur5.reach_m), task, crosscheck=False)
    assert not ev.feasible and ev.min_cycle_time_s is None
    assert ev.reasons[0].kind == "unknown limits" and "shoulder_pan_joint" in ev.reasons[0].message


def test_coulomb_friction_is_off_for_round_off_speeds(robot_by_name):
    from dynsim.serial.dynamics import coulomb_friction

    chain = robot_by_name("puma560").chain
    qd = np.array([[1e-16, -1e-16, 0.0, 1e-3, -1e-3, 0.0]])
    tc = coulomb_friction(chain, qd)[0]
    assert np.all(tc[:3] == 0) and tc[3] > 0 and tc[4] < 0


def test_static_reason_reports_the_static_part(robot_by_name, task):
    ev = evaluate(robot_by_name("stanford_arm"), task, crosscheck=False)
    reason = ev.reasons[0]
    assert reason.kind == "static torque"
    parts = torque_parts(robot_by_name("stanford_arm"), ev.motion, motor=True)
    j = ev.joint_names.index(reason.joint)
    static = np.abs(parts.static[:, j]).max() / robot_by_name("stanford_arm").effort_limits[j]
    assert reason.value == pytest.approx(static, rel=1e-12)
    assert "Coulomb friction" in reason.message


@pytest.mark.parametrize("name", ["ur5", "ur10", "puma560", "panda"])
def test_rerun_at_the_reported_speed_up_is_feasible_and_one_percent_more_is_not(
        robot_by_name, task, name):
    """The limits hold at every instant: the corners of the profiles are samples, so the
    reported speed-up, applied to the task itself (speeds × s, accelerations × s²), is
    within every limit, and 1 % more is not."""
    robot = robot_by_name(name)
    ev = evaluate(robot, task, crosscheck=False)
    s = ev.speed_scale
    assert 0 < s < np.inf

    def sped_up(k: float):
        return replace(task, speed=task.speed * k, accel=task.accel * k**2,
                       angular_speed=task.angular_speed * k,
                       angular_accel=task.angular_accel * k**2)

    at = evaluate(robot, sped_up(s), crosscheck=False)
    kinds = {r.kind for r in at.reasons}
    assert not kinds & {"torque", "speed"}, at.reasons
    # on the limit, to the O(h³) accuracy of the between-sample peak (~1e-8 here)
    assert max(at.peak_torque_ratio.max(), at.peak_speed_ratio.max()) == pytest.approx(
        1.0, abs=1e-7)
    over = evaluate(robot, sped_up(1.01 * s), crosscheck=False)
    assert {r.kind for r in over.reasons} & {"torque", "speed"}


def test_a_peak_between_samples_is_found():
    """A smooth peak between two samples is recovered to O(h³); a corner is left alone."""
    from dynsim.evaluation.cycle_time import refine_peak

    t = np.arange(0.0, 1.0, 0.05)
    peak_at = 0.4321
    y = np.cos(3.0 * (t - peak_at))
    seg = np.zeros(len(t), dtype=int)
    k = int(np.argmax(y))
    assert y[k] < 1.0 - 1e-3
    assert refine_peak(t, seg, y, k) == pytest.approx(1.0, abs=1e-5)
    assert refine_peak(t, None, y, k) == y[k]  # no segments: samples only
    seg[k + 1] = 1  # across a segment boundary (a phase switch): the sample is the peak
    assert refine_peak(t, seg, y, k) == y[k]
    corner = 1.0 - np.abs(t - t[k])  # a kink at a sample: no parabola above it
    assert refine_peak(t, np.zeros(len(t), dtype=int), corner, k) == pytest.approx(1.0)


def _at_payload(task, mass):
    """``task`` carrying ``mass`` [kg] of the same payload (inertia scaled with the mass)."""
    return replace(task, payload_mass=mass,
                   payload_inertia=task.payload_inertia * mass / task.payload_mass)


@pytest.mark.parametrize(("name", "inertia", "joint"), [
    ("ur10", 2.0, "wrist_3_joint"),   # a payload that is mostly inertia binds where it turns
    ("puma560", None, "shoulder"),    # with the drive model (rotor inertia, friction)
])
def test_max_payload_is_exact_where_and_when_it_binds(robot_by_name, task, name, inertia,
                                                      joint):
    from dynsim.evaluation.payload import max_payload

    robot = robot_by_name(name)
    if inertia is not None:
        task = replace(task, payload_inertia=np.eye(3) * inertia)
    limit = max_payload(robot, task)
    assert limit.feasible_empty and limit.joint == joint
    at_limit = evaluate(robot, _at_payload(task, limit.torque_kg), crosscheck=False)
    j = robot.joint_names.index(joint)
    ratio = np.abs(at_limit.torques[:, j]) / robot.effort_limits[j]
    # on the limit at a sample, or between two (the refined peak)
    assert ratio.max() <= 1.0 + 1e-12 and ratio.max() == pytest.approx(1.0, abs=1e-4)
    assert at_limit.peak_torque_ratio.max() == pytest.approx(1.0, abs=1e-7)
    assert at_limit.motion.t[np.argmax(ratio)] == pytest.approx(limit.time_s, abs=1e-12)


def test_max_payload_counts_the_drive_model_and_refuses_an_arm_that_cannot_hold_itself(
        robot_by_name, task):
    from dynsim.evaluation.payload import PayloadLimit, max_payload

    puma = robot_by_name("puma560")
    with_drive, rigid = max_payload(puma, task), max_payload(puma, task, motor=False)
    assert with_drive.torque_kg < rigid.torque_kg  # rotor inertia and friction eat into it
    at_rigid = evaluate(puma, _at_payload(task, rigid.torque_kg), motor=False, crosscheck=False)
    assert at_rigid.peak_torque_ratio.max() == pytest.approx(1.0, abs=1e-9)
    # gravity alone takes the Stanford arm over a limit: no payload at all
    stanford = robot_by_name("stanford_arm")
    assert max_payload(stanford, task) == PayloadLimit(0.0, 0.0, stanford.payload_kg, "torque",
                                                      None, None, False)
    assert evaluate(stanford, task, crosscheck=False).reasons[0].kind == "static torque"


def test_speed_scale_on_linear_falling_and_negative_torque_cases():
    """First s at which |τ(s)| = τ_max, solved by hand, for each sign pattern."""

    def bound(static, viscous, inertial, limit=10.0, qd=0.0, vmax=100.0):
        class P:
            pass

        P.static, P.viscous, P.inertial = (np.array([[v]]) for v in (static, viscous, inertial))
        return max_speed_scale(P, np.array([[qd]]), np.array([limit]), np.array([vmax]))

    assert bound(1.0, 2.0, 0.0).speed_scale == pytest.approx(4.5)  # 1 + 2 s = 10
    assert bound(-1.0, -2.0, 0.0).speed_scale == pytest.approx(4.5)  # -1 - 2 s = -10
    assert bound(9.0, 2.0, 0.0).speed_scale == pytest.approx(0.5)  # 9 + 2 s = 10: slow down
    assert bound(5.0, 0.0, -3.0).speed_scale == pytest.approx(np.sqrt(5.0))  # 5 - 3 s² = -10
    # -1 - 2 s - 3 s² = -10: s = (-2 + sqrt(4 + 108)) / 6, on the negative limit
    assert bound(-1.0, -2.0, -3.0).speed_scale == pytest.approx((-2 + np.sqrt(112)) / 6)
    # 4 - 8 s + 3 s² stays within ±10 for s up to (8 + sqrt(136)) / 6
    assert bound(4.0, -8.0, 3.0).speed_scale == pytest.approx((8 + np.sqrt(136)) / 6)
    # a nearly linear case (tiny inertial part): s + 1e-11 s² = 10, to full precision
    assert bound(0.0, 1.0, 1e-11).speed_scale == pytest.approx(
        20.0 / (1.0 + np.sqrt(1.0 + 4e-10)), rel=1e-14)
    free = bound(0.0, 0.0, 0.0)
    assert (free.speed_scale, free.joint, free.sample, free.limit) == (np.inf, -1, -1, "none")
    tight = bound(1.0, 2.0, 3.0, qd=2.0, vmax=1.0)  # the speed limit binds first: s = 0.5
    assert (tight.speed_scale, tight.joint, tight.sample, tight.limit) == (0.5, 0, 0, "speed")


def test_row_energy_rms_and_reasons_of_an_evaluation(robot_by_name, task):
    robot = robot_by_name("ur10")
    ev = evaluate(robot, task)
    m, ratio = ev.motion, np.abs(ev.torques) / robot.effort_limits
    # rigid bodies around a closed rest-to-rest cycle: the net work is zero (to quadrature)
    assert ev.drive_model == "rigid body"
    assert abs(ev.energy_net_J) < 2e-3 * ev.energy_J
    duration = m.t[-1] - m.t[0]
    np.testing.assert_allclose(ev.rms_torque_ratio,
                               np.sqrt(np.trapezoid(ratio**2, m.t, axis=0) / duration))
    assert np.all(ev.rms_torque_ratio < ev.peak_torque_ratio)
    row = ev.to_dict()
    assert row["name"] == "ur10" and row["feasible"] == ev.feasible
    assert row["peak_torque_ratio"] == ev.peak_torque_ratio.max()
    assert row["per_joint"]["rms_torque_ratio"] == dict(
        zip(robot.joint_names, ev.rms_torque_ratio.tolist(), strict=True))
    for key in ("energy_J", "energy_net_J", "min_manipulability", "min_conditioning",
                "joint_limit_margin", "min_cycle_time_s", "nominal_cycle_time_s"):
        assert row[key] == getattr(ev, key)
    # friction dissipates: with the drive model the net work is what friction took
    puma = evaluate(robot_by_name("puma560"), task)
    assert puma.drive_model == "rigid body + drive (rotor inertia, friction)"
    assert puma.energy_net_J > 0.1 * puma.energy_J
    assert puma.crosscheck_tau_rel_error < 1e-9  # Pinocchio given the same drive terms
    # too slow drives: a speed reason naming the joint, the time and the ratio
    slow = evaluate(robot, replace(task, speed=task.speed * 2.0), crosscheck=False)
    (reason,) = [r for r in slow.reasons if r.kind == "speed"]
    j = robot.joint_names.index(reason.joint)
    speed = np.abs(slow.motion.qd[:, j]) / robot.velocity_limits[j]
    # the peak: at least the largest sample, refined between samples
    assert speed.max() <= reason.value == pytest.approx(speed.max(), rel=1e-4)
    assert reason.value > 1.0
    # at the first sample of the peak (a path that repeats itself reaches it twice, equal
    # but for rounding: PEAK_TIE)
    first = np.argmax(speed >= speed.max() * (1 - PEAK_TIE))
    assert reason.time_s == pytest.approx(slow.motion.t[first])
    assert reason.message == (f"{reason.joint} needs {reason.value:.1%} of its speed limit at "
                              f"t = {reason.time_s:.2f} s")
    assert slow.to_dict()["reasons"][0] == reason.to_dict()


def test_an_unreachable_placement_is_reported_not_raised(robot_by_name, task):
    robot = robot_by_name("ur10")
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]  # the robot 3 m away from the work
    ev = evaluate(robot, task, base=far)
    assert not ev.feasible and ev.reasons[0].kind == "unreachable"
    assert ev.task == task.name and ev.min_cycle_time_s is None
    assert ev.nominal_cycle_time_s == pytest.approx(evaluate(robot, task).nominal_cycle_time_s)


def test_max_payload_of_a_task_without_payload_is_a_point_mass_at_its_centre(robot_by_name,
                                                                           task):
    from dynsim.evaluation.payload import max_payload

    robot = robot_by_name("ur10")
    none = max_payload(robot, replace(task, payload_mass=0.0, payload_inertia=np.zeros((3, 3))))
    point = max_payload(robot, replace(task, payload_inertia=np.zeros((3, 3))))
    assert none.torque_kg == pytest.approx(point.torque_kg, rel=1e-12)
    assert (none.joint, none.time_s) == (point.joint, point.time_s)


def test_a_peak_reached_twice_is_reported_where_it_is_first_reached():
    """Two equal peaks but for rounding (a path that repeats itself): the first sample is
    reported whichever is larger by an ulp, the value at least the largest sample; a peak
    larger by more than rounding wins."""
    t = np.linspace(0.0, 4.0, 9)
    ratio = np.array([0.1, 0.5, 0.9, 0.5, 0.1, 0.5, 0.9, 0.5, 0.1])[:, None]
    for second in (np.nextafter(0.9, 1.0), 0.9, np.nextafter(0.9, 0.0)):
        bumped = ratio.copy()
        bumped[6, 0] = second
        peak, worst = peak_ratios(t, None, bumped)
        assert worst[0] == 2 and peak[0] >= bumped.max()  # never below a sample
    bumped[6, 0] = 0.9 * (1 + 1e-9)
    assert peak_ratios(t, None, bumped)[1][0] == 6
    assert peak_ratios(t, None, np.zeros((9, 1)))[1][0] == 0
