"""The main job: evaluate candidate robots on a task and rank them."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from dynsim.catalog import catalog
from dynsim.evaluation.metrics import Evaluation
from dynsim.evaluation.placement import Executor, Placement, place_robot
from dynsim.evaluation.ranking import rank
from dynsim.parallel import fork_map, one_blas_thread
from dynsim.serial.robot import Robot, load_robot
from dynsim.specs.task import Task, load_task


@dataclass(frozen=True, eq=False)
class Comparison:
    """Ranked evaluations of several robots on one task.

    Attributes:
        task: the task.
        criterion: label of the ranking criterion.
        rows: ranking rows (dicts, best first) as written to ranking.json.
        evaluations: the evaluations, in the same order as ``rows``.
        robots: the robots, in the same order as ``rows``.
        placements: each robot's placement (chosen base, what was tried), same order.
    """

    task: Task
    criterion: str
    rows: list[dict]
    evaluations: list[Evaluation]
    robots: list[Robot]
    placements: list[Placement] | None = None

    @property
    def best(self) -> Evaluation | None:
        """The top-ranked feasible robot's evaluation, or None if none is feasible."""
        first = self.evaluations[0] if self.evaluations else None
        return first if first is not None and first.feasible else None


@one_blas_thread()
def compare(task: Task | str | None = None, robots: Sequence[Robot | str] | None = None,
            criterion: str = "cycle_time",
            motor: bool = True, progress: Callable[[int, int, Evaluation], None] | None = None,
            place: bool | None = None, executor: Executor | None = None,
            workers: int | None = 1) -> Comparison:
    """Evaluate ``robots`` (default: the whole catalog) on ``task`` (default: "default").

    Args:
        task: a Task, a bundled task name or a task .yaml path.
        robots: Robot objects or names/paths accepted by :func:`dynsim.load_robot`.
        criterion: ``cycle_time`` (default), ``energy``, ``peak_torque``, ``peak_speed`` or
            a weights .yaml file.
        motor: include drive-train terms for robots that have motor data.
        progress: called as ``progress(k, count, evaluation)`` after each robot.
        place: None: each robot at its best base in the task's placement region, where
            the task has one; False: at the task's bases only; True: search (a task
            without a region is an error). See :mod:`dynsim.evaluation.placement`.
        executor: evaluates placement candidates in parallel (robots given by name or
            file travel by that name).
        workers: processes evaluating the robots side by side
            (:func:`dynsim.parallel.fork_map`; None: the idle cores); 1 (the default) and
            any executor keep them in this process. The result is the same.
    """
    task = task if isinstance(task, Task) else load_task(task or "default")
    names = list(catalog()) if robots is None else list(robots)
    loaded = [r if isinstance(r, Robot) else load_robot(r) for r in names]
    # -- placement: each robot at its best base (dynsim.evaluation.placement) --
    def placed(k: int) -> Placement:
        ref = names[k]
        return place_robot(loaded[k], task, place, motor=motor, executor=executor,
                           robot_ref=ref if isinstance(ref, str) else None)

    placements = []
    for k, placement in enumerate(fork_map(placed, range(len(loaded)),
                                           workers=1 if executor is not None else workers), 1):
        placements.append(placement)
        if progress is not None:
            progress(k, len(loaded), placement.evaluation)
    evaluations = [p.evaluation for p in placements]
    label, rows, order = rank(evaluations, criterion)
    for row, i in zip(rows, order, strict=True):
        row.update(placements[i].row_fields())
    # -- end of placement --
    return Comparison(task, label, rows, [evaluations[i] for i in order],
                      [loaded[i] for i in order], [placements[i] for i in order])
