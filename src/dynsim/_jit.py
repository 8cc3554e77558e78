"""numba, imported only where compiled code is first needed (the import takes ~0.3 s)."""

from __future__ import annotations


def compiled(function):
    """``function`` compiled by numba, cached on disk where a cache folder can be written."""
    import numba

    try:
        return numba.njit(cache=True)(function)
    except RuntimeError:  # no writable place for numba's cache: compile in each process
        return numba.njit(function)
