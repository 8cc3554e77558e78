"""Parallel work: Dask for many independent jobs, forked processes for the main job's robots.

:func:`dask_client` is the one way dynsim starts Dask (a client on a running scheduler, or
on a LocalCluster): ``dynsim sweep`` (:mod:`dynsim.sweep.run`), ``platform compare`` and
``platform design`` (:class:`dynsim.platforms.executor.Executor`); the placement search
takes any executor with ``submit`` (a :class:`distributed.Client` qualifies).

:func:`fork_map` shares a few jobs on objects already loaded here (the robots of one
``compare``, its figures and 3-D pages) among forked processes on the idle cores: no
cluster to start, nothing to pickle but the results.

:func:`one_blas_thread` keeps numpy's BLAS on one thread while dynsim computes (the
evaluation, the placement search, the payload search and every CLI command).
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from dynsim.errors import DynsimError

#: The threadpoolctl controller of this process's thread pools (:func:`_thread_pools`).
_POOLS: Any = None

#: Seconds to wait for a scheduler to answer.
CONNECT_TIMEOUT_S = 30.0


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None,
                most: int | None = None) -> Iterator[Any]:
    """A :class:`distributed.Client`, closed (with its cluster) on exit.

    Args:
        workers: processes of the LocalCluster, one thread each (default: one per CPU).
        scheduler: address of a running Dask scheduler (``tcp://host:8786``); then
            ``workers`` is not used.
        most: at most this many LocalCluster processes (e.g. the number of jobs).

    Raises:
        DynsimError: ``workers`` < 1, dask.distributed is missing, the scheduler cannot be
            reached or the cluster does not start.
    """
    try:
        from distributed import Client, LocalCluster
    except ImportError as err:  # pragma: no cover - a dependency
        raise DynsimError("parallel evaluation needs dask.distributed "
                          "(pip install distributed), or use one worker") from err
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except ValueError as err:  # not an address: no port, an unknown scheme, ...
            raise DynsimError(f"--scheduler {scheduler}: expected a Dask scheduler address "
                              f"such as tcp://HOST:8786 ({err})") from err
        except (OSError, TimeoutError) as err:
            raise DynsimError(f"--scheduler {scheduler}: cannot reach the Dask scheduler "
                              f"({err})") from err
        with client:
            yield client
        return
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise DynsimError(f"workers: expected a number >= 1, got {n}")
    try:
        cluster = LocalCluster(n_workers=n if most is None else max(1, min(n, most)),
                               threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address=":0", silence_logs=logging.ERROR)
    except (OSError, TimeoutError, RuntimeError) as err:  # the cluster did not start
        raise DynsimError(f"cannot start a Dask LocalCluster of {n} processes: {err}") from err
    with cluster, Client(cluster) as client:
        yield client


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """Keep numpy's BLAS on one thread inside (a context manager, and a decorator).

    dynsim's matrix products are small (a few joints by a few hundred samples) and many;
    OpenBLAS spreads each over every core, which costs more than it gives and stalls
    whenever another process holds a core: with the second core busy, the Panda's
    time-optimal timing took 117 ms with two BLAS threads and 34 ms with one (then with
    toppra, whose LP set-up multiplies 91 × 43 matrices). Parallel work is done by processes
    instead (:func:`fork_map`, :func:`dask_client`). The previous limit is restored on
    exit; nesting is cheap (~10 µs).
    """
    with _thread_pools().limit(limits=1, user_api="blas"):
        yield


@contextlib.contextmanager
def openmp_threads_kept() -> Iterator[None]:
    """OpenMP's thread count as it was, again on exit.

    Pinocchio's ``rneaInParallel`` sets OpenMP's thread count for the whole process (to
    the threads it is given): without this, one batched call would leave the user's
    other OpenMP code on one thread.
    """
    pools = _thread_pools("openmp").select(user_api="openmp").lib_controllers
    counts = [pool.get_num_threads() for pool in pools]
    try:
        yield
    finally:
        for pool, count in zip(pools, counts, strict=True):
            pool.set_num_threads(count)


def _thread_pools(api: str = "blas") -> Any:
    """The threadpoolctl controller of this process's thread pools, made on first use.

    Made again if it holds no pool of ``api`` (the library may have been loaded since:
    Pinocchio loads OpenMP).
    """
    global _POOLS
    if _POOLS is None or not _POOLS.select(user_api=api).lib_controllers:
        from threadpoolctl import ThreadpoolController
        _POOLS = ThreadpoolController()
    return _POOLS


def idle_cores() -> int:
    """Cores not busy with other work now: the core count less the other runnable processes.

    The runnable count is the kernel's at this instant (``/proc/loadavg``); the 1-minute
    load average stands in where there is none, though it still counts work that ended
    seconds ago (a second run right after a first would see the first). At least 1.
    """
    cores = os.cpu_count() or 1
    others = _other_runnable()
    return cores if others is None else max(1, min(cores, round(cores - others)))


def _other_runnable(stat: str = "/proc/loadavg") -> float | None:
    """Processes runnable now besides this one, or the load average, or None if neither."""
    try:
        running = Path(stat).read_text().split()[3].split("/")[0]
        return max(0, int(running) - 1)  # this process is running: it reads the file
    except (OSError, IndexError, ValueError):
        pass
    try:
        return max(0.0, os.getloadavg()[0] - 1.0)
    except (AttributeError, OSError):  # no load average on this system
        return None


def fork_map(func: Callable[[Any], Any], items: Sequence[Any],
             workers: int | None = None) -> Iterator[Any]:
    """``func(item)`` for each item, in order, in forked processes where cores are idle.

    For work on objects already loaded in this process (robots, their Pinocchio models,
    matplotlib): a forked worker inherits them, so nothing but the item's index and the
    result travels (results must pickle). On Linux with two or more workers the items are
    shared among ``workers`` forked processes (default: :func:`idle_cores`, at most one
    per item) and results arrive in order as they are ready; otherwise, or with one
    worker, they are computed here one after the other. The results are the same either
    way. A failure in a worker is raised here.

    Args:
        func: the function (any callable: it is not pickled).
        items: its arguments.
        workers: processes to use.
    """
    items = list(items)
    count = min(len(items), idle_cores() if workers is None else workers)
    if count < 2 or "fork" not in multiprocessing.get_all_start_methods() \
            or not sys.platform.startswith("linux"):
        yield from (func(item) for item in items)
        return
    global _FORKED
    _FORKED = (func, items)
    try:
        with ProcessPoolExecutor(count, mp_context=multiprocessing.get_context("fork")) as pool:
            yield from pool.map(_call_forked, range(len(items)))
    finally:
        _FORKED = None


#: What the forked workers of :func:`fork_map` call: (func, items), inherited by the fork.
_FORKED: tuple[Callable[[Any], Any], list[Any]] | None = None


def _call_forked(index: int) -> Any:
    func, items = _FORKED
    return func(items[index])
