"""Time-optimal timing (TOPP-RA) of every catalog robot that can do the task, same process.

Run: python benchmarks/bench_time_optimal.py [--task default] [--repeat 5]
Per robot (best of --repeat, the motion planned once outside the timing): ms for
``time_optimal`` (with its verification by both backends) and the same as a multiple of a
unit of work measured in this run, a loop of 10,000 ``pin.rnea`` calls on the UR5; the
segments, friction iterations and tightenings; the time-optimal and the uniformly scaled
cycle times; the worst limit ratio by each backend. Also the one-time cost of importing
toppra (it imports matplotlib.pyplot). Target (issue "Right answers"): the whole catalog's
time-optimal timing adds well under a second to ``compare``.
"""

from __future__ import annotations

import time

import numpy as np
import pinocchio as pin
from _timing import best_of, task_arguments

from dynsim import load_robot, load_task
from dynsim.catalog import catalog
from dynsim.evaluation.metrics import evaluate
from dynsim.evaluation.time_optimal import time_optimal


def rnea_unit() -> float:
    """Seconds for 10,000 ``pin.rnea`` calls on the UR5 (random states), best of 5."""
    arm = load_robot("ur5").pinocchio
    model = arm.model_for((0.0, 0.0, -9.81))
    data = model.createData()
    rng = np.random.default_rng(0)
    q = arm.to_pin_q(rng.uniform(-np.pi, np.pi, (10_000, 6)))
    v, a = arm.to_pin_v(rng.normal(size=(10_000, 6))), arm.to_pin_v(rng.normal(size=(10_000, 6)))

    def loop():
        for x, y, z in zip(q, v, a, strict=True):
            pin.rnea(model, data, x, y, z)

    return best_of(loop, 5)


def main() -> None:
    args = task_arguments(__doc__)
    task = load_task(args.task)
    start = time.perf_counter()
    import toppra  # noqa: F401  (the one-time import, timed on its own)

    t_import = time.perf_counter() - start
    unit = rnea_unit()
    print(f"task {task.name!r}, best of {args.repeat}; unit = 10,000 pin.rnea calls = "
          f"{unit * 1e3:.1f} ms; import toppra {t_import * 1e3:.0f} ms (once per process)")
    print(f"{'robot':13s} {'ms':>7s} {'/unit':>6s} {'segs':>4s} {'fric':>4s} {'tight':>5s} "
          f"{'optimal s':>9s} {'scaled s':>9s} {'hand ratio-1':>12s} {'pin ratio-1':>12s}  "
          "binding")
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
        print(f"{name:13s} {seconds * 1e3:7.1f} {seconds / unit:6.2f} {segments:4d} "
              f"{result.friction_iterations:4d} {result.tightenings:5d} "
              f"{result.cycle_time_s:9.4f} {ev.min_cycle_time_s:9.4f} "
              f"{ratio['hand'] - 1:12.1e} {ratio['pinocchio'] - 1:12.1e}  {result.binding}")
    print(f"\nall robots: {total * 1e3:.0f} ms ({total / unit:.1f} units), "
          f"+ {t_import * 1e3:.0f} ms import once")


if __name__ == "__main__":
    main()
