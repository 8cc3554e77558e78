"""``dynsim platform ACTION …``: parallel platforms from the shell.

NAME is a preset or a path to a platform YAML (info, ik, fk, workspace, envelope, spec,
stiffness); compare SHEET ranks platforms against a requirement sheet (a bundled name such
as vibration_table1 or a sheet YAML); design FAMILY SHEET searches a design family for a
platform that meets the sheet. Poses are given as --position-m X Y Z --rpy-deg R P Y
(translation from home), lengths as --lengths-m L0 … L5. --out DIR writes figures and
JSON, all or nothing.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from dynsim.cli._common import check_out, finite_float, print_json
from dynsim.errors import DynsimError


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``platform`` subcommand and its actions."""
    from dynsim.specs.platform import available_platforms

    presets = ", ".join(available_platforms())
    parser = subparsers.add_parser(
        "platform", help="parallel-platform kinematics",
        description="Six-axis parallel platforms: kinematics, workspace, vibration envelope "
        "and requirement sheet.\n\n" + __doc__.split("\n", 1)[1].strip()
        + f" Presets: {presets}.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    actions = parser.add_subparsers(dest="action", metavar="ACTION", required=True)

    def action(name: str, help_text: str) -> argparse.ArgumentParser:
        p = actions.add_parser(name, help=help_text, description=f"{help_text[0].upper()}"
                               f"{help_text[1:]}. NAME: a preset ({presets}) or a platform "
                               ".yaml.")
        p.add_argument("name", metavar="NAME", help="preset name or path to a platform .yaml")
        p.add_argument("--json", action="store_true", help="print JSON")
        return p

    info = action("info", "geometry, stroke, conditioning at home, requirements")
    info.set_defaults(func=_info)

    ik = action("ik", "leg lengths and joint angles at a pose")
    _pose_args(ik)
    ik.add_argument("--out", metavar="DIR", help="write a 3-D view and ik.json here")
    ik.set_defaults(func=_ik)

    fk = action("fk", "pose from leg lengths (Newton–Raphson)")
    fk.add_argument("--lengths-m", nargs=6, type=finite_float, required=True, metavar="L")
    fk.add_argument("--guess-position-m", nargs=3, type=finite_float, metavar=("X", "Y", "Z"))
    fk.add_argument("--guess-rpy-deg", nargs=3, type=finite_float, metavar=("R", "P", "Y"))
    fk.set_defaults(func=_fk)

    ws = action("workspace", "constant-orientation workspace, reachable ranges, spec check")
    ws.add_argument("--rpy-deg", nargs=3, type=finite_float, default=[0.0, 0.0, 0.0],
                    metavar=("R", "P", "Y"), help="fixed orientation")
    ws.add_argument("--resolution", type=int, default=41, help="grid points per axis")
    ws.add_argument("--out", metavar="DIR", help="write section plots and workspace.json here")
    ws.set_defaults(func=_workspace)

    env = action("envelope", "vibration envelope per axis (stroke, velocity, force limits)")
    env.add_argument("--out", metavar="DIR", required=True,
                     help="write envelope.png and envelope.json here")
    _payload_arg(env)
    env.set_defaults(func=_envelope)

    spec = action("spec", "Table 1 requirements: required vs available, pass/fail")
    _payload_arg(spec)
    spec.set_defaults(func=_spec)

    stiff = action("stiffness", "6x6 stiffness at a pose and the natural frequencies")
    _pose_args(stiff)
    _payload_arg(stiff)
    stiff.set_defaults(func=_stiffness)

    comp = actions.add_parser(
        "compare", help="rank platforms against a requirement sheet",
        description="Rank platforms against a requirement sheet: every line of the sheet "
        "(motion range, stroke, speed, force, joint cones, first mode) with its margin, "
        "every failing line a reason, both dynamics paths cross-checked.")
    comp.add_argument("sheet", metavar="SHEET",
                      help="bundled requirement sheet (e.g. vibration_table1) or a sheet .yaml")
    comp.add_argument("--platforms", default="all",
                      help="comma-separated presets or platform .yaml files (default: all)")
    comp.add_argument("--out", default="dynsim-platform-out",
                      help="output folder (default: ./dynsim-platform-out)")
    comp.add_argument("--criterion", default="min_margin",
                      help="min_margin (default), force_margin, stroke_margin, speed_margin, "
                      "motion_margin, acceleration_margin, first_mode, peak_force, footprint, "
                      "condition")
    _executor_args(comp, default_workers=1)
    comp.add_argument("--no-plots", action="store_true", help="skip the figures")
    comp.add_argument("--json", action="store_true", help="print the ranking as JSON")
    comp.set_defaults(func=_compare)

    des = actions.add_parser(
        "design", help="search a design family for a platform that meets a requirement sheet",
        description="Search a design family (hexapod or orthogonal) for the platform that "
        "meets every line of a requirement sheet with the smallest objective; writes the "
        "design as a platform YAML and the force/footprint front.")
    des.add_argument("family", metavar="FAMILY", help="hexapod or orthogonal")
    des.add_argument("sheet", metavar="SHEET", help="bundled requirement sheet or a .yaml")
    des.add_argument("--objective", default="force",
                     help="force (peak actuator force, default), stroke or footprint")
    des.add_argument("--bounds", action="append", default=[], metavar="NAME=LO:HI",
                     help="a variable's bounds (NAME=VALUE fixes it); repeatable")
    des.add_argument("--bounds-file", metavar="YAML",
                     help="bounds as {variables: {name: [lo, hi] or value}}")
    des.add_argument("--template", default="vibration_simulator",
                     help="platform whose bodies, friction and stiffness the designs take")
    des.add_argument("--seed", type=int, default=0, help="optimiser seed (default 0)")
    des.add_argument("--popsize", type=int, default=5,
                     help="population per free variable (default 5)")
    des.add_argument("--maxiter", type=int, default=6, help="generations (default 6)")
    des.add_argument("--polish", type=int, default=80,
                     help="designs the local search may evaluate (default 80; 0: none)")
    _executor_args(des, default_workers=None)
    des.add_argument("--out", default="dynsim-design-out",
                     help="output folder (default: ./dynsim-design-out)")
    des.add_argument("--no-plots", action="store_true", help="skip the figure")
    des.add_argument("--json", action="store_true", help="print design.json's summary")
    des.set_defaults(func=_design)


def _executor_args(parser: argparse.ArgumentParser, default_workers: int | None) -> None:
    where = "in-process" if default_workers == 1 else "one per CPU"
    parser.add_argument("--workers", type=int, default=default_workers,
                        help=f"worker processes (default: {where}; more than 1 starts a Dask "
                        "LocalCluster)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="a running Dask scheduler to use instead (tcp://host:port)")


def _payload_arg(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--payload", choices=("human", "none"), default="human",
                        help="payload on the platform (default: the seated human)")


def _payload(args: argparse.Namespace) -> str | None:
    """The ``--payload`` choice as the library takes it (``None`` for ``none``)."""
    return None if args.payload == "none" else args.payload


def _pose_args(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--position-m", nargs=3, type=finite_float, default=[0.0, 0.0, 0.0],
                        metavar=("X", "Y", "Z"))
    parser.add_argument("--rpy-deg", nargs=3, type=finite_float, default=[0.0, 0.0, 0.0],
                        metavar=("R", "P", "Y"))


def _pose(position: list[float], rpy_deg: list[float]) -> np.ndarray:
    return np.concatenate([position, np.radians(rpy_deg)])


def _emit(args: argparse.Namespace, data: dict[str, Any], lines: list[str]) -> None:
    if args.json:
        print_json(data)
    else:
        print("\n".join(lines))


def _write_folder(out: str, figure, png: str, data: dict[str, Any], json_name: str) -> None:
    """Write ``figure`` as ``png`` and ``data`` as ``json_name`` into ``out``, atomically."""
    from dynsim._io import atomic_directory, to_json
    from dynsim.plots import save

    with atomic_directory(out) as tmp:
        save(figure, tmp / png, dpi=100)
        (tmp / json_name).write_text(to_json(data), encoding="utf-8")


def _info(args: argparse.Namespace) -> int:
    from dynsim.specs.platform import describe, load_platform
    from dynsim.stewart.jacobian import singularity_measures

    platform = load_platform(args.name)
    data = dict(describe(platform))
    cond = singularity_measures(platform, platform.home_pose)
    data["home_condition_number"] = float(cond.condition)
    data["length_scale_m"] = cond.length_scale
    req = platform.requirements
    if req is not None and req.motion_range is not None:
        data["required_motion_range"] = req.motion_range.tolist()
    lines = [f"{platform.name}: {platform.description}",
             f"home height {platform.home_height * 1e3:.1f} mm; neutral lengths [mm]: "
             + " ".join(f"{v * 1e3:.1f}" for v in platform.neutral_lengths),
             "stroke: " + ("none" if platform.stroke is None else
                           " ".join(f"[{a * 1e3:.1f}, {b * 1e3:.1f}]"
                                    for a, b in platform.stroke.T) + " mm"),
             f"condition number at home {float(cond.condition):.3f} "
             f"(rotations scaled by {cond.length_scale:.4g} m)"]
    lines += [f"source: {s}" for s in platform.sources]
    lines += [f"assumption: {a}" for a in platform.assumptions]
    _emit(args, data, lines)
    return 0


def _ik(args: argparse.Namespace) -> int:
    from dynsim.specs.platform import load_platform

    check_out(args.out)
    platform = load_platform(args.name)
    pose = _pose(args.position_m, args.rpy_deg)
    with np.errstate(over="ignore", invalid="ignore"):
        lengths = platform.leg_lengths(pose)
    if not np.all(np.isfinite(lengths)):
        raise DynsimError(f"pose {pose.tolist()}: leg lengths overflow; expected a pose near "
                          "the platform's workspace (metres and degrees)")
    base, plat = platform.joint_angles(pose)
    data = {"pose": pose.tolist(), "lengths_m": lengths.tolist(),
            "base_joint_angles_rad": base.tolist(), "platform_joint_angles_rad": plat.tolist(),
            "feasible": bool(platform.feasible(pose))}
    lines = [f"leg {i}: length {lengths[i] * 1e3:9.3f} mm, joint angles base "
             f"{np.degrees(base[i]):6.2f} deg, platform {np.degrees(plat[i]):6.2f} deg"
             for i in range(6)]
    lines.append(f"within stroke and joint limits: {data['feasible']}")
    if args.out:
        from dynsim.plots.platform import plot_platform

        _write_folder(args.out, plot_platform(platform, pose), "platform.png", data, "ik.json")
        lines.append(f"wrote {Path(args.out)}")
    _emit(args, data, lines)
    return 0


def _fk(args: argparse.Namespace) -> int:
    from dynsim.specs.platform import load_platform
    from dynsim.stewart import forward_kinematics

    platform = load_platform(args.name)
    guess = None
    if args.guess_position_m or args.guess_rpy_deg:
        guess = _pose(args.guess_position_m or [0.0] * 3, args.guess_rpy_deg or [0.0] * 3)
    result = forward_kinematics(platform, args.lengths_m, guess)
    data = {"pose": result.pose.tolist(), "iterations": result.iterations,
            "residual_m": result.residual, "condition_number": result.condition,
            "history_m": result.history.tolist()}
    p = result.pose
    lines = [f"position [mm]: {p[0] * 1e3:.4f} {p[1] * 1e3:.4f} {p[2] * 1e3:.4f}",
             "rpy [deg]: " + " ".join(f"{v:.5f}" for v in np.degrees(p[3:])),
             f"{result.iterations} Newton iterations, residual {result.residual:.2e} m, "
             f"condition number {result.condition:.3g}"]
    _emit(args, data, lines)
    return 0


def _workspace(args: argparse.Namespace) -> int:
    from dynsim.specs.platform import load_platform
    from dynsim.stewart.requirements import AXES
    from dynsim.stewart.spec_check import check_motion_ranges
    from dynsim.stewart.workspace import constant_orientation_workspace, reachable_ranges

    check_out(args.out)
    platform = load_platform(args.name)
    if platform.stroke is None and platform.base_joint_limit is None \
            and platform.platform_joint_limit is None:
        raise DynsimError(f"{platform.name}: no stroke or joint limits, the workspace is "
                          "unbounded")
    ws = constant_orientation_workspace(platform, np.radians(args.rpy_deg),
                                        resolution=args.resolution)
    ranges = reachable_ranges(platform)
    if not ws.mask.any():
        rpy = " ".join(f"{v:g}" for v in args.rpy_deg)
        raise DynsimError(f"--rpy-deg {rpy}: {platform.name} reaches no position at this "
                          "orientation (the constant-orientation workspace is empty); expected "
                          "roll, pitch, yaw within " + ", ".join(
                              f"[{lo:.1f}, {hi:.1f}]" for lo, hi in np.degrees(ranges[3:]))
                          + " deg")
    checks = []
    if platform.requirements is not None and platform.requirements.motion_range is not None:
        checks = [c.display() for c in check_motion_ranges(platform)]
    data = {"volume_m3": ws.volume, "touches_grid_bounds": ws.touches_bounds,
            "reachable_ranges": dict(zip(AXES, ranges.tolist(), strict=True)),
            "spec_check": checks}
    lines = [f"constant-orientation workspace volume {ws.volume * 1e3:.3f} L "
             f"({ws.mask.sum()} of {ws.mask.size} grid points)"]
    for axis, (lo, hi) in zip(AXES, ranges, strict=True):
        scale, unit = (1e3, "mm") if axis in AXES[:3] else (180 / np.pi, "deg")
        lines.append(f"{axis:>5}: [{lo * scale:9.3f}, {hi * scale:9.3f}] {unit}")
    if checks:
        lines.append("requirement check (ranges from home, one axis at a time):")
    for c in checks:
        lines.append(f"{c['axis']:>5}: required ±{c['required']:.1f} {c['unit']}, margin "
                     f"{c['margin']:+.2f} {c['unit']}: {'PASS' if c['passed'] else 'FAIL'}")
    if args.out:
        from dynsim.plots.platform import plot_workspace_sections

        _write_folder(args.out, plot_workspace_sections(ws), "workspace_sections.png", data,
                      "workspace.json")
        lines.append(f"wrote {Path(args.out)}")
    _emit(args, data, lines)
    return 0


def _envelope(args: argparse.Namespace) -> int:
    from dynsim.plots.platform import plot_envelope
    from dynsim.specs.platform import load_platform
    from dynsim.stewart.envelope import REGIMES, vibration_envelope
    from dynsim.stewart.requirements import AXES

    check_out(args.out)
    platform = load_platform(args.name)
    env = vibration_envelope(platform, payload=_payload(args))
    data = {"frequencies_Hz": env.frequencies.tolist(),
            "velocity_limit_peak_m_s": env.velocity_limit,
            "force_limit_N": env.force_limit, "payload": args.payload,
            "axes": {axis: {"amplitude": env.amplitude[j].tolist(),
                            "unit": "m" if j < 3 else "rad",
                            "limited_by": env.regime_names(axis)}
                     for j, axis in enumerate(AXES)}}
    _write_folder(args.out, plot_envelope(env, platform.requirements), "envelope.png", data,
                  "envelope.json")
    lines = []
    for j, axis in enumerate(AXES):
        counts = {name: int((env.regime[j] == k).sum()) for k, name in enumerate(REGIMES)}
        k = int(np.argmax(env.acceleration[j]))
        unit = "m/s²" if j < 3 else "rad/s²"
        lines.append(f"{axis:>5}: peak acceleration {env.acceleration[j, k]:.4g} {unit} at "
                     f"{env.frequencies[k]:.3g} Hz; limited by "
                     + ", ".join(f"{n} at {c} of {len(env.frequencies)} frequencies"
                                 for n, c in counts.items() if c))
    lines.append(f"wrote {Path(args.out)}")
    _emit(args, data, lines)
    return 0


def _spec(args: argparse.Namespace) -> int:
    from dynsim.cli._common import print_table
    from dynsim.specs.platform import load_platform
    from dynsim.stewart.spec_sheet import spec_sheet

    platform = load_platform(args.name)
    rows = spec_sheet(platform, payload=_payload(args))
    if args.json:
        print_json([r.as_dict() for r in rows])
        return 0
    print_table(("axis", "quantity", "unit", "required", "available", "result"),
                [(r.axis, r.quantity, r.unit, f"{r.required:.4g}", f"{r.available:.4g}",
                  "PASS" if r.passed else "FAIL") for r in rows])
    failed = sum(not r.passed for r in rows)
    print(f"{len(rows) - failed} of {len(rows)} requirements met (payload: {args.payload})")
    return 0


def _stiffness(args: argparse.Namespace) -> int:
    from dynsim.specs.platform import load_platform
    from dynsim.stewart.modes import stiffness
    from dynsim.stewart.requirements import AXES

    platform = load_platform(args.name)
    result = stiffness(platform, _pose(args.position_m, args.rpy_deg), _payload(args))
    data = {"platform": platform.name, "payload": args.payload, **result.as_dict()}
    lines = [f"{platform.name}: stiffness at pose {np.round(result.pose, 6).tolist()} "
             "(about the platform origin, base axes; N/m, N/rad, N·m/rad)",
             "        " + "".join(f"{a:>12}" for a in AXES)]
    lines += [f"{a:>7} " + "".join(f"{v:12.4g}" for v in row)
              for a, row in zip(AXES, result.stiffness_matrix, strict=True)]
    if result.natural_frequencies is None:
        lines.append("no mass properties: no natural frequencies")
    else:
        lines.append(f"natural frequencies [Hz] (payload {args.payload}):")
        lines += [f"  mode {k + 1}: {f:9.3f} Hz  ({axis})" for k, (f, axis) in enumerate(
            zip(result.natural_frequencies, result.dominant_axes(), strict=True))]
    _emit(args, data, lines)
    return 0


def _compare(args: argparse.Namespace) -> int:
    import sys

    from dynsim.cli._common import print_table
    from dynsim.platforms.compare import compare_platforms, criterion_key
    from dynsim.platforms.report import write_comparison
    from dynsim.specs.requirements import load_requirements

    check_out(args.out)  # bad input first: nothing is computed for an unwritable --out
    sheet = load_requirements(args.sheet)
    criterion_key(args.criterion)  # a bad criterion fails before the work

    def progress(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    result = compare_platforms(sheet, args.platforms, args.criterion, args.workers,
                               args.scheduler, progress=progress)
    out = write_comparison(result, args.out, plots=not args.no_plots)
    if args.json:
        print_json(result.as_dict())
        return 0
    print(f"sheet {sheet.name!r} (payload {sheet.payload_name}), criterion "
          f"{args.criterion}, {len(result.rows)} platforms")
    print_table(["rank", "platform", "feasible", "min margin", "first mode [Hz]",
                 "peak force [kN]", "failing", "worst line"],
                [[r["rank"], r["name"], "yes" if r["feasible"] else "no",
                  _percent(r["margins"]["min"]), r["metrics"].get("first_mode_Hz"),
                  None if r["metrics"].get("peak_force_N") is None
                  else r["metrics"]["peak_force_N"] / 1e3, len(r["reasons"]),
                  _short(r["reasons"][0]) if r["reasons"] else ""] for r in result.rows])
    for r in result.rows:
        for w in r["warnings"]:
            print(f"warning: {r['name']}: {w}")
    best = result.best
    print(f"\nmost suitable: {best.name}" if best else "\nno platform meets every line")
    print(f"report: {Path(out) / 'report.md'}")
    return 0


def _percent(value: float | None) -> str:
    return "-" if value is None else f"{value:+.1%}"


def _short(text: str, width: int = 70) -> str:
    return text if len(text) <= width else text[:width - 3] + "..."


def _bounds(args: argparse.Namespace) -> dict[str, object]:
    from dynsim.platforms.design import load_bounds

    out: dict[str, object] = load_bounds(args.bounds_file) if args.bounds_file else {}
    for item in args.bounds:
        name, sep, value = item.partition("=")
        parts = value.split(":")
        try:
            numbers = [float(v) for v in parts]
        except ValueError:
            numbers = []
        if not sep or not name or len(numbers) not in (1, 2):
            raise DynsimError(f"--bounds {item!r}: expected NAME=LO:HI or NAME=VALUE")
        out[name.strip()] = numbers[0] if len(numbers) == 1 else numbers
    return out


def _design(args: argparse.Namespace) -> int:
    import sys

    from dynsim.platforms.design import OBJECTIVES, design, write_design

    if args.objective not in OBJECTIVES:
        raise DynsimError(f"--objective: expected one of {', '.join(OBJECTIVES)}, got "
                          f"{args.objective!r}")
    for name in ("popsize", "maxiter"):
        if getattr(args, name) < 1:
            raise DynsimError(f"--{name} must be >= 1")
    if args.polish < 0:
        raise DynsimError("--polish must be >= 0")
    check_out(args.out)  # bad input first: nothing is computed for an unwritable --out

    def progress(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    result = design(args.family, args.sheet, args.objective, _bounds(args), args.template,
                    args.seed, args.popsize, args.maxiter, args.polish, args.workers,
                    args.scheduler, progress=progress)
    out = write_design(result, args.out, plots=not args.no_plots)
    summary = {k: v for k, v in result.as_dict().items() if k != "assessment"}
    summary["reasons"] = result.assessment.reasons
    if args.json:
        print_json(summary)
        return 0
    value = "—" if result.best.objective is None else f"{result.best.objective:.6g}"
    print(f"{result.family} for {result.sheet.name}: {OBJECTIVES[result.objective][1]} "
          f"{value}; the full check "
          f"{'passes' if result.feasible else 'FAILS'}")
    for name, value in result.variables.items():
        print(f"  {name:>24} = {value:.6g}")
    for reason in result.assessment.reasons:
        print(f"  failing: {reason}")
    print(f"{len(result.history)} designs evaluated in {result.seconds:.1f} s; "
          f"front of {len(result.front())}; wrote {out}")
    return 0
