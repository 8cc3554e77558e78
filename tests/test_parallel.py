"""dynsim.parallel: BLAS on one thread while dynsim computes; the idle cores work is shared on."""

from __future__ import annotations

import threadpoolctl

import dynsim
from dynsim import parallel
from dynsim.evaluation import metrics
from dynsim.parallel import one_blas_thread


def _blas_threads() -> list[int]:
    return [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "blas"]


def test_blas_runs_on_one_thread_inside_and_as_before_after():
    with threadpoolctl.threadpool_limits(2, user_api="blas"):
        before = _blas_threads()
        assert before and max(before) == 2  # numpy's BLAS, two threads
        with one_blas_thread():
            assert set(_blas_threads()) == {1}
            with one_blas_thread():  # nested
                assert set(_blas_threads()) == {1}
            assert set(_blas_threads()) == {1}
        assert _blas_threads() == before


def test_an_evaluation_computes_on_one_blas_thread(robot_by_name, monkeypatch):
    seen = []
    planner = metrics.planned_motion

    def spy(*args, **kwargs):
        seen.append(set(_blas_threads()))
        return planner(*args, **kwargs)

    monkeypatch.setattr(metrics, "planned_motion", spy)
    with threadpoolctl.threadpool_limits(2, user_api="blas"):
        task = dynsim.load_task("default")
        dynsim.evaluate(robot_by_name("ur5"), task, base=task.base_for("ur5"), optimal=False)
        assert seen == [{1}] and max(_blas_threads()) == 2


def _openmp_threads() -> list[int]:
    return [p["num_threads"] for p in threadpoolctl.threadpool_info() if p["user_api"] == "openmp"]


def test_a_pinocchio_batch_leaves_openmp_as_it_was(robot_by_name):
    """rneaInParallel sets OpenMP's thread count for the whole process; dynsim puts it back."""
    robot = robot_by_name("ur5")
    q = robot.random_configurations(20, seed=1)
    with threadpoolctl.threadpool_limits(2, user_api="openmp"):
        assert set(_openmp_threads()) == {2}
        robot.inverse_dynamics(q, 0 * q, 0 * q, backend="pinocchio")
        assert set(_openmp_threads()) == {2}
        task = dynsim.load_task("default")
        dynsim.evaluate(robot, task, base=task.base_for("ur5"))
        assert set(_openmp_threads()) == {2}


def test_idle_cores_count_the_processes_runnable_now(tmp_path, monkeypatch):
    """The kernel's runnable count at this instant, this process not counted; the load
    average where there is none; all cores where neither exists; never fewer than one."""
    stat = tmp_path / "loadavg"
    stat.write_text("3.90 2.10 1.00 3/211 4242\n")  # this process and two others running
    assert parallel._other_runnable(str(stat)) == 2
    stat.write_text("3.90 2.10 1.00\n")  # no runnable count: the 1-minute average, less us
    monkeypatch.setattr(parallel.os, "getloadavg", lambda: (3.5, 0.0, 0.0))
    assert parallel._other_runnable(str(stat)) == 2.5
    assert parallel._other_runnable(str(tmp_path / "missing")) == 2.5

    def no_average():
        raise OSError("no load average")

    monkeypatch.setattr(parallel.os, "getloadavg", no_average)
    assert parallel._other_runnable(str(stat)) is None
    monkeypatch.setattr(parallel.os, "cpu_count", lambda: 8)
    for others, idle in ((None, 8), (0, 8), (2.4, 6), (2.6, 5), (7, 1), (30, 1)):
        monkeypatch.setattr(parallel, "_other_runnable", lambda o=others: o)
        assert parallel.idle_cores() == idle
