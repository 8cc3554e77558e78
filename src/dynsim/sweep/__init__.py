"""Sweeps: many evaluations over a product of task variations, on dask.distributed.

Modules, lowest first: ``spec`` (sweep files) → ``worker`` (one row) → ``output`` (the
folder, resumable) → ``run`` (the executor: a LocalCluster by default, or a scheduler).
"""

from __future__ import annotations

from dynsim.sweep.run import SweepResult, sweep
from dynsim.sweep.spec import SweepSpec, load_sweep, parse_sweep

__all__ = ["SweepResult", "SweepSpec", "load_sweep", "parse_sweep", "sweep"]
