"""Planning the default task for every catalog robot, and the torques of each planned motion.

Run: python benchmarks/bench_plan.py [--task default] [--repeat 5]
Per robot (best of --repeat, same process): seconds for ``plan`` and per 1,000 samples, the
share of it spent in inverse kinematics (``follow_path`` timed on its own, so the share is
only as steady as the two timings; arms without a closed form try IK branches in turn and
the failed ones count here), then the hand Newton–Euler and Pinocchio RNEA times for the
planned motion and their ratio. Robots that cannot reach the task are reported with the
time they fail after and the error.
"""

from __future__ import annotations

import time

from _timing import task_arguments

from dynsim import UnreachableError, load_robot, load_task
from dynsim.catalog import catalog
from dynsim.motion.cartesian import cartesian_path
from dynsim.motion.plan import follow_path, plan


def best_of(fn, repeat: int) -> tuple[float, object]:
    """(best wall time [s], last result) of ``repeat`` calls."""
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def bench_robot(name: str, task, repeat: int) -> str:
    robot = load_robot(name)
    robot.pinocchio  # noqa: B018  (load the model outside the timings)
    t0 = time.perf_counter()
    try:
        t_plan, motion = best_of(lambda: plan(robot, task), repeat)
    except UnreachableError as err:  # raised by the first call: its time is the failure's
        return f"{name:12s} unreachable after {time.perf_counter() - t0:6.3f} s: {err}"
    path = cartesian_path(task).in_frame(task.base_for(name))
    t_ik, _ = best_of(lambda: follow_path(robot, path.poses, path.t), repeat)
    state = (motion.q, motion.qd, motion.qdd)
    kw = {"gravity": motion.gravity, "payload": motion.payload}
    t_hand, _ = best_of(lambda: robot.inverse_dynamics(*state, **kw), repeat)
    t_pin, _ = best_of(lambda: robot.inverse_dynamics(*state, backend="pinocchio", **kw), repeat)
    per_k = 1000.0 / len(motion.t)
    return (f"{name:12s} {len(motion.t):7d} {t_plan:9.3f} {t_plan * per_k:10.3f} "
            f"{100 * min(t_ik / t_plan, 1.0):6.0f}% {t_hand * 1e3:10.2f} {t_pin * 1e3:10.2f} "
            f"{t_hand / t_pin:9.2f}")


def main() -> None:
    args = task_arguments(__doc__)
    task = load_task(args.task)
    print(f"task {task.name!r}, best of {args.repeat}")
    print(f"{'robot':12s} {'samples':>7s} {'plan [s]':>9s} {'s/1000 smp':>10s} {'IK':>7s} "
          f"{'hand [ms]':>10s} {'pin [ms]':>10s} {'hand/pin':>9s}")
    for name in catalog():
        print(bench_robot(name, task, args.repeat), flush=True)


if __name__ == "__main__":
    main()
