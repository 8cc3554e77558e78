"""max_payload's contract: what sets the answer, what the answer carries, the limits it holds."""

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.evaluation.metrics import evaluate
from dynsim.evaluation.payload import max_payload


@pytest.fixture(scope="module")
def task():
    base = dynsim.load_task("default")
    return replace(base, dwell=np.zeros(len(base.waypoints)))  # no dwell: cycle = moving time


def _quick(robot, task):
    """The evaluation's verdict on the limits only (no cross-check, collisions or TOPP)."""
    return evaluate(robot, task, crosscheck=False, optimal=False, collisions=False)


@pytest.mark.parametrize("joint", ["waist", "flange_roll"])
def test_an_empty_tool_on_a_limit_has_no_payload_to_spare_never_a_negative_one(
        robot_by_name, task, joint):
    """A limit equal to the empty tool's largest sampled torque: the evaluation decides
    whether the peak between samples passes it, and max_payload agrees (>= 0 kg)."""
    puma = robot_by_name("puma560")
    empty = replace(task, payload_mass=0.0, payload_inertia=np.zeros((3, 3)))
    j = puma.joint_names.index(joint)
    limits = puma.effort_limits.copy()
    limits[j] = np.abs(_quick(puma, empty).torques[:, j]).max()
    tight = puma.with_limits(effort_limits=limits)
    within = "torque" not in [r.kind for r in _quick(tight, empty).reasons]
    result = max_payload(tight, task)
    assert result.feasible_empty == within
    assert result.mass_kg == result.torque_kg == 0.0
    assert (result.joint == joint) if within else (result.joint is None)


def test_the_answer_says_whether_the_torque_or_the_rating_sets_it(robot_by_name, task):
    from dynsim.evaluation.payload import PayloadLimit

    puma = robot_by_name("puma560")  # 2.5 kg rated; its shoulder allows less on this task
    by_torque = max_payload(puma, task)
    assert 0.0 < by_torque.torque_kg < puma.payload_kg
    assert by_torque == PayloadLimit(by_torque.torque_kg, by_torque.torque_kg, puma.payload_kg,
                                     "torque", "shoulder", by_torque.time_s, True)
    ur10 = robot_by_name("ur10")  # 10 kg rated; its torques would allow more
    by_rating = max_payload(ur10, task)
    assert by_rating.torque_kg > ur10.payload_kg
    assert by_rating == PayloadLimit(ur10.payload_kg, by_rating.torque_kg, ur10.payload_kg,
                                     "rating", "shoulder_lift_joint", by_rating.time_s, True)
    assert isinstance(by_rating.mass_kg, float)


def test_a_joint_without_a_torque_limit_bounds_nothing(robot_by_name, task):
    from dynsim.evaluation.payload import PayloadLimit
    from dynsim.serial.robot import Robot

    puma = robot_by_name("puma560")  # binds at the shoulder, not at the waist (joint 0)
    free_waist = puma.with_limits(effort_limits=np.r_[np.inf, puma.effort_limits[1:]])
    assert max_payload(free_waist, task) == max_payload(puma, task)
    ur5 = robot_by_name("ur5")
    unlimited = ur5.with_limits(effort_limits=np.full(6, np.inf))
    assert max_payload(unlimited, task) == PayloadLimit(ur5.payload_kg, np.inf, ur5.payload_kg,
                                                        "rating", None, None, True)
    unrated = Robot(unlimited.chain, ur5.urdf_path, ur5.tool_frame, tool=ur5.tool,
                    reach_m=ur5.reach_m)
    assert max_payload(unrated, task) == PayloadLimit(np.inf, np.inf, None, "torque", None, None,
                                                      True)


def test_the_task_margin_scales_the_torque_limits(robot_by_name, task):
    ur10 = robot_by_name("ur10")
    held = max_payload(ur10, replace(task, limit_margin=0.8))
    weaker = max_payload(ur10.with_limits(effort_limits=0.8 * ur10.effort_limits), task)
    assert held.torque_kg < max_payload(ur10, task).torque_kg
    assert held.torque_kg == pytest.approx(weaker.torque_kg, rel=1e-12)
    assert (held.joint, held.time_s) == (weaker.joint, weaker.time_s)


def test_the_payload_is_scaled_in_mass_keeping_its_shape(robot_by_name, task):
    """Half a kilogram or two of the same body (inertia in proportion to the mass): one
    answer, set by the wrist turning its inertia, not by the task's own mass."""
    ur10 = robot_by_name("ur10")
    light, heavy = (max_payload(ur10, replace(task, payload_mass=m, payload_inertia=m * np.eye(3)))
                    for m in (0.5, 2.0))
    assert light.joint == heavy.joint == "wrist_3_joint"
    assert light.torque_kg == pytest.approx(heavy.torque_kg, rel=1e-12)


def test_a_weak_joint_binds_though_a_kilogram_adds_little_torque_to_it(robot_by_name, task):
    """The last wrist joint feels well under 1 N·m per kg of this payload; given a 0.05 N·m
    limit it binds, and the evaluation at that payload puts it exactly on its limit."""
    ur10 = robot_by_name("ur10")
    weak = ur10.with_limits(effort_limits=np.r_[ur10.effort_limits[:5], 0.05])
    result = max_payload(weak, task)
    assert result.joint == "wrist_3_joint" and 0.0 < result.torque_kg < 10.0
    m = result.torque_kg
    at = _quick(weak, replace(task, payload_mass=m,
                              payload_inertia=task.payload_inertia * m / task.payload_mass))
    assert at.peak_torque_ratio[5] == pytest.approx(1.0, abs=1e-9)
    assert at.peak_torque_ratio.max() == at.peak_torque_ratio[5]


def test_max_payload_warns_about_nothing(robot_by_name, task):
    """Joints no payload loads at some sample (ur10's base at rest) give no RuntimeWarning."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert max_payload(robot_by_name("ur10"), task).feasible_empty
