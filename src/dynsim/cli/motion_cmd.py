"""``dynsim motion ROBOT [TASK] --out DIR``: plan a task for one robot, write its motion.

ROBOT is a catalog name, an arm .yaml or a .urdf; TASK a bundled task name or a task .yaml.
DIR receives, all or nothing: motion.csv (t, q, q̇, q̈, τ per joint, units in the column
names), summary.json (peaks against the limits, conditioning, hand-vs-Pinocchio torque
error, collisions and clearance) and, unless --no-plots, the figures of paper 1 as PNG and
animation.html (the robot doing the task in 3-D, a self-contained page). The motion is
the one `dynsim compare --fixed-base` evaluates: on the IK branch nearest mid-range, or
the nearest collision-free one where that one collides.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from dynsim.cli._common import add_catalog_option, check_out, print_table


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``motion`` subcommand."""
    from dynsim.specs.task import available_tasks

    tasks = ", ".join(available_tasks())
    p = sub.add_parser("motion", help="plan a task for one robot: joint motion, torques, plots",
                       description="Plan a task for one robot and write its motion.\n\n"
                       + __doc__.split("\n", 1)[1].strip() + f" Bundled tasks: {tasks}.",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("robot", metavar="ROBOT", help="catalog name, arm .yaml or .urdf")
    p.add_argument("task", metavar="TASK", nargs="?", default="default",
                   help=f"bundled task name ({tasks}) or task .yaml (default: default)")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="output folder: new, empty, or an earlier dynsim output, whose files "
                   "are replaced; any other file there is refused")
    p.add_argument("--backend", choices=("hand", "pinocchio"), default="hand",
                   help="torques written to motion.csv (the other one is the cross-check)")
    p.add_argument("--rigid", action="store_true",
                   help="rigid bodies only (ignore motor inertia and friction data)")
    p.add_argument("--no-plots", action="store_true",
                   help="skip the PNG figures and animation.html")
    add_catalog_option(p)
    p.set_defaults(func=_motion)


def _motion(args: argparse.Namespace) -> int:
    from dynsim._io import atomic_directory, to_json
    from dynsim.catalog import catalog
    from dynsim.evaluation.metrics import planned_motion
    from dynsim.geometry.animation import write_animation
    from dynsim.motion.summary import motion_csv, motion_summary
    from dynsim.serial.robot import load_robot
    from dynsim.specs.task import load_task

    check_out(args.out)  # bad input first: nothing is computed for an unwritable --out
    robot = load_robot(args.robot)
    task = load_task(args.task)
    task.check_bases(set(catalog()) | {robot.name})
    motion, check = planned_motion(robot, task)  # the branch compare evaluates
    state = (motion.q, motion.qd, motion.qdd)
    motor = robot.has_drive_model and not args.rigid  # the same default as compare
    torques = {b: robot.inverse_dynamics(*state, backend=b, gravity=motion.gravity,
                                         payload=motion.payload, motor=motor)
               for b in ("hand", "pinocchio")}
    other = "pinocchio" if args.backend == "hand" else "hand"
    tau, reference = torques[args.backend], torques[other]
    summary = motion_summary(robot, motion, tau, reference, backend=args.backend, motor=motor)
    summary["robot_source"], summary["task_source"] = str(args.robot), str(args.task)
    summary["tool"] = task.tool_dict()
    summary["collisions"] = [c["message"] for c in check.reasons()]
    summary["min_clearance_m"] = check.min_clearance_m
    with atomic_directory(args.out) as tmp:
        (tmp / "motion.csv").write_text(motion_csv(robot, motion, tau), encoding="utf-8")
        (tmp / "summary.json").write_text(to_json(summary), encoding="utf-8")
        if not args.no_plots:
            _plots(tmp, robot, motion, task, tau, reference, args.backend, other)
            write_animation(robot, motion, task, tmp / "animation.html")
    _print_summary(summary, Path(args.out))
    return 0


def _plots(folder: Path, robot, motion, task, tau, reference, label: str, other: str) -> None:
    from dynsim import plots

    names, slide = robot.joint_names, robot.prismatic
    head = f"{robot.name} on {motion.task}"
    figures = {
        "joint_angles": plots.joint_angles(motion.t, motion.q, names, slide, robot.lower_limits,
                                           robot.upper_limits, title=f"{head}: joint angles"),
        "joint_torques": plots.joint_torques(motion.t, tau, names, slide, robot.effort_limits,
                                             reference=reference, reference_label=other,
                                             label=label, title=f"{head}: joint torques"),
        "torque_difference": plots.torque_difference(motion.t, tau, reference, names, slide,
                                                     label=label, reference_label=other,
                                                     title=f"{head}: {label} vs {other}"),
        "torque_speed": plots.torque_speed(motion.qd, tau, names, slide, robot.velocity_limits,
                                           robot.effort_limits,
                                           title=f"{head}: torque vs speed"),
        "stick_figure": plots.stick_figure(robot, motion.q,
                                           tool_path=(motion.poses @ task.tool)[:, :3, 3],
                                           t=motion.t, title=f"{head}: arm and tool path",
                                           tool=task.tool),
    }
    for name, fig in figures.items():
        plots.save(fig, folder / f"{name}.png", dpi=90)


def _print_summary(summary: dict, out: Path) -> None:
    print(f"{summary['robot']} on task {summary['task']!r}: {summary['duration_s']:.3f} s, "
          f"{summary['samples']} samples; torques: {summary['drive_model']}")
    rows = []
    for name, j in summary["joints"].items():
        flag = "OVER" if max(j["effort_ratio"], j["speed_ratio"]) > 1 else ""
        rows.append([name, j["peak_effort"], j["effort_limit"], j["effort_ratio"],
                     j["peak_speed"], j["velocity_limit"], j["speed_ratio"], flag])
    print_table(["joint", "peak |tau|", "limit", "ratio", "peak |qd|", "limit", "ratio", "note"],
                rows)
    print("(torque in N·m or N, speed in rad/s or m/s)")
    stretches = summary["near_singular"]
    print(f"min conditioning {summary['min_conditioning']:.3g}; "
          + (f"{len(stretches)} near-singular stretch(es), worst at t = "
             + ", ".join(f"{s['t_s']:.3f} s" for s in stretches) if stretches
             else "no near-singular stretch"))
    check = summary["torque_cross_check"]
    print(f"{summary['torque_backend']} vs {check['reference']} torques: max relative error "
          f"{check['max_rel_error']:.2e} ({check['max_abs_error']:.2e} abs)")
    for text in summary["collisions"]:
        print(f"COLLISION: {text}")
    if not summary["collisions"] and summary["min_clearance_m"] is not None:
        print(f"collision-free, closest approach {summary['min_clearance_m'] * 1e3:.1f} mm")
    print(f"wrote {out}")
