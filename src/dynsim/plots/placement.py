"""The placement map: a robot's minimum cycle time over the x–y region of its base."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import ListedColormap

from dynsim.errors import ShapeError
from dynsim.plots._figure import Figure

#: How a cell that is not feasible is drawn: verdict -> (marker, label).
MARKS = {"feasible if retimed": ("x", "feasible if retimed (over a limit as specified)"),
         "infeasible at any speed": ("s", "infeasible at any speed"),
         "unreachable": (None, "unreachable")}


def placement_map(x, y, cycle_time, verdict, chosen=None, yaw: float = 0.0,
                  title: str | None = None) -> Figure:
    """Minimum cycle time over base offsets x–y, the cells that fail marked, the choice shown.

    Args:
        x: base offsets of the grid columns [m], (nx,).
        y: base offsets of the grid rows [m], (ny,).
        cycle_time: minimum cycle time [s] per cell, NaN where there is none, (ny, nx).
        verdict: each cell's verdict, ``feasible``, ``feasible if retimed``,
            ``infeasible at any speed`` or ``unreachable``, (ny, nx).
        chosen: the chosen (x, y) offset [m], or None.
        yaw: the yaw offset of the map [rad] (named in the title).
        title: figure title (the yaw is appended).

    Returns:
        The figure: feasible cells coloured by their cycle time, the others hatched grey
        (unreachable) or marked; the chosen placement a star.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    times, kinds = np.asarray(cycle_time, float), np.asarray(verdict, dtype=object)
    if times.shape != (len(y), len(x)) or kinds.shape != times.shape:
        raise ShapeError(f"cycle_time and verdict must have shape ({len(y)}, {len(x)}), got "
                         f"{times.shape} and {kinds.shape}")
    unknown = set(kinds.ravel()) - {"feasible", *MARKS}
    if unknown:
        raise ShapeError(f"verdict: unknown {sorted(unknown)}; expected feasible or one of "
                         f"{', '.join(MARKS)}")
    fig = Figure(figsize=(6.0, 4.8), layout="constrained")
    ax = fig.add_subplot()
    edges = [_edges(v) for v in (x, y)]
    feasible = np.where(kinds == "feasible", times, np.nan)
    out = np.where(kinds == "unreachable", 1.0, np.nan)
    ax.pcolormesh(*edges, np.ma.masked_invalid(out), cmap=ListedColormap(["0.85"]),
                  hatch="//", shading="flat")
    mesh = ax.pcolormesh(*edges, np.ma.masked_invalid(feasible), cmap="viridis_r",
                         shading="flat")
    if np.isfinite(feasible).any():
        fig.colorbar(mesh, ax=ax, label="minimum cycle time [s] (feasible cells)")
    gx, gy = np.meshgrid(x, y)
    for kind, (marker, label) in MARKS.items():
        cells = kinds == kind
        if marker and cells.any():
            ax.scatter(gx[cells], gy[cells], marker=marker, color="tab:red", label=label)
    if (kinds == "unreachable").any():
        ax.scatter([], [], marker="s", color="0.85", label=MARKS["unreachable"][1])
    for (j, i), t in np.ndenumerate(times):
        if math.isfinite(t):
            ax.annotate(f"{t:.2f}", (x[i], y[j]), textcoords="offset points", xytext=(0, 7),
                        ha="center", fontsize="x-small")
    if chosen is not None:
        ax.scatter([chosen[0]], [chosen[1]], marker="*", s=220, color="gold",
                   edgecolor="black", zorder=5, label="chosen placement")
    ax.set_xlabel("base offset x [m]")
    ax.set_ylabel("base offset y [m]")
    ax.set_aspect("equal", adjustable="box")
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(0.0, -0.15), ncol=2)
    ax.set_title(f"{title + ': ' if title else ''}yaw {math.degrees(yaw):.0f}°")
    return fig


def _edges(centres: np.ndarray) -> np.ndarray:
    """Cell edges around grid centres (one cell of 2 cm around a single value)."""
    if len(centres) == 1:
        return np.array([centres[0] - 0.01, centres[0] + 0.01])
    mid = (centres[1:] + centres[:-1]) / 2
    return np.r_[2 * centres[0] - mid[0], mid, 2 * centres[-1] - mid[-1]]
