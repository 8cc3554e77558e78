"""``dynsim motion``: the files it writes hold the planned motion, and bad input fails cleanly."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dynsim.cli import main
from dynsim.evaluation.metrics import evaluate
from dynsim.motion.plan import plan
from dynsim.motion.summary import motion_columns
from dynsim.specs.task import load_task

ROBOTS = ("puma560", "ur5")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Each robot's default-task run once: (exit status, output folder)."""
    out = {}
    for name in ROBOTS:
        folder = tmp_path_factory.mktemp(name) / "out"
        out[name] = (main(["motion", name, "--out", str(folder)]), folder)
    return out


@pytest.fixture(scope="module")
def expected(robot_by_name):
    """name -> (robot, motion, hand torques, Pinocchio torques), planned in the test process.

    The motion is the one ``compare --fixed-base`` evaluates (for the UR5 not the branch
    nearest the seed: that one runs its upper arm through the table).
    """
    task = load_task("default")
    result = {}
    for name in ROBOTS:
        robot = robot_by_name(name)
        m = evaluate(robot, task, base=task.base_for(name), optimal=False).motion
        kw = {"gravity": m.gravity, "payload": m.payload, "motor": robot.chain.has_motor_data}
        result[name] = (robot, m, robot.inverse_dynamics(m.q, m.qd, m.qdd, **kw),
                        robot.inverse_dynamics(m.q, m.qd, m.qdd, backend="pinocchio", **kw))
    return result


def _read_csv(path):
    header = path.read_text(encoding="utf-8").splitlines()[0].split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


@pytest.mark.parametrize("name", ROBOTS)
def test_csv_columns_are_the_motion(name, runs, expected):
    status, folder = runs[name]
    assert status == 0
    robot, m, tau, _ = expected[name]
    header, data = _read_csv(folder / "motion.csv")
    n = robot.dof
    assert len(header) == 1 + 4 * n and header[0] == "t_s"
    assert header[1] == f"q_{robot.joint_names[0]}_rad"
    assert header[1 + 3 * n] == f"tau_{robot.joint_names[0]}_N_m"
    out = m.output  # the task's own sample grid; the extra evaluation samples are left out
    assert data.shape == (out.sum(), 1 + 4 * n) and out.sum() < len(m.t)
    np.testing.assert_array_equal(data[:, 0], m.t[out])
    assert np.all(np.diff(data[:, 0]) > 0)
    np.testing.assert_array_equal(data[:, 1:1 + n], m.q[out])
    np.testing.assert_array_equal(data[:, 1 + n:1 + 2 * n], m.qd[out])
    np.testing.assert_array_equal(data[:, 1 + 2 * n:1 + 3 * n], m.qdd[out])
    np.testing.assert_array_equal(data[:, 1 + 3 * n:], tau[out])


@pytest.mark.parametrize("name", ROBOTS)
def test_summary_ratios_are_recomputed_peaks(name, runs, expected):
    _, folder = runs[name]
    robot, m, tau, _ = expected[name]
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    header, data = _read_csv(folder / "motion.csv")
    n = robot.dof
    assert summary["robot"] == name and summary["task"] == m.task
    assert summary["samples"] == len(m.t) and summary["duration_s"] == pytest.approx(data[-1, 0])
    for i, joint in enumerate(robot.joint_names):  # peaks over every evaluation sample
        row = summary["joints"][joint]
        peak_tau, peak_qd = np.abs(tau[:, i]).max(), np.abs(m.qd[:, i]).max()
        assert row["effort_ratio"] == pytest.approx(peak_tau / robot.effort_limits[i], rel=1e-12)
        assert row["speed_ratio"] == pytest.approx(peak_qd / robot.velocity_limits[i], rel=1e-12)
        assert np.abs(data[:, 1 + 3 * n + i]).max() <= peak_tau  # the CSV is a subset
        k = np.flatnonzero(np.abs(tau[:, i]) == peak_tau)
        assert row["t_peak_effort_s"] in m.t[k]
    assert summary["min_conditioning"] == pytest.approx(m.conditioning.min())
    assert 0 < summary["min_conditioning"] <= 1
    check = summary["torque_cross_check"]
    assert check["reference"] == "pinocchio" and check["max_rel_error"] < 1e-9


@pytest.mark.parametrize("name", ROBOTS)
def test_plots_written(name, runs):
    _, folder = runs[name]
    for figure in ("joint_angles", "joint_torques", "torque_difference", "torque_speed",
                   "stick_figure"):
        png = folder / f"{figure}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in folder.parent.iterdir() if p.name.startswith(".")]


def test_pinocchio_backend_no_plots(tmp_path, expected, capsys):
    folder = tmp_path / "out"
    assert main(["motion", "puma560", "default", "--out", str(folder), "--backend", "pinocchio",
                 "--no-plots"]) == 0
    out = capsys.readouterr().out
    assert "puma560" in out and "pinocchio vs hand" in out and str(folder) in out
    assert sorted(p.name for p in folder.iterdir()) == [".dynsim-output", "motion.csv",
                                                        "summary.json"]
    robot, m, _, tau_pin = expected["puma560"]
    _, data = _read_csv(folder / "motion.csv")
    np.testing.assert_array_equal(data[:, 1 + 3 * robot.dof:], tau_pin[m.output])
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert summary["torque_backend"] == "pinocchio"
    assert summary["torque_cross_check"]["reference"] == "hand"


def test_unreachable_task_exit_2_nothing_written(tmp_path, capsys):
    folder = tmp_path / "out"
    assert main(["motion", "so100", "--out", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dynsim: error: so100")
    assert "t = 0.000 s" in err
    assert list(tmp_path.iterdir()) == []


def test_unreachable_leaves_existing_folder(tmp_path):
    folder = tmp_path / "out"
    folder.mkdir()
    (folder / "keep.txt").write_text("earlier run", encoding="utf-8")
    assert main(["motion", "so100", "--out", str(folder)]) == 2
    assert [p.name for p in tmp_path.iterdir()] == ["out"]
    assert (folder / "keep.txt").read_text(encoding="utf-8") == "earlier run"


def test_bad_task_file_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nwaypoints: []\nspeed_m_s: 1\naccel_m_s2: 1\n", encoding="utf-8")
    folder = tmp_path / "out"
    assert main(["motion", "puma560", str(bad), "--out", str(folder)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and "waypoints" in err
    assert not folder.exists()


def test_unknown_robot_lists_catalog(tmp_path, capsys):
    assert main(["motion", "nope", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "puma560" in err


def test_columns_of_a_sliding_joint(robot_by_name):
    robot = robot_by_name("stanford_arm")
    m = plan(robot, load_task("default"))
    cols = motion_columns(robot, m, np.zeros_like(m.q))
    assert {"q_boom_m", "qd_boom_m_s", "qdd_boom_m_s2", "tau_boom_N", "q_j1_rad"} <= set(cols)
    np.testing.assert_array_equal(cols["qd_boom_m_s"], m.qd[m.output, 2])


def test_rigid_flag_drops_the_drive(tmp_path, expected):
    import json

    folder = tmp_path / "rigid"
    assert main(["motion", "puma560", "--out", str(folder), "--rigid", "--no-plots"]) == 0
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["drive_model"] == "rigid body"
    robot, m, _, _ = expected["puma560"]
    rigid = robot.inverse_dynamics(m.q, m.qd, m.qdd, gravity=m.gravity, payload=m.payload)
    peak = np.abs(rigid).max(axis=0) / robot.effort_limits
    ratios = [j["effort_ratio"] for j in summary["joints"].values()]
    np.testing.assert_allclose(ratios, peak, rtol=1e-12)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_3d_page_is_written(name, runs):
    page = (runs[name][1] / "animation.html").read_text(encoding="utf-8")
    assert f"<title>{name} on palletising</title>" in page and "new MeshCat.Viewer" in page


GRIPPER = """\
name: gripper
waypoints:
  - {position_m: [0.45, -0.15, 0.05], rpy_deg: [180, 0, 0]}
  - {position_m: [0.45, 0.15, 0.05], rpy_deg: [180, 0, 90], dwell_s: 0.2}
speed_m_s: 0.5
accel_m_s2: 2.0
tool: {position_m: [0.02, 0, 0.25], rpy_deg: [0, 0, 30]}
"""


def test_motion_with_a_tool_drives_the_tcp(tmp_path, robot_by_name):
    task_file = tmp_path / "gripper.yaml"
    task_file.write_text(GRIPPER, encoding="utf-8")
    folder = tmp_path / "out"
    assert main(["motion", "ur5", str(task_file), "--out", str(folder), "--no-plots"]) == 0
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert summary["tool"] == {"position_m": [0.02, 0.0, 0.25], "rpy_deg": [0.0, 0.0, 30.0]}
    header, data = _read_csv(folder / "motion.csv")
    robot, task = robot_by_name("ur5"), load_task(task_file)
    q = data[:, 1:1 + robot.dof]
    tcp = robot.forward_kinematics(q) @ task.tool  # the written joints put the TCP ...
    np.testing.assert_allclose(tcp[[0, -1]], task.waypoints, atol=1e-9)  # ... at the waypoints
    assert np.abs(tcp[:, 0, 3] - 0.45).max() < 1e-9 and np.abs(tcp[:, 2, 3] - 0.05).max() < 1e-9


@pytest.mark.parametrize("name", ROBOTS)
def test_the_motion_is_the_one_compare_ranks_and_collision_free(name, runs, expected):
    _, folder = runs[name]
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    assert summary["collisions"] == [] and summary["min_clearance_m"] > 0
    if name == "ur5":  # its nearest branch collides: the file holds the other one
        robot, motion, _, _ = expected[name]
        nearest = plan(robot, load_task("default"))
        assert np.abs(nearest.q[0] - motion.q[0]).max() > 0.5
