"""Shared figure plumbing: the figure class, per-joint grid, units, checks, titles, saving.

Figures are built as :class:`Figure` objects (a :class:`matplotlib.figure.Figure` that
renders itself as a PNG for IPython), never through pyplot, so there is no global state,
no display is needed, and a notebook shows a figure whatever the matplotlib backend.
"""

from __future__ import annotations

import inspect
import io
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib.figure
import numpy as np
from matplotlib.axes import Axes
from matplotlib.transforms import Bbox

from dynsim._io import atomic_write_bytes
from dynsim.errors import ShapeError
from dynsim.parallel import fork_map, idle_cores

RAD_S_TO_RPM = 60.0 / (2.0 * math.pi)
"""Factor from [rad/s] to [r.p.m.]."""


class Figure(matplotlib.figure.Figure):
    """A matplotlib figure that Jupyter shows as an image, with no pyplot and any backend.

    IPython displays an object through its ``_repr_png_``; a plain matplotlib figure has
    none and relies on pyplot's inline backend, so a figure built without pyplot would
    show as ``<Figure size ...>`` text. This one renders itself with Agg instead.

    Attributes:
        grid: (rows, columns, panels, panel size, titled) of a :func:`joint_grid`, else
            None; a figure with the same grid can be drawn into again.
    """

    grid: tuple | None = None

    def _repr_png_(self) -> bytes:
        """The figure as PNG bytes at 100 dpi, for IPython's display."""
        return png_bytes(self, dpi=100)


@dataclass(frozen=True)
class JointUnits:
    """Plot units of one joint: revolute in degrees and r.p.m., prismatic in mm and mm/s.

    Attributes:
        position_scale: factor from [rad | m] to the plotted position unit.
        position_unit: ``"deg"`` or ``"mm"``.
        speed_scale: factor from [rad/s | m/s] to the plotted speed unit.
        speed_unit: ``"r.p.m."`` or ``"mm/s"``.
        effort_label: ``"torque [N·m]"`` or ``"force [N]"``.
        effort_unit: ``"N·m"`` or ``"N"``.
    """

    position_scale: float
    position_unit: str
    speed_scale: float
    speed_unit: str
    effort_label: str
    effort_unit: str


_REVOLUTE = JointUnits(180.0 / math.pi, "deg", RAD_S_TO_RPM, "r.p.m.", "torque [N·m]", "N·m")
_PRISMATIC = JointUnits(1000.0, "mm", 1000.0, "mm/s", "force [N]", "N")


def joint_units(prismatic, n: int) -> list[JointUnits]:
    """Units of each of ``n`` joints from a bool mask (n,) (None: all revolute)."""
    mask = np.zeros(n, dtype=bool) if prismatic is None else np.asarray(prismatic, dtype=bool)
    if mask.shape != (n,):
        raise ShapeError(f"prismatic must have shape ({n},), got {mask.shape}")
    return [_PRISMATIC if p else _REVOLUTE for p in mask]


def series(values, n: int, name: str, length: int | None = None) -> np.ndarray:
    """``values`` as a float array (T, n) with T == ``length`` if given; else ShapeError."""
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != n or (length is not None and arr.shape[0] != length):
        rows = "T" if length is None else str(length)
        raise ShapeError(f"{name} must have shape ({rows}, {n}), got {arr.shape}")
    return arr


def per_joint(values, n: int, name: str) -> np.ndarray | None:
    """``values`` as a float array (n,), or None if None; else ShapeError."""
    if values is None:
        return None
    arr = np.asarray(values, dtype=float)
    if arr.shape != (n,):
        raise ShapeError(f"{name} must have shape ({n},), got {arr.shape}")
    return arr


def times(t) -> np.ndarray:
    """Sample times [s] as a float array (T,); else ShapeError."""
    arr = np.asarray(t, dtype=float)
    if arr.ndim != 1:
        raise ShapeError(f"t must have shape (T,), got {arr.shape}")
    return arr


def joint_grid(joint_names, title: str | None, cell: tuple[float, float] = (3.3, 2.5),
               xlabel: str | None = None, figure: Figure | None = None
               ) -> tuple[Figure, list[Axes]]:
    """A figure with one subplot per joint, titled with the joint names.

    The grid has one row up to three joints, else two rows (2×3 for 6, 2×4 for 7, 2×4
    for 8) and at most four columns. Only the n axes are created, placed by
    :func:`fixed_layout`.

    Args:
        joint_names: the n joint names.
        title: figure title, or None.
        cell: size of one subplot [in].
        xlabel: one shared x label for the figure, or None.
        figure: a figure this function made before, to draw into again if its grid is the
            same (cleared first: the result looks as a new one would, and is made in a
            fraction of the time, the axes and their ticks being built already); else
            ignored.

    Returns:
        The figure and its n axes in joint order.
    """
    n = len(joint_names)
    cols = n if n <= 3 else min(math.ceil(n / 2), 4)
    rows = math.ceil(n / cols)
    grid = (rows, cols, n, tuple(cell), bool(title))
    if figure is not None and figure.grid == grid:
        fig, axes = figure, figure.axes
        _clear(fig)
    else:
        fig = Figure(figsize=(cell[0] * cols, cell[1] * rows + 0.4))
        fig.grid = grid
        fixed_layout(fig, rows, cols, top=GRID_MARGINS["top"] + (GRID_MARGINS["title"]
                                                                  if title else 0.0))
        axes = [fig.add_subplot(rows, cols, i + 1) for i in range(n)]
        for ax in axes:
            ax.grid(True, alpha=0.3)
    for ax, name in zip(axes, joint_names, strict=True):
        # at the top edge, where matplotlib would put it after measuring every tick label
        ax.set_title(name, fontsize="medium", y=1.0)
    if xlabel or figure is not None:
        fig.supxlabel(xlabel or "", fontsize="medium", y=0.02)
    if title:
        fig.suptitle(title, y=1.0 - 0.08 / fig.get_size_inches()[1], va="top")
    return fig, axes


def _clear(fig: Figure) -> None:
    """Take everything a plot added off a joint grid, keeping its axes, ticks and layout."""
    for ax in fig.axes:
        for artist in [*ax.lines, *ax.patches, *ax.collections, *ax.texts]:
            artist.remove()
        ax.set_xlabel("")
        ax.set_ylabel("")
        ax.set_yscale("linear")
        ax.dataLim.set(Bbox.null())
        ax.ignore_existing_data_limits = True
        ax.set_autoscale_on(True)
        ax.title.set_color(_title_color())
    for legend in list(fig.legends):
        legend.remove()


def _title_color() -> str:
    """The colour a panel title is drawn in by default."""
    color = matplotlib.rcParams["axes.titlecolor"]
    return matplotlib.rcParams["text.color"] if color == "auto" else color


#: Margins [in] of a grid of joint subplots, room for what every panel carries: tick labels
#: and an axis label on the left and below each panel, the panel's title above it, the
#: figure's title (``title``) and its x label at the edges.
GRID_MARGINS = {"left": 0.8, "right": 0.2, "top": 0.35, "title": 0.35, "bottom": 0.6,
                "between_columns": 0.8, "between_rows": 0.75}


def fixed_layout(fig: matplotlib.figure.Figure, rows: int, cols: int, top: float) -> None:
    """Place a rows × cols grid of subplots with the :data:`GRID_MARGINS` [in].

    A fixed layout instead of matplotlib's constrained one, whose solve (a text layout of
    every tick label, twice per save) is most of the time a figure takes to save; the
    panels hold the same kind of labels, so the same room fits them all.

    Args:
        fig: the figure (its size is kept).
        rows: rows of the grid.
        cols: columns of the grid.
        top: room [in] above the top row (its titles and the figure's title).
    """
    width, height = fig.get_size_inches()
    m = GRID_MARGINS
    panel_w = (width - m["left"] - m["right"] - (cols - 1) * m["between_columns"]) / cols
    panel_h = (height - top - m["bottom"] - (rows - 1) * m["between_rows"]) / rows
    fig.subplots_adjust(left=m["left"] / width, right=1.0 - m["right"] / width,
                        bottom=m["bottom"] / height, top=1.0 - top / height,
                        wspace=m["between_columns"] / panel_w,
                        hspace=m["between_rows"] / panel_h)


def titled(title: str | None, timing: str | None) -> str | None:
    """``title`` with the motion's timing in parentheses; the timing alone without a title.

    Example: ``titled("ur5: joint torques", "specified timing")`` is
    ``"ur5: joint torques (specified timing)"``. None if there is neither.
    """
    if not timing:
        return title
    return f"{title} ({timing})" if title else timing


def png_bytes(fig: matplotlib.figure.Figure, dpi: int = 120) -> bytes:
    """``fig`` rendered as PNG bytes at ``dpi`` [dots per inch] (Agg, no pyplot)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=dpi)
    return buffer.getvalue()


def save(fig: matplotlib.figure.Figure, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Write ``fig`` as a PNG to ``path`` atomically (temporary sibling, then rename).

    Returns:
        The path written.
    """
    return atomic_write_bytes(path, png_bytes(fig, dpi))


#: A figure to write: (figure function, its keyword arguments, PNG path).
FigureJob = tuple[Callable[..., matplotlib.figure.Figure], dict, Path]


def save_all(jobs: Sequence[FigureJob], dpi: int = 120, workers: int | None = None) -> None:
    """Build and write many figures, in parallel processes where there are idle cores.

    Each job's figure is built by ``function(**kwargs)`` and written by :func:`save`; a
    function that takes a ``figure`` argument (the per-joint figures) draws into the
    previous job's figure when the grid is the same, which spares building the axes and
    their ticks again (so give jobs with the same grid one after the other). The jobs
    are shared, in runs of neighbours, among forked processes
    (:func:`dynsim.parallel.fork_map`: they inherit the loaded modules, so they start at
    once). The files are the same either way.

    Args:
        jobs: the figures.
        dpi: resolution [dots per inch].
        workers: processes to use (default: the idle cores, at most one per job).
    """
    count = max(1, min(len(jobs), idle_cores() if workers is None else workers))
    cut = np.linspace(0, len(jobs), count + 1).round().astype(int)  # neighbours stay together
    shares = [list(jobs[a:b]) for a, b in zip(cut[:-1], cut[1:], strict=True)]
    list(fork_map(lambda share: _save_jobs(share, dpi), shares, workers=count))


def _save_jobs(jobs: list[FigureJob], dpi: int) -> None:
    """Write ``jobs`` one after the other, each drawn into the last figure where it can be."""
    previous = None
    for function, kwargs, path in jobs:
        if previous is not None and "figure" in inspect.signature(function).parameters:
            kwargs = {**kwargs, "figure": previous}
        previous = function(**kwargs)
        save(previous, path, dpi)


