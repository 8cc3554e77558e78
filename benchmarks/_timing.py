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
