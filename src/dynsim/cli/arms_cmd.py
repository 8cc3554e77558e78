"""``dynsim robots``, ``dynsim check`` and ``dynsim compile``: the serial-arm commands."""

from __future__ import annotations

import argparse
import sys

from dynsim.cli._common import add_catalog_option, int_range, print_json, print_table

#: Most random states ``dynsim check`` draws per case (a 7-DOF arm: ~9 kB and 0.3 ms each).
MAX_CHECK_SAMPLES = 10_000


def register(sub: argparse._SubParsersAction) -> None:
    """Add the serial-arm subcommands."""
    p = sub.add_parser("robots", help="list the catalog robots",
                       description="List the catalog robots (the bundled ones and those of a "
                       "user catalog): degrees of freedom, reach, rated payload, source.")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_catalog_option(p)
    p.set_defaults(func=_robots)

    p = sub.add_parser("check", help="cross-check the hand path against Pinocchio",
                       description="Cross-check dynsim's hand-written kinematics and dynamics "
                       "against Pinocchio on random states; exit status 1 if any error "
                       "exceeds 1e-9.")
    p.add_argument("robot", nargs="?", help="catalog name, arm .yaml or .urdf")
    p.add_argument("--all", action="store_true", help="every catalog robot")
    p.add_argument("--samples", type=int_range(1, MAX_CHECK_SAMPLES), default=50,
                   help=f"random states per case (50; at most {MAX_CHECK_SAMPLES:,})")
    p.add_argument("--seed", type=int_range(0, 2**32 - 1), default=0,
                   help="seed of the random states (0)")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_catalog_option(p)
    p.set_defaults(func=_check)

    p = sub.add_parser("compile", help="compile an arm spec (.yaml) to URDF",
                       description="Compile an arm spec (.yaml) to URDF with the dh_arm xacro "
                       "macro. An existing output file is overwritten only if it is a URDF "
                       "dynsim wrote and nobody edited since, or with --force.")
    p.add_argument("spec", help="arm spec .yaml")
    p.add_argument("-o", "--output", required=True, help="URDF file to write")
    p.add_argument("--force", action="store_true",
                   help="overwrite the output file even if dynsim did not write it")
    p.set_defaults(func=_compile)


def _robots(args: argparse.Namespace) -> int:
    from dynsim.catalog import catalog
    from dynsim.serial.robot import load_robot

    rows = []
    for name in catalog():
        r = load_robot(name)
        rows.append({"name": name, "dof": r.dof, "reach_m": r.reach_m,
                     "payload_kg": r.payload_kg, "urdf": str(r.urdf_path),
                     "source": r.sources[0] if r.sources else ""})
    if args.json:
        print_json(rows)
    else:
        print_table(["robot", "dof", "reach [m]", "payload [kg]", "source"],
                    [[x["name"], x["dof"], x["reach_m"], x["payload_kg"], x["source"][:70]]
                     for x in rows])
    return 0


def _check(args: argparse.Namespace) -> int:
    from dynsim.catalog import catalog
    from dynsim.errors import DynsimError
    from dynsim.serial.crosscheck import cross_check
    from dynsim.serial.robot import load_robot

    if args.all == bool(args.robot):
        raise DynsimError("check: give a ROBOT or --all (not both)")
    names = list(catalog()) if args.all else [args.robot]
    reports = []
    for k, name in enumerate(names, 1):
        if len(names) > 1 and not args.json:
            print(f"[{k}/{len(names)}] {name} ...", file=sys.stderr, flush=True)
        reports.append(cross_check(load_robot(name), samples=args.samples, seed=args.seed))
    if args.json:
        print_json({"robots": [r.to_dict() for r in reports]})
    else:
        print_table(["robot", "FK err", "J err", "tau abs [N·m]", "tau rel", "M rel", "pass"],
                    [[r.robot, r.fk_max_error, r.jacobian_max_error, r.tau_max_abs_error,
                      r.tau_max_rel_error, r.mass_matrix_max_rel_error,
                      "yes" if r.passed else "NO"] for r in reports])
    return 0 if all(r.passed for r in reports) else 1


def _compile(args: argparse.Namespace) -> int:
    from dynsim.specs.arm import compile_arm

    out = compile_arm(args.spec, args.output, force=args.force)
    print(out)
    return 0
