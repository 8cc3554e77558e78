"""Sweep files: a task, candidate robots and the task fields to vary (their cartesian product).

Schema (``?`` marks optional keys)::

    task: default                 # a bundled task name or a task file (relative to this file)
    robots?: [ur5, ur10, puma560] # catalog names or robot files; default: the catalog
    vary:                         # task fields -> the values to try; every combination runs
      payload_kg: [0.5, 2.0, 4.0]
      speed_m_s: [0.5, 1.0]
    place?: false                 # run the placement search per row (the task's region)
    rigid?: false                 # rigid bodies only (ignore drive data)
    criterion?: cycle_time        # ranking within each combination (as ``dynsim compare``)
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dynsim import fields as f
from dynsim._io import read_yaml
from dynsim.catalog import catalog
from dynsim.data import TASKS_DIR, bundled, is_path
from dynsim.errors import SpecError
from dynsim.evaluation.ranking import CRITERIA
from dynsim.specs.task import TASK_FIELDS, parse_task

_KEYS = ("task", "robots", "vary", "place", "rigid", "criterion")


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: everything a worker needs travels in it as plain values.

    Attributes:
        task_data: the task file's parsed YAML (a plain mapping).
        task_source: where it came from (named in errors).
        robots: catalog names or robot file paths, in order.
        vary: task field -> values, in the file's order.
        place: run the placement search per row.
        motor: include drive-train terms where a robot has drive data.
        criterion: ranking criterion within each combination.
        source: the sweep file, or "".
    """

    task_data: Mapping[str, Any]
    task_source: str
    robots: tuple[str, ...]
    vary: Mapping[str, tuple] = field(default_factory=dict)
    place: bool = False
    motor: bool = True
    criterion: str = "cycle_time"
    source: str = ""

    def combinations(self) -> list[dict[str, Any]]:
        """Every combination of the varied values, the last field varying fastest."""
        keys = list(self.vary)
        return [dict(zip(keys, values, strict=True))
                for values in itertools.product(*(self.vary[k] for k in keys))]

    def jobs(self) -> list[tuple[dict[str, Any], str]]:
        """(combination, robot) of every row, in output order."""
        return [(combo, robot) for combo in self.combinations() for robot in self.robots]

    def fingerprint(self) -> str:
        """Hash of what the rows depend on besides the combination and the robot."""
        from importlib.metadata import version

        text = json.dumps([self.task_data, self.place, self.motor, version("dynsim")],
                          sort_keys=True, default=str)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def row_key(combination: Mapping[str, Any], robot: str) -> str:
    """The key of one row: its varied values and its robot (as JSON text)."""
    return json.dumps([sorted(combination.items()), robot], default=str)


def parse_sweep(data: Any, source: str = "", base_dir: Path | None = None) -> SweepSpec:
    """A :class:`SweepSpec` from parsed YAML; errors name ``source`` and the field."""
    data = f.mapping(source, "", data)
    f.check_keys(source, "", data, required=("task", "vary"), optional=_KEYS)
    task_path = _task_path(source, f.text(source, "task", data["task"]), base_dir)
    task_data = f.mapping(str(task_path), "", read_yaml(task_path))
    parse_task(task_data, str(task_path))  # the task as written must be valid
    robots = data.get("robots")
    if robots is None:
        robots = list(catalog())
    if not isinstance(robots, list) or not robots:
        raise SpecError(source, "robots", f"expected a non-empty list of robot names or files, "
                        f"got {robots!r}")
    names = [f.text(source, f"robots[{i}]", r) for i, r in enumerate(robots)]
    names = [str(_relative(n, base_dir)) if is_path(n) else n for n in names]
    if len(set(names)) != len(names):
        raise SpecError(source, "robots", "a robot is listed twice")
    vary = f.mapping(source, "vary", data["vary"])
    if not vary:
        raise SpecError(source, "vary", "expected at least one task field to vary")
    for key, values in vary.items():
        if key not in TASK_FIELDS or key == "name":
            raise SpecError(source, f"vary.{key}", f"not a task field one can vary; task "
                            f"fields: {', '.join(k for k in TASK_FIELDS if k != 'name')}")
        if not isinstance(values, list) or not values:
            raise SpecError(source, f"vary.{key}", f"expected a non-empty list of values, "
                            f"got {values!r}")
        _check_values(source, key, values)
    _check_robots(source, names, task_data, str(task_path))
    place = _flag(source, "place", data.get("place", False))
    if place and "placement" not in task_data and not task_data.get("placements"):
        raise SpecError(source, "place", f"the task {task_path.name} has no placement region "
                        "(placement: {x_m: [low, high], ...}) to search")
    criterion = f.text(source, "criterion", data.get("criterion", "cycle_time"))
    if criterion not in CRITERIA and not criterion.endswith((".yaml", ".yml")):
        raise SpecError(source, "criterion", f"unknown criterion {criterion!r}; expected one "
                        f"of {', '.join(CRITERIA)} or a weights .yaml file")
    return SweepSpec(task_data=task_data, task_source=str(task_path), robots=tuple(names),
                     vary={str(k): tuple(v) for k, v in vary.items()},
                     place=place,
                     motor=not _flag(source, "rigid", data.get("rigid", False)),
                     criterion=criterion, source=source)


def _check_values(source: str, key: str, values: list) -> None:
    """Refuse a value given twice (a row is its values and its robot).

    A value that makes the task invalid is not refused here: its rows record the error
    and the sweep goes on (:func:`dynsim.sweep`).
    """
    for i, value in enumerate(values):
        if any(value == other for other in values[:i]):
            raise SpecError(source, f"vary.{key}[{i}]", f"{value!r} is already given; "
                            "expected each value once")


def _check_robots(source: str, names: Sequence[str], task_data: Mapping[str, Any],
                  task_source: str) -> None:
    """Refuse an unknown robot, and task ``bases``/``placements`` entries naming none.

    A robot is a catalog name or an existing file.
    """
    known = set(catalog())
    for i, name in enumerate(names):
        if is_path(name):
            if not Path(name).is_file():
                raise SpecError(source, f"robots[{i}]", f"no such robot file {name!r}")
        elif name not in known:
            close = difflib.get_close_matches(name, sorted(known), n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise SpecError(source, f"robots[{i}]", f"no catalog robot is named {name!r}"
                            f"{hint}; `dynsim robots` lists them")
    parse_task(task_data, task_source).check_bases(known | set(names))


def load_sweep(path: str | os.PathLike[str]) -> SweepSpec:
    """Read and validate a sweep file (see the module schema)."""
    path = Path(path)
    if not path.is_file():
        raise SpecError(str(path), "", "is a folder; expected a sweep .yaml file"
                        if path.is_dir() else "no such sweep file")
    return parse_sweep(read_yaml(path), str(path), path.parent)


def sweep_spec(spec: SweepSpec | Mapping | str | os.PathLike[str]) -> SweepSpec:
    """``spec`` as a :class:`SweepSpec`: one already, a mapping as in a file, or a file path."""
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, Mapping):
        return parse_sweep(spec, "sweep")
    return load_sweep(spec)


def _task_path(source: str, name: str, base_dir: Path | None) -> Path:
    if is_path(name):
        path = _relative(name, base_dir)
        if not path.is_file():
            raise SpecError(source, "task", f"no such task file {str(path)!r}")
        return path
    return bundled(name, TASKS_DIR, "task")


def _relative(name: str, base_dir: Path | None) -> Path:
    path = Path(name)
    return path if path.is_absolute() or base_dir is None else base_dir / path


def _flag(source: str, key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise SpecError(source, key, f"expected true or false, got {value!r}")
    return value


def jobs_left(jobs: Sequence[tuple[dict, str]], done: Mapping[str, Any]) -> list[int]:
    """Indices of the jobs whose row is not in ``done`` (keyed by :func:`row_key`)."""
    return [i for i, (combo, robot) in enumerate(jobs) if row_key(combo, robot) not in done]
