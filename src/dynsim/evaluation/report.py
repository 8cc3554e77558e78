"""Write a comparison to a folder: ranking.json/.csv, time series, figures and report.md.

Everything is written into a temporary sibling folder that replaces the target only when
complete, so a failed run leaves nothing half-written.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Callable, Mapping
from pathlib import Path

from dynsim._io import atomic_directory, safe_filename, to_json
from dynsim.errors import unreachable_miss
from dynsim.evaluation.ranking import VERDICTS, verdict
from dynsim.motion.summary import motion_csv
from dynsim.parallel import fork_map

#: Flat columns of ranking.csv, in order.
CSV_COLUMNS = ("rank", "name", "verdict", "feasible", "min_cycle_time_s", "cycle_time_method",
               "binding", "nominal_cycle_time_s", "scaled_cycle_time_s", "speed_scale",
               "scaled_binding", "peak_torque_ratio", "rms_torque_ratio", "peak_speed_ratio",
               "energy_J", "energy_net_J", "min_manipulability", "min_conditioning",
               "joint_limit_margin", "min_clearance_m", "crosscheck_tau_rel_error",
               "time_optimal_limit_ratio", "limit_margin", "drive_model", "base_position_m",
               "base_rpy_deg", "placements_evaluated", "reasons", "warnings")


def _ranking_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in rows:
        writer.writerow(["; ".join(r["message"] for r in row["reasons"]) if c == "reasons"
                         else "; ".join(row[c]) if c == "warnings"
                         else _cell(row.get(c)) for c in CSV_COLUMNS])
    return buf.getvalue()


def _cell(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        return " ".join(_cell(v) for v in value)
    return str(value)


#: Header of the ranking table in report.md and report.html.
TABLE_HEAD = ("rank", "robot", "verdict", "min cycle [s]", "binding", "peak τ/τmax",
              "peak q̇/q̇max", "energy [J]", "why not")


def _table_cells(rows: list[dict]) -> list[list[str]]:
    """The cells of the ranking table, one list per row (in ``TABLE_HEAD`` order)."""
    return [[str(r["rank"]), r["name"], r["verdict"], _cycle(r), r["binding"] or "—",
             _fmt(r["peak_torque_ratio"]), _fmt(r["peak_speed_ratio"]), _fmt(r["energy_J"]),
             "; ".join(x["message"] for x in r["reasons"]) or "—"] for r in rows]


def markdown_table(rows: list[dict]) -> str:
    """The ranking as a Markdown table."""
    head = "| " + " | ".join(TABLE_HEAD) + " |\n|" + "---|" * len(TABLE_HEAD) + "\n"
    return head + "\n".join("| " + " | ".join(c) + " |" for c in _table_cells(rows)) + "\n"


def _cycle(row: dict) -> str:
    """The minimum cycle time, marked where it is the scaled one (the time-optimal failed)."""
    text = _fmt(row["min_cycle_time_s"])
    return text + " (scaled)" if row.get("cycle_time_method") == "scaled" else text


def _fmt(x) -> str:
    return "—" if x is None else f"{x:.3g}"


def write_report(comparison, out: str | Path, plots: bool = True,
                 progress: Callable[[str], None] | None = None,
                 extra_figures: Mapping[str, Mapping[str, object]] | None = None,
                 workers: int | None = None) -> Path:
    """Write ``comparison`` into the folder ``out`` (replaced atomically). Returns its path.

    Args:
        comparison: a :class:`~dynsim.evaluation.compare.Comparison`.
        out: the folder.
        plots: also the figures (per robot and the comparison chart) and the 3-D views.
        progress: called with a line of progress now and then.
        extra_figures: robot name -> file name -> figure (e.g. placement maps), saved into
            ``robots/<name>/`` and shown in report.md beside the robot's own figures.
        workers: processes drawing the figures and the 3-D views (default: the idle
            cores; see :func:`dynsim.parallel.fork_map`).
    """
    from dynsim.geometry.animation import write_animation  # Pinocchio and meshcat on demand

    task = comparison.task
    with atomic_directory(out) as tmp:
        payload = {"task": task.name, "tool": task.tool_dict(),
                   "criterion": comparison.criterion, "robots": comparison.rows}
        (tmp / "ranking.json").write_text(to_json(payload), encoding="utf-8")
        (tmp / "ranking.csv").write_text(_ranking_csv(comparison.rows), encoding="utf-8")
        figures: dict[str, list[str]] = {}
        jobs, views = [], []
        for ev, robot in zip(comparison.evaluations, comparison.robots, strict=True):
            if ev.motion is None:
                continue
            folder = tmp / "robots" / safe_filename(ev.robot)
            folder.mkdir(parents=True, exist_ok=True)
            m = ev.motion
            (folder / "motion.csv").write_text(motion_csv(robot, m, ev.torques),
                                               encoding="utf-8")
            if ev.time_optimal is not None:  # the motion at the headline cycle time
                (folder / "motion_time_optimal.csv").write_text(
                    motion_csv(robot, ev.time_optimal.motion, ev.time_optimal.torques),
                    encoding="utf-8")
            if plots:
                robot_jobs = _robot_figures(ev, robot, folder)
                figures[safe_filename(ev.robot)] = [path.name for _, _, path in robot_jobs]
                jobs += robot_jobs
                views.append((robot, m, folder / "animation.html"))
        if views:
            if progress:
                progress(f"{len(views)} 3-D views")
            list(fork_map(lambda view: write_animation(view[0], view[1], task, view[2]), views,
                          workers=workers))
        for name, extra in (extra_figures or {}).items() if plots else ():
            from dynsim.plots import save

            folder = tmp / "robots" / safe_filename(name)
            folder.mkdir(parents=True, exist_ok=True)
            for file, fig in extra.items():
                save(fig, folder / file)
            figures.setdefault(safe_filename(name), []).extend(extra)
        if plots:
            from dynsim.plots import comparison_chart, save_all

            jobs.sort(key=lambda job: len(job[1]["joint_names"]))  # same grids together
            if progress:
                progress(f"{len(jobs) + 1} figures")
            jobs.append((comparison_chart, {"rows": comparison.rows,
                                            "title": f"{task.name}: candidates"},
                         tmp / "comparison.png"))
            save_all(jobs, workers=workers)
        (tmp / "report.md").write_text(_report_md(comparison, figures, plots), encoding="utf-8")
        (tmp / "report.html").write_text(_report_html(comparison, figures, plots, tmp),
                                         encoding="utf-8")
    return Path(out)


def _report_html(comparison, figures: dict[str, list[str]], plots: bool, folder: Path) -> str:
    """report.md's content as one self-contained page, with links to the 3-D views."""
    from dynsim.geometry.pages import report_page

    best = comparison.best
    task = comparison.task
    pngs = [("comparison", "comparison.png")] if plots else []
    pngs += [(f"{name}: {f}", f"robots/{name}/{f}") for name, files in figures.items()
             for f in files]
    notes = [f"{row['name']}: {r['kind']}: {r['message']}" for row in comparison.rows
             for r in row["reasons"]] + [f"{row['name']}: warning: {w}"
                                         for row in comparison.rows for w in row["warnings"]]
    headline = (f"Most suitable: {best.robot} (minimum cycle time {best.min_cycle_time_s:.2f} s "
                f"against {best.nominal_cycle_time_s:.2f} s specified)." if best
                else "No candidate can do this task as specified.")
    legend = [" ".join(item.split()) for item in COLUMNS.split("\n- ")]
    return report_page(f"dynsim comparison: {task.name}",
                       [p for p in (task.description, task.describe_tool(),
                                    f"Criterion: {comparison.criterion}. {headline}") if p],
                       TABLE_HEAD, _table_cells(comparison.rows),
                       [(caption, (folder / f).read_bytes()) for caption, f in pngs],
                       [(f"{name} doing the task", f"robots/{name}/animation.html")
                        for name in figures], notes, legend)


def _robot_figures(ev, robot, folder: Path) -> list:
    """The figure jobs (``(function, kwargs, path)``) of one robot's motion.

    They show the time-optimal motion where there is one, else the specified one, and say
    which in their titles.
    """
    from dynsim.plots import joint_angles, joint_torques, torque_speed

    fastest = ev.time_optimal  # the motion at the headline cycle time, where there is one
    m, tau = (ev.motion, ev.torques) if fastest is None else (fastest.motion, fastest.torques)
    common = {"joint_names": robot.joint_names, "prismatic": robot.prismatic,
              "timing": "specified timing" if fastest is None else fastest.timing}
    return [
        (joint_angles, {"t": m.t, "q": m.q, **common, "lower": robot.lower_limits,
                        "upper": robot.upper_limits, "title": f"{ev.robot}: joint angles"},
         folder / "joint_angles.png"),
        (joint_torques, {"t": m.t, "tau": tau, **common,
                         "effort_limits": robot.effort_limits,
                         "title": f"{ev.robot}: joint torques"}, folder / "joint_torques.png"),
        (torque_speed, {"qd": m.qd, "tau": tau, **common,
                        "velocity_limits": robot.velocity_limits,
                        "effort_limits": robot.effort_limits,
                        "title": f"{ev.robot}: torque vs speed"}, folder / "torque_speed.png"),
    ]


#: The report's explanation of its columns and of ranking.csv's.
COLUMNS = """What the columns mean (ratios and energy are at the specified timing, as is each
robot's motion.csv; the per-robot figures show the time-optimal motion where there is one,
and say which timing they show; motion_time_optimal.csv holds that motion):

- *min cycle* [s]: the time-optimal cycle time — the fastest traversal of the planned joint
  path within every torque and speed limit (drive model included), at rest at every
  waypoint, dwells kept (— where no timing works, or where a reason holds at every timing:
  a payload over the rating, a collision, a singularity); marked "(scaled)" where the
  time-optimal parameterisation failed and the scaled time stands in (a warning says why);
  *binding*: the joint and limit active the longest in it. `scaled_cycle_time_s`
  (ranking.csv): the fastest uniform scaling of the task's own velocity profile, with
  `scaled_binding`; `speed_scale`: how much faster than specified that profile could run
  (< 1: it must slow down);
  `time_optimal_limit_ratio`: the worst limit ratio of the time-optimal motion as both
  dynamics paths recompute it (<= 1 + 1e-6).
- *peak τ/τmax*, *peak q̇/q̇max*: the largest |value| / limit over the joints and the
  whole cycle (<= 1 is within the limit); `rms_torque_ratio`: the largest joint's r.m.s.
  torque / limit.
- *energy* (`energy_J`) [J]: ∫ Σ|τ·q̇| dt over one cycle, the work the drives deliver plus
  the work they absorb while braking; `energy_net_J` [J]: ∫ Σ τ·q̇ dt, the net work
  ((energy_J − energy_net_J) / 2 is the braking work a regenerative drive could recover).
- `min_manipulability`: the least Yoshikawa measure √det(J·Jᵀ) along the path, with J's
  linear rows divided by the robot's reach, so dimensionless for revolute joints and
  comparable across robots; `min_conditioning`: the least inverse condition number of
  that J (0: singular, 1: isotropic).
- `joint_limit_margin`: the least distance to a joint limit, as a fraction of its range;
  `crosscheck_tau_rel_error`: max |τ_hand − τ_Pinocchio| / max |τ_Pinocchio|.
"""


def _unreachable_md(rows: list[dict]) -> str:
    """One line per robot that cannot reach the path: where, and by how much."""
    lines = []
    for row in rows:
        if verdict(row) != VERDICTS[3]:
            continue
        why = next(r for r in row["reasons"] if r["kind"] == "unreachable")
        where = [] if why["time_s"] is None else [f"t = {why['time_s']:.3f} s"]
        if why["value"] is not None:
            where.append(f"best attempt {unreachable_miss(why['value'])}")
        lines.append(f"- **{row['name']}** ({', '.join(where) or 'where unknown'}): "
                     f"{why['message']}")
    if not lines:
        return ""
    return "Robots that cannot reach the path (no motion, no figures):\n\n" + "\n".join(
        lines) + "\n"


def _reasons_md(rows: list[dict]) -> str:
    """Every reason and every data warning, per robot, in ranking order."""
    lines = []
    for row in rows:
        items = [f"- {r['kind']}: {r['message']}" for r in row["reasons"]]
        items += [f"- warning: {w}" for w in row["warnings"]]
        if items:
            lines += [f"\n**{row['name']}**\n", *items]
    return "\n## Why not, and what to doubt\n" + "\n".join(lines) + "\n" if lines else ""


def _report_md(comparison, figures: dict[str, list[str]], plots: bool) -> str:
    task = comparison.task
    best = comparison.best
    headline = (f"**Most suitable: {best.robot}** (minimum cycle time "
               f"{best.min_cycle_time_s:.2f} s against {best.nominal_cycle_time_s:.2f} s "
               "specified)." if best else "**No candidate can do this task as specified.**")
    parts = [f"# dynsim comparison: {task.name}\n", f"{task.description}\n" if
             task.description else "", f"{task.describe_tool()}\n" if task.describe_tool()
             else "", f"Criterion: {comparison.criterion}. {headline}\n",
             markdown_table(comparison.rows), COLUMNS, _unreachable_md(comparison.rows),
             _reasons_md(comparison.rows)]
    if plots:
        parts.append("\n![comparison](comparison.png)\n")
    for name, files in figures.items():
        parts.append(f"\n## {name}\n")
        parts += [f"![{f}](robots/{name}/{f})\n" for f in files]
    return "\n".join(parts)
