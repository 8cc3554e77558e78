"""specs/requirements.py: requirement sheets as files, and a platform's own sheet."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from dynsim import Payload, SpecError, UnknownRobotError
from dynsim.data import REQUIREMENTS_DIR
from dynsim.specs.platform import load_platform
from dynsim.specs.requirements import available_sheets, load_requirements

FIELDS = ("motion_range", "acceleration", "angular_acceleration", "actuator_stroke",
          "actuator_neutral_lengths", "actuator_velocity_rms", "actuator_force",
          "frequency_range", "platform_size", "payload", "first_mode_min", "motion_box")


def test_table1_sheet_is_the_simulators_own_sheet():
    sheet = load_requirements("vibration_table1")
    own = load_platform("vibration_simulator").requirements
    assert "vibration_table1" in available_sheets()
    assert sheet.name == "vibration_table1" and sheet.sources and sheet.assumptions
    for name in FIELDS:
        a, b = getattr(sheet, name), getattr(own, name)
        assert (a is None and b is None) or np.array_equal(a, b) or a == b, name
    np.testing.assert_allclose(sheet.acceleration, np.array([5.0, 3.5, 8.0]) * 9.8)
    assert sheet.payload == "human" and sheet.first_mode_min is None and sheet.motion_box is None


def _sheet(tmp_path: Path, **changes) -> Path:
    data = yaml.safe_load((REQUIREMENTS_DIR / "vibration_table1.yaml").read_text())
    data.update(changes)
    path = tmp_path / "sheet.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_payload_forms(tmp_path):
    assert load_requirements(_sheet(tmp_path, payload="none")).payload is None
    body = {"mass_kg": 90.0, "com_m": [0.0, 0.1, 0.5],
            "inertia_kg_m2": {"ixx": 5, "ixy": 0, "ixz": 0, "iyy": 4, "iyz": 0, "izz": 3}}
    payload = load_requirements(_sheet(tmp_path, payload=body)).payload
    assert isinstance(payload, Payload) and payload.mass == 90.0
    np.testing.assert_allclose(payload.inertia_matrix, np.diag([5.0, 4.0, 3.0]))
    assert load_requirements(_sheet(tmp_path, payload={"mass_kg": 10})).payload_name == "10 kg"


def test_first_mode_and_motion_box(tmp_path):
    sheet = load_requirements(_sheet(tmp_path, first_mode_min_Hz=40.0,
                                     motion_box={"x_m": 0.02, "yaw_deg": 3}))
    assert sheet.first_mode_min == 40.0
    np.testing.assert_allclose(sheet.motion_box, [0.02, 0, 0, 0, 0, np.radians(3)])


@pytest.mark.parametrize("change,message", [
    ({"payload": "robot"}, "sheet.yaml: payload: expected human, none or"),
    ({"payload": {"mass_kg": -1}}, "sheet.yaml: payload.mass_kg: must be >= 0"),
    ({"first_mode_min_Hz": 0}, "sheet.yaml: first_mode_min_Hz: must be > 0"),
    ({"motion_box": {"x_m": 0.0}}, "sheet.yaml: motion_box: give at least one axis > 0"),
    ({"motion_box": {"x": 0.1}}, "sheet.yaml: motion_box.x: unknown field"),
    ({"motion_range": {"x_m": 0.1}}, "sheet.yaml: motion_range"),
    ({"frequency_range_Hz": [60, 0.1]}, "sheet.yaml: frequency_range"),
    ({"speed": 3}, "sheet.yaml: speed: unknown field"),
])
def test_bad_sheet_names_file_and_field(tmp_path, change, message):
    with pytest.raises(SpecError) as info:
        load_requirements(_sheet(tmp_path, **change))
    assert message in str(info.value) and "\n" not in str(info.value)


def test_unknown_sheet_lists_the_bundled_ones():
    with pytest.raises(UnknownRobotError, match="vibration_table1"):
        load_requirements("table9")


def test_a_platforms_own_sheet_takes_the_new_fields(tmp_path):
    from dynsim.data import PLATFORMS_DIR

    data = yaml.safe_load((PLATFORMS_DIR / "vibration_simulator.yaml").read_text())
    data["requirements"].update(payload="none", first_mode_min_Hz=25.0)
    path = tmp_path / "vs.yaml"
    path.write_text(yaml.safe_dump(data))
    req = load_platform(path).requirements
    assert req.payload is None and req.first_mode_min == 25.0
    data["requirements"]["first_mode_min_Hz"] = "fast"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(SpecError, match="vs.yaml: requirements.first_mode_min_Hz"):
        load_platform(path)


@pytest.mark.parametrize("name", ["vibration_simulator", "symmetric_hexapod",
                                  "hexapod_for_vibration_table1"])
def test_platform_spec_reads_back_to_the_same_platform(name):
    from dynsim.platforms.design import platform_yaml
    from dynsim.specs.platform import parse_platform, platform_spec

    platform = load_platform(name)
    again = parse_platform(yaml.safe_load(platform_yaml(platform_spec(platform))), "x.yaml")
    for attr in ("base_anchors", "platform_anchors", "home_height", "stroke", "leg_stiffness",
                 "base_joint_limit", "platform_joint_limit", "platform_mass", "platform_com",
                 "platform_inertia", "viscous_friction", "joint_friction"):
        a, b = getattr(platform, attr), getattr(again, attr)
        assert (a is None and b is None) or np.array_equal(a, b), attr
    assert (again.lower_leg, again.upper_leg) == (platform.lower_leg, platform.upper_leg)
    assert again.sources == platform.sources and again.requirements is None
