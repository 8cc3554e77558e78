"""Many platform evaluations on dask.distributed (a LocalCluster of processes by default).

One small executor for ``platform compare`` and ``platform design``: ``Executor.map(func,
items)`` returns ``[func(item) for item in items]`` in order, computed

* in this process when ``workers == 1`` and no scheduler or client is given;
* on the given ``client`` (a :class:`distributed.Client`), or on a scheduler at
  ``scheduler`` (an address such as ``tcp://host:8786``);
* otherwise on a :class:`distributed.LocalCluster` of ``workers`` processes (default: one
  per CPU), one thread each, started on entry and closed on exit.

``func`` and the items must pickle (module-level functions, plain data, dynsim value
types). The result of a map does not depend on where it ran.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from typing import Any

from dynsim.errors import DynsimError


class Executor:
    """A context manager that maps functions over items, serially or on Dask.

    Args:
        workers: processes of the LocalCluster (default: CPU count); 1 runs in-process.
        scheduler: address of a running Dask scheduler.
        client: a connected ``distributed.Client`` (not closed on exit).
    """

    def __init__(self, workers: int | None = None, scheduler: str | None = None,
                 client: Any = None) -> None:
        if workers is not None and workers < 1:
            raise DynsimError(f"workers must be >= 1, got {workers}")
        self.workers = workers
        self.scheduler = scheduler
        self.client = client
        self._owned: list[Any] = []

    @property
    def serial(self) -> bool:
        """Whether maps run in this process."""
        return self.client is None and self.scheduler is None and self.workers == 1

    def __enter__(self) -> Executor:
        if self.serial or self.client is not None:
            return self
        try:
            from distributed import Client, LocalCluster
        except ImportError as err:  # pragma: no cover - a dependency
            raise DynsimError("parallel evaluation needs dask.distributed "
                              "(pip install distributed), or use workers=1") from err
        try:
            if self.scheduler is not None:
                self.client = Client(self.scheduler, timeout="10s")
            else:
                cluster = LocalCluster(n_workers=self.workers or os.cpu_count() or 1,
                                       threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                self._owned.append(cluster)
                self.client = Client(cluster)
        except (OSError, TimeoutError, RuntimeError) as err:  # the cluster did not start
            self.close()
            where = self.scheduler or "a LocalCluster"
            raise DynsimError(f"cannot start Dask on {where}: {err}") from err
        self._owned.insert(0, self.client)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close what this executor started (not a client it was given)."""
        for thing in self._owned:
            thing.close()
        if self._owned:
            self.client = None
        self._owned.clear()

    def map(self, func: Callable[[Any], Any], items: Iterable[Any]) -> list[Any]:
        """``[func(item) for item in items]``, in order."""
        items = list(items)
        if self.serial or not items:
            return [func(item) for item in items]
        if self.client is None:
            raise DynsimError("Executor.map outside its `with` block")
        futures = self.client.map(func, items, pure=False)
        return self.client.gather(futures)

    @property
    def description(self) -> str:
        """Where maps run, in words."""
        if self.serial:
            return "in-process (1 worker)"
        if self.scheduler is not None:
            return f"Dask scheduler {self.scheduler}"
        n = self.workers or os.cpu_count() or 1
        return f"Dask LocalCluster of {n} processes" if self._owned else "a Dask client"
