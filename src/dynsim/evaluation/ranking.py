"""Order evaluated robots by a criterion: feasible first, ties broken by a fixed rule.

Order of classes: (1) feasible as specified; (2) infeasible as specified but able to do
the path at some speed (they have a minimum cycle time); (3) unable at any speed
(unreachable, or gravity alone over a torque limit). Within a class: the criterion
(lower is better), then the peak torque ratio, then the name — so the order is total and
reproducible.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

from dynsim import fields as f
from dynsim._io import read_yaml
from dynsim.errors import DynsimError, SpecError
from dynsim.evaluation.metrics import SPEED_DEPENDENT, Evaluation

#: Built-in criteria: row key minimised.
CRITERIA = {
    "cycle_time": "min_cycle_time_s",
    "energy": "energy_J",
    "peak_torque": "peak_torque_ratio",
    "peak_speed": "peak_speed_ratio",
}

#: What a ranking row says a robot can do, in ranking order (see :func:`verdict`).
VERDICTS = ("feasible", "feasible if retimed", "infeasible at any speed", "unreachable")


def verdict(row: Mapping) -> str:
    """Which of :data:`VERDICTS` a ranking row is.

    ``feasible``: does the task as specified. ``feasible if retimed``: over a torque or speed
    limit at the task's own timing, nothing another timing cannot cure, and a minimum
    (time-optimal) cycle time exists — which may be shorter than the specified one.
    ``unreachable``: the path leaves its reach, so nothing was computed. ``infeasible at
    any speed``: the rest (gravity alone over a torque limit, a payload above the rating,
    a singularity on the path, model disagreement, unknown limits, invalid torques).
    """
    kinds = {r["kind"] for r in row["reasons"]}
    if row["feasible"]:
        return VERDICTS[0]
    if "unreachable" in kinds:
        return VERDICTS[3]
    if row["min_cycle_time_s"] is not None and kinds <= set(SPEED_DEPENDENT):
        return VERDICTS[1]
    return VERDICTS[2]


#: Metrics a weights file may name.
WEIGHTABLE = ("min_cycle_time_s", "energy_J", "peak_torque_ratio", "peak_speed_ratio",
              "rms_torque_ratio")


def load_weights(path: str | Path) -> dict[str, float]:
    """Read ``{weights: {metric: weight, ...}}`` from a YAML file (weights >= 0)."""
    source = str(path)
    data = f.mapping(source, "", read_yaml(path))
    f.check_keys(source, "", data, ("weights",), ("description",))
    weights = f.mapping(source, "weights", data["weights"])
    f.check_keys(source, "weights", weights, (), WEIGHTABLE)
    out = {k: f.number(source, f"weights.{k}", v, minimum=0.0) for k, v in weights.items()}
    if not any(out.values()):
        raise SpecError(source, "weights", "at least one weight must be > 0")
    return out


def criterion_function(criterion: str, rows: Sequence[Mapping]) -> tuple[str, Callable]:
    """(label, key(row) -> float) for a built-in criterion name or a weights-file path.

    A weighted score is Σ wᵢ · metricᵢ / bestᵢ, with bestᵢ the best value among the robots
    that can do the path at some speed (those that cannot do not move the normalisation).
    """
    if criterion in CRITERIA:
        key = CRITERIA[criterion]
        return criterion, lambda row: _value(row, key)
    if criterion.endswith((".yaml", ".yml")):
        weights = load_weights(criterion)
        able = [r for r in rows if r["min_cycle_time_s"] is not None]  # classes 1 and 2
        best = {k: min((_value(r, k) for r in able if math.isfinite(_value(r, k))),
                       default=1.0) or 1.0 for k in weights}

        def score(row: Mapping) -> float:
            return sum(w * _value(row, k) / best[k] for k, w in weights.items() if w)

        return f"weighted ({Path(criterion).name})", score
    raise DynsimError(f"unknown criterion {criterion!r}; expected one of "
                      f"{', '.join(CRITERIA)} or a weights .yaml file")


def rank(evaluations: Sequence[Evaluation], criterion: str = "cycle_time"
         ) -> tuple[str, list[dict], list[int]]:
    """Rank ``evaluations``.

    Returns:
        (criterion label, rows best first with ``rank`` and ``score``, the index into
        ``evaluations`` of each row).
    """
    rows = [e.to_dict() for e in evaluations]
    label, key = criterion_function(criterion, rows)

    def order(row: Mapping) -> tuple:
        klass = min(VERDICTS.index(verdict(row)), 2)  # unreachable ranks with "at any speed"
        return (klass, key(row) if klass < 2 else 0.0, _value(row, "peak_torque_ratio"),
                row["name"])

    for row in rows:
        row["score"] = key(row) if row["min_cycle_time_s"] is not None else None
        row["verdict"] = verdict(row)
    order_idx = sorted(range(len(rows)), key=lambda i: order(rows[i]))
    ranked = [rows[i] for i in order_idx]
    for k, row in enumerate(ranked, 1):
        row["rank"] = k
    return label, ranked, order_idx


def _value(row: Mapping, key: str) -> float:
    v = row.get(key)
    return math.inf if v is None else float(v)
