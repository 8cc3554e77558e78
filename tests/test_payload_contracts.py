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
