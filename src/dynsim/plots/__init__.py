"""Matplotlib figures of dynsim results, one module per subject.

Every function builds and returns a :class:`matplotlib.figure.Figure` without pyplot, so
it works headless (Agg) and leaves no global state; :func:`save` writes a PNG atomically.
The figures show themselves as images in Jupyter (they render their own PNG), whatever the
backend and without ``%matplotlib inline``.
"""

from __future__ import annotations

from dynsim.plots._figure import save, save_all
from dynsim.plots.comparison import comparison_chart, cycle_time_sweep
from dynsim.plots.motion import segment_profile
from dynsim.plots.placement import placement_map
from dynsim.plots.serial import (
    joint_angles,
    joint_torques,
    stick_figure,
    torque_difference,
    torque_speed,
)
from dynsim.plots.sweep import sweep_summary

__all__ = [
    "comparison_chart",
    "cycle_time_sweep",
    "joint_angles",
    "joint_torques",
    "placement_map",
    "save",
    "save_all",
    "segment_profile",
    "stick_figure",
    "sweep_summary",
    "torque_difference",
    "torque_speed",
]
