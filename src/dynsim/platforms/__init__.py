"""Platforms compared and sized: rank candidates against a requirement sheet, search designs.

Above :mod:`dynsim.plots` (its reports draw figures) and below the CLI:

* :mod:`~dynsim.platforms.executor`: many evaluations, in-process or on dask.distributed;
* :mod:`~dynsim.platforms.compare`: :func:`compare_platforms`, the ranking;
* :mod:`~dynsim.platforms.report`: :func:`write_comparison` (ranking.json/.csv, report.md,
  figures);
* :mod:`~dynsim.platforms.design`: :func:`design`, the search for a platform that meets a
  sheet, and its output.
"""

from __future__ import annotations

from dynsim.platforms.compare import CRITERIA, PlatformComparison, compare_platforms
from dynsim.platforms.design import OBJECTIVES, DesignResult, design, write_design
from dynsim.platforms.executor import Executor
from dynsim.platforms.report import write_comparison

__all__ = [
    "CRITERIA",
    "OBJECTIVES",
    "DesignResult",
    "Executor",
    "PlatformComparison",
    "compare_platforms",
    "design",
    "write_comparison",
    "write_design",
]
