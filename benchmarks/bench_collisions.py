"""Collision checking along the default task per robot, and the time to write the 3-D pages.

Run: python benchmarks/bench_collisions.py [--task default] [--repeat 5]
Per catalog robot that can follow the path (best of --repeat, same process): the scene
build (geometry cached per URDF; the allowed-collision matrix sampled once per robot and
payload, so the first build is reported apart), the check of the whole motion and per
1,000 samples (conservative advancement: distances computed out of pairs × samples), the
same motion checked by brute force (every pair at every sample, ``computeDistances``) for
comparison, and the time to write ``animation.html`` with its size.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from _timing import best_of, task_arguments

from dynsim import UnreachableError, load_robot, load_task, plan
from dynsim.catalog import catalog
from dynsim.geometry import collisions
from dynsim.geometry.animation import write_animation


def bench_robot(name: str, task, repeat: int, folder: Path) -> str:
    robot = load_robot(name)
    try:
        motion = plan(robot, task)
    except UnreachableError:
        return f"{name:12s} cannot follow the path"
    t0 = time.perf_counter()
    scene = collisions.collision_scene(robot, motion, task)
    first = time.perf_counter() - t0
    t_scene = best_of(lambda: collisions.collision_scene(robot, motion, task), repeat)
    t_check = best_of(lambda: collisions._sweep(robot, motion, scene), repeat)
    result = collisions._sweep(robot, motion, scene)
    q_pin = robot.pinocchio.to_pin_q(motion.q)
    t_brute = best_of(lambda: [scene.distances(q) for q in q_pin], max(1, repeat // 2))
    page = folder / f"{name}.html"
    t_page = best_of(lambda: write_animation(robot, motion, task, page), max(1, repeat // 2))
    per_k = 1000.0 / len(motion.t)
    state = "clear" if result.collision_free else f"{len(result.contacts)} contact(s)"
    return (f"{name:12s} {len(motion.t):7d} {len(scene.pairs):5d} {first:8.3f} "
            f"{t_scene * 1e3:8.1f} {t_check * 1e3:8.1f} {t_check * per_k * 1e3:8.1f} "
            f"{result.evaluations / (result.pairs * result.samples):6.1%} "
            f"{t_brute * per_k * 1e3:9.1f} {t_page:7.2f} {page.stat().st_size / 1e6:6.1f}  "
            f"{state}, min {result.min_clearance_m * 1e3:.1f} mm")


def main() -> None:
    args = task_arguments(__doc__)
    task, repeat = load_task(args.task), args.repeat
    print(f"task {task.name!r}, {len(task.obstacles)} obstacles, best of {repeat}")
    print(f"{'robot':12s} {'samples':>7s} {'pairs':>5s} {'1st [s]':>8s} {'scene ms':>8s} "
          f"{'check ms':>8s} {'ms/1000':>8s} {'evals':>6s} {'brute/1k':>9s} {'page s':>7s} "
          f"{'MB':>6s}")
    with tempfile.TemporaryDirectory() as tmp:
        for name in catalog():
            print(bench_robot(name, task, repeat, Path(tmp)), flush=True)


if __name__ == "__main__":
    main()
