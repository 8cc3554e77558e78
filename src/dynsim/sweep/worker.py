"""What a worker runs for one sweep row: plain values in, a plain row out.

Workers keep the robots they load (:func:`dynsim.evaluation.workers.cached_robot`), so a
robot is read and compiled once per worker, whatever the number of rows.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from dynsim.errors import DynsimError
from dynsim.evaluation.placement import place_robot
from dynsim.evaluation.workers import cached_robot
from dynsim.specs.task import parse_task


def run_row(task_data: Mapping[str, Any], task_source: str, combination: Mapping[str, Any],
            robot_ref: str, place: bool, motor: bool) -> dict:
    """The ranking row of ``robot_ref`` on the task with ``combination`` applied.

    Never raises for the row's own sake: bad input (a varied value the task refuses, a
    robot that cannot be loaded) gives a row with ``error`` set, as does an unexpected
    failure (``error`` starting with "internal error"), so one row never stops a sweep.

    Args:
        task_data: the task file's parsed YAML.
        task_source: its file name, for error messages.
        combination: varied task fields -> values, applied over ``task_data``.
        robot_ref: catalog name or robot file.
        place: search the task's placement region (False: the task's base).
        motor: include drive-train terms where the robot has drive data.
    """
    where = ", ".join(f"{k}={v!r}" for k, v in combination.items())
    try:
        task = parse_task(_varied(task_data, combination), f"{task_source} [{where}]")
        placement = place_robot(cached_robot(robot_ref), task, place or False, motor=motor)
        row = placement.evaluation.to_dict() | placement.row_fields()
        row["error"] = None
    except DynsimError as err:
        row = {"name": robot_ref, "error": str(err)}
    except Exception as err:  # noqa: BLE001 - a bug in one row must not end the sweep
        row = {"name": robot_ref, "error": f"internal error: {type(err).__name__}: {err}"}
    row["robot"] = robot_ref
    return row


def _varied(task_data: dict, combination: dict) -> dict:
    """The task file's data with the combination applied.

    A varied ``payload_kg`` keeps the payload's shape: its inertia (when the task gives one
    and the combination does not) is scaled with the mass, so the same part weighs more.
    """
    data = {**task_data, **combination}
    mass, inertia = task_data.get("payload_kg"), task_data.get("payload_inertia_kg_m2")
    if ("payload_kg" in combination and "payload_inertia_kg_m2" not in combination
            and isinstance(inertia, dict) and isinstance(mass, (int, float)) and mass > 0
            and isinstance(combination["payload_kg"], (int, float))):
        factor = combination["payload_kg"] / mass
        data["payload_inertia_kg_m2"] = {k: v * factor if isinstance(v, (int, float)) else v
                                         for k, v in inertia.items()}
    return data
