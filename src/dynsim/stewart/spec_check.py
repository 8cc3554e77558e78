"""Kinematic spec check: the required motion ranges against the reachable ranges."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.errors import DynsimError
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.requirements import AXES, Requirements
from dynsim.stewart.workspace import reachable_ranges


@dataclass(frozen=True)
class AxisCheck:
    """One pose axis: the required ± range against the reachable range from home.

    Values are in pose units ([m] for x, y, z; [rad] for roll, pitch, yaw).

    Attributes:
        axis: ``"x"`` … ``"yaw"``.
        required: required excursion ± about home.
        lower: reachable excursion in the negative direction (<= 0).
        upper: reachable excursion in the positive direction (>= 0).
        margin: ``min(upper, -lower) - required``; negative when the requirement is missed.
        passed: ``margin >= 0``.
    """

    axis: str
    required: float
    lower: float
    upper: float
    margin: float
    passed: bool

    def display(self) -> dict[str, float | str | bool]:
        """The row in display units: mm for translations, degrees for rotations."""
        scale = 1e3 if self.axis in AXES[:3] else 180.0 / np.pi
        unit = "mm" if self.axis in AXES[:3] else "deg"
        return {"axis": self.axis, "unit": unit, "required": self.required * scale,
                "lower": self.lower * scale, "upper": self.upper * scale,
                "margin": self.margin * scale, "passed": self.passed}


def check_motion_ranges(platform: StewartPlatform, requirements: Requirements | None = None,
                        scan: int = 2048) -> list[AxisCheck]:
    """Check the required per-axis motion ranges (Table 1) against the reachable ranges.

    Args:
        platform: the platform; its stroke and joint limits bound the ranges.
        requirements: default ``platform.requirements``; needs ``motion_range``.
        scan: scan points per half-axis of :func:`reachable_ranges`.

    Returns:
        One :class:`AxisCheck` per pose axis, in the order of :data:`AXES`.

    Raises:
        DynsimError: no motion ranges are required.
    """
    req = platform.requirements if requirements is None else requirements
    if req is None or req.motion_range is None:
        raise DynsimError(f"{platform.name}: no motion_range requirements to check")
    ranges = reachable_ranges(platform, scan=scan)
    rows = []
    for k, axis in enumerate(AXES):
        lower, upper = (float(v) for v in ranges[k])
        margin = min(upper, -lower) - float(req.motion_range[k])
        rows.append(AxisCheck(axis, float(req.motion_range[k]), lower, upper, margin,
                              margin >= 0))
    return rows
