"""Platform comparison and design benchmark: candidates per second, 1 and 2 workers.

Run: ``python benchmarks/bench_platform_compare.py [--quick]``. Prints

* ``platform compare``: candidates assessed per second in full (envelope, corners, modes,
  Pinocchio cross-check), in-process and on a 2-process Dask LocalCluster (cluster start-up
  reported apart);
* the design search's fast assessment: designs per second, in-process and on 2 workers;
* each family's default search (``dynsim platform design FAMILY vibration_table1``): time
  to its answer, designs evaluated, the answer's objective and whether the full check
  passes, on 1 and on 2 workers (``--quick``: 2 workers only, a third of the budget).
"""

from __future__ import annotations

import sys
import time

from _timing import best_of

import dynsim
from dynsim.platforms.compare import compare_platforms
from dynsim.platforms.design import design, evaluate_design
from dynsim.platforms.executor import Executor
from dynsim.specs.platform import available_platforms
from dynsim.specs.requirements import load_requirements
from dynsim.stewart.assessment import assess
from dynsim.stewart.families import FAMILIES


def _jobs(n: int) -> list[tuple]:
    """n hexapod designs spread over the family's bounds."""
    fam = FAMILIES["hexapod"]
    sheet = load_requirements("vibration_table1")
    template = dynsim.load_platform("vibration_simulator")
    jobs = []
    for k in range(n):
        t = (k + 0.5) / n
        values = tuple(v.lower + ((t * (i + 1)) % 1.0) * (v.upper - v.lower)
                       for i, v in enumerate(fam.variables))
        jobs.append(("hexapod", template, sheet, values, "force"))
    return jobs


def main(quick: bool = False) -> None:
    sheet = load_requirements("vibration_table1")
    platforms = [dynsim.load_platform(n) for n in available_platforms()]
    assess(platforms[0], sheet)  # warm the caches (URDF, Pinocchio model)
    t1 = best_of(lambda: compare_platforms(sheet, platforms, workers=1), 1)
    print(f"platform compare, {len(platforms)} candidates, in-process: {t1:6.2f} s "
          f"= {len(platforms) / t1:.2f} candidates/s")
    start = time.perf_counter()
    with Executor(2) as ex:
        up = time.perf_counter() - start
        ex.map(abs, [1, 2])  # workers ready
        t2 = best_of(lambda: compare_platforms(sheet, platforms, client=ex.client), 1)
        jobs = _jobs(40)
        ex.map(evaluate_design, jobs[:4])  # workers import dynsim
        d2 = best_of(lambda: ex.map(evaluate_design, jobs), 1)
    print(f"platform compare, {len(platforms)} candidates, 2 workers:  {t2:6.2f} s "
          f"= {len(platforms) / t2:.2f} candidates/s (LocalCluster start-up {up:.1f} s)")
    d1 = best_of(lambda: [evaluate_design(j) for j in jobs], 1)
    print(f"design search, fast assessment, in-process: {len(jobs) / d1:6.1f} designs/s")
    print(f"design search, fast assessment, 2 workers:  {len(jobs) / d2:6.1f} designs/s")
    workers = (2,) if quick else (1, 2)
    budget = {"popsize": 5, "maxiter": 3, "polish": 40} if quick else {}
    for name in FAMILIES:
        for w in workers:
            start = time.perf_counter()
            result = design(name, sheet, workers=w, seed=0, **budget)
            took = time.perf_counter() - start
            print(f"design {name:>10}, {w} worker(s): {took:6.1f} s to the answer, "
                  f"{len(result.history)} designs ({len(result.history) / took:.1f}/s), "
                  f"peak force {result.best.objective:.5g} N, full check "
                  f"{'passes' if result.feasible else 'FAILS'}")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
