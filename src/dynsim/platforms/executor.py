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

import contextlib
import os
from collections.abc import Callable, Iterable
from typing import Any

from dynsim.errors import DynsimError
from dynsim.parallel import dask_client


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
        self._stack: contextlib.ExitStack | None = None

    @property
    def serial(self) -> bool:
        """Whether maps run in this process."""
        return self.client is None and self.scheduler is None and self.workers == 1

    def __enter__(self) -> Executor:
        if self.serial or self.client is not None:
            return self
        self._stack = contextlib.ExitStack()
        self.client = self._stack.enter_context(dask_client(self.workers, self.scheduler))
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close what this executor started (not a client it was given)."""
        if self._stack is not None:
            self._stack.close()
            self._stack, self.client = None, None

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
        return f"Dask LocalCluster of {n} processes" if self._stack else "a Dask client"
