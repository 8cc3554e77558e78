"""The robot comparison chart: one horizontal bar panel per ranking metric."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from matplotlib.axes import Axes
from matplotlib.patches import Patch

from dynsim.errors import DynsimError, unreachable_miss
from dynsim.plots._figure import Figure

METRICS = (
    ("min_cycle_time_s", "min. cycle time [s]", False),
    ("peak_torque_ratio", "peak torque / limit [–]", True),
    ("peak_speed_ratio", "peak speed / limit [–]", True),
    ("energy_J", "energy at the specified timing [J]", False),
)
"""(row key, panel label, is a ratio) of each panel, left to right."""

CAP = 2.0
"""Ratio panels end at CAP × the limit and the cycle-time panel at CAP × the specified cycle
time; a longer bar is clipped there and labelled with its value."""

FEASIBLE, SLOWER, NEVER, UNREACHABLE = ("feasible", "feasible if retimed",
                                        "infeasible at any speed", "unreachable")
"""The verdicts a ranking row carries in ``row["verdict"]`` (see
:func:`dynsim.evaluation.ranking.verdict`)."""

STYLES = {
    FEASIBLE: {"color": "tab:blue", "hatch": None},
    SLOWER: {"color": "tab:orange", "hatch": "//"},
    NEVER: {"color": "0.6", "hatch": "xx"},
}
"""Bar style of each verdict that has numbers (an unreachable robot has none)."""

_TEXT = {"va": "center", "fontsize": "small"}
_ON_BAR = {"bbox": {"facecolor": "white", "edgecolor": "none", "pad": 1.0}}


def _number(row: Mapping, key: str) -> float | None:
    """``row[key]`` as a finite float, or None where it is None or not finite."""
    value = row[key]
    return None if value is None or not math.isfinite(float(value)) else float(value)


def _label(value: float) -> str:
    """A bar's value in three significant digits, without an exponent below 10⁶."""
    return f"{value:.0f}" if 1e3 <= abs(value) < 1e6 else f"{value:.3g}"


def _missing(row: Mapping, key: str) -> str:
    """What a panel says where a row has no number for ``key``."""
    kind = row["verdict"]
    if key != "min_cycle_time_s":
        return "" if kind == UNREACHABLE else "n/a"
    if kind == NEVER:
        return "none at any speed"
    if kind != UNREACHABLE:
        return "n/a"
    where = next(r for r in row["reasons"] if r["kind"] == "unreachable")
    off = "" if where["value"] is None else f", {unreachable_miss(where['value'])}"
    at = "" if where["time_s"] is None else f" at t = {where['time_s']:.3f} s"
    return f"unreachable{at}{off}"



def _panel(ax: Axes, rows: Sequence[Mapping], key: str, cap: float | None,
           reference: float | None) -> bool:
    """Draw one metric's bars, clipped at ``cap``, the axis reaching ``reference``.

    Returns:
        Whether a bar was clipped.
    """
    values = [_number(row, key) for row in rows]
    drawn = [v if cap is None or v is None else min(v, cap) for v in values]
    clipped = any(v is not None and cap is not None and v > cap for v in values)
    largest = max([d for d in drawn if d is not None] + [reference or 0.0, 1e-12])
    right = cap if clipped else 1.15 * largest
    for y, (row, value, width) in enumerate(zip(rows, values, drawn, strict=True)):
        if value is None:
            if _missing(row, key):
                ax.text(0.0, y, f" {_missing(row, key)}", ha="left", color="0.35", **_TEXT,
                        **_ON_BAR)
            continue
        ax.barh(y, width, height=0.6, edgecolor="0.3", linewidth=0.6,
                **STYLES[row["verdict"]])
        if width < value:  # clipped: the true value, inside the bar's end
            ax.text(width, y, f"{_label(value)} ▸", ha="right", fontweight="bold", **_TEXT,
                    **_ON_BAR)
        elif width > 0.75 * right:  # a long bar: its label inside, so it stays on the panel
            ax.text(width, y, f"{_label(value)} ", ha="right", **_TEXT, **_ON_BAR)
        else:
            ax.text(width, y, f" {_label(value)}", ha="left", **_TEXT)
    ax.set_xlim(0.0, right)
    return clipped


def comparison_chart(rows: Sequence[Mapping], title: str | None = None) -> Figure:
    """Compare robots metric by metric, in the order given (first robot on top).

    Bars are styled by the row's ``verdict`` (:func:`dynsim.evaluation.ranking.verdict`):
    feasible, feasible if retimed, infeasible at any speed; an unreachable robot has no
    numbers and reads "unreachable", another missing number "n/a". Ratio panels carry a
    dashed line at 1, the drive limit, and end at :data:`CAP` × the limit; the cycle-time
    panel carries a dotted line at the specified (nominal) cycle time and ends at
    :data:`CAP` × it. A bar beyond the end is clipped there and labelled with its value.

    Args:
        rows: ranking rows (:func:`dynsim.evaluation.ranking.rank`), each a mapping with
            keys ``name``, ``verdict`` (one of the four above), ``reasons`` (each with a
            ``kind``),
            ``nominal_cycle_time_s`` [s], ``min_cycle_time_s`` [s] (or None),
            ``peak_torque_ratio``, ``peak_speed_ratio`` and ``energy_J`` [J].
        title: figure title.

    Returns:
        The figure; one axes per entry of :data:`METRICS`, each with one bar per robot
        that has a number for that metric, of width min(value, end of the panel).

    Raises:
        DynsimError: no rows, or a row lacks a key.
    """
    if not rows:
        raise DynsimError("comparison_chart needs at least one robot row")
    keys = ("name", "verdict", "reasons", "nominal_cycle_time_s",
            *(key for key, _, _ in METRICS))
    for i, row in enumerate(rows):
        missing = [key for key in keys if key not in row]
        if missing:
            raise DynsimError(f"comparison row {i} lacks {', '.join(missing)}; "
                              f"expected keys: {', '.join(keys)}")
    nominal = [float(row["nominal_cycle_time_s"]) for row in rows]
    fig = Figure(figsize=(3.4 * len(METRICS), 0.45 * len(rows) + 1.9), layout="constrained")
    axes = fig.subplots(1, len(METRICS), sharey=True)
    same = max(nominal) - min(nominal) <= 1e-9 * max(nominal)
    for ax, (key, label, ratio) in zip(axes, METRICS, strict=True):
        if key == "min_cycle_time_s":
            clipped = _panel(ax, rows, key, CAP * max(nominal), max(nominal))
            ys = range(len(rows))
            specified = ax.vlines(nominal, [y - 0.5 for y in ys], [y + 0.5 for y in ys],
                                  color="black", linestyle=":", linewidth=1.2,
                                  label="specified cycle time"
                                  + (f" ({nominal[0]:.2f} s)" if same else ""))
        else:
            clipped = _panel(ax, rows, key, CAP if ratio else None, 1.0 if ratio else None)
        if ratio:
            ax.axvline(1.0, color="tab:red", linestyle="--", linewidth=1.0)
        ax.set_xlabel(f"{label}\n(bars ▸ clipped at the axis end)" if clipped else label)
        ax.grid(True, axis="x", alpha=0.3)
    axes[0].set_yticks(range(len(rows)), [str(row["name"]) for row in rows])
    axes[0].set_ylim(len(rows) - 0.5, -0.5)
    legend = [Patch(facecolor=s["color"], hatch=s["hatch"], edgecolor="0.3", label=name)
              for name, s in STYLES.items()]
    legend.append(specified)
    fig.legend(handles=legend, loc="outside lower center", ncols=len(legend))
    if title:
        fig.suptitle(title)
    return fig


def cycle_time_sweep(values, cycle_times: Mapping[str, Sequence[float | None]], xlabel: str,
                     nominal: float | None = None, title: str | None = None) -> Figure:
    """Each robot's minimum cycle time against one swept task quantity (e.g. the payload).

    Args:
        values: the swept quantity, (K,), in the unit named by ``xlabel``.
        cycle_times: robot name -> K minimum cycle times [s]; None where the robot cannot
            do the task at any speed (the curve breaks there).
        xlabel: x-axis label with its unit, e.g. ``"payload [kg]"``.
        nominal: the specified cycle time [s], drawn as a dotted horizontal line; None: none.
        title: axes title.

    Returns:
        The figure; its axes hold one line per robot (values, cycle times with None as NaN),
        in the order given, then the nominal line.

    Raises:
        DynsimError: no robots, or a robot without one cycle time per value.
    """
    x = [float(v) for v in values]
    if not cycle_times:
        raise DynsimError("cycle_time_sweep needs at least one robot")
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    for name, times in cycle_times.items():
        if len(times) != len(x):
            raise DynsimError(f"cycle_time_sweep: {name} has {len(times)} cycle times for "
                              f"{len(x)} values")
        ax.plot(x, [math.nan if c is None else float(c) for c in times], "o-", label=name)
    if nominal is not None:
        ax.axhline(nominal, color="black", linestyle=":", linewidth=1.2,
                   label=f"specified ({nominal:.2f} s)")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("minimum cycle time [s]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    if title:
        ax.set_title(title)
    return fig
