"""Workspace of a six-leg platform under its stroke and joint-angle limits (seed Fig. 3).

* Constant-orientation workspace: the positions reachable at a fixed orientation, sampled on
  a regular (x, y, z) grid and evaluated in vectorised blocks; its volume, boundary cells
  and planar sections.
* Reachable ranges: along each pose axis from a start pose (home by default), the largest
  excursion in each direction before the first limit is hit, found by a coarse scan and a
  vectorised bisection over all twelve half-axes at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import DynsimError
from dynsim.fields import batch
from dynsim.spatial import Array
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.requirements import AXES

#: Poses evaluated per vectorised block (bounds memory to ~100 MB).
BLOCK = 200_000

#: Most grid points a workspace evaluation builds (the grid is held in memory: ~50 B each).
MAX_GRID_POINTS = 2e7


def feasible_mask(platform: StewartPlatform, poses: Array) -> Array:
    """``platform.feasible`` over (N, 6) poses in blocks of :data:`BLOCK`; (N,) bool."""
    out = np.empty(poses.shape[0], dtype=bool)
    for lo in range(0, poses.shape[0], BLOCK):
        out[lo:lo + BLOCK] = platform.feasible(poses[lo:lo + BLOCK])
    return out


@dataclass(frozen=True, eq=False)
class Workspace:
    """A constant-orientation workspace sampled on a grid.

    Attributes:
        axes: grid coordinates ``(x, y, z)`` [m], pose translations from home.
        rpy: the fixed orientation [rad], (3,).
        mask: reachable grid points, (nx, ny, nz) bool.
    """

    axes: tuple[Array, Array, Array]
    rpy: Array
    mask: Array

    @property
    def cell_volume(self) -> float:
        """Volume [m³] of one grid cell."""
        return float(np.prod([a[1] - a[0] if a.size > 1 else 0.0 for a in self.axes]))

    @property
    def volume(self) -> float:
        """Workspace volume [m³]: reachable points × cell volume."""
        return float(self.mask.sum()) * self.cell_volume

    @property
    def touches_bounds(self) -> bool:
        """Whether reachable points lie on the grid's outer faces (the grid is too small)."""
        m = self.mask
        return bool(m[[0, -1]].any() or m[:, [0, -1]].any() or m[:, :, [0, -1]].any())

    def boundary_points(self) -> Array:
        """Reachable grid points with an unreachable 6-neighbour or on the grid face, (K, 3) [m]."""
        m = np.pad(self.mask, 1, constant_values=False)
        inner = m[1:-1, 1:-1, 1:-1]
        interior = inner.copy()
        for axis in range(3):
            for shift in (1, -1):
                interior &= np.roll(m, shift, axis=axis)[1:-1, 1:-1, 1:-1]
        idx = np.nonzero(inner & ~interior)
        return np.stack([self.axes[k][idx[k]] for k in range(3)], axis=-1)

    def section(self, axis: str, value: float = 0.0) -> tuple[Array, Array, Array]:
        """Planar section through the grid point nearest ``value`` [m] along ``axis``.

        Args:
            axis: ``"x"``, ``"y"`` or ``"z"``, the axis normal to the section.
            value: where to cut [m].

        Returns:
            ``(u, v, mask)``: the two remaining grid axes [m] (in x, y, z order) and the
            (len(u), len(v)) reachable mask.
        """
        if axis not in AXES[:3]:
            raise DynsimError(f"section axis must be x, y or z, got {axis!r}")
        k = AXES.index(axis)
        i = int(np.argmin(np.abs(self.axes[k] - value)))
        rest = [a for j, a in enumerate(self.axes) if j != k]
        return rest[0], rest[1], np.take(self.mask, i, axis=k)


def constant_orientation_workspace(
    platform: StewartPlatform,
    rpy: ArrayLike = (0.0, 0.0, 0.0),
    bounds: ArrayLike | None = None,
    resolution: int | tuple[int, int, int] = 41,
) -> Workspace:
    """Sample the positions reachable at a fixed orientation on a regular grid.

    Args:
        platform: the platform.
        rpy: fixed orientation [rad], (3,).
        bounds: ``[[x0, x1], [y0, y1], [z0, z1]]`` [m]; default 1.25 × the reachable
            translation ranges from home (check :attr:`Workspace.touches_bounds`).
        resolution: grid points per axis (one number or three).

    Returns:
        The sampled workspace. A 100³ grid (10⁶ poses) takes about a second.
    """
    rpy_arr = batch(rpy, 3, "rpy")[0][0]
    if bounds is None:
        ranges = reachable_ranges(platform)[:3]
        bounds = 1.25 * ranges
    box = np.asarray(bounds, dtype=float)
    if box.shape != (3, 2) or not np.all(np.isfinite(box)) or np.any(box[:, 1] <= box[:, 0]):
        raise DynsimError(f"bounds: expected [[lo, hi]] × 3 with lo < hi, got {box.tolist()}")
    counts = np.broadcast_to(np.asarray(resolution, dtype=int), (3,))
    if np.any(counts < 2):
        raise DynsimError(f"resolution must be >= 2 per axis, got {counts.tolist()}")
    if float(np.prod(counts.astype(float))) > MAX_GRID_POINTS:
        raise DynsimError(f"resolution {counts.tolist()} gives {np.prod(counts.astype(float)):.3g}"
                          f" grid points; at most {MAX_GRID_POINTS:.0e} are evaluated")
    axes = tuple(np.linspace(box[k, 0], box[k, 1], counts[k]) for k in range(3))
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    poses = np.concatenate([grid, np.broadcast_to(rpy_arr, grid.shape)], axis=1)
    mask = feasible_mask(platform, poses).reshape(tuple(counts))
    return Workspace(axes=axes, rpy=rpy_arr, mask=mask)


def reachable_ranges(
    platform: StewartPlatform,
    start: ArrayLike | None = None,
    max_translation: float = 2.0,
    max_rotation: float = np.pi / 2,
    tol: float = 1e-9,
    scan: int = 2048,
) -> Array:
    """Per-axis reachable ranges along each pose axis from ``start`` (the others held).

    Along each half-axis the first limit hit (stroke or joint angle) is found by a scan of
    ``scan`` points and a bisection to ``tol``; excursions beyond ``max_translation`` [m] /
    ``max_rotation`` [rad] are not searched (the range is then reported as that bound).
    A limit crossed and recrossed between two scan points is not seen.

    Args:
        platform: the platform.
        start: start pose (6,); default home. Must itself be feasible.
        max_translation: search bound for x, y, z [m].
        max_rotation: search bound for roll, pitch, yaw [rad].
        tol: bisection tolerance [m or rad].
        scan: scan points per half-axis.

    Returns:
        (6, 2) ``[[lower, upper], ...]`` in pose units (m, rad), relative to ``start``
        (lower <= 0 <= upper).
    """
    x0 = np.zeros(6) if start is None else batch(start, 6, "start")[0][0]
    if not platform.feasible(x0):
        raise DynsimError("reachable_ranges: the start pose is outside the limits")
    reach = np.array([max_translation] * 3 + [max_rotation] * 3)
    direction = np.concatenate([np.eye(6), -np.eye(6)]) * np.tile(reach, 2)[:, None]  # (12, 6)
    fractions = np.linspace(0.0, 1.0, scan + 1)[1:]
    points = x0 + fractions[None, :, None] * direction[:, None, :]  # (12, scan, 6)
    ok = feasible_mask(platform, points.reshape(-1, 6)).reshape(12, -1)
    first_bad = np.where(ok.all(axis=1), ok.shape[1], np.argmin(ok, axis=1))
    lo = np.where(first_bad > 0, fractions[np.maximum(first_bad - 1, 0)], 0.0)
    hi = np.where(first_bad < ok.shape[1], fractions[np.minimum(first_bad, ok.shape[1] - 1)],
                  1.0)
    open_ended = first_bad == ok.shape[1]
    steps = int(np.ceil(np.log2(max(reach.max() / scan / tol, 2.0))))
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        good = feasible_mask(platform, x0 + mid[:, None] * direction) | open_ended
        lo, hi = np.where(good, mid, lo), np.where(good, hi, mid)
    extent = np.where(open_ended, 1.0, lo) * np.tile(reach, 2)
    return np.stack([-extent[6:], extent[:6]], axis=1)
