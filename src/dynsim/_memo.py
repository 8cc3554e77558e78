"""The last few results of a computation on objects, looked up by the objects' identity."""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any


class IdentityMemo:
    """Results keyed by a tuple of objects, matched by identity (``is``), newest last.

    The key objects are kept alive with their result, so an identity stays a valid key (no
    new object can take a dropped one's ``id``). For objects that are costly to compare or
    hash (arrays inside frozen dataclasses), where the same object is asked about again.
    Each thread has its own entries (a stored result may hold state, as a collision scene
    placed at a configuration does).

    Args:
        size: how many results are kept (the oldest is dropped first).
    """

    def __init__(self, size: int) -> None:
        self.size = size
        self._local = threading.local()

    @property
    def _entries(self) -> list[tuple[tuple, Any]]:
        return self._local.__dict__.setdefault("entries", [])

    def get(self, key: tuple) -> Any | None:
        """The result stored for the objects ``key`` (the very same ones), or None."""
        for seen, value in self._entries:
            if len(seen) == len(key) and all(a is b for a, b in zip(seen, key, strict=True)):
                return value
        return None

    def lookup(self, key: tuple, compute: Callable[[], Any]) -> Any:
        """The result stored for ``key``, else ``compute()``, stored."""
        value = self.get(key)
        return value if value is not None else self.put(key, compute())

    def put(self, key: tuple, value: Any) -> Any:
        """Store ``value`` for the objects ``key``; returns ``value``."""
        self._entries.append((key, value))
        del self._entries[:-self.size]
        return value
