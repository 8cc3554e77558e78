"""The one way dynsim starts Dask: a client on a running scheduler, or on a LocalCluster.

Used by ``dynsim sweep`` (:mod:`dynsim.sweep.run`) and by ``platform compare`` and
``platform design`` (:class:`dynsim.platforms.executor.Executor`); the placement search
takes any executor with ``submit`` (a :class:`distributed.Client` qualifies).
"""

from __future__ import annotations

import contextlib
import logging
import os
from collections.abc import Iterator
from typing import Any

from dynsim.errors import DynsimError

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
