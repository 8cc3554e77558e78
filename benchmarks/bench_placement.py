"""Placement search and sweeps: cost per robot, and a sweep's throughput on 1 and 2 workers.

Run: python benchmarks/bench_placement.py [--rows 200] [--skip-sweep]
Targets (placement/sweep issue): the search costs a few full evaluations per robot and is
never worse than the task's own base; the default `dynsim compare` (all catalog robots,
each at its best placement) stays under ~15 s without plots on a 2-core machine; a
200-row sweep runs >= 1.7x faster on 2 local workers than on 1 when the second core is
free (the machine's load is printed: other processes share the cores).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import dynsim
from dynsim.catalog import catalog
from dynsim.evaluation.metrics import evaluate
from dynsim.evaluation.placement import search_placement
from dynsim.evaluation.ranking import verdict


def placement_per_robot() -> None:
    task = dynsim.load_task("default")
    print(f"placement search on {task.name!r}, region "
          f"{task.placement_for('ur5').describe()}")
    print(f"{'robot':13s} {'evals':>5s} {'screened':>8s} {'CPU s':>6s} {'wall s':>6s} "
          f"{'fixed-base s':>12s} {'placed s':>8s}  verdict")
    cpu_all = wall_all = fixed_cpu = 0.0
    for name in catalog():
        robot = dynsim.load_robot(name)
        c0 = time.process_time()
        fixed = evaluate(robot, task)
        fixed_cpu += time.process_time() - c0
        c1, w1 = time.process_time(), time.perf_counter()
        found = search_placement(robot, task)
        cpu, wall = time.process_time() - c1, time.perf_counter() - w1
        cpu_all, wall_all = cpu_all + cpu, wall_all + wall
        ev = found.evaluation

        def fmt(x):
            return "-" if x is None else f"{x:.3f}"

        print(f"{name:13s} {len(found.trials):5d} {found.screened:8d} {cpu:6.2f} {wall:6.2f} "
              f"{fmt(fixed.min_cycle_time_s):>12s} {fmt(ev.min_cycle_time_s):>8s}  "
              f"{verdict(ev.to_dict())}")
    print(f"total: search {cpu_all:.2f} s CPU ({wall_all:.2f} s wall); the fixed-base "
          f"evaluations alone {fixed_cpu:.2f} s CPU")

    c0, w0 = time.process_time(), time.perf_counter()
    dynsim.compare(task)
    print(f"\ndynsim.compare (default task, every robot placed): {time.process_time() - c0:.2f}"
          f" s CPU, {time.perf_counter() - w0:.2f} s wall   target < ~15 s")


def sweep_throughput(rows: int) -> None:
    robots = ["ur10", "ur5"]
    per_robot = rows // len(robots)
    side = int(np.ceil(np.sqrt(per_robot)))
    spec = {"task": "default", "robots": robots, "place": False,
            "vary": {"payload_kg": [float(v) for v in np.linspace(0.5, 4.0, side)],
                     "speed_m_s": [float(v) for v in np.linspace(0.4, 1.0,
                                                                 int(np.ceil(per_robot / side)))]}}
    count = len(robots) * side * int(np.ceil(per_robot / side))
    print(f"\nsweep: {count} rows (fixed base), load average before: "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    times = {}
    results = {}
    for workers in (1, 2):
        start = time.perf_counter()
        results[workers] = dynsim.sweep(spec, workers=workers)
        times[workers] = time.perf_counter() - start
        print(f"  {workers} worker(s): {times[workers]:6.1f} s wall, "
              f"{count / times[workers]:5.2f} rows/s (cluster start-up included)")
    same = results[1].rows == results[2].rows
    print(f"  throughput ratio 2 vs 1 workers: {times[1] / times[2]:.2f}   target >= 1.7 with a "
          f"free second core; rows identical: {same}; load average after: "
          f"{', '.join(f'{x:.2f}' for x in os.getloadavg())}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=200)
    parser.add_argument("--skip-sweep", action="store_true")
    args = parser.parse_args()
    placement_per_robot()
    if not args.skip_sweep:
        sweep_throughput(args.rows)


if __name__ == "__main__":
    main()
