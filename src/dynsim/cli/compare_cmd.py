"""``dynsim compare``: evaluate candidate robots for a job and rank them (the main job)."""

from __future__ import annotations

import argparse
import sys
import time

from dynsim.cli._common import add_catalog_option, check_out, print_json, print_table


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``compare`` subcommand."""
    from dynsim.specs.task import available_tasks

    tasks = ", ".join(available_tasks())
    p = sub.add_parser("compare", help="rank candidate robots for a task (the main job)",
                       description="Evaluate candidate robots on a task and rank them. With no "
                       "arguments: the bundled default task on every catalog robot, written "
                       f"to ./dynsim-out/. Bundled tasks: {tasks}.")
    p.add_argument("task", nargs="?", default="default",
                   help=f"bundled task name ({tasks}) or task .yaml (default: default)")
    p.add_argument("--robots", help="comma-separated catalog names, arm .yaml or .urdf files "
                   "(default: the whole catalog)")
    p.add_argument("--out", default="dynsim-out",
                   help="output folder (default: ./dynsim-out): new, empty, or an earlier "
                   "dynsim output, whose files are replaced; any other file there is refused")
    p.add_argument("--criterion", default="cycle_time",
                   help="cycle_time (default), energy, peak_torque, peak_speed, or a weights "
                   ".yaml file")
    p.add_argument("--rigid", action="store_true",
                   help="rigid bodies only (ignore motor inertia and friction data)")
    p.add_argument("--fixed-base", action="store_true",
                   help="evaluate each robot at the task's base only (no placement search in "
                   "the task's placement region)")
    p.add_argument("--maps", action="store_true",
                   help="also map each robot's minimum cycle time over the x-y placement "
                   "region (robots/<name>/placement_map.png; one full evaluation per cell)")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--json", action="store_true", help="print the ranking as JSON")
    p.add_argument("--workers", type=int, metavar="N",
                   help="processes evaluating robots and drawing figures side by side "
                   "(default: the idle cores; 1: all in this process; the results are the "
                   "same)")
    add_catalog_option(p)
    p.set_defaults(func=_compare)


def _compare(args: argparse.Namespace) -> int:
    from dynsim.catalog import catalog
    from dynsim.errors import DynsimError
    from dynsim.evaluation.compare import compare
    from dynsim.evaluation.ranking import criterion_function, verdict
    from dynsim.evaluation.report import write_report
    from dynsim.serial.robot import load_robot
    from dynsim.specs.task import load_task

    check_out(args.out)  # bad input first: nothing is computed for an unwritable --out
    if args.workers is not None and args.workers < 1:
        raise DynsimError(f"--workers: expected a number >= 1, got {args.workers}")
    task = load_task(args.task)
    criterion_function(args.criterion, [])
    if args.robots is None:
        names = list(catalog())
    else:
        names = [r.strip() for r in args.robots.split(",") if r.strip()]
        if not names:
            raise DynsimError(f"--robots: expected comma-separated robot names or files, got "
                              f"{args.robots!r}")
    robots = _unique([load_robot(n) for n in names], names)
    task.check_bases(set(catalog()) | {r.name for r in robots})
    start = time.perf_counter()

    def progress(k: int, count: int, ev) -> None:
        kind = verdict({"feasible": ev.feasible, "min_cycle_time_s": ev.min_cycle_time_s,
                        "reasons": [r.to_dict() for r in ev.reasons]})
        state = kind if ev.feasible else f"{kind} ({ev.reasons[0].kind})"
        if ev.min_cycle_time_s is not None:
            state += f", min cycle {ev.min_cycle_time_s:#.3g} s"
        print(f"[{k}/{count}] {ev.robot}: {state}", file=sys.stderr, flush=True)

    result = compare(task, names, criterion=args.criterion, motor=not args.rigid,
                     progress=progress, place=False if args.fixed_base else None,
                     workers=args.workers)
    maps = _maps(result, task, not args.rigid) if args.maps and not args.no_plots else None
    out = write_report(result, args.out, plots=not args.no_plots,
                       progress=lambda msg: print(f"  {msg}", file=sys.stderr, flush=True),
                       extra_figures=maps, workers=args.workers)
    if args.json:
        print_json({"task": task.name, "tool": task.tool_dict(), "criterion": result.criterion,
                    "robots": result.rows})
    else:
        print(f"task {task.name!r}, criterion {result.criterion}, "
              f"{len(result.rows)} robot{'s' if len(result.rows) != 1 else ''}, "
              f"{time.perf_counter() - start:.1f} s")
        if task.describe_tool():
            print(task.describe_tool())
        placed = any(r["placement_region"] for r in result.rows)
        print_table(
            ["rank", "robot", "verdict", "min cycle [s]", "binding", "peak τ ratio",
             "peak speed ratio", "energy [J]"] + (["base x, y, z [m]", "yaw [°]", "tried"]
                                                  if placed else []) + ["why not"],
            [[r["rank"], r["name"], r["verdict"], _cycle(r),
              r["binding"], r["peak_torque_ratio"], r["peak_speed_ratio"], r["energy_J"]]
             + ([_position(r), round(r["base_rpy_deg"][2], 1), r["placements_evaluated"]]
                if placed else []) + [_first_reason(r)] for r in result.rows])
        notes = [(r["name"], w) for r in result.rows for w in r["warnings"]]
        if notes:
            print("\nwarnings:")
            for name, text in notes:
                print(f"  {name}: {text}")
        best = result.best
        print(f"\nmost suitable: {best.robot}" if best else "\nno robot can do the task "
              "as specified")
        print(f"report: {out / 'report.md'}")
    return 0


def _unique(robots: list, names: list[str]) -> list:
    """``robots`` if their names (and output folder names) differ, else a DynsimError."""
    from dynsim._io import safe_filename
    from dynsim.errors import DynsimError

    seen: dict[str, str] = {}
    for robot, given in zip(robots, names, strict=True):
        key = safe_filename(robot.name)
        if seen.get(key) == given:
            raise DynsimError(f"--robots: {given!r} is given twice; give each robot once")
        if key in seen:
            raise DynsimError(f"candidates {seen[key]!r} and {given!r} are both named "
                              f"{robot.name!r}: their rows and files would write over each "
                              "other's (rename one)")
        seen[key] = given
    return robots


def _cycle(row: dict) -> str | float | None:
    if row["min_cycle_time_s"] is None or row.get("cycle_time_method") != "scaled":
        return row["min_cycle_time_s"]
    return f"{row['min_cycle_time_s']:.3g} (scaled)"


def _maps(result, task, motor: bool) -> dict:
    """Placement map figures of the robots that were placed, by robot name."""
    from dynsim.evaluation.placement import placement_map
    from dynsim.plots import placement_map as map_figure

    out = {}
    for robot, placement in zip(result.robots, result.placements, strict=True):
        if placement.region is None:
            continue
        print(f"  placement map for {robot.name}", file=sys.stderr, flush=True)
        grid = placement_map(robot, task, placement, motor=motor)
        out[robot.name] = {"placement_map.png": map_figure(
            grid.x, grid.y, grid.cycle_time, grid.verdict, grid.chosen, grid.yaw,
            title=f"{robot.name}: minimum cycle time over the base offset")}
    return out


def _position(row: dict) -> str:
    return ", ".join(f"{v:.3f}" for v in row["base_position_m"])


def _first_reason(row: dict) -> str:
    if not row["reasons"]:
        return ""
    text = row["reasons"][0]["message"]
    more = len(row["reasons"]) - 1
    text = text if len(text) < 70 else text[:67] + "..."
    return text + (f" (+{more})" if more else "")
