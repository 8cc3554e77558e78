"""Time-optimal timing (TOPP-RA) of every catalog robot that can do the task, same process.

Run: python benchmarks/bench_time_optimal.py [--task default] [--repeat 5]
Per robot (best of --repeat, the motion planned once outside the timing): ms for
``time_optimal`` (with its verification by both backends) and the same as a multiple of a
unit of work measured in this run, a loop of 10,000 ``pin.rnea`` calls on the UR5; the
segments, friction iterations and tightenings; the time-optimal and the uniformly scaled
cycle times; the worst limit ratio by each backend; and TOPP-RA's two passes alone on the
rows of each robot's segments (dynsim's compiled passes, ``passes ms``) against toppra's
on the same rows (``toppra ms``, if installed: the test extra has it). Also the one-time
cost per process of importing numba and loading the compiled passes from numba's cache.
Target (issue "Right answers"): the whole catalog's time-optimal timing adds well under a
second to ``compare``.
"""

from __future__ import annotations

import time

import numpy as np
from _timing import best_of, rnea_unit, task_arguments

from dynsim import load_robot, load_task
from dynsim.catalog import catalog
from dynsim.evaluation import _topp
from dynsim.evaluation.metrics import evaluate
from dynsim.evaluation.time_optimal import time_optimal


def segment_problems(robot, motion) -> list[tuple]:
    """(a, b, c, x bounds, r) of each segment's first TOPP-RA solve (friction taken as 0)."""
    dyn = _topp.PathDynamics(robot, motion, True, 1.0)
    grids = _topp.path_grids(motion)
    problems = []
    for grid, co in zip(grids, dyn.coefficients(grids), strict=True):
        dq = grid.points[1]
        zero = np.zeros_like(co.v)
        problems.append(_topp.stage_problem(grid, co, (zero, zero), np.tile(dyn.torque,
                        (len(dq), 1)), np.tile(dyn.speed, (len(dq), 1)), dq))
    return problems


def main() -> None:
    args = task_arguments(__doc__)
    task = load_task(args.task)
    start = time.perf_counter()
    from dynsim.evaluation._reachability import parameterize, toppra_parameterize  # numba

    r = np.linspace(0.0, 1.0, 3)
    parameterize(np.ones((3, 1)), np.zeros((3, 1)), np.zeros((3, 1)),
                 np.column_stack([np.zeros(3), np.ones(3)]), r)  # loads the compiled passes
    t_import = time.perf_counter() - start
    try:
        import toppra  # noqa: F401
    except ImportError:
        toppra = None
    unit = rnea_unit()()
    print(f"task {task.name!r}, best of {args.repeat}; unit = 10,000 pin.rnea calls = "
          f"{unit * 1e3:.1f} ms; numba and the compiled passes loaded in "
          f"{t_import * 1e3:.0f} ms (once per process)")
    print(f"{'robot':13s} {'ms':>7s} {'/unit':>6s} {'segs':>4s} {'fric':>4s} {'tight':>5s} "
          f"{'optimal s':>9s} {'scaled s':>9s} {'hand ratio-1':>12s} {'pin ratio-1':>12s}  "
          f"{'passes ms':>9s} {'toppra ms':>9s}  binding")
    passes_total = toppra_total = 0.0
    total = 0.0
    for name in catalog():
        robot = load_robot(name)
        robot.pinocchio  # noqa: B018  (load the model outside the timings)
        ev = evaluate(robot, task, crosscheck=False)
        if ev.motion is None:
            print(f"{name:13s} unreachable: {ev.reasons[0].message}")
            continue
        result = time_optimal(robot, ev.motion, motor=True)
        seconds = best_of(lambda r=robot, m=ev.motion: time_optimal(r, m, motor=True),
                          args.repeat)
        total += seconds
        segments = len(np.unique(ev.motion.segment[ev.motion.segment >= 0]))
        if result is None:
            print(f"{name:13s} {seconds * 1e3:7.1f} {seconds / unit:6.2f} {segments:4d}  no "
                  f"traversal ({ev.reasons[0].message})")
            continue
        ratio = result.limit_ratio
        problems = segment_problems(robot, ev.motion)
        passes = best_of(lambda p=problems: [parameterize(*x) for x in p], args.repeat)
        theirs = (best_of(lambda p=problems: [toppra_parameterize(*x) for x in p], args.repeat)
                  if toppra else float("nan"))
        passes_total, toppra_total = passes_total + passes, toppra_total + theirs
        print(f"{name:13s} {seconds * 1e3:7.1f} {seconds / unit:6.2f} {segments:4d} "
              f"{result.friction_iterations:4d} {result.tightenings:5d} "
              f"{result.cycle_time_s:9.4f} {ev.min_cycle_time_s:9.4f} "
              f"{ratio['hand'] - 1:12.1e} {ratio['pinocchio'] - 1:12.1e}  "
              f"{passes * 1e3:9.2f} {theirs * 1e3:9.2f}  {result.binding}")
    print(f"\nall robots: {total * 1e3:.0f} ms ({total / unit:.1f} units), "
          f"+ {t_import * 1e3:.0f} ms once per process; TOPP-RA's passes alone "
          f"{passes_total * 1e3:.1f} ms, toppra's on the same rows {toppra_total * 1e3:.1f} ms "
          f"({toppra_total / passes_total:.0f}×)")


if __name__ == "__main__":
    main()
