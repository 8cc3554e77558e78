"""Catalog data: every robot's limits against the manufacturers' published figures.

The published figures are written here, each with its citation, as the oracle; the catalog
(``robots/catalog.yaml``) and the URDFs it overrides are what is under test.
"""

from __future__ import annotations

import re
import textwrap
import xml.etree.ElementTree as ET
from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.catalog import catalog, read_catalog, resolve_urdf
from dynsim.cli import main
from dynsim.errors import SpecError

NAMES = sorted(catalog())
UR_RANGE = ([-360, -360, -180, -360, -360, -360], [360, 360, 180, 360, 360, 360])

# Published figures: lower/upper [deg], speed [deg/s], torque [N·m], payload [kg], reach [m].
PUBLISHED = {
    # Universal Robots CB3 user manuals v3.13, technical specifications: ±360 deg on every
    # joint (the elbow is stopped near ±180 deg by the shoulder housing, ros-industrial/
    # universal_robot#265); speeds per joint. Torques: UR support article "Max. joint
    # torques" (joint sizes 0-4 = 12, 28, 56, 150, 330 N·m), as tabulated in ros-industrial/
    # universal_robot PR #513. Payload and reach: UR3 3 kg / 500 mm, UR5 5 kg / 850 mm,
    # UR10 10 kg / 1300 mm.
    "ur3": {"range": UR_RANGE, "speed": [180, 180, 180, 360, 360, 360],
            "torque": [56, 56, 28, 12, 12, 12], "payload": 3.0, "reach": 0.50},
    "ur5": {"range": UR_RANGE, "speed": [180] * 6,
            "torque": [150, 150, 150, 28, 28, 28], "payload": 5.0, "reach": 0.85},
    "ur10": {"range": UR_RANGE, "speed": [120, 120, 180, 180, 180, 180],
             "torque": [330, 330, 150, 56, 56, 56], "payload": 10.0, "reach": 1.30},
    # Franka Emika, "Robot and interface specifications", Limits for Panda
    # (frankaemika.github.io/docs/control_parameters.html, control-parameters-joint-panda.csv),
    # in rad, rad/s and N·m; Panda datasheet: payload 3 kg, reach 855 mm.
    "panda": {"range_rad": ([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973],
                            [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]),
              "speed_rad": [2.175] * 4 + [2.61] * 3, "torque": [87] * 4 + [12] * 3,
              "payload": 3.0, "reach": 0.855},
    # UFACTORY Studio user manual ch. 10 Technical Specifications: xArm7 joint ranges and
    # maximum joint speed 180 deg/s (no torque table is published).
    "xarm7": {"range": ([-360, -118, -360, -11, -360, -97, -360],
                        [360, 120, 360, 225, 360, 180, 360]), "speed": [180] * 7},
}

# Joints that turn without a stop: Kinova's kinova-ros j2s6s200.xacro declares actuators
# 1, 4 and 6 "continuous".
CONTINUOUS = {"kinova_gen2": {"j2s6s200_joint_1", "j2s6s200_joint_4", "j2s6s200_joint_6"}}


@pytest.mark.parametrize("name", sorted(PUBLISHED))
def test_limits_equal_the_published_figures(name, robot_by_name):
    robot, fig = robot_by_name(name), PUBLISHED[name]
    lower, upper = (np.radians(fig["range"]) if "range" in fig else np.array(fig["range_rad"]))
    np.testing.assert_allclose(robot.lower_limits, lower, rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.upper_limits, upper, rtol=0, atol=1e-12)
    speed = np.radians(fig["speed"]) if "speed" in fig else np.array(fig["speed_rad"])
    np.testing.assert_allclose(robot.velocity_limits, speed, rtol=1e-12)
    if "torque" in fig:
        np.testing.assert_allclose(robot.effort_limits, fig["torque"], rtol=1e-12)
    if "payload" in fig:
        assert robot.payload_kg == fig["payload"] and robot.reach_m == fig["reach"]


def _continuous_joints(name: str) -> set[str]:
    entry = catalog()[name]
    if entry.urdf is None:
        return set()
    root = ET.parse(resolve_urdf(entry)).getroot()
    return {j.get("name") for j in root.iter("joint") if j.get("type") == "continuous"}


@pytest.mark.parametrize("name", NAMES)
def test_every_robot_has_finite_limits_and_a_rated_payload(name, robot_by_name):
    robot = robot_by_name(name)
    for limit in (robot.velocity_limits, robot.effort_limits):
        assert np.all(np.isfinite(limit)) and np.all(limit > 0)
    unlimited = {n for n, lo, hi in zip(robot.joint_names, robot.lower_limits,
                                        robot.upper_limits, strict=True)
                 if not (np.isfinite(lo) and np.isfinite(hi))}
    assert unlimited == CONTINUOUS.get(name, set())
    assert unlimited <= _continuous_joints(name)  # only joints the URDF declares continuous
    assert np.all(robot.lower_limits < robot.upper_limits)
    assert robot.payload_kg > 0 and robot.reach_m > 0


@pytest.mark.parametrize("name", NAMES)
def test_every_override_has_a_source(name, robot_by_name):
    entry = catalog()[name]
    assert entry.sources and all(s.strip() for s in entry.sources)
    if entry.limits:
        assert entry.limits_source and entry.limits_source in robot_by_name(name).sources


def test_a_dh_arm_keeps_its_spec_payload(robot_by_name):
    """A DH arm's rated payload is its spec's rated_payload_kg (its one source)."""
    robot = robot_by_name("puma560")
    assert catalog()["puma560"].payload_kg is None
    assert robot.payload_kg == robot.spec.rated_payload_kg == 2.5


def test_ur3_cannot_carry_15_kg(robot_by_name):
    """The reported bug: with the UR10's torques a UR3 could hold 15 kg (rated: 3 kg).

    Physics bound: with the tool pointing down (the bench task), the wrist-3 axis is vertical
    and 0.08535 m (the URDF's wrist_2 -> wrist_3 offset, along the wrist-2 axis, which is
    horizontal and square to wrist 1) from the wrist-1 axis, so holding 15 kg on the tool axis
    takes at least 15 kg · g · 0.08535 m = 12.6 N·m at wrist 1, above UR's 12 N·m.
    """
    task = replace(dynsim.load_task("bench_top"), payload_mass=15.0)
    robot = robot_by_name("ur3")
    q = dynsim.plan(robot, task).q
    held = robot.inverse_dynamics(q, np.zeros_like(q), np.zeros_like(q),
                                  payload=dynsim.Payload(15.0, task.payload_com))
    assert np.abs(held[:, 3]).min() >= 15.0 * 9.81 * 0.08535 > robot.effort_limits[3]


UR5_ENTRY = """\
robots:
  ur5:
    urdf: ur_description/urdf/ur5_robot.urdf
    tool_frame: tool0
    limits:
      {limits}
      source: "a test"
    sources: ["a test"]
"""


def _catalog_file(tmp_path, limits: str):
    path = tmp_path / "catalog.yaml"
    path.write_text(UR5_ENTRY.format(limits=textwrap.indent(limits, "      ").strip()))
    return path


def test_position_overrides_are_applied(tmp_path, monkeypatch):
    path = _catalog_file(tmp_path, "lower_deg: [-170, -90, -150, -180, -120, -350]\n"
                                   "upper_rad: [1, 2, 3, 1, 2, 3]")
    monkeypatch.setattr("dynsim.serial.robot.catalog", lambda: read_catalog(path))
    robot = dynsim.load_robot("ur5")
    np.testing.assert_allclose(robot.lower_limits,
                               np.radians([-170, -90, -150, -180, -120, -350]))
    np.testing.assert_allclose(robot.upper_limits, [1, 2, 3, 1, 2, 3])
    np.testing.assert_allclose(robot.effort_limits, [150, 150, 150, 28, 28, 28])  # the URDF's


@pytest.mark.parametrize(("key", "values"), [
    ("effort_N_m", [150, 150, 150, 28, 28]),
    ("velocity_deg_s", [180] * 7),
    ("lower_deg", [-90] * 5),
])
def test_wrong_number_of_joints_is_refused(tmp_path, monkeypatch, capsys, key, values):
    path = _catalog_file(tmp_path, f"{key}: {values}")
    monkeypatch.setattr("dynsim.serial.robot.catalog", lambda: read_catalog(path))
    with pytest.raises(SpecError) as err:
        dynsim.load_robot("ur5")
    text = str(err.value)
    assert text.startswith(f"{path}: robots.ur5.limits.{key}: expected 6 values")
    assert f"got {len(values)}" in text and "\n" not in text
    assert main(["check", "ur5"]) == 2
    stderr = capsys.readouterr().err
    assert f"robots.ur5.limits.{key}" in stderr and stderr.count("\n") == 1
    assert "Traceback" not in stderr


@pytest.mark.parametrize(("limits", "message"), [
    ("velocity: [1, 1, 1, 1, 1, 1]", "limits.velocity: unknown field (did you mean"),
    ("velocity_deg_s: [1, 1, 1, 1, 1, 1]\nvelocity_rad_s: [1, 1, 1, 1, 1, 1]",
     "give one of velocity_deg_s or velocity_rad_s, not both"),
    ("effort_N_m: [150, 150, 0, 28, 28, 28]", "limits.effort_N_m[2]: must be > 0"),
    ("lower_deg: [0, 0, 0, 0, 0, 0]\nupper_deg: [1, 1, 0, 1, 1, 1]",
     "each lower below its upper"),
    ("lower_deg: [0, 0, 200, 0, 0, 0]", "a lower position limit is not below its upper"),
])
def test_bad_overrides_are_refused(tmp_path, monkeypatch, limits, message):
    path = _catalog_file(tmp_path, limits)
    monkeypatch.setattr("dynsim.serial.robot.catalog", lambda: read_catalog(path))
    with pytest.raises(SpecError, match=re.escape(message)) as err:
        dynsim.load_robot("ur5")
    assert str(err.value).startswith(f"{path}: robots.ur5.limits")  # the file it is in


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace('      source: "a test"\n', ""), "limits.source: missing required"),
    (lambda t: t.replace('    sources: ["a test"]\n', ""), "ur5.sources: missing required"),
    (lambda t: t.replace("urdf: ur_description/urdf/ur5_robot.urdf",
                         "spec: arms/puma560.yaml\n    payload_kg: 2.5"),
     "payload_kg: a DH arm's rated payload belongs in its arm spec"),
])
def test_sources_are_required(tmp_path, edit, message):
    path = tmp_path / "catalog.yaml"
    path.write_text(edit(UR5_ENTRY.format(limits="effort_N_m: [1, 1, 1, 1, 1, 1]")))
    with pytest.raises(SpecError, match=re.escape(message)):
        read_catalog(path)
