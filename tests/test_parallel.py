"""dynsim.parallel: BLAS on one thread while dynsim computes."""

from __future__ import annotations

import threadpoolctl

import dynsim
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
