"""Evaluations on an executor: tasks travel by value, robots by name, workers keep robots."""

from __future__ import annotations

from dataclasses import fields
from functools import cache
from types import MappingProxyType
from typing import Any, Protocol

import numpy as np

from dynsim.evaluation.metrics import Evaluation, evaluate
from dynsim.serial.robot import Robot, load_robot
from dynsim.specs.task import Task


class Executor(Protocol):
    """What the search needs of an executor: ``submit(fn, *args).result()``.

    :class:`concurrent.futures.Executor` and :class:`dask.distributed.Client` both qualify.
    """

    def submit(self, fn, *args, **kwargs) -> Any:  # noqa: D102
        ...


def portable_task(task: Task) -> dict:
    """``task`` as a dict of plain values that pickles (:func:`task_from_portable` undoes it)."""
    out = {}
    for f in fields(task):
        value = getattr(task, f.name)
        out[f.name] = dict(value) if isinstance(value, MappingProxyType) else value
    return out


def task_from_portable(state: dict) -> Task:
    """The :class:`Task` :func:`portable_task` made ``state`` from (validated again)."""
    return Task(**state)


@cache
def cached_robot(ref: str) -> Robot:
    """``load_robot(ref)``, once per process (a worker keeps its robots)."""
    return load_robot(ref)


def evaluate_at(robot_ref: str, task_state: dict, base: np.ndarray, motor: bool) -> Evaluation:
    """:func:`dynsim.evaluate` on a worker: the robot by name or file, the task by value."""
    return evaluate(cached_robot(robot_ref), task_from_portable(task_state), motor=motor,
                    base=base)
