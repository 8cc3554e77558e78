"""A user catalog ($DYNSIM_CATALOG or --catalog FILE) extends the bundled one."""

from __future__ import annotations

import copy
import os

import pytest
import yaml
from test_bad_input import GOOD

from dynsim.catalog import CATALOG_ENV, catalog, resolve_urdf
from dynsim.cli import main
from dynsim.errors import UnknownRobotError
from dynsim.serial.robot import load_robot


@pytest.fixture
def user_catalog(tmp_path):
    """A catalog beside its own arm spec and URDF, with one example-robot-data URDF."""
    arm = copy.deepcopy(GOOD)
    arm["name"] = "my_arm"
    (tmp_path / "arms").mkdir()
    (tmp_path / "arms" / "my_arm.yaml").write_text(yaml.safe_dump(arm))
    assert main(["compile", str(tmp_path / "arms" / "my_arm.yaml"), "-o",
                 str(tmp_path / "my_arm.urdf")]) == 0
    path = tmp_path / "catalog.yaml"
    path.write_text(
        "robots:\n"
        "  my_arm: {spec: arms/my_arm.yaml, reach_m: 0.3, sources: [mine]}\n"
        "  my_arm_urdf: {urdf: my_arm.urdf, tool_frame: flange, sources: [mine]}\n"
        "  ur3_again: {urdf: ur_description/urdf/ur3_robot.urdf, tool_frame: tool0,"
        " sources: [example-robot-data]}\n")
    return path


def test_entries_join_the_bundled_ones(user_catalog, monkeypatch):
    bundled = set(catalog())
    monkeypatch.setenv(CATALOG_ENV, str(user_catalog))
    merged = catalog()
    assert set(merged) == bundled | {"my_arm", "my_arm_urdf", "ur3_again"}
    assert merged["my_arm"].spec == user_catalog.parent / "arms" / "my_arm.yaml"
    assert resolve_urdf(merged["my_arm_urdf"]) == user_catalog.parent / "my_arm.urdf"
    assert resolve_urdf(merged["ur3_again"]) == resolve_urdf(merged["ur3"])
    spec, urdf = load_robot("my_arm"), load_robot("my_arm_urdf")
    assert spec.name == "my_arm" and spec.reach_m == 0.3 and urdf.dof == spec.dof == 1
    q = spec.mid_range
    assert (abs(spec.forward_kinematics(q) - urdf.forward_kinematics(q)) < 1e-12).all()


def test_the_cli_option_is_the_environment_variable(user_catalog, capsys):
    assert CATALOG_ENV not in os.environ
    assert main(["check", "my_arm", "--samples", "3", "--catalog", str(user_catalog)]) == 0
    assert "my_arm" in capsys.readouterr().out
    assert CATALOG_ENV not in os.environ  # restored after the run
    with pytest.raises(UnknownRobotError):
        load_robot("my_arm")
    assert main(["check", "my_arm", "--samples", "3"]) == 2
