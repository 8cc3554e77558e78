"""``dynsim compare``: ranking, outputs, bad input."""

import csv
import json
import os
import textwrap

import pytest

from dynsim.cli import main
from dynsim.evaluation.compare import compare
from dynsim.evaluation.ranking import VERDICTS, verdict

FEW = "ur5,ur10,ur3,puma560"
#: The default task's dwells: 0.3 s at the pick and 0.3 s at the place (tasks/default.yaml).
DWELL_S = 0.6


@pytest.fixture(scope="module")
def result():
    return compare("default", FEW.split(","), place=False)  # placement: test_placement.py


def check_ranking(rows, key="min_cycle_time_s"):
    """The ranking contract, on rows as returned or as read back from JSON.

    Ranks run 1..n; feasible robots come first, then those able to do the path with
    another timing, then those unable at any speed; within the first two classes the
    criterion never decreases. A robot that can do the path at some speed has a scaled
    cycle time (its moving part run at ``speed_scale``, plus the task's dwells, which do
    not scale) and a time-optimal one no longer than it.
    """
    assert [r["rank"] for r in rows] == list(range(1, len(rows) + 1))
    klass = [0 if r["feasible"] else 1 if r["min_cycle_time_s"] is not None else 2
             for r in rows]
    assert klass == sorted(klass)
    for k in (0, 1):
        values = [r[key] for r, c in zip(rows, klass, strict=True) if c == k]
        assert values == sorted(values)
    for r, c in zip(rows, klass, strict=True):
        if c == 2:
            assert r["min_cycle_time_s"] is None and r["score"] is None
            continue
        moving = r["nominal_cycle_time_s"] - DWELL_S
        assert r["scaled_cycle_time_s"] == pytest.approx(moving / r["speed_scale"] + DWELL_S,
                                                         rel=1e-12)
        # the time-optimal traversal is never slower than the scaled profile, dwells kept
        assert DWELL_S < r["min_cycle_time_s"] <= r["scaled_cycle_time_s"] * (1 + 1e-9)
        if c == 0:  # within every limit as specified: it could run at least as fast
            assert r["speed_scale"] >= 1.0 and not r["reasons"]
        assert r["score"] == r[key]


def test_feasible_first_then_by_cycle_time(result):
    rows = result.rows
    check_ranking(rows)
    assert [r["rank"] for r in rows] == [1, 2, 3, 4]
    feasible = [r for r in rows if r["feasible"]]
    assert rows[: len(feasible)] == feasible
    times = [r["min_cycle_time_s"] for r in feasible]
    assert times == sorted(times)
    assert result.task.dwell.sum() == pytest.approx(DWELL_S)
    assert [e.robot for e in result.evaluations] == [r["name"] for r in rows]
    assert [r.name for r in result.robots] == [r["name"] for r in rows]
    assert result.best.robot == rows[0]["name"] == "ur5"
    ur3 = next(r for r in rows if r["name"] == "ur3")
    assert not ur3["feasible"] and ur3["reasons"][0]["kind"] == "unreachable"
    assert ur3["rank"] == 4  # unable at any speed: last


def test_verdicts_follow_the_ranking_and_the_rows(result):
    kinds = [verdict(r) for r in result.rows]
    assert kinds == sorted(kinds, key=VERDICTS.index)
    for row, kind in zip(result.rows, kinds, strict=True):
        assert (kind == "feasible") == row["feasible"]
        assert (kind == "feasible if retimed") == (not row["feasible"]
                                                  and row["min_cycle_time_s"] is not None)
        if kind == "feasible if retimed":  # over a limit as specified: the scaled profile
            assert row["scaled_cycle_time_s"] > row["nominal_cycle_time_s"]  # must slow down
    assert verdict(next(r for r in result.rows if r["name"] == "ur3")) == "unreachable"
    never = {"feasible": False, "min_cycle_time_s": None,
             "reasons": [{"kind": "static torque"}]}
    assert verdict(never) == "infeasible at any speed"


def test_outputs(tmp_path, capsys, result):
    out = tmp_path / "res"
    assert main(["compare", "--robots", FEW, "--fixed-base", "--out", str(out)]) == 0
    printed = capsys.readouterr()
    assert "most suitable: ur5" in printed.out and "[4/4]" in printed.err
    data = json.loads((out / "ranking.json").read_text())
    check_ranking(data["robots"])
    # the file holds the numbers the Python API computes
    expected = {r["name"]: r for r in result.rows}
    for row in data["robots"]:
        api = expected[row["name"]]
        for key in ("rank", "feasible", "min_cycle_time_s", "speed_scale", "binding",
                    "peak_torque_ratio", "peak_speed_ratio", "energy_J", "per_joint"):
            assert row[key] == (pytest.approx(api[key], rel=1e-12)
                                if isinstance(api[key], float) else api[key]), key
        assert [r["kind"] for r in row["reasons"]] == [r["kind"] for r in api["reasons"]]
    with open(out / "ranking.csv") as fh:
        table = list(csv.DictReader(fh))
    assert [r["name"] for r in table] == [r["name"] for r in data["robots"]]
    for line, row in zip(table, data["robots"], strict=True):  # 6 significant digits
        assert int(line["rank"]) == row["rank"]
        for key in ("min_cycle_time_s", "peak_torque_ratio", "energy_J"):
            assert (float(line[key]) if line[key] else None) == (
                None if row[key] is None else pytest.approx(row[key], rel=1e-5))
    # the printed table: rank, robot, verdict, min cycle [s] (columns two spaces apart)
    table_rows = [[c.strip() for c in line.split("  ") if c.strip()]
                  for line in printed.out.splitlines() if line[:1].isdigit()]
    assert [(int(c[0]), c[1]) for c in table_rows] == [(r["rank"], r["name"])
                                                       for r in result.rows]
    for cells in table_rows:
        api = expected[cells[1]]
        assert cells[2] == api["verdict"]
        if api["min_cycle_time_s"] is not None:
            assert float(cells[3]) == pytest.approx(api["min_cycle_time_s"], abs=0.005)
            assert len(cells[3].replace(".", "").lstrip("0")) == 3  # 3 digits: 2.60, not 2.6
    progress = dict(line.split("] ", 1)[1].split(": ", 1) for line in printed.err.splitlines()
                    if line.startswith("["))
    for name, api in expected.items():  # the progress lines say what the table says
        assert progress[name].startswith(api["verdict"]), (name, progress[name])
        if api["min_cycle_time_s"] is not None:
            assert f"min cycle {api['min_cycle_time_s']:#.3g} s" in progress[name]
    assert (out / "robots" / "ur5" / "motion.csv").exists()
    for fig in ("joint_angles.png", "joint_torques.png", "torque_speed.png"):
        assert (out / "robots" / "ur5" / fig).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"](robots/ur5/{fig})" in (out / "report.md").read_text()
    assert not (out / "robots" / "ur3").exists()  # unreachable: no motion, no figures
    report = (out / "report.md").read_text()
    assert "![comparison](comparison.png)" in report and "| 1 | ur5 | feasible |" in report
    ur3 = next(r for r in data["robots"] if r["name"] == "ur3")["reasons"][0]
    (line,) = [x for x in report.splitlines() if x.startswith("- **ur3**")]
    assert f"t = {ur3['time_s']:.3f} s" in line  # where it fails
    assert f"best attempt {ur3['value'] * 1e3:.3g} mm off" in line  # and by how much
    words = " ".join(report.split())
    for term in ("energy_net_J", "min_manipulability", "dimensionless", "at the specified timing"):
        assert term in words  # the columns are explained
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_default_runs_without_arguments(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["compare", "--no-plots", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    from dynsim.catalog import catalog

    assert sorted(r["name"] for r in data["robots"]) == sorted(catalog())  # each once
    check_ranking(data["robots"])
    written = json.loads((tmp_path / "dynsim-out" / "ranking.json").read_text())
    assert written["robots"] == data["robots"]
    assert len(data["robots"]) >= 10
    for row in data["robots"]:  # the default task has a region: each robot at its best base
        assert row["placement_region"] is not None and row["placements_evaluated"] >= 1


def test_json_and_files_as_candidates(tmp_path, capsys):
    from dynsim.data import ROBOTS_DIR

    arm = ROBOTS_DIR / "arms" / "puma560.yaml"
    assert main(["compare", "--robots", f"ur10,{arm}", "--no-plots", "--json", "--fixed-base",
                 "--out", str(tmp_path / "o")]) == 0
    names = [r["name"] for r in json.loads(capsys.readouterr().out)["robots"]]
    assert sorted(names) == ["puma560", "ur10"]


def test_criterion_energy_and_weights(tmp_path):
    by_energy = compare("default", ["ur5", "ur10"], criterion="energy", place=False)
    energies = [r["energy_J"] for r in by_energy.rows]
    assert energies == sorted(energies)
    weights = tmp_path / "w.yaml"
    weights.write_text("weights: {min_cycle_time_s: 1.0, energy_J: 1.0}\n")
    weighted = compare("default", ["ur5", "ur10"], criterion=str(weights), place=False)
    assert weighted.criterion.startswith("weighted")
    assert all(r["score"] >= 2.0 - 1e-12 for r in weighted.rows)  # each metric / best >= 1


@pytest.mark.parametrize(("args", "message"), [
    (["compare", "nope_task"], "unknown task 'nope_task'"),
    (["compare", "--robots", "ur55"], "unknown robot 'ur55'; available:"),
    (["compare", "--criterion", "speedy"], "unknown criterion 'speedy'"),
])
def test_bad_input(tmp_path, capsys, args, message):
    assert main(args + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_invalid_task_file(tmp_path, capsys):
    bad = tmp_path / "task.yaml"
    bad.write_text("name: x\nwaypoints: []\nspeed_m_s: 1\naccel_m_s2: 1\n")
    assert main(["compare", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert f"{bad}" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="root can write anywhere")
def test_unwritable_output(tmp_path, capsys):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    assert main(["compare", "--robots", "ur5", "--no-plots", "--out",
                 str(locked / "out")]) == 2
    assert "cannot write the output folder" in capsys.readouterr().err


def test_output_inside_a_file_is_refused(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["compare", "--robots", "ur5", "--no-plots", "--out",
                 str(blocker / "out")]) == 2
    assert "cannot write the output folder" in capsys.readouterr().err


def test_unreachable_task_ranks_everyone_infeasible(tmp_path, capsys):
    far = tmp_path / "far.yaml"
    far.write_text(
        "name: far\nwaypoints:\n"
        "  - {position_m: [3.0, 0, 0.5], rpy_deg: [180, 0, 0]}\n"
        "  - {position_m: [3.0, 0.5, 0.5], rpy_deg: [180, 0, 0]}\n"
        "speed_m_s: 0.5\naccel_m_s2: 2.0\n")
    assert main(["compare", str(far), "--robots", "ur5,ur10", "--no-plots", "--json",
                 "--out", str(tmp_path / "o")]) == 0
    rows = json.loads(capsys.readouterr().out)["robots"]
    assert all(not r["feasible"] and r["reasons"][0]["kind"] == "unreachable" for r in rows)


@pytest.mark.parametrize("robots", ["", ",", " , "])
def test_empty_robot_list_is_refused(tmp_path, capsys, robots):
    assert main(["compare", "--robots", robots, "--out", str(tmp_path / "o")]) == 2
    assert "--robots: expected" in capsys.readouterr().err


def test_comparison_chart_draws_the_ranking_rows(result):
    """comparison.png's bars are the ranking's numbers, robot by robot, best on top."""
    from matplotlib.patches import Rectangle

    from dynsim.plots import comparison_chart
    from dynsim.plots.comparison import METRICS

    fig = comparison_chart(result.rows)
    for ax, (key, _, ratio) in zip(fig.axes, METRICS, strict=True):
        bars = {round(b.get_y() + b.get_height() / 2): b.get_width()
                for b in ax.patches if isinstance(b, Rectangle)}
        drawn = {y: r[key] for y, r in enumerate(result.rows) if r[key] is not None}
        assert bars == pytest.approx(drawn, rel=1e-12)
        limits = [line.get_xdata()[0] for line in ax.get_lines()]
        assert limits == ([1.0] if ratio else [])  # the drive limit on the ratio panels
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == [
        r["name"] for r in result.rows]


def test_a_tool_is_shown_where_the_task_is(tmp_path, capsys):
    task = tmp_path / "gripper.yaml"
    task.write_text(textwrap.dedent("""\
        name: gripper
        waypoints:
          - {position_m: [0.45, -0.15, 0.05], rpy_deg: [180, 0, 0]}
          - {position_m: [0.45, 0.15, 0.05], rpy_deg: [180, 0, 90]}
        speed_m_s: 0.5
        accel_m_s2: 2.0
        tool: {position_m: [0.02, 0, 0.25], rpy_deg: [0, 0, 30]}
        """))
    out = tmp_path / "o"
    assert main(["compare", str(task), "--robots", "ur5", "--no-plots", "--out", str(out)]) == 0
    line = "Tool: TCP at [0.02, 0.0, 0.25] m, rpy [0.0, 0.0, 30.0]° in the flange frame"
    assert line in capsys.readouterr().out
    assert line in (out / "report.md").read_text(encoding="utf-8")
    assert line in (out / "report.html").read_text(encoding="utf-8")
    tool = json.loads((out / "ranking.json").read_text())["tool"]
    assert tool == {"position_m": [0.02, 0.0, 0.25], "rpy_deg": [0.0, 0.0, 30.0]}


def test_robots_side_by_side_give_the_same_rows(result, monkeypatch):
    import dynsim.parallel

    forks = []
    real = dynsim.parallel.ProcessPoolExecutor
    monkeypatch.setattr(dynsim.parallel, "ProcessPoolExecutor",
                        lambda *a, **k: forks.append(a) or real(*a, **k))
    again = compare("default", FEW.split(","), place=False, workers=2)
    assert forks == [(2,)]  # it did run in two forked processes
    assert json.dumps(again.rows, sort_keys=True) == json.dumps(result.rows, sort_keys=True)


def test_an_error_in_a_worker_arrives_whole(tmp_path):
    from dynsim.errors import SpecError

    path = tmp_path / "fixed.yaml"
    path.write_text(textwrap.dedent("""\
        name: fixed
        waypoints:
          - {position_m: [0.4, -0.2, 0.3], rpy_deg: [180, 0, 0]}
          - {position_m: [0.4, 0.2, 0.3], rpy_deg: [180, 0, 90]}
        speed_m_s: 0.5
        accel_m_s2: 2.0
        """))
    messages = []
    for workers in (1, 2):
        with pytest.raises(SpecError) as err:
            compare(str(path), ["ur10", "ur5"], place=True, workers=workers)
        messages.append((str(err.value), err.value.field))
    assert messages[0] == messages[1] and messages[0][1] == "placement"
    assert str(path) in messages[0][0] and "no placement region" in messages[0][0]
