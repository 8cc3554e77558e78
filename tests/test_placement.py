"""Placement search: regions in task files, the screen, the search against a brute-force grid."""

from __future__ import annotations

import itertools
import json
import math
import pickle
import textwrap
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim import plots
from dynsim.cli import main
from dynsim.errors import SpecError
from dynsim.evaluation import placement as pl
from dynsim.evaluation import screen as sc
from dynsim.evaluation import workers
from dynsim.evaluation.metrics import evaluate
from dynsim.spatial import pose_to_matrix, rotz
from dynsim.specs.task import PlacementRegion, load_task

TASK = """\
name: tiny
waypoints:
  - {position_m: [0.4, -0.2, 0.3], rpy_deg: [180, 0, 0]}
  - {position_m: [0.4, 0.2, 0.3], rpy_deg: [180, 0, 90]}
speed_m_s: 0.5
accel_m_s2: 2.0
"""


def write(tmp_path, text, name="task.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


# -- the schema ----------------------------------------------------------------------------------
def test_region_fields_units_and_overrides(tmp_path):
    task = load_task(write(tmp_path, TASK + textwrap.dedent("""\
        placement: {x_m: [-0.2, 0.1], yaw_deg: [-90, 45]}
        placements: {ur10: {y_m: [0.0, 0.3], z_m: [0.05, 0.05]}, ur3: null}
        """)))
    region = task.placement_for("ur5")
    assert region.x == (-0.2, 0.1) and region.y == (0.0, 0.0) and region.z == (0.0, 0.0)
    assert np.allclose(region.yaw, np.radians([-90, 45]))
    assert list(region.free) == [True, False, False, True]
    other = task.placement_for("ur10")  # replaces the task's region for that robot
    assert other.x == (0.0, 0.0) and other.y == (0.0, 0.3) and other.z == (0.05, 0.05)
    assert task.placement_for("ur3") is None  # null: that robot stays at its base
    assert "x ∈ [-0.2, 0.1] m" in region.describe() and "yaw ∈ [-90, 45]°" in region.describe()
    assert load_task(write(tmp_path, TASK, "plain.yaml")).placement_for("ur5") is None


@pytest.mark.parametrize(("extra", "field"), [
    ("placement: {x_m: [0.2, -0.2]}", "placement.x_m"),
    ("placement: {x_m: [0.2]}", "placement.x_m"),
    ("placement: {x: [0.0, 0.2]}", "placement.x"),
    ("placement: {yaw_deg: [0, 10], yaw_rad: [0, 0.1]}", "placement.yaw_deg"),
    ("placement: {yaw_deg: [-200, 200]}", "placement.yaw"),
    ("placement: {y_m: [0, .nan]}", "placement.y_m[1]"),
    ("placement: [0, 1]", "placement"),
    ("placements: {ur5: {z_m: [1, 0]}}", "placements.ur5.z_m"),
])
def test_bad_regions_name_the_file_and_field(tmp_path, capsys, extra, field):
    path = write(tmp_path, TASK + extra + "\n")
    with pytest.raises(SpecError) as err:
        load_task(path)
    assert str(path) in str(err.value) and f"{field}:" in str(err.value)
    assert main(["compare", str(path), "--robots", "ur5", "--out", str(tmp_path / "o")]) == 2
    out = capsys.readouterr().err
    assert out.count("\n") == 1 and field in out and "Traceback" not in out


def test_base_pose_turns_about_the_vertical_through_the_base():
    nominal = pose_to_matrix([0.3, -0.1, 0.2], [0.0, 0.2, 0.4])
    region = PlacementRegion(x=(-1, 1), y=(-1, 1), z=(-1, 1), yaw=(-3, 3))
    base = region.base(nominal, np.array([0.1, 0.2, -0.05, 0.7]))
    assert np.allclose(base[:3, 3], [0.4, 0.1, 0.15])  # the yaw does not move the origin
    assert np.allclose(base[:3, :3], rotz(0.7) @ nominal[:3, :3])
    assert np.allclose(base[3], [0, 0, 0, 1])
    up = nominal[:3, :3].T @ [0, 0, 1]  # the vertical, seen from the base, is unchanged
    assert np.allclose(base[:3, :3].T @ [0, 0, 1], up)
    many = region.base(nominal, np.zeros((3, 2, 4)))
    assert many.shape == (3, 2, 4, 4) and np.allclose(many, nominal)


def test_grid_covers_the_region_and_its_corners():
    region = PlacementRegion(x=(-0.2, 0.2), y=(0.1, 0.1), yaw=(-math.pi, math.pi))
    offsets = pl.grid(region, (3, 3, 3, 4))
    assert offsets.shape == (12, 4)
    assert set(np.round(offsets[:, 0], 12)) == {-0.2, 0.0, 0.2}
    assert np.all(offsets[:, 1] == 0.1) and np.all(offsets[:, 2] == 0.0)
    assert len(set(np.round(offsets[:, 3], 12))) == 4  # a full turn: no repeated end


# -- the screen ----------------------------------------------------------------------------------
def test_the_screen_starts_on_the_plans_branch(robot_by_name):
    task = load_task("default")
    for name in ("ur10", "puma560", "panda", "kinova_gen2"):  # closed forms and numerical IK
        robot = robot_by_name(name)
        region = task.placement_for(name)
        bases = region.base(task.base_for(name), pl.grid(region, (2, 2, 1, 1)))
        poses = np.linalg.inv(bases) @ task.waypoints[0]
        starts, _ = sc.start_solutions(robot, poses)
        for pose, found in zip(poses, starts, strict=True):
            try:
                expected = robot.ik_solutions(pose)
            except dynsim.UnreachableError:  # then the screen finds none either
                assert len(found) == 0
                continue
            assert np.allclose(found, expected, atol=1e-9)  # the same, in the same order


def test_screen_verdicts_agree_with_full_evaluations(robot_by_name):
    task = load_task("default")
    ur10, ur3 = robot_by_name("ur10"), robot_by_name("ur3")
    base = task.base_for("ur10")[None]
    good, small = sc.screen(ur10, task, base), sc.screen(ur3, task, base)
    assert good.reachable[0] and good.able[0] and good.error[0] == 0.0
    assert not small.reachable[0] and small.reached[0] < 1 and small.error[0] > 1e-3
    assert np.isinf(small.cycle_time[0]) and list(small.order()) == [0]
    assert np.isinf(small.least_cycle_time[0])
    ev = evaluate(ur10, task)
    # the speed-bound estimate is of the order of the real minimum cycle time
    assert 0.3 < ev.min_cycle_time_s / good.cycle_time[0] < 3.0
    assert good.static_ratio[0] < ev.peak_torque_ratio.max()  # gravity alone asks less


def test_a_tool_decides_what_is_in_reach_for_the_plan_and_the_screen(robot_by_name):
    """UR5 (reach 0.85 m): a TCP 1.1 m out pointing outward is reached only through a tool
    that puts the flange 0.4 m back (at 0.7 m); the same tool turned round puts it at 1.5 m."""
    out = np.radians([0, 90, 0])  # approach axis (TCP z) along the cell's +x
    far = dynsim.Task(name="far", speed=0.2, accel=1.0, waypoints=np.stack(
        [pose_to_matrix([1.1, y, 0.2], out) for y in (-0.1, 0.1)]))
    ur5, base = robot_by_name("ur5"), np.eye(4)[None]
    long_tool = replace(far, tool=pose_to_matrix([0, 0, 0.4], [0, 0, 0]))
    reversed_tool = replace(far, tool=pose_to_matrix([0, 0, -0.4], [0, 0, 0]))
    for task in (far, reversed_tool):
        assert not sc.screen(ur5, task, base).reachable[0]
        with pytest.raises(dynsim.UnreachableError):
            dynsim.plan(ur5, task)
    assert sc.screen(ur5, long_tool, base).able[0]
    coarse = sc.coarse_path(long_tool)  # the screen's samples are flange poses ...
    assert np.allclose(coarse.poses[:, 0, 3], 0.7) and np.allclose(coarse.poses[:, 2, 3], 0.2)
    tcp = coarse.poses @ long_tool.tool  # ... that put the TCP on the task's line
    assert np.allclose(tcp[:, 0, 3], 1.1) and np.allclose(tcp[:, :3, :3], far.waypoints[0, :3, :3])
    m = dynsim.plan(ur5, long_tool)
    assert np.allclose(np.linalg.norm(m.poses[:, :2, 3], axis=1).max(), np.hypot(0.7, 0.1))


# -- the search ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ur10_search():
    robot = dynsim.load_robot("ur10")
    task = load_task("default")
    return robot, task, pl.search_placement(robot, task)


def test_search_is_never_worse_than_a_brute_force_grid(ur10_search):
    robot, task, found = ur10_search
    region = task.placement_for("ur10")
    nominal = task.base_for("ur10")
    grid = [np.array([x, y, 0.0, 0.0]) for x, y in
            itertools.product(np.linspace(*region.x, 3), np.linspace(*region.y, 3))]
    brute = [evaluate(robot, task, base=region.base(nominal, o)) for o in grid]
    best = min(brute, key=pl.score)
    # the screen's bound is below every timing of the path: the time-optimal and the scaled
    least = sc.screen(robot, task, region.base(nominal, np.array(grid))).least_cycle_time
    for bound, ev in zip(least, brute, strict=True):
        assert 0 < bound <= ev.min_cycle_time_s <= ev.scaled_cycle_time_s
    assert best.feasible  # the grid has feasible placements (the task's base among them)
    assert found.evaluation.feasible
    assert pl.score(found.evaluation) <= pl.score(best)
    assert found.evaluation.min_cycle_time_s <= best.min_cycle_time_s
    assert len(found.trials) <= pl.MAX_EVALUATIONS < len(grid)  # and it costs less


def test_the_reported_placement_reproduces_its_cycle_time(ur10_search):
    robot, task, found = ur10_search
    region = task.placement_for("ur10")
    assert region.contains(found.offset)
    assert np.allclose(found.base, region.base(task.base_for("ur10"), found.offset))
    again = evaluate(robot, task, base=found.base)
    assert again.min_cycle_time_s == pytest.approx(found.evaluation.min_cycle_time_s,
                                                   rel=1e-12)
    row = found.row_fields()
    assert np.allclose(row["base_position_m"], found.base[:3, 3])
    assert row["placements_evaluated"] == len(found.trials) >= 1
    assert row["placements_screened"] >= len(pl.grid(region))
    # the chosen placement is the best of those evaluated by the headline cycle time
    assert found.evaluation.min_cycle_time_s == min(t.min_cycle_time_s for t in found.trials
                                                    if t.verdict == "feasible")


def test_an_executor_gives_the_same_placement(ur10_search):
    robot, task, found = ur10_search
    with ThreadPoolExecutor(2) as pool:
        again = pl.search_placement(robot, task, executor=pool, robot_ref="ur10")
    assert np.array_equal(again.offset, found.offset)
    assert again.evaluation.min_cycle_time_s == found.evaluation.min_cycle_time_s
    assert [t.offset for t in again.trials] == [t.offset for t in found.trials]


def test_a_robot_too_small_stays_infeasible_and_names_the_region(robot_by_name):
    task = load_task("default")
    result = dynsim.compare(task, [robot_by_name("ur3")])
    (row,) = result.rows
    assert not row["feasible"] and row["verdict"] == "unreachable"
    why = row["reasons"][0]
    assert why["kind"] == "unreachable"
    assert task.placement_for("ur3").describe() in why["message"]
    assert row["placements_evaluated"] == 1
    assert row["placements_screened"] == len(pl.grid(task.placement_for("ur3")))
    assert task.placement_for("ur3").contains(np.r_[np.subtract(
        row["base_position_m"], task.base_for("ur3")[:3, 3]), 0.0])


def test_fixed_base_and_a_required_region(robot_by_name, tmp_path):
    task = load_task("default")
    fixed = dynsim.compare(task, [robot_by_name("ur10")], place=False)
    (row,) = fixed.rows
    assert row["base_position_m"] == [0.0, 0.0, 0.0] and row["placements_evaluated"] == 1
    assert row["placement_region"] is None
    plain = load_task(write(tmp_path, TASK))
    with pytest.raises(SpecError, match="placement: no placement region for ur10"):
        dynsim.compare(plain, [robot_by_name("ur10")], place=True)


def test_a_task_travels_to_a_worker_by_value(ur10_search):
    _, task, found = ur10_search
    state = pickle.loads(pickle.dumps(workers.portable_task(task)))
    back = workers.task_from_portable(state)
    assert back.placement == task.placement and dict(back.bases).keys() == task.bases.keys()
    assert np.array_equal(back.waypoints, task.waypoints)
    there = pickle.loads(pickle.dumps(workers.evaluate_at("ur10", state, found.base, True)))
    assert there.min_cycle_time_s == found.evaluation.min_cycle_time_s


def test_placement_map_cells_and_figure(ur10_search):
    robot, task, found = ur10_search
    grid = pl.placement_map(robot, task, found, points=2)
    assert grid.cycle_time.shape == grid.verdict.shape == (2, 2)
    assert np.array_equal(grid.x, [-0.15, 0.15]) and np.array_equal(grid.y, [-0.15, 0.15])
    # no cycle time where nothing was computed or no timing cures the reasons
    assert np.all(np.isnan(grid.cycle_time) == np.isin(grid.verdict,
                                                       ["unreachable", "infeasible at any speed"]))
    assert np.any(grid.verdict == "feasible")
    fig = plots.placement_map(grid.x, grid.y, grid.cycle_time, grid.verdict,
                                     grid.chosen, grid.yaw, title="ur10")
    assert fig._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


def test_placement_map_figure_marks_every_kind():
    x, y = np.array([0.0, 0.1, 0.2]), np.array([0.0, 0.1])
    from dynsim.evaluation.ranking import VERDICTS

    feasible, retimed, never, unreachable = VERDICTS  # the names the rows carry
    kinds = np.array([[feasible, retimed, unreachable],
                      [never, feasible, unreachable]], dtype=object)
    times = np.array([[3.0, 4.0, np.nan], [np.nan, 2.5, np.nan]])
    fig = plots.placement_map(x, y, times, kinds, chosen=(0.1, 0.1))
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert {"chosen placement", "unreachable", "infeasible at any speed",
            "feasible if retimed (over a limit as specified)"} <= set(labels)
    with pytest.raises(dynsim.ShapeError):
        plots.placement_map(x, y, times[:1], kinds)
    with pytest.raises(dynsim.ShapeError, match="unknown"):
        plots.placement_map(x, y, times, np.where(kinds == retimed, "slower", kinds))


def test_compare_cli_writes_placements_and_maps(tmp_path, capsys):
    from dynsim.data import TASKS_DIR

    text = (TASKS_DIR / "default.yaml").read_text()
    text = text.replace("  x_m: [-0.15, 0.15]\n  y_m: [-0.15, 0.15]\n", "  x_m: [-0.15, 0.0]\n")
    task = write(tmp_path, text, "narrow.yaml")
    out = tmp_path / "o"
    assert main(["compare", str(task), "--robots", "ur10", "--maps", "--json",
                 "--out", str(out)]) == 0
    (row,) = json.loads(capsys.readouterr().out)["robots"]
    assert -0.15 <= row["base_position_m"][0] <= 0.0 and row["base_position_m"][1] == 0.0
    png = out / "robots" / "ur10" / "placement_map.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "](robots/ur10/placement_map.png)" in (out / "report.md").read_text()
    header, line = (out / "ranking.csv").read_text().splitlines()[:2]
    assert "base_position_m" in header and "placements_evaluated" in header


def test_the_screen_never_drops_a_base_the_evaluation_reaches(robot_by_name):
    robot, task = robot_by_name("ur5"), load_task("default")
    region, nominal = task.placement_for("ur5"), task.base_for("ur5")
    offsets = pl.grid(region, (3, 3, 1, 1))
    scr = sc.screen(robot, task, region.base(nominal, offsets))
    reached = 0
    for k, offset in enumerate(offsets):
        ev = evaluate(robot, task, base=region.base(nominal, offset), optimal=False)
        if not any(r.kind == "unreachable" for r in ev.reasons):
            reached += 1
            assert scr.reachable[k], f"offset {offset}: reachable, screened unreachable"
            assert scr.least_cycle_time[k] <= ev.min_cycle_time_s  # whichever branch it took
    assert reached >= 5  # the UR5 reaches most of this region (the nominal base among them)


def test_max_payload_where_the_search_put_the_robot(ur10_search):
    from dataclasses import replace

    robot, task, found = ur10_search
    here = dynsim.max_payload(robot, task, base=found.base)
    assert here.binding == "torque" or here.mass_kg == here.rated_kg
    nominal = dynsim.max_payload(robot, task)
    assert here.torque_kg != nominal.torque_kg  # another base, another limit
    scale = here.torque_kg / task.payload_mass  # payload inertia scaled with the mass

    def peak(factor):
        heavier = replace(task, payload_mass=factor * here.torque_kg,
                          payload_inertia=task.payload_inertia * scale * factor)
        ev = evaluate(robot, heavier, base=found.base, optimal=False, collisions=False)
        return float(np.max(ev.peak_torque_ratio))

    assert peak(0.999) <= 1.0 < peak(1.001)  # the bound is that base's torque limit
