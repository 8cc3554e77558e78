"""Serial-arm figures: axes per joint, plotted data in plot units, limits, envelope counts."""

from __future__ import annotations

import inspect
import math
import subprocess
import sys

import numpy as np
import pytest
from matplotlib.colors import to_rgba

from dynsim import plots
from dynsim.errors import ShapeError
from dynsim.plots._figure import joint_grid
from dynsim.serial.kinematics import flange_pose, joint_frames

RPM = 60.0 / (2.0 * math.pi)
DEG = 180.0 / math.pi
RED = to_rgba("tab:red")


def motion(n: int, samples: int = 25, seed: int = 0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 2.0, samples)
    q = rng.uniform(-1, 1, n) + np.outer(np.sin(t), rng.uniform(-1, 1, n))
    return t, q


def limit_values(ax) -> list[float]:
    """y of every dashed red horizontal limit line, sorted."""
    return sorted(float(line.get_ydata()[0]) for line in ax.get_lines()
                  if line.get_linestyle() == "--" and to_rgba(line.get_color()) == RED)


@pytest.mark.parametrize(("n", "grid"), [(1, (1, 1)), (3, (1, 3)), (6, (2, 3)), (7, (2, 4)),
                                         (8, (2, 4)), (9, (3, 4))])
def test_joint_grid_has_one_axes_per_joint(n, grid):
    fig, axes = joint_grid([f"j{i}" for i in range(n)], "title")
    assert len(fig.axes) == len(axes) == n
    assert axes[0].get_subplotspec().get_geometry()[:2] == grid
    assert [ax.get_title() for ax in axes] == [f"j{i}" for i in range(n)]


def test_joint_angles_plots_degrees_and_millimetres_with_limits():
    t, q = motion(3)
    prismatic = np.array([False, True, False])
    lower = np.array([-2.0, -0.5, -np.inf])
    upper = np.array([2.0, 0.25, np.inf])
    fig = plots.joint_angles(t, q, ["a", "b", "c"], prismatic=prismatic, lower=lower,
                             upper=upper, title="angles")
    assert len(fig.axes) == 3
    scale = np.array([DEG, 1000.0, DEG])
    for i, ax in enumerate(fig.axes):
        x, y = ax.get_lines()[0].get_data()
        np.testing.assert_allclose(x, t)
        np.testing.assert_allclose(y, q[:, i] * scale[i])
    assert limit_values(fig.axes[0]) == pytest.approx([-2.0 * DEG, 2.0 * DEG])
    assert limit_values(fig.axes[1]) == pytest.approx([-500.0, 250.0])
    assert limit_values(fig.axes[2]) == []
    assert fig.axes[0].get_ylabel() == "angle [deg]"
    assert fig.axes[1].get_ylabel() == "position [mm]"
    assert fig.get_supxlabel() == "time [s]"


def test_joint_torques_overlays_reference_and_limits(robot_by_name):
    robot = robot_by_name("puma560")
    t, q = motion(robot.dof)
    tau = robot.inverse_dynamics(q, np.zeros_like(q), np.zeros_like(q))
    reference = tau + 1e-3
    fig = plots.joint_torques(t, tau, robot.joint_names, prismatic=robot.prismatic,
                              effort_limits=robot.effort_limits, reference=reference)
    assert len(fig.axes) == robot.dof
    for i, ax in enumerate(fig.axes):
        own, ref = ax.get_lines()[:2]
        np.testing.assert_allclose(own.get_ydata(), tau[:, i])
        np.testing.assert_allclose(ref.get_ydata(), reference[:, i])
        assert (own.get_label(), ref.get_label()) == ("hand", "Pinocchio")
        assert ref.get_linestyle() == "--"
        limit = robot.effort_limits[i]
        assert limit_values(ax) == pytest.approx([-limit, limit])
        assert ax.get_ylabel() == "torque [N·m]"
    assert len(fig.legends) == 1
    alone = plots.joint_torques(t, tau, robot.joint_names)
    assert [len(ax.get_lines()) for ax in alone.axes] == [1] * robot.dof
    assert alone.legends == []


def test_torque_difference_is_absolute_and_log_where_positive():
    t, tau = motion(2)
    reference = tau.copy()
    reference[:, 0] += np.linspace(-1e-9, 1e-9, len(t))
    fig = plots.torque_difference(t, tau, reference, ["a", "b"], prismatic=[False, True])
    first, second = fig.axes
    np.testing.assert_allclose(first.get_lines()[0].get_ydata(),
                               np.abs(tau[:, 0] - reference[:, 0]))
    assert first.get_yscale() == "log" and second.get_yscale() == "linear"
    assert first.get_title() == "a: max 1.0e-09 N·m"
    assert second.get_title() == "b: max 0.0e+00 N"


def torque_speed_case():
    """Joint 0: speeds ±1.2 rad/s with limit 1 rad/s; torques ±12 N·m with limit 10 N·m."""
    qd = np.array([[0.5, 0.1], [1.2, 0.1], [-1.2, 0.1], [0.0, 0.1], [0.9, 0.1], [-0.5, 0.1]])
    tau = np.array([[5.0, 1.0], [5.0, 1.0], [5.0, 1.0], [12.0, 1.0], [-9.0, 1.0], [-12.0, 1.0]])
    return qd, tau


def test_torque_speed_plots_rpm_and_counts_points_outside_the_rectangle():
    qd, tau = torque_speed_case()
    fig = plots.torque_speed(qd, tau, ["a", "b"], velocity_limits=[1.0, 2.0],
                             effort_limits=[10.0, 5.0])
    assert len(fig.axes) == 2
    ax = fig.axes[0]
    speed, torque = ax.get_lines()[0].get_data()
    np.testing.assert_allclose(speed, qd[:, 0] * RPM)
    np.testing.assert_allclose(torque, tau[:, 0])
    outside = [1, 2, 3, 5]
    np.testing.assert_allclose(ax.collections[-1].get_offsets(),
                               np.c_[qd[outside, 0] * RPM, tau[outside, 0]])
    assert ax.get_title() == "a: 4 of 6 outside"
    assert fig.axes[1].get_title() == "b: 0 of 6 outside"
    boundary = ax.get_lines()[1].get_xydata()
    np.testing.assert_allclose(np.abs(boundary), np.tile([RPM, 10.0], (len(boundary), 1)))
    assert ax.get_xlabel() == "speed [r.p.m.]" and ax.get_ylabel() == "torque [N·m]"


def test_torque_speed_curve_and_polygon_envelopes():
    qd, tau = torque_speed_case()
    # the drive gives 10 N·m up to 5 r.p.m., then falls linearly to 0 at 15 r.p.m.
    curve = lambda rpm: 10.0 * np.clip((15.0 - rpm) / 10.0, 0.0, 1.0)  # noqa: E731
    square = np.array([[-20.0, -6.0], [20.0, -6.0], [20.0, 6.0], [-20.0, 6.0]])
    fig = plots.torque_speed(qd, tau, ["a", "b"], envelope=[curve, square])
    # 0.5 rad/s = 4.8 rpm -> 10 N·m: 5 inside; 1.2 rad/s = 11.5 rpm -> 3.5 N·m: 5 outside;
    # 0 rpm: 12 outside; 0.9 rad/s = 8.6 rpm -> 6.4 N·m: 9 outside; 4.8 rpm: 12 outside
    assert fig.axes[0].get_title() == "a: 5 of 6 outside"
    assert fig.axes[1].get_title() == "b: 0 of 6 outside"
    # a speed limit of 0.4 rad/s also cuts the curve: the 0.5 rad/s point falls outside
    limited = plots.torque_speed(qd, tau, ["a", "b"], velocity_limits=[0.4, 1.0],
                                 envelope=[curve, None])
    assert limited.axes[0].get_title() == "a: 6 of 6 outside"
    assert limited.axes[1].get_title() == "b: 0 of 6 outside"


def test_torque_speed_prismatic_units_and_no_envelope():
    qd, tau = torque_speed_case()
    fig = plots.torque_speed(qd, tau, ["a", "b"], prismatic=[True, False])
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_xdata(), qd[:, 0] * 1000.0)
    assert fig.axes[0].get_xlabel() == "speed [mm/s]" and fig.axes[0].get_ylabel() == "force [N]"
    assert [ax.get_title() for ax in fig.axes] == ["a", "b"]
    assert all(len(ax.collections) == 0 for ax in fig.axes)


@pytest.mark.parametrize("name", ["puma560", "ur5"])
def test_stick_figure_polylines_are_the_joint_frame_origins(robot_by_name, name):
    robot = robot_by_name(name)
    t, q = motion(robot.dof, samples=21)
    tool = np.c_[np.linspace(0.2, 0.4, 10), np.zeros(10), np.full(10, 0.5)]
    fig = plots.stick_figure(robot, q, instants=5, tool_path=tool, t=t)
    (ax,) = fig.axes
    lines = ax.get_lines()
    assert len(lines) == 6
    frames = joint_frames(robot.chain, q[[0, 5, 10, 15, 20]])
    flange = flange_pose(robot.chain, frames)
    for line, f, e in zip(lines[:5], frames, flange, strict=True):
        expected = np.vstack([np.zeros(3), f[:, :3, 3], e[:3, 3]])
        np.testing.assert_allclose(np.array(line.get_data_3d()).T, expected, atol=1e-12)
    np.testing.assert_allclose(np.array(lines[5].get_data_3d()).T, tool)
    assert lines[0].get_label() == "t = 0.00 s"
    spans = [np.ptp(lim) for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    assert spans == pytest.approx([spans[0]] * 3)
    assert ax.get_xlabel() == "x [m]" and ax.get_zlabel() == "z [m]"


def test_stick_figure_single_configuration(robot_by_name):
    robot = robot_by_name("puma560")
    q = np.radians([10.0, -30.0, 45.0, 5.0, 20.0, -15.0])
    fig = plots.stick_figure(robot, q, instants=5)
    (line,) = fig.axes[0].get_lines()
    assert line.get_label() == "sample 0"
    # the polyline ends at the flange the robot's own FK (Pinocchio) puts there
    points = np.array(line.get_data_3d()).T
    np.testing.assert_allclose(points[0], 0.0, atol=1e-15)
    np.testing.assert_allclose(points[-1], robot.forward_kinematics(q, backend="pinocchio")[:3, 3],
                               atol=1e-12)


def test_stick_figure_reaches_the_tcp_of_a_tool(robot_by_name):
    from dynsim.spatial import pose_to_matrix

    robot = robot_by_name("ur5")
    q = np.radians([10.0, -60.0, 80.0, -110.0, -90.0, 30.0])
    tool = pose_to_matrix([0.05, 0.0, 0.25], np.radians([0.0, 30.0, 0.0]))
    (line,) = plots.stick_figure(robot, q, tool=tool).axes[0].get_lines()
    points = np.array(line.get_data_3d()).T
    flange = robot.forward_kinematics(q, backend="pinocchio")
    np.testing.assert_allclose(points[-2], flange[:3, 3], atol=1e-12)
    np.testing.assert_allclose(points[-1], (flange @ tool)[:3, 3], atol=1e-12)  # the TCP
    (plain,) = plots.stick_figure(robot, q, tool=np.eye(4)).axes[0].get_lines()
    np.testing.assert_allclose(np.array(plain.get_data_3d()).T, points[:-1], atol=1e-15)


def test_bad_shapes_raise_shape_error(robot_by_name):
    t, q = motion(3)
    with pytest.raises(ShapeError, match="q must have shape"):
        plots.joint_angles(t, q[:, :2], ["a", "b", "c"])
    with pytest.raises(ShapeError, match="lower must have shape"):
        plots.joint_angles(t, q, ["a", "b", "c"], lower=[0.0])
    with pytest.raises(ShapeError, match="prismatic must have shape"):
        plots.joint_torques(t, q, ["a", "b", "c"], prismatic=[True])
    with pytest.raises(ShapeError, match="one entry per joint"):
        plots.torque_speed(q, q, ["a", "b", "c"], envelope=[None])
    with pytest.raises(ShapeError, match="instants"):
        plots.stick_figure(robot_by_name("puma560"), np.zeros(6), instants=0)


def test_save_writes_a_png_atomically(tmp_path):
    t, q = motion(2)
    target = tmp_path / "out" / "angles.png"
    for _ in range(2):  # a second save replaces the first
        assert plots.save(plots.joint_angles(t, q, ["a", "b"]), target) == target
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in target.parent.iterdir()] == ["angles.png"]


def test_importing_plots_does_not_import_pyplot():
    code = "import sys, dynsim.plots; print('matplotlib.pyplot' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_segment_profile_matches_the_path():
    import dynsim
    from dynsim.plots import segment_profile

    path = dynsim.cartesian_path(dynsim.load_task("default"))
    fig = segment_profile(path, 2)
    s_line = fig.axes[0].lines[0]
    drive = path.drives[2]
    assert s_line.get_ydata()[-1] == pytest.approx(drive.length, rel=1e-12)
    speed = fig.axes[1].lines[0].get_ydata()
    assert speed.max() == pytest.approx(np.linalg.norm(path.twist[path.segment == 2, :3],
                                                       axis=1).max(), rel=1e-9)
    # every sample: time from the segment start, distance from the start point along the
    # line, speed and acceleration of the tool origin (a straight line: the full vectors)
    on = (path.segment == 2) & ~path.at_rest
    t = path.t[on] - path.t[on][0]
    origin = path.poses[on, :3, 3]
    for ax, y in zip(fig.axes, (np.linalg.norm(origin - drive.start[:3, 3], axis=1),
                                np.linalg.norm(path.twist[on, :3], axis=1),
                                None), strict=True):
        np.testing.assert_allclose(ax.lines[0].get_xdata(), t)
        if y is not None:
            np.testing.assert_allclose(ax.lines[0].get_ydata(), y, rtol=0, atol=1e-12)
    accel = fig.axes[2].lines[0].get_ydata()
    np.testing.assert_allclose(np.abs(accel), np.linalg.norm(path.accel[on, :3], axis=1),
                               atol=1e-9)
    assert np.abs(accel).max() == pytest.approx(dynsim.load_task("default").accel, rel=1e-9)



def test_figures_display_as_png_in_ipython_without_pyplot():
    formatters = pytest.importorskip("IPython.core.formatters")
    from dynsim.plots import _figure, comparison, platform, serial
    from dynsim.plots import motion as motion_plots

    modules = (comparison, motion_plots, platform, serial)
    assert all(module.Figure is _figure.Figure for module in modules)
    t, q = motion(2)
    fig = plots.joint_angles(t, q, ["a", "b"])
    data, _ = formatters.DisplayFormatter().format(fig)  # what Jupyter shows; backend Agg
    assert data["image/png"][:8] == b"\x89PNG\r\n\x1a\n"
    assert data["image/png"] == fig._repr_png_()


def timed_figures(robot, timing: str | None = plots.serial.SPECIFIED, title: str = "T"):
    """Each serial figure of one short motion, titled ``title``, by its function name."""
    t, q = motion(robot.dof, samples=5)
    tau = np.zeros_like(q)
    kw = {"title": title, "timing": timing}
    return {
        "joint_angles": plots.joint_angles(t, q, robot.joint_names, **kw),
        "joint_torques": plots.joint_torques(t, tau, robot.joint_names, **kw),
        "torque_difference": plots.torque_difference(t, tau, tau, robot.joint_names, **kw),
        "torque_speed": plots.torque_speed(q, tau, robot.joint_names, **kw),
        "stick_figure": plots.stick_figure(robot, q, instants=2, **kw),
    }


def title_of(fig) -> str:
    return fig.get_suptitle() or fig.axes[0].get_title()


@pytest.mark.parametrize(("timing", "expected"), [
    (plots.serial.SPECIFIED, "T (specified timing)"),
    ("scaled 1.23× slower", "T (scaled 1.23× slower)"),
    (None, "T"),
])
def test_titles_say_which_timing_they_show(robot_by_name, timing, expected):
    figures = timed_figures(robot_by_name("puma560"), timing)
    assert {name: title_of(fig) for name, fig in figures.items()} == dict.fromkeys(
        figures, expected)


def test_timing_defaults_to_the_specified_timing(robot_by_name):
    robot = robot_by_name("puma560")
    t, q = motion(robot.dof, samples=5)
    assert plots.joint_angles(t, q, robot.joint_names).get_suptitle() == "specified timing"
    assert plots.stick_figure(robot, q).axes[0].get_title() == (
        "puma560: arm at 5 instants (specified timing)")
    for name in ("joint_angles", "joint_torques", "torque_difference", "torque_speed",
                 "stick_figure"):
        default = inspect.signature(getattr(plots, name)).parameters["timing"].default
        assert default == "specified timing", name


def test_a_figure_drawn_into_again_is_the_figure_made_afresh(robot_by_name, tmp_path):
    # save_all draws each per-joint figure into the one before it: the files must be the
    # ones fresh figures give, byte for byte, whatever came before
    from dynsim.plots._figure import png_bytes, save_all

    jobs, expected = [], []
    for name in ("ur5", "stanford_arm"):
        robot = robot_by_name(name)
        t, q = motion(robot.dof, samples=40, seed=len(name))
        tau = robot.inverse_dynamics(q, np.gradient(q, t, axis=0), np.zeros_like(q))
        joints = {"joint_names": robot.joint_names, "prismatic": robot.prismatic}
        kinds = [
            (plots.joint_angles, {"t": t, "q": q, **joints, "lower": robot.lower_limits,
                                  "upper": robot.upper_limits, "title": f"{name} angles"}),
            (plots.torque_speed, {"qd": np.gradient(q, t, axis=0), "tau": tau, **joints,
                                  "velocity_limits": robot.velocity_limits / 50,
                                  "effort_limits": robot.effort_limits, "title": "speed"}),
            (plots.torque_difference, {"t": t, "tau": tau, "reference": tau * (1 + 1e-9),
                                       **joints, "title": None}),
            (plots.joint_torques, {"t": t, "tau": tau, **joints, "reference": tau,
                                   "effort_limits": robot.effort_limits, "title": "torques"}),
        ]
        for k, (function, kwargs) in enumerate(kinds):
            jobs.append((function, kwargs, tmp_path / f"{name}_{k}.png"))
            expected.append(png_bytes(function(**kwargs), dpi=50))
    save_all(jobs, dpi=50, workers=1)
    for (_, _, path), png in zip(jobs, expected, strict=True):
        assert path.read_bytes() == png, path.name
