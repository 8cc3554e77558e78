"""``dynsim platform …``: exit codes, JSON output, atomic --out."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from dynsim.cli import main


def _run(capsys, *argv):
    code = main(["platform", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_info_json(capsys):
    code, out, _ = _run(capsys, "info", "vibration_simulator", "--json")
    data = json.loads(out)
    assert code == 0 and data["name"] == "vibration_simulator"
    assert data["home_condition_number"] < 5
    np.testing.assert_allclose(data["neutral_lengths_m"], [1.453] * 3 + [1.473] * 2 + [1.453])


def test_ik_and_fk_round_trip(capsys):
    code, out, _ = _run(capsys, "ik", "vibration_simulator", "--position-m", "0.05", "0", "0",
                        "--rpy-deg", "0", "5", "0", "--json")
    assert code == 0
    lengths = json.loads(out)["lengths_m"]
    code, out, _ = _run(capsys, "fk", "vibration_simulator", "--lengths-m",
                        *map(str, lengths), "--json")
    data = json.loads(out)
    assert code == 0 and data["residual_m"] <= 1e-12
    np.testing.assert_allclose(data["pose"], [0.05, 0, 0, 0, np.radians(5), 0], atol=1e-10)


def test_ik_out_writes_a_figure(capsys, tmp_path):
    out_dir = tmp_path / "view"
    code, out, _ = _run(capsys, "ik", "symmetric_hexapod", "--rpy-deg", "0", "0", "10",
                        "--out", str(out_dir))
    assert code == 0 and (out_dir / "platform.png").stat().st_size > 0
    assert json.loads((out_dir / "ik.json").read_text())["feasible"] is True


def test_workspace_text_and_out(capsys, tmp_path):
    code, out, _ = _run(capsys, "workspace", "vibration_simulator", "--resolution", "15",
                        "--out", str(tmp_path / "ws"))
    assert code == 0 and "pitch" in out and "PASS" in out and "FAIL" not in out
    data = json.loads((tmp_path / "ws" / "workspace.json").read_text())
    assert len(data["spec_check"]) == 6
    assert (tmp_path / "ws" / "workspace_sections.png").exists()


@pytest.mark.parametrize("argv", [
    ["info", "nope"],
    ["fk", "vibration_simulator", "--lengths-m", "1", "1", "1", "1", "1", "1"],
    ["workspace", "symmetric_hexapod"],
    ["fk", "symmetric_hexapod", "--lengths-m", "0.01", "0.01", "0.01", "0.01", "0.01", "0.01"],
])
def test_bad_input_exits_2_with_one_line(capsys, argv):
    code, out, err = _run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.startswith("dynsim: error: ") and err.count("\n") == 1


def test_failed_run_leaves_no_output_folder(capsys, tmp_path):
    bad = tmp_path / "spec.yaml"
    bad.write_text("name: x\n")
    code, _, err = _run(capsys, "ik", str(bad), "--out", str(tmp_path / "out"))
    assert code == 2 and "base_anchors_m" in err
    assert not (tmp_path / "out").exists()
    assert list(tmp_path.iterdir()) == [bad]


def _from_the_yaml(pose):
    """Leg vectors at ``pose`` and at home, straight from the platform file's anchors."""
    import yaml

    from dynsim.data import PLATFORMS_DIR

    spec = yaml.safe_load((PLATFORMS_DIR / "vibration_simulator.yaml").read_text())
    base, top = np.array(spec["base_anchors_m"]), np.array(spec["platform_anchors_m"])
    lift = np.array([0.0, 0.0, spec["home_height_m"]])
    c, s = np.cos(pose[3:]), np.sin(pose[3:])  # roll, pitch, yaw
    rx = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]])
    ry = np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]])
    rz = np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
    rot = rz @ ry @ rx  # X–Y–Z fixed angles
    return pose[:3] + lift + top @ rot.T - base, lift + top - base, rot


def _angle(u, v):
    cos = np.sum(u * v, axis=1) / np.linalg.norm(u, axis=1) / np.linalg.norm(v, axis=1)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def test_ik_prints_the_anchor_distances_and_the_joint_tilts(capsys):
    """Lengths are |t + R p_i - b_i|; the base joints tilt from the home leg direction, the
    platform joints from it carried along with the platform."""
    argv = ["ik", "vibration_simulator", "--position-m", "0.05", "0", "0.02",
            "--rpy-deg", "3", "5", "-4"]
    code, out, _ = _run(capsys, *argv, "--json")
    assert code == 0
    data = json.loads(out)
    pose = np.array([0.05, 0.0, 0.02, *np.radians([3.0, 5.0, -4.0])])
    np.testing.assert_allclose(data["pose"], pose, rtol=0, atol=1e-15)
    leg, home, rot = _from_the_yaml(pose)
    np.testing.assert_allclose(data["lengths_m"], np.linalg.norm(leg, axis=1), atol=1e-12)
    np.testing.assert_allclose(data["base_joint_angles_rad"], _angle(leg, home), atol=1e-9)
    np.testing.assert_allclose(data["platform_joint_angles_rad"], _angle(leg @ rot, home),
                               atol=1e-9)
    assert data["feasible"] is True
    # the text output prints the same numbers in mm and degrees
    code, out, _ = _run(capsys, *argv)
    printed = [line.replace(",", " ").split() for line in out.splitlines()
               if line.startswith("leg ")]
    assert code == 0 and len(printed) == 6
    for cells, length, base, top in zip(printed, data["lengths_m"],
                                        data["base_joint_angles_rad"],
                                        data["platform_joint_angles_rad"], strict=True):
        assert float(cells[3]) == pytest.approx(1e3 * length, abs=5e-4)
        assert float(cells[8]) == pytest.approx(np.degrees(base), abs=5e-3)
        assert float(cells[11]) == pytest.approx(np.degrees(top), abs=5e-3)
    assert out.strip().endswith("within stroke and joint limits: True")


def test_workspace_prints_the_reachable_ranges_and_the_spec_check(capsys, tmp_path):
    from _stewart_cases import VIBRATION

    from dynsim.stewart.spec_check import check_motion_ranges

    code, out, _ = _run(capsys, "workspace", "vibration_simulator", "--resolution", "9",
                        "--out", str(tmp_path / "ws"))
    assert code == 0
    found = (re.match(r"\s*(\w+): \[\s*(\S+),\s*(\S+)\]", line) for line in out.splitlines())
    ranges = {m[1]: (float(m[2]), float(m[3])) for m in found if m}
    assert list(ranges) == ["x", "y", "z", "roll", "pitch", "yaw"]
    for axis in ("x", "y", "z"):  # each translation runs one leg family through its stroke
        assert ranges[axis] == pytest.approx((-135.0, 135.0), abs=1e-3)
    checks = check_motion_ranges(VIBRATION)
    for row in checks:
        shown = row.display()
        assert ranges[row.axis] == pytest.approx((shown["lower"], shown["upper"]), abs=1e-3)
        line = next(x for x in out.splitlines() if x.strip().startswith(f"{row.axis}: req"))
        assert f"margin {shown['margin']:+.2f}" in line and line.endswith("PASS")
    data = json.loads((tmp_path / "ws" / "workspace.json").read_text())
    assert data["spec_check"] == [row.display() for row in checks]
