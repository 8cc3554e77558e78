"""evaluate's contract: the ranking row, the time-optimal cycle time and its fallbacks, and
the reasons it gives (margins, singularities, non-finite torques) with their messages."""

from __future__ import annotations

import dataclasses
import gc
import weakref
from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import ConvergenceError
from dynsim.evaluation import metrics
from dynsim.evaluation.metrics import Reason, evaluate
from dynsim.evaluation.time_optimal import time_optimal
from dynsim.motion import plan as plan_module
from dynsim.serial.robot import Robot

ROW_KEYS = {
    "name", "feasible", "reasons", "nominal_cycle_time_s", "min_cycle_time_s",
    "cycle_time_method", "scaled_cycle_time_s", "speed_scale", "binding", "scaled_binding",
    "time_optimal_limit_ratio", "peak_torque_ratio", "rms_torque_ratio", "peak_speed_ratio",
    "energy_J", "energy_net_J", "min_manipulability", "min_conditioning", "joint_limit_margin",
    "min_clearance_m", "crosscheck_tau_rel_error", "drive_model", "warnings", "limit_margin",
    "per_joint"}
PER_JOINT = ("peak_torque_ratio", "rms_torque_ratio", "peak_speed_ratio")


@pytest.fixture(scope="module")
def task():
    base = dynsim.load_task("default")
    return replace(base, dwell=np.zeros(len(base.waypoints)))  # no dwell: cycle = moving time


@pytest.fixture(scope="module")
def ur10(robot_by_name, task):
    return evaluate(robot_by_name("ur10"), task)


@pytest.fixture(scope="module")
def ur10_limits(robot_by_name, task):
    """The UR10 held against its limits only (no cross-check, collisions or TOPP)."""
    return _quick(robot_by_name("ur10"), task, optimal=False)


def _quick(robot, task, **kwargs):
    return evaluate(robot, task, crosscheck=False, collisions=False, **kwargs)


def test_a_reason_row_has_its_five_fields():
    reason = Reason("speed", "elbow needs 120.0% of its speed limit", 1.25, "elbow", 1.2)
    assert reason.to_dict() == {"kind": "speed", "message": reason.message, "time_s": 1.25,
                                "joint": "elbow", "value": 1.2}


def test_the_ranking_row_carries_every_result(ur10):
    row = ur10.to_dict()
    assert set(row) == ROW_KEYS
    for key in ROW_KEYS - {"name", "reasons", "warnings", "per_joint",
                           "time_optimal_limit_ratio", *PER_JOINT}:
        assert row[key] == getattr(ur10, key), key
    assert row["name"] == "ur10" and row["warnings"] == list(ur10.warnings)
    assert ur10.task == "palletising"
    # the least Yoshikawa measure and inverse condition number along the path
    assert ur10.min_manipulability == ur10.motion.manipulability.min() > 0
    assert ur10.min_conditioning == ur10.motion.conditioning.min() > 0
    assert row["reasons"] == [r.to_dict() for r in ur10.reasons]
    assert row["time_optimal_limit_ratio"] == ur10.time_optimal.max_limit_ratio
    for key in PER_JOINT:
        values = getattr(ur10, key)
        assert row[key] == float(values.max())
        assert row["per_joint"][key] == dict(zip(ur10.joint_names, values.tolist(),
                                                 strict=True))


def test_an_unreachable_row_has_no_numbers(robot_by_name, task):
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    row = evaluate(robot_by_name("ur10"), task, base=far).to_dict()
    assert set(row) == ROW_KEYS and row["feasible"] is False
    for key in ("min_cycle_time_s", "time_optimal_limit_ratio", *PER_JOINT):
        assert row[key] is None
    assert row["per_joint"] == dict.fromkeys(PER_JOINT)


def test_the_cycle_time_is_the_time_optimal_one_with_the_drives_and_the_margin(
        robot_by_name, task):
    """The PUMA's drive model changes its time-optimal timing (tests/test_time_optimal.py):
    the evaluation's is the one with the drives, at the task's margin."""
    puma = robot_by_name("puma560")
    held = replace(task, limit_margin=0.9, speed=0.3 * task.speed)
    ev = _quick(puma, held)
    best = time_optimal(puma, ev.motion, True, 0.9)
    assert ev.cycle_time_method == "time-optimal"
    assert (ev.min_cycle_time_s, ev.binding) == (best.cycle_time_s, best.binding)
    assert ev.min_cycle_time_s <= ev.scaled_cycle_time_s


def test_a_failed_time_optimal_solve_falls_back_to_the_scaled_time(robot_by_name, task,
                                                                   monkeypatch):
    def stalled(*args):
        raise ConvergenceError("the friction iteration stalled")

    monkeypatch.setattr(metrics, "time_optimal", stalled)
    ev = _quick(robot_by_name("ur10"), task)
    assert ev.cycle_time_method == "scaled" and ev.time_optimal is None
    assert (ev.min_cycle_time_s, ev.binding) == (ev.scaled_cycle_time_s, ev.scaled_binding)
    assert "time-optimal timing not found (the friction iteration stalled); the cycle time " \
        "is the scaled one" in ev.warnings


def test_a_time_optimal_timing_over_a_limit_is_kept_with_a_warning(robot_by_name, task,
                                                                  monkeypatch):
    def over(*args):
        return dataclasses.replace(time_optimal(*args), max_limit_ratio=1.05)

    monkeypatch.setattr(metrics, "time_optimal", over)
    ev = _quick(robot_by_name("ur10"), task)
    assert ev.cycle_time_method == "time-optimal"
    assert ev.to_dict()["time_optimal_limit_ratio"] == 1.05
    assert "the time-optimal timing exceeds a limit by 0.05 (relative) at a check sample" \
        in ev.warnings


def test_a_path_close_to_a_singularity_is_a_reason_with_its_time_and_value(
        robot_by_name, task, monkeypatch):
    dexterity = plan_module.dexterity

    def through_a_singularity(jac, length):
        conditioning, manipulability = dexterity(jac, length)
        conditioning[len(conditioning) // 2] = 0.004
        return conditioning, manipulability

    monkeypatch.setattr(plan_module, "dexterity", through_a_singularity)
    ev = _quick(robot_by_name("ur10"), task)
    (reason,) = [r for r in ev.reasons if r.kind == "singularity"]
    t = ev.motion.t[len(ev.motion.t) // 2]
    assert (reason.time_s, reason.joint, reason.value) == (t, None, 0.004)
    assert reason.message == (f"the path passes close to a singularity at t = {t:.2f} s "
                              "(inverse condition number 0.004 < 0.01)")
    assert ev.scaled_cycle_time_s is None  # no timing cures it


def test_a_margin_is_named_in_the_reasons(robot_by_name, task):
    ur10 = robot_by_name("ur10")
    slow = _quick(ur10, replace(task, limit_margin=0.5), optimal=False)
    (reason,) = [r for r in slow.reasons if r.kind == "speed"]
    share = reason.value * 0.5
    assert reason.message == (f"{reason.joint} needs {share:.1%} of its speed limit (50% of it "
                              f"allowed) at t = {reason.time_s:.2f} s")


def test_non_finite_torques_are_an_invalid_model(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    masses = ur5.chain.masses.copy()
    masses[2] = np.nan
    broken = Robot(replace(ur5.chain, masses=masses), ur5.urdf_path, ur5.tool_frame,
                   tool=ur5.tool, reach_m=ur5.reach_m, payload_kg=5.0)
    ev = evaluate(broken, replace(task, payload_mass=7.0), crosscheck=False)
    assert [r.kind for r in ev.reasons] == ["invalid"]  # nothing else is judged (7 kg > 5)
    assert ev.reasons[0].message == ("the torques are not finite (check the payload and the "
                                     "model's inertials)")
    assert ev.min_clearance_m is None and ev.min_cycle_time_s is None


def test_a_time_optimal_timing_within_the_limits_needs_no_warning(ur10):
    assert ur10.time_optimal.within_limits()
    assert not [w for w in ur10.warnings if "time-optimal" in w]


def test_dwells_are_kept_when_the_motion_is_sped_up(robot_by_name, task, ur10_limits):
    """The scaled cycle time runs the moves s times faster and keeps every dwell."""
    ur10 = robot_by_name("ur10")
    dwelling = dynsim.load_task("default")
    assert dwelling.dwell.sum() > 0.1
    moving = ur10_limits
    both = _quick(ur10, dwelling, optimal=False)
    assert both.speed_scale == pytest.approx(moving.speed_scale, rel=1e-12)
    assert both.speed_scale > 1.1  # faster than specified
    assert both.scaled_cycle_time_s - moving.scaled_cycle_time_s == pytest.approx(
        dwelling.dwell[1:].sum(), rel=1e-12)


def test_a_path_exactly_at_a_speed_limit_runs_at_the_task_s_timing(robot_by_name, task,
                                                                 ur10_limits):
    """Give the joint that binds the speed-up exactly its peak speed as its limit: the
    speed-up is exactly 1 and the scaled cycle time the task's own."""
    from dynsim.evaluation.cycle_time import refine_peak

    ur10 = robot_by_name("ur10")
    free = ur10_limits
    joint, kind = free.scaled_binding.split()
    assert kind == "speed" and free.speed_scale > 1.0
    j = ur10.joint_names.index(joint)
    speed = np.abs(free.motion.qd[:, j])
    peak = refine_peak(free.motion.t, free.motion.segment, speed, int(np.argmax(speed)))
    limits = ur10.velocity_limits.copy()
    limits[j] = peak
    exact = _quick(ur10.with_limits(velocity_limits=limits), task, optimal=False)
    assert exact.speed_scale == 1.0 and exact.feasible
    assert exact.scaled_cycle_time_s == exact.nominal_cycle_time_s


@pytest.mark.parametrize(("motor", "cause"), [
    (True, "gravity, payload and Coulomb friction"), (False, "gravity and payload")])
def test_a_static_torque_over_a_limit_names_its_causes_joint_and_time(robot_by_name, task,
                                                                      motor, cause):
    ev = _quick(robot_by_name("stanford_arm"), task, motor=motor, optimal=False)
    reason = ev.reasons[0]
    assert reason.kind == "static torque" and reason.time_s in ev.motion.t
    assert (ev.min_cycle_time_s, ev.cycle_time_method) == (None, None)
    assert reason.message == (f"{cause} alone need {reason.value:.1%} of {reason.joint}'s "
                              f"torque limit at t = {reason.time_s:.2f} s: infeasible at any "
                              "speed")


def test_limit_reasons_give_the_refined_peaks_the_worst_first(robot_by_name, task):
    """Each joint over a limit is one reason whose value is that joint's peak ratio as the
    row reports it (refined between samples, above the largest sample)."""
    ur10 = robot_by_name("ur10")
    weak = ur10.with_limits(velocity_limits=0.3 * ur10.velocity_limits)
    slow = _quick(weak, task, optimal=False)
    over = [r for r in slow.reasons if r.kind in ("torque", "speed")]
    assert len(over) >= 3
    values = [r.value for r in over]
    assert values == sorted(values, reverse=True)
    for r in over:
        j = ur10.joint_names.index(r.joint)
        ratio = slow.peak_speed_ratio if r.kind == "speed" else slow.peak_torque_ratio
        assert r.value == ratio[j]
    speed = [r for r in over if r.kind == "speed"][0]
    j = ur10.joint_names.index(speed.joint)
    assert speed.value > np.abs(slow.motion.qd[:, j]).max() / weak.velocity_limits[j]


def test_missing_limits_are_named_by_kind_and_joint(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    effort, velocity = ur5.effort_limits.copy(), ur5.velocity_limits.copy()
    effort[[0, 2]] = np.inf
    velocity[4] = np.inf
    names = ur5.joint_names
    ev = _quick(ur5.with_limits(effort_limits=effort, velocity_limits=velocity),
                replace(task, payload_mass=7.0))  # over the 5 kg rating: not judged either
    assert [(r.kind, r.message) for r in ev.reasons] == [
        ("unknown limits", f"no effort limit for {names[0]}, {names[2]} in the model: the "
         "robot cannot be held against it"),
        ("unknown limits", f"no velocity limit for {names[4]} in the model: the robot cannot "
         "be held against it")]


def test_a_short_move_s_rms_is_its_time_average(robot_by_name, task):
    """A 0.45 s move, sampled unevenly at its phase switches: the rms ratio is the
    time average, not the per-sample mean."""
    ur10 = robot_by_name("ur10")
    ev = _quick(ur10, replace(task, waypoints=task.waypoints[:2], dwell=np.zeros(2)),
                optimal=False)
    t, ratio = ev.motion.t, ev.torques / ur10.effort_limits
    assert t[-1] < 1.0
    mean_square = np.trapezoid(ratio**2, t, axis=0) / t[-1]
    np.testing.assert_allclose(ev.rms_torque_ratio, np.sqrt(mean_square), rtol=1e-12)
    assert np.abs(np.sqrt(np.mean(ratio**2, axis=0)) / ev.rms_torque_ratio - 1).max() > 1e-4


def test_a_task_that_does_not_move_is_its_one_sample(robot_by_name, task):
    ur10 = robot_by_name("ur10")
    still = replace(task, waypoints=np.stack([task.waypoints[0]] * 2), dwell=np.zeros(2))
    ev = _quick(ur10, still, optimal=False)
    assert ev.motion.t.tolist() == [0.0] and ev.feasible
    ratio = np.abs(ev.torques[0]) / ur10.effort_limits
    np.testing.assert_array_equal(ev.rms_torque_ratio, ratio)
    np.testing.assert_array_equal(ev.peak_torque_ratio, ratio)


def test_model_disagreement_states_the_relative_residual_and_the_gate(robot_by_name, task):
    """A hand model 1 % heavier: the residual is relative (the same for the motion run ten
    times slower without gravity, where every torque is under 1 N·m), the reason states it,
    and the limits are still judged (here the 7 kg payload over the 5 kg rating)."""
    from dynsim.evaluation.metrics import CROSSCHECK_GATE

    ur5 = robot_by_name("ur5")
    heavier = Robot(replace(ur5.chain, masses=ur5.chain.masses * 1.01), ur5.urdf_path,
                    ur5.tool_frame, tool=ur5.tool, reach_m=ur5.reach_m, payload_kg=5.0)
    zero_g = (0.0, 0.0, 0.0)
    heavy = replace(task, payload_mass=7.0)
    slow = replace(heavy, speed=0.1 * task.speed, accel=0.01 * task.accel,
                   angular_speed=0.1 * task.angular_speed,
                   angular_accel=0.01 * task.angular_accel)
    fast, crawl = (evaluate(heavier, t, gravity=zero_g, collisions=False, optimal=False)
                   for t in (heavy, slow))
    assert np.abs(crawl.torques).max() < 1.0
    residual = fast.crosscheck_tau_rel_error
    assert 1e-4 < residual < 0.02 and residual > CROSSCHECK_GATE
    assert crawl.crosscheck_tau_rel_error == pytest.approx(residual, rel=1e-6)
    (reason,) = [r for r in fast.reasons if r.kind == "model disagreement"]
    assert (reason.time_s, reason.joint, reason.value) == (None, None, residual)
    assert reason.message == (f"the hand and Pinocchio torques differ by {residual:.2g} "
                              "(relative) > 1e-06: the model cannot be trusted")
    assert "payload" in [r.kind for r in fast.reasons]


def test_a_tilted_base_is_cross_checked_with_gravity_in_its_own_axes(robot_by_name, task):
    from dynsim.spatial import pose_to_matrix

    tilted = pose_to_matrix([0.0, 0.0, 0.0], np.radians([10.0, -5.0, 0.0]))
    ev = evaluate(robot_by_name("ur10"), task, base=tilted, collisions=False, optimal=False)
    assert "unreachable" not in [r.kind for r in ev.reasons]
    assert not np.allclose(ev.motion.gravity, (0.0, 0.0, -9.81))
    assert ev.crosscheck_tau_rel_error < 1e-9


def test_the_joint_limit_margin_is_the_nearest_limit_over_the_range(robot_by_name, task,
                                                                  ur10_limits):
    """Limits 0.2 rad below and 0.3 rad above each joint's travel on this path: the margin
    is 0.2 over the widest range; a continuous joint (no limits) does not count."""
    ur10 = robot_by_name("ur10")
    q = ur10_limits.motion.q
    lower, upper = q.min(axis=0) - 0.2, q.max(axis=0) + 0.3
    lower[5], upper[5] = -np.inf, np.inf
    ev = _quick(ur10.with_limits(lower=lower, upper=upper), task, optimal=False)
    span = (upper - lower)[:5]
    assert ev.joint_limit_margin == pytest.approx(0.2 / span.max(), rel=1e-12)
    endless = ur10.with_limits(lower=np.full(6, -np.inf), upper=np.full(6, np.inf))
    assert _quick(endless, task, optimal=False).joint_limit_margin is None


def test_nothing_binds_a_robot_without_any_limit(robot_by_name, task):
    ur5 = robot_by_name("ur5")
    free = ur5.with_limits(effort_limits=np.full(6, np.inf), velocity_limits=np.full(6, np.inf))
    ev = _quick(free, task, optimal=False)
    assert ev.speed_scale == np.inf and ev.scaled_binding is None
    assert (ev.min_cycle_time_s, ev.cycle_time_method) == (None, None)


def test_the_torque_limits_are_held_at_the_task_margin(robot_by_name, task, ur10_limits):
    full = ur10_limits
    half = _quick(robot_by_name("ur10"), replace(task, limit_margin=0.5), optimal=False)
    np.testing.assert_allclose(half.peak_torque_ratio, 2.0 * full.peak_torque_ratio,
                               rtol=1e-12)
    np.testing.assert_allclose(half.peak_speed_ratio, 2.0 * full.peak_speed_ratio, rtol=1e-12)
    assert (half.limit_margin, full.limit_margin) == (0.5, 1.0)


def test_an_unreachable_placement_reports_where_the_path_fails(robot_by_name, task):
    """The reason is the planner's own finding (without the robot's name in front), with its
    time and position error; the evaluation still names the robot, its joints, its drive
    model and the data warnings."""
    from dynsim.errors import UnreachableError

    ur10 = robot_by_name("ur10")
    unrated = Robot(ur10.chain, ur10.urdf_path, ur10.tool_frame, tool=ur10.tool,
                    reach_m=ur10.reach_m)
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    with pytest.raises(UnreachableError) as info:
        metrics.planned_motion(unrated, task, base=far)
    ev = evaluate(unrated, task, base=far)
    (reason,) = ev.reasons
    assert str(info.value).startswith(f"{ur10.name}: ")
    assert reason.message == str(info.value).removeprefix(f"{ur10.name}: ")
    assert (reason.kind, reason.time_s, reason.joint, reason.value) == (
        "unreachable", info.value.time, None, info.value.position_error)
    assert info.value.time is not None and info.value.position_error > 0.1
    assert (ev.robot, ev.joint_names, ev.drive_model) == (ur10.name, ur10.joint_names,
                                                          "rigid body")
    assert ("no rated payload in the data: the payload is held against the torque limits "
            "only") in ev.warnings


def test_the_evaluation_checks_collisions_by_default(ur10):
    assert ur10.min_clearance_m is not None and ur10.min_clearance_m > 0


def test_no_time_optimal_traversal_keeps_the_scaled_time_with_a_warning(
        robot_by_name, task, monkeypatch):
    """time_optimal returns None where the static torque reaches a limit between the
    evaluation's samples (its own grid is finer) or comes within its slack of one: the
    cycle time is then the scaled one, and a warning says so (it is not the optimum)."""
    monkeypatch.setattr(metrics, "time_optimal", lambda *args: None)
    ev = _quick(robot_by_name("ur10"), task)
    assert (ev.cycle_time_method, ev.time_optimal) == ("scaled", None)
    assert (ev.min_cycle_time_s, ev.binding) == (ev.scaled_cycle_time_s, ev.scaled_binding)
    assert [w for w in ev.warnings if w.startswith("no time-optimal timing")]


def test_an_unreachable_row_still_names_the_drive_model(robot_by_name, task):
    far = np.eye(4)
    far[:3, 3] = [3.0, 0.0, 0.0]
    ev = _quick(robot_by_name("puma560"), task, base=far)
    assert [r.kind for r in ev.reasons] == ["unreachable"]
    assert ev.drive_model == "rigid body + drive (rotor inertia, friction)"


def test_the_planned_motion_is_checked_for_collisions_by_default(robot_by_name, task, ur10):
    """The payload search and `dynsim motion` take the evaluation's branch: the default is
    the collision-checked one, with its clearance."""
    motion, check = metrics.planned_motion(robot_by_name("ur10"), task)
    assert check is not None and check.min_clearance_m == ur10.min_clearance_m
    np.testing.assert_array_equal(motion.q, ur10.motion.q)


@pytest.mark.parametrize(("free", "chosen"), [(7, 7), (8, 0), (None, 0)])
def test_up_to_max_branches_are_tried_for_a_collision_free_one(monkeypatch, free, chosen):
    """Branches nearest the seed first: the first collision-free one among the first
    MAX_BRANCHES (8), else the nearest with its contacts (here only branch ``free`` is free)."""
    assert metrics.MAX_BRANCHES == 8
    checked = []

    class Branch:  # branch i; its Motion is ("motion", i)
        def __init__(self, i):
            self.i = i

        def motion(self):
            return ("motion", self.i)

    def check(robot, motion, task, **options):
        i = motion.i if isinstance(motion, Branch) else motion[1]
        checked.append(i)
        return dataclasses.make_dataclass("Check", ["collision_free"])(i == free)

    monkeypatch.setattr(metrics, "branches", lambda *args, **kwargs: map(Branch, range(12)))
    monkeypatch.setattr(metrics, "check_motion", check)
    monkeypatch.setattr(metrics, "remember", lambda *args: None)
    motion, found = metrics.planned_motion(None, None)
    assert motion == ("motion", chosen) and found.collision_free == (free == chosen)
    assert sorted(set(checked)) == list(range(8))  # the 9th branch is never checked


def test_collisions_off_checks_nothing(robot_by_name, task):
    """(On by default: test_the_evaluation_checks_collisions_by_default.)"""
    still = replace(task, waypoints=np.stack([task.waypoints[0]] * 2), dwell=np.zeros(2))
    assert _quick(robot_by_name("ur10"), still, optimal=False).min_clearance_m is None


def test_a_branch_dropped_for_a_collision_never_builds_its_motion(robot_by_name, monkeypatch):
    """On the default task the UR5's nearest branch collides: it is checked on its joint
    path only, and the motion taken is the next branch's, with the check made on it."""
    built = []
    build = plan_module.Branch._build
    monkeypatch.setattr(plan_module.Branch, "_build",
                        lambda self: built.append(self) or build(self))
    checked = []
    check = metrics.check_motion

    def spy(robot, motion, task, **options):
        checked.append(motion)
        return check(robot, motion, task, **options)

    monkeypatch.setattr(metrics, "check_motion", spy)
    robot, task = robot_by_name("ur5"), dynsim.load_task("default")
    motion, found = metrics.planned_motion(robot, task)
    assert len(checked) == 2 and built == [checked[1]]  # the first collides, is never built
    assert motion is checked[1].motion() and found.collision_free
    assert check(robot, motion, task) is found  # the Motion's check is its branch's
    nearest = dynsim.plan(robot, task)
    np.testing.assert_array_equal(nearest.q, checked[0].q)
    np.testing.assert_array_equal(nearest.qd, checked[0].qd)  # the rates checked: the Motion's
    assert not check(robot, nearest, task).collision_free


def test_a_base_changed_in_place_is_a_new_base(robot_by_name):
    """The caller's base array moved in place between two plans: the second is planned and
    checked at the new pose, as with a fresh array (the plans keep their own copy)."""
    robot, task = robot_by_name("ur5"), dynsim.load_task("default")
    base = np.array(task.base_for("ur5"))
    first = metrics.planned_motion(robot, task, base=base)
    base[2, 3] += 0.05
    moved = metrics.planned_motion(robot, task, base=base)
    fresh = metrics.planned_motion(robot, task, base=base.copy())
    np.testing.assert_array_equal(moved[0].base, base)
    assert moved[1].min_clearance_m == fresh[1].min_clearance_m != first[1].min_clearance_m
    np.testing.assert_array_equal(first[0].base[2, 3] + 0.05, base[2, 3])  # its own, unchanged


def test_the_branches_checked_are_not_kept(robot_by_name, monkeypatch):
    """A branch holds its kinematics (frames, Jacobians, J⁻¹): once the motion is planned,
    none is kept alive by the collision checks (the Motion's check is kept instead)."""
    refs = []
    check = metrics.check_motion

    def spy(robot, motion, task, **options):
        refs.append(weakref.ref(motion))
        return check(robot, motion, task, **options)

    monkeypatch.setattr(metrics, "check_motion", spy)
    robot, task = robot_by_name("ur5"), dynsim.load_task("default")
    motion, found = metrics.planned_motion(robot, task)
    gc.collect()
    assert len(refs) == 2 and [ref() for ref in refs] == [None, None]
    assert check(robot, motion, task) is found
