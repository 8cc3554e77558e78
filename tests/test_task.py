"""Task files: bundled tasks load; every malformed input names the file and the field."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

import dynsim
from dynsim.errors import SpecError, UnknownRobotError
from dynsim.specs.task import DEFAULT_ANGULAR_SPEED, Task, available_tasks, load_task

GOOD = """\
name: tiny
waypoints:
  - {position_m: [0.4, -0.2, 0.3], rpy_deg: [180, 0, 0]}
  - {position_m: [0.4, 0.2, 0.3], rpy_deg: [180, 0, 90], dwell_s: 0.5}
speed_m_s: 0.5
accel_m_s2: 2.0
"""


def write(tmp_path, text, name="bad.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_bundled_default_is_a_mid_size_arm_job():
    task = dynsim.load_task("default")
    assert isinstance(task, Task) and task.source.endswith("default.yaml")
    dist = np.linalg.norm(task.waypoints[:, :3, 3], axis=1)
    assert 0.5 <= dist.min() and dist.max() <= 0.85 and dist.max() > 0.7  # beyond small arms
    assert np.all(task.waypoints[:, 2, 2] < -0.9)  # tool pointing down (within 25 deg)
    assert 1.5 <= task.payload_mass <= 2.5
    assert np.array_equal(task.waypoints[0], task.waypoints[-1])  # a closed cycle
    assert task.dwell.max() > 0 and task.profile == "trapezoidal"
    assert np.allclose(task.payload_inertia, task.payload_inertia.T)


def test_bundled_bench_top_fits_a_small_arm():
    task = load_task("bench_top")
    assert np.linalg.norm(task.waypoints[:, :3, 3], axis=1).max() < 0.3
    assert task.profile == "quintic" and task.payload_mass <= 0.5
    assert set(available_tasks()) >= {"default", "bench_top"}


def test_good_file_defaults_and_conversions(tmp_path):
    task = load_task(write(tmp_path, GOOD, "tiny.yaml"))
    assert task.name == "tiny" and task.waypoints.shape == (2, 4, 4)
    assert np.allclose(task.waypoints[1][:3, 0], [0, 1, 0], atol=1e-12)  # yaw 90 deg
    assert np.array_equal(task.dwell, [0.0, 0.5])
    assert task.angular_speed == DEFAULT_ANGULAR_SPEED and task.cycles == 1
    assert task.payload_mass == 0 and np.array_equal(task.base, np.eye(4))
    assert task.sample_period == 0.005 and task.profile == "trapezoidal"
    assert np.array_equal(task.tool, np.eye(4)) and task.describe_tool() == ""
    with pytest.raises(ValueError):
        task.waypoints[0, 0, 0] = 2.0  # read-only


def test_angular_units_bases_and_payload(tmp_path):
    text = GOOD + textwrap.dedent("""\
        angular_speed_rad_s: 1.5
        angular_accel_deg_s2: 180
        dwell_s: 0.25
        payload_kg: 1.0
        payload_com_m: [0, 0, 0.05]
        payload_inertia_kg_m2: {ixx: 0.001, ixy: 0, ixz: 0, iyy: 0.001, iyz: 0, izz: 0.001}
        base: {position_m: [0, 0, 0.5]}
        bases: {ur10: {position_m: [0.1, 0, 0], rpy_deg: [0, 0, 90]}}
        cycles: 3
        """)
    task = load_task(write(tmp_path, text, "ok.yaml"))
    assert task.angular_speed == 1.5 and math.isclose(task.angular_accel, math.pi)
    assert np.array_equal(task.dwell, [0.25, 0.5])  # per-waypoint dwell_s overrides
    assert task.base_for("puma560")[2, 3] == 0.5
    assert np.allclose(task.base_for("ur10")[:3, 3], [0.1, 0, 0])
    assert task.cycles == 3 and task.payload_com[2] == 0.05


def test_tool_is_the_tcp_in_the_flange_frame(tmp_path):
    text = GOOD + "tool: {position_m: [0.01, 0, 0.2], rpy_deg: [0, 0, 90]}\n"
    task = load_task(write(tmp_path, text, "tool.yaml"))
    # yaw 90° (X-Y-Z fixed angles): the TCP's x axis is the flange's y axis
    np.testing.assert_allclose(task.tool[:3, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(task.tool[:3, 3], [0.01, 0, 0.2])
    assert task.tool_dict() == {"position_m": [0.01, 0.0, 0.2], "rpy_deg": [0.0, 0.0, 90.0]}
    assert "[0.01, 0.0, 0.2] m" in task.describe_tool()
    in_rad = load_task(write(tmp_path, GOOD + "tool: {rpy_rad: [0.1, -0.2, 0.3]}\n", "r.yaml"))
    assert in_rad.tool_dict()["rpy_deg"] == pytest.approx(np.degrees([0.1, -0.2, 0.3]))
    assert np.array_equal(in_rad.tool[:3, 3], np.zeros(3))
    with pytest.raises(SpecError, match="tool"):
        Task(name="t", waypoints=task.waypoints, speed=1.0, accel=1.0, tool=np.diag([2.0, 1, 1, 1]))


def test_unknown_name_lists_bundled_tasks():
    with pytest.raises(UnknownRobotError) as err:
        load_task("no-such-task")
    assert "unknown task 'no-such-task'" in str(err.value) and "default" in str(err.value)


def test_missing_path_raises_spec_error(tmp_path):
    with pytest.raises(SpecError, match="no such task file"):
        load_task(tmp_path / "missing.yaml")
    with pytest.raises(SpecError, match=f"{tmp_path}: is a folder; expected a task .yaml"):
        load_task(tmp_path)


def replace(old, new):
    assert old in GOOD
    return GOOD.replace(old, new)


BAD = [
    (replace("speed_m_s: 0.5", "speed: 0.5"), "speed"),
    (replace("speed_m_s: 0.5\n", ""), "speed_m_s"),
    (replace("speed_m_s: 0.5", "speed_m_s: .nan"), "speed_m_s"),
    (replace("speed_m_s: 0.5", "speed_m_s: 0"), "speed_m_s"),
    (replace("speed_m_s: 0.5", "speed_m_s: fast"), "speed_m_s"),
    (replace("accel_m_s2: 2.0", "accel_m_s2: -2.0"), "accel_m_s2"),
    (replace("accel_m_s2: 2.0", "accel_m_s2: .inf"), "accel_m_s2"),
    (replace("name: tiny", "name: ''"), "name"),
    (replace("  - {position_m: [0.4, 0.2, 0.3], rpy_deg: [180, 0, 90], dwell_s: 0.5}\n", ""),
     "waypoints"),
    (replace("{position_m: [0.4, 0.2, 0.3], rpy_deg", "{rpy_deg"), "waypoints[1].position_m"),
    (replace("[0.4, -0.2, 0.3]", "[0.4, -0.2]"), "waypoints[0].position_m"),
    (replace("[0.4, -0.2, 0.3], rpy_deg: [180, 0, 0]", "[0.4, -0.2, 0.3]"),
     "waypoints[0].rpy_deg"),
    (replace("rpy_deg: [180, 0, 0]", "rpy: [180, 0, 0]"), "waypoints[0].rpy"),
    (replace("dwell_s: 0.5", "dwell_s: -1"), "waypoints[1].dwell_s"),
    (GOOD + "profile: s-curve\n", "profile"),
    (GOOD + "dwell_s: -0.1\n", "dwell_s"),
    (GOOD + "sample_period_s: 0\n", "sample_period_s"),
    (GOOD + "angular_speed_deg_s: 90\nangular_speed_rad_s: 1\n", "angular_speed"),
    (GOOD + "angular_accel_deg_s2: -5\n", "angular_accel_deg_s2"),
    (GOOD + "payload_kg: -1\n", "payload_kg"),
    (GOOD + "payload_com_m: [0, 0, 0.1]\n", "payload_com_m"),
    (GOOD + "payload_kg: 1\npayload_inertia_kg_m2: {ixx: 1, ixy: 0, ixz: 0, iyy: 0.1, iyz: 0,"
     " izz: 0.1}\n", "payload_inertia_kg_m2"),
    (GOOD + "payload_kg: 1\npayload_inertia_kg_m2: {ixx: 1}\n", "payload_inertia_kg_m2.ixy"),
    (GOOD + "cycles: 0\n", "cycles"),
    (GOOD + "cycles: 1.5\n", "cycles"),
    (GOOD + "base: {position_m: [0, 0, 0], rpy: [0, 0, 0]}\n", "base.rpy"),
    (GOOD + "bases: {ur10: {position_m: [0, 0]}}\n", "bases.ur10.position_m"),
    (GOOD + "bases: [ur10]\n", "bases"),
    (GOOD + "tool: [0, 0, 0.1]\n", "tool"),
    (GOOD + "tool: {position_m: [0, 0.1]}\n", "tool.position_m"),
    (GOOD + "tool: {position_m: [0, 0, .nan]}\n", "tool.position_m[2]"),
    (GOOD + "tool: {rpy_deg: [0, .inf, 0]}\n", "tool.rpy_deg[1]"),
    (GOOD + "tool: {rpy_deg: [0, 0, 90, 0]}\n", "tool.rpy_deg"),
    (GOOD + "tool: {position_m: [0, 0, 0.1], rpy: [0, 0, 0]}\n", "tool.rpy"),
    (GOOD + "tool: {rpy_deg: [0, 0, 0], rpy_rad: [0, 0, 0]}\n", "tool.rpy"),
    ("- just\n- a list\n", ""),
    (GOOD + "speed_m_s: [unclosed\n", "line"),
    (GOOD + "extra: !!python/object/apply:os.system ['echo unsafe']\n", "line"),
]


@pytest.mark.parametrize(("text", "field"), BAD, ids=[f for _, f in BAD])
def test_bad_input_names_file_and_field(tmp_path, text, field):
    path = write(tmp_path, text)
    with pytest.raises(SpecError) as err:
        load_task(path)
    message = str(err.value)
    assert "\n" not in message
    assert message.startswith(f"{path}: {field}"), message
    assert err.value.source == str(path)


def test_task_validates_itself():
    wp = np.stack([np.eye(4), np.eye(4)])
    Task(name="ok", waypoints=wp, speed=1.0, accel=1.0)
    with pytest.raises(SpecError, match="waypoints"):
        Task(name="one", waypoints=wp[:1], speed=1.0, accel=1.0)
    bent = wp.copy()
    bent[1, 0, 0] = 2.0
    with pytest.raises(SpecError, match=r"waypoints\[1\]"):
        Task(name="bent", waypoints=bent, speed=1.0, accel=1.0)
    with pytest.raises(SpecError, match="speed_m_s"):
        Task(name="slow", waypoints=wp, speed=0.0, accel=1.0)
    with pytest.raises(SpecError, match="profile"):
        Task(name="p", waypoints=wp, speed=1.0, accel=1.0, profile="cubic")
    with pytest.raises(SpecError, match="dwell_s"):
        Task(name="d", waypoints=wp, speed=1.0, accel=1.0, dwell=np.array([0.0]))
    with pytest.raises(SpecError, match="cycles"):
        Task(name="c", waypoints=wp, speed=1.0, accel=1.0, cycles=True)
