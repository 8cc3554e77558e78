"""The main job's speed targets (fast-evaluation issue), in a unit of work measured in the same run.

Run: python benchmarks/bench_evaluation.py [--repeat 5] [--no-cli]

The unit is the time of a Python loop of 10,000 ``pin.rnea`` calls on the UR5 (random
states), measured in this run, so the figures of different machines compare: each line
gives seconds and "units" (seconds / unit). Targets, on the 2-core machine the issue was
measured on:

* ``compare`` of the whole catalog on the default task, each robot at its fixed base,
  compute only: <= 0.6 s (CPU time, best of --repeat, models loaded beforehand);
* one evaluation of a 6-DOF arm (UR5) at a given base: <= 30 ms (a new base each run, so
  nothing that depends on the base is reused);
* ``dynsim compare`` with every output (figures, report, CSVs), a fresh process: <= 4 s
  wall;
* hand Newton–Euler / the ``pin.rnea`` loop per sample at T = 10,000: <= 0.5, and per
  sample at T = 100,000 no more than 1.2 × that at 10,000;
* the report's figures, built and written in this one process: well under half of the
  0.34–0.40 s per figure measured before (the CLI adds processes on idle cores).

CPU times count this process only; the wall time of the CLI depends on how busy the
machine is (the load average is printed).
"""

from __future__ import annotations

import argparse
import itertools
import os
import shutil
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
from _timing import best_cpu, rnea_loop, rnea_unit

import dynsim
from dynsim.catalog import catalog
from dynsim.evaluation.compare import compare
from dynsim.evaluation.metrics import evaluate
from dynsim.evaluation.report import write_report


def placements(base: np.ndarray):
    """Bases 0.1 mm apart along x, each a new array: what depends on the base (the path in
    its frame, the IK, the collision scene) is computed for each, as in a placement search."""
    for k in itertools.count():
        moved = base.copy()
        moved[0, 3] += 1e-4 * k
        yield moved


def line(label: str, seconds: float, unit: Callable[[], float], target: str) -> str:
    """One result, in seconds and in the unit measured again now (``unit()``): this machine's
    speed drifts by tens of percent over a minute, so each ratio takes its own unit."""
    now = unit()
    text = f"{label:58s} {seconds:9.4f} s {seconds / now:6.2f} units of {now * 1e3:5.2f} ms"
    return f"{text}   target {target}" if target else text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs")
    parser.add_argument("--no-cli", action="store_true", help="skip the `dynsim compare` run")
    args = parser.parse_args()
    ur5 = dynsim.load_robot("ur5")
    unit = rnea_unit(args.repeat)
    start = unit()

    print(f"pinocchio {pin.__version__}, numpy {np.__version__}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}; best of {args.repeat}")
    print(f"unit: loop of 10,000 pin.rnea calls (UR5) = {start * 1e3:.2f} ms now (each line "
          "below takes the unit measured again right after it)\n")

    task = dynsim.load_task("default")
    robots = [dynsim.load_robot(name) for name in catalog()]
    for robot in robots:
        robot.pinocchio  # noqa: B018  (load the models outside the timings)
    compare(task, robots, place=False)
    t_compare = best_cpu(lambda: compare(task, robots, place=False), args.repeat)
    print(line(f"compare, {len(robots)} robots, default task, compute (CPU)", t_compare, unit,
               "<= 0.6 s"))

    bases = placements(task.base_for("ur5"))
    t_eval = best_cpu(lambda: evaluate(ur5, task, base=next(bases)), args.repeat)
    print(line("one evaluation, UR5 at a new base (CPU)", t_eval, unit, "<= 0.030 s"))
    for label, options in (("without the time-optimal timing", {"optimal": False}),
                           ("without the collision check", {"collisions": False}),
                           ("kinematics and dynamics only",
                            {"optimal": False, "collisions": False})):
        t_part = best_cpu(lambda o=options: evaluate(ur5, task, base=next(bases), **o),
                          args.repeat)
        print(line(f"  the same, {label}", t_part, unit, ""))

    for name in ("ur5", "puma560", "panda"):
        robot = ur5 if name == "ur5" else next(r for r in robots if r.name == name)
        ratios = []
        for samples in (10_000, 100_000):
            ref, (q, qd, qdd) = rnea_loop(robot, samples)
            t_loop = best_cpu(ref, max(1, args.repeat // (samples // 10_000)))
            t_hand = best_cpu(lambda r=robot, q=q, qd=qd, qdd=qdd: r.inverse_dynamics(q, qd, qdd),
                              args.repeat)
            ratios.append((t_hand, t_loop, samples))
        (h10, l10, _), (h100, _, _) = ratios
        print(line(f"hand Newton–Euler, {name}, T = 10,000 (CPU)", h10, unit,
                   f"<= 0.5 × pin.rnea loop: {h10 / l10:.2f}"))
        print(f"{'':58s} per sample at T = 100,000: {h100 / 10 / h10:.2f} × at 10,000   "
              "target <= 1.2")

    result = compare(task, robots, place=False)
    with tempfile.TemporaryDirectory() as folder:
        t_plain = best_cpu(lambda: write_report(result, Path(folder) / "a", plots=False), 3)
        t_plots = best_cpu(lambda: write_report(result, Path(folder) / "b", plots=True, workers=1),
                           3)
        figures = len(list((Path(folder) / "b").rglob("*.png")))
    print(line(f"figures of the report, one process, per figure ({figures}) (CPU)",
               (t_plots - t_plain) / figures, unit, "well under half of 0.34–0.40 s"))

    if args.no_cli:
        print(f"\nunit at the end: {unit() * 1e3:.2f} ms")
        return
    for extra, label, target in (
            (["--fixed-base"], "fixed bases", "<= 4 s"),
            ([], "each robot at its best placement (the default)", "<= 15 s without figures")):
        out = Path(tempfile.mkdtemp()) / "out"
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [str(Path(dynsim.__file__).resolve().parents[1])] + sys.path))
        began = time.perf_counter()
        subprocess.run([sys.executable, "-m", "dynsim", "compare", "--out", str(out), *extra],
                       check=True, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        wall = time.perf_counter() - began
        figures = len(list(out.rglob("*.png")))
        shutil.rmtree(out.parent, ignore_errors=True)
        print(line(f"dynsim compare, {label}, every output ({figures} figures), wall", wall,
                   unit, f"{target} (load average {os.getloadavg()[0]:.1f})"))

    print(f"\nunit at the end: {unit() * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
