"""A sweep's summary: each robot's minimum cycle time against each varied task field."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from dynsim.errors import DynsimError
from dynsim.plots._figure import Figure


def sweep_summary(rows: Sequence[Mapping], fields: Sequence[str],
                  title: str | None = None) -> Figure:
    """One panel per varied field: each robot's minimum cycle time against its values.

    With more than one varied field, a point is the best (smallest) minimum cycle time
    over the other fields' values at that value; rows without one (unreachable,
    infeasible at any speed, or an error) leave a gap.

    Args:
        rows: sweep rows with the varied fields, ``robot`` and ``min_cycle_time_s`` [s].
        fields: the varied fields, one panel each (numeric values on a numeric axis,
            others as categories).
        title: figure title.

    Raises:
        DynsimError: no fields.
    """
    if not fields:
        raise DynsimError("sweep_summary needs at least one varied field")
    fig = Figure(figsize=(4.2 * len(fields), 3.8), layout="constrained")
    robots = list(dict.fromkeys(str(r["robot"]) for r in rows))
    for k, name in enumerate(fields):
        ax = fig.add_subplot(1, len(fields), k + 1)
        values = list(dict.fromkeys(_key(r.get(name)) for r in rows))
        numeric = all(isinstance(v, float) for v in values)
        values = sorted(values) if numeric else values
        x = values if numeric else list(range(len(values)))
        for robot in robots:
            best = []
            for v in values:
                times = [float(r["min_cycle_time_s"]) for r in rows
                         if str(r["robot"]) == robot and _key(r.get(name)) == v
                         and r.get("min_cycle_time_s") is not None]
                best.append(min(times) if times else math.nan)
            ax.plot(x, best, "o-", label=robot)
        if not numeric:
            ax.set_xticks(x, [str(v) for v in values])
        ax.set_xlabel(name)
        ax.set_ylabel("minimum cycle time [s]")
        ax.grid(alpha=0.3)
        if len(fields) > 1:
            ax.set_title(f"best over {', '.join(f for f in fields if f != name)}",
                         fontsize="small")
    fig.axes[0].legend(fontsize="small")
    if title:
        fig.suptitle(title)
    return fig


def _key(value):
    """A varied value as a sortable, hashable key (numbers as float, the rest as text)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return str(value)
