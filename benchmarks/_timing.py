"""Shared timing helper for the benchmark scripts (run them as ``python benchmarks/x.py``)."""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable


def best_of(fn: Callable[[], object], repeat: int = 5,
            clock: Callable[[], float] = time.perf_counter) -> float:
    """Smallest time [s] of ``repeat`` calls of ``fn`` on ``clock`` (default: wall time)."""
    times = []
    for _ in range(repeat):
        start = clock()
        fn()
        times.append(clock() - start)
    return min(times)


def task_arguments(doc: str) -> argparse.Namespace:
    """``--task`` (bundled name or .yaml) and ``--repeat`` (best of) from the command line."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--task", default="default", help="bundled task name or .yaml")
    parser.add_argument("--repeat", type=int, default=5, help="best of this many runs")
    return parser.parse_args()


def best_cpu(fn: Callable[[], object], repeat: int) -> float:
    """Smallest CPU time [s] of this process over ``repeat`` calls of ``fn``."""
    return best_of(fn, repeat, time.process_time)


def rnea_loop(robot, samples: int, seed: int = 0):
    """A function running ``pin.rnea`` over ``samples`` random states of ``robot``, and them."""
    import numpy as np
    import pinocchio as pin

    rng = np.random.default_rng(seed)
    q = robot.random_configurations(samples, seed=seed + 1)
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    arm = robot.pinocchio
    model = arm.model_for((0.0, 0.0, -9.81))
    data = model.createData()
    qp, vp, ap = arm.to_pin_q(q), arm.to_pin_v(qd), arm.to_pin_v(qdd)

    def loop():
        for a, b, c in zip(qp, vp, ap, strict=True):
            pin.rnea(model, data, a, b, c)

    return loop, (q, qd, qdd)


def rnea_unit(repeat: int = 5) -> Callable[[], float]:
    """The benchmarks' unit of work: a function measuring, each time it is called, the CPU
    time [s] of a loop of 10,000 ``pin.rnea`` calls on the UR5 (random states), best of
    ``repeat`` (measure it beside each result: this machine's speed drifts)."""
    from dynsim import load_robot

    loop = rnea_loop(load_robot("ur5"), 10_000)[0]
    return lambda: best_cpu(loop, repeat)
