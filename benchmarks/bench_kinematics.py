"""The kinematics and IK pieces of one evaluation (fast-evaluation issue), in units of this run.

Run: python benchmarks/bench_kinematics.py [--repeat 7] [--compile]

The unit is the one of ``bench_evaluation.py`` (a loop of 10,000 ``pin.rnea`` calls on the
UR5), measured in this run. On the UR5's default-task path at its base (T samples): the
joint frames, J and J̇ of the path's first branch, every closed-form branch at every
sample, the first branch and the first two of ``path_branches``, and one whole evaluation;
then the first branch of ``path_branches`` of arms that take the other IK paths (a
spherical-wrist closed form, 7-DOF redundancy, damped least squares through knots).
CPU times of this process, best of ``--repeat``.

``--compile`` also times, in fresh processes, importing dynsim, loading the UR5 and the
task, its first branch and J̇: with an empty numba cache (every kernel on that way compiled)
and then with that cache (loaded).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import subprocess
import sys
import tempfile

import numpy as np
from _timing import best_cpu, rnea_unit

import dynsim
from dynsim.errors import UnreachableError
from dynsim.evaluation.metrics import evaluate
from dynsim.motion.cartesian import cartesian_path
from dynsim.motion.follow import path_branches
from dynsim.motion.redundant import redundant_branches
from dynsim.serial import kinematics

#: Arms timed on the first branch besides the UR5, and how their IK goes.
OTHERS = {"puma560": "closed form, spherical wrist", "panda": "7-DOF, redundant_branches",
          "xarm7": "7-DOF, redundant_branches",
          "stanford_arm": "prismatic joint, knots"}

FIRST_CALL = ("import time; s = time.perf_counter(); import dynsim; "
              "from dynsim.motion.cartesian import cartesian_path; "
              "from dynsim.motion.follow import path_branches; "
              "r = dynsim.load_robot('ur5'); t = dynsim.load_task('default'); "
              "p = cartesian_path(t).in_frame(t.base_for('ur5')); "
              "q = next(path_branches(r, p.poses, p.t)); r.state(q).jacobian_dot(q); "
              "print(time.perf_counter() - s)")


def first_call_seconds(cache: str) -> float:
    """Wall time [s] of a fresh process's first UR5 branch and J̇ (imports, loading, numba)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], env=env, check=True,
                         capture_output=True, text=True).stdout
    return float(out.split()[-1])


def first(branches) -> None:
    """The first joint path of ``branches()``, or nothing if the path is out of reach."""
    with contextlib.suppress(UnreachableError):
        next(branches())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7, help="best of this many runs")
    parser.add_argument("--compile", action="store_true", help="time numba's first call")
    args = parser.parse_args()
    ur5 = dynsim.load_robot("ur5")
    unit = rnea_unit(args.repeat)
    print(f"unit: loop of 10,000 pin.rnea calls (UR5) = {unit() * 1e3:.2f} ms now, measured "
          f"again beside each line; best of {args.repeat}\n")

    def line(label: str, fn) -> None:
        fn()  # warm up (numba's cache, the lazy properties)
        seconds = best_cpu(fn, args.repeat)
        print(f"{label:58s} {seconds * 1e3:8.3f} ms {seconds / unit():8.4f} units")

    task = dynsim.load_task("default")

    path = cartesian_path(task).in_frame(task.base_for("ur5"))
    poses, t = path.poses, path.t
    q = next(path_branches(ur5, poses, t))
    qd = np.random.default_rng(0).normal(size=q.shape)
    frames = kinematics.joint_frames(ur5.chain, q)
    chain = ur5.chain
    print(f"UR5, default task at its base, T = {len(q)}")
    line("  joint frames", lambda: kinematics.joint_frames(chain, q))
    line("  Jacobian from the frames", lambda: kinematics.jacobian_from_frames(chain, frames))
    line("  J̇ from the frames", lambda: kinematics.jacobian_derivative(chain, frames, qd))
    line("  joint frames, one joint vector", lambda: kinematics.joint_frames(chain, q[0]))
    line("  closed form, every branch at every sample", lambda: ur5.ik_branches(poses))
    line("  path_branches, the first branch", lambda: next(path_branches(ur5, poses, t)))

    def two(robot, poses_, t_):
        it = path_branches(robot, poses_, t_)
        next(it), next(it)

    line("  path_branches, the first two branches", lambda: two(ur5, poses, t))
    base = task.base_for("ur5")
    line("  one evaluation", lambda: evaluate(ur5, task, base=base))
    for name, how in OTHERS.items():  # the first branch, as motion.plan.plans takes it
        robot = dynsim.load_robot(name)
        path = cartesian_path(task).in_frame(task.base_for(name))
        branches = (lambda r=robot, p=path: redundant_branches(r, p)) if robot.dof > 6 \
            else (lambda r=robot, p=path: path_branches(r, p.poses, p.t))
        try:
            next(branches())
            outcome = "the first branch"
        except UnreachableError:
            outcome = "unreachable, to the error"
        line(f"{name} ({how}), T = {len(path.t)}: {outcome}", lambda b=branches: first(b))
    if args.compile:
        with tempfile.TemporaryDirectory() as cache:
            compiling = first_call_seconds(cache)
            loading = first_call_seconds(cache)
        print(f"\na fresh process, import to the first UR5 branch and J̇: {compiling:.2f} s with "
              f"an empty numba cache (compiling), {loading:.2f} s with it (loading)")


if __name__ == "__main__":
    main()
