"""numba for dynsim's inner loops (bottom layer): compiled, cached on disk where it can be.

numba takes ~0.3 s to import, which a command that never runs such a loop should not pay:
:func:`compiled` imports it when the loop first runs. The compiled code is kept in numba's
cache beside the source, so a new process loads it instead of compiling again.
"""

from __future__ import annotations

from functools import wraps


def compiled(function):
    """``function`` compiled by numba on its first call (a loop called from Python)."""
    kernel = None

    @wraps(function)
    def call(*args):
        nonlocal kernel
        if kernel is None:
            kernel = compiled_now(function)
        return kernel(*args)

    return call


def compiled_now(function):
    """``function`` compiled by numba now: a numba function other compiled code can call."""
    import numba

    try:
        return numba.njit(cache=True)(function)
    except RuntimeError:  # no writable place for numba's cache: compile in each process
        return numba.njit(function)
