"""dynsim sweep SWEEP.yaml --out DIR: every robot on every combination of task variations.

SWEEP.yaml names a task, the robots (default: the catalog) and the task fields to vary;
every combination runs for every robot, on a local Dask cluster of worker processes
(--workers N, default one per CPU) or on a running one (--scheduler ADDRESS).
DIR receives results.csv and results.parquet (one row per combination and robot: the
varied values, the robot and every ranking field; a row that failed says why in its
error column), summary.png, sweep.json and rows.jsonl; a rerun into DIR skips the rows
already done.
"""

from __future__ import annotations

import argparse
import sys


def register(sub: argparse._SubParsersAction) -> None:
    """Add the ``sweep`` subcommand."""
    p = sub.add_parser("sweep", help="rank robots over a product of task variations (Dask)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", metavar="SWEEP.yaml", help="the sweep file")
    p.add_argument("--out", metavar="DIR", required=True,
                   help="output folder (a rerun into it resumes)")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, metavar="N",
                       help="worker processes of the local cluster (default: one per CPU; "
                       "0: in this process, without Dask)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run on an existing Dask cluster, e.g. tcp://127.0.0.1:8786")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=_sweep)


def _sweep(args: argparse.Namespace) -> int:
    from dynsim.errors import DynsimError
    from dynsim.sweep import load_sweep, sweep

    if args.workers is not None and args.workers < 0:
        raise DynsimError(f"--workers: expected a number >= 0, got {args.workers}")
    spec = load_sweep(args.spec)
    result = sweep(spec, workers=args.workers, scheduler=args.scheduler, out=args.out,
                   progress=not args.quiet)
    errors = result.errors
    print(f"{len(result.rows)} rows ({result.computed} computed, "
          f"{len(result.rows) - result.computed} already done), {len(errors)} with errors: "
          f"{result.out}")
    for row in errors[:5]:
        print(f"  {row['robot']}: {row['error']}", file=sys.stderr)
    return 0
