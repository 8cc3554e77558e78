"""numba for the hand path's inner loops, imported when one of them first runs (bottom layer)."""

from __future__ import annotations

from functools import wraps


def compiled(function):
    """``function`` compiled by numba on its first call, cached on disk where it can be.

    numba is imported then, not with the module that uses it (it takes 0.3 s, which a
    command that never runs such a loop should not pay); the compiled code is kept in
    numba's cache beside the source, so a new process loads it instead of compiling again.
    """
    kernel = None

    @wraps(function)
    def call(*args):
        nonlocal kernel
        if kernel is None:
            import numba

            try:
                kernel = numba.njit(cache=True)(function)
            except RuntimeError:  # no writable place for numba's cache: compile in each process
                kernel = numba.njit(function)
        return kernel(*args)

    return call
