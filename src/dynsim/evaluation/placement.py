"""Each robot at its best base pose: a cheap reach screen, few full evaluations, a local refine.

The objective is :attr:`Evaluation.min_cycle_time_s` among feasible placements; where no
placement is feasible, the one closest to feasible (:func:`score`). The search costs a
few full evaluations (:func:`dynsim.evaluate`) and some cheap screens
(:func:`dynsim.evaluation.screen.screen`):

1. **screen** a grid over the region (:data:`SCREEN_GRID` points along every free
   coordinate of :class:`~dynsim.specs.task.PlacementRegion`): inverse kinematics at the
   ends, the middle and the cruise ends of every segment, batched across all candidates,
   starting on the IK branch the plan starts on and carried from sample to sample; a
   reached candidate gets the cycle time at which its fastest joint meets its speed
   limit at those samples (an optimistic estimate: the sampled speeds are at most the
   peaks, and torque limits only lengthen a cycle), a lower bound on any timing of its
   path (the slowest joint's sampled travel at its speed limit), and the static torque
   gravity and the payload ask there;
2. **evaluate** fully the best screened candidate, then the next ones while their
   lower bound could beat the best evaluated cycle time (at most
   :data:`INITIAL_EVALUATIONS`);
3. **refine** by a compass (pattern) search from the best one: the neighbours at ± one
   step along each free coordinate are screened, the most promising whose lower bound
   could beat it by :data:`REFINE_GAIN` evaluated,
   an improvement taken, else the step halved (down to :data:`MIN_STEP`), within
   :data:`MAX_EVALUATIONS` full evaluations in all.

A robot that no candidate lets reach the path (or hold its load) is evaluated once, at
the candidate closest to it, so that its reasons say where and by how much it fails.

Deterministic for a given task (seeded IK starts, fixed grids and polling order), and the
same with or without an executor: the candidates of each stage are chosen before any is
evaluated, so an executor only evaluates them in parallel.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from dynsim.errors import SpecError
from dynsim.evaluation.metrics import Evaluation, evaluate
from dynsim.evaluation.ranking import VERDICTS, verdict
from dynsim.evaluation.screen import Screen, screen
from dynsim.evaluation.workers import Executor, evaluate_at, portable_task
from dynsim.parallel import one_blas_thread
from dynsim.serial.robot import Robot
from dynsim.spatial import matrix_to_rpy
from dynsim.specs.task import PlacementRegion, Task

#: Grid points per free coordinate of the screen: x, y, z, yaw.
SCREEN_GRID = (3, 3, 3, 3)

#: Most full evaluations of grid candidates (best screened first) before the refinement.
INITIAL_EVALUATIONS = 3

#: Neighbours evaluated fully per poll of the refinement (the best screened ones).
POLL_EVALUATIONS = 1

#: Most full evaluations of one search (initial ones and refinement together).
MAX_EVALUATIONS = 6

#: Least gain in the estimated cycle time (a fraction) for which the refinement spends a
#: full evaluation on a neighbour (the grid's candidates need none).
REFINE_GAIN = 0.01

#: Smallest refinement step: translation [m], rotation [rad].
MIN_STEP = (0.01, math.radians(2.0))



# -- the objective -----------------------------------------------------------------------------
def score(evaluation: Evaluation) -> tuple[int, float, float]:
    """Sort key of an evaluation, lower is better: (verdict class, value, tie-break).

    Feasible placements by ``min_cycle_time_s`` (the time-optimal cycle time, the row's
    headline); then those feasible if retimed, by the same; then those infeasible at any
    speed, by the worst peak torque ratio; then the unreachable ones, by how far their
    best IK attempt is off [m] (closest to feasible first).
    """
    row = evaluation.to_dict()
    klass = VERDICTS.index(verdict(row))
    inf = math.inf
    if klass <= 1:
        return klass, float(evaluation.min_cycle_time_s), 0.0
    if klass == 2:
        peak = row["peak_torque_ratio"]
        return klass, inf if row["min_cycle_time_s"] is None else row["min_cycle_time_s"], \
            inf if peak is None else float(peak)
    off = next((r.value for r in evaluation.reasons if r.kind == "unreachable"), None)
    return klass, inf if off is None else float(off), 0.0


# -- the search --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Trial:
    """One fully evaluated placement.

    Attributes:
        offset: ``[dx, dy, dz, ψ]`` from the nominal base [m, m, m, rad], (4,).
        verdict: the evaluation's verdict (see :func:`dynsim.evaluation.ranking.verdict`).
        min_cycle_time_s: its minimum cycle time [s], or None.
    """

    offset: tuple[float, float, float, float]
    verdict: str
    min_cycle_time_s: float | None


@dataclass(frozen=True, eq=False)
class Placement:
    """A robot at the best base pose found in its region (or at its fixed base).

    Attributes:
        evaluation: the full evaluation at ``base``.
        base: chosen base pose in the cell, (4, 4).
        offset: ``[dx, dy, dz, ψ]`` of ``base`` from the nominal base [m, m, m, rad], (4,).
        region: the region searched, or None for a fixed base.
        trials: every full evaluation of the search, in the order made.
        screened: how many candidates the screens looked at.
    """

    evaluation: Evaluation
    base: np.ndarray
    offset: np.ndarray
    region: PlacementRegion | None
    trials: tuple[Trial, ...]
    screened: int = 0

    def row_fields(self) -> dict:
        """The ranking row's placement fields (JSON-ready)."""
        return {
            "base_position_m": [float(v) for v in self.base[:3, 3]],
            "base_rpy_deg": [round(float(v), 9) + 0.0  # no -0 or 1e-15 from round-off
                             for v in np.degrees(matrix_to_rpy(self.base[:3, :3]))],
            "placement_offset": {"x_m": float(self.offset[0]), "y_m": float(self.offset[1]),
                                 "z_m": float(self.offset[2]),
                                 "yaw_deg": float(np.degrees(self.offset[3]))},
            "placement_region": None if self.region is None else self.region.to_dict(),
            "placements_evaluated": len(self.trials),
            "placements_screened": self.screened,
        }


@one_blas_thread()
def search_placement(robot: Robot, task: Task, region: PlacementRegion | None = None, *,
          motor: bool = True, executor: Executor | None = None, robot_ref: str | None = None,
          max_evaluations: int = MAX_EVALUATIONS) -> Placement:
    """The base pose in ``region`` with the smallest minimum cycle time among feasible ones.

    Where none is feasible: the one closest to feasible (:func:`score`); its reasons
    name the region. See the module docstring for the search.

    Args:
        robot: the robot.
        task: the task; its base (or ``bases`` entry) is the nominal base.
        region: offsets searched (default: the task's region for this robot; None there
            too: the nominal base alone).
        motor: include drive-train terms where the robot has motor data.
        executor: evaluates candidates in parallel (``submit(fn, *args).result()``), with
            the robot loaded on the worker from ``robot_ref``; the result is the same.
        robot_ref: catalog name or file the robot was loaded from; without one the
            executor is not used (a Robot object does not travel).
        max_evaluations: most full evaluations.
    """
    region = task.placement_for(robot.name) if region is None else region
    nominal = task.base_for(robot.name)
    runner = _Runner(robot, task, nominal, region, motor, executor, robot_ref)
    if region is None or not region.free.any():
        offset = np.zeros(4) if region is None else region.low
        return runner.result(runner.evaluate([offset])[0], 0)
    offsets = grid(region)
    scr = screen(robot, task, region.base(nominal, offsets))
    screened = len(offsets)
    if not scr.able.any():  # nothing reaches the path, or holds the load, anywhere:
        return runner.result(runner.evaluate(offsets[scr.order()[:1]])[0], screened)  # the closest
    best = min(runner.evaluate(offsets[scr.order()[:1]]), key=lambda t: t[0])
    while len(runner.trials) < min(INITIAL_EVALUATIONS, max_evaluations):  # more of the grid
        more = [i for i in _worth(scr, best[2]) if not runner.tried(offsets[i])]
        if not more:
            break
        best = min([best, *runner.evaluate(offsets[more[:POLL_EVALUATIONS]])],
                   key=lambda t: t[0])
    step = np.where(region.free, (region.high - region.low) / (np.array(SCREEN_GRID) - 1) / 2,
                    0.0)
    floor = np.array([MIN_STEP[0]] * 3 + [MIN_STEP[1]])
    while len(runner.trials) < max_evaluations and np.any((step >= floor)[region.free]):
        around = [o for o in _neighbours(best[1], step, region) if not runner.tried(o)]
        poll = screen(robot, task, region.base(nominal, np.array(around))) if around else None
        screened += len(around)
        picks = [] if poll is None else _worth(poll, best[2], REFINE_GAIN)
        picks = picks[:min(POLL_EVALUATIONS, max_evaluations - len(runner.trials))]
        better = min(runner.evaluate(np.array(around)[picks]), key=lambda t: t[0],
                     default=None) if picks else None
        if better is not None and better[0] < best[0]:
            best = better
        else:
            step = step / 2
    return runner.result(best, screened)


def _worth(scr: Screen, incumbent: Evaluation, gain: float = 0.0) -> list[int]:
    """Screened candidates worth a full evaluation against ``incumbent``, most promising first.

    The screen's :attr:`~dynsim.evaluation.screen.Screen.least_cycle_time` is a lower
    bound on any cycle time of the candidate's path, so where the incumbent has a minimum
    cycle time only candidates bounded below it (by the fraction ``gain`` at least) can
    beat it (by that much), the most promising first by the screen's speed-bound estimate;
    otherwise (the incumbent is infeasible at any speed or unreachable) every reached
    candidate may.
    """
    order = [int(i) for i in scr.order()]
    if incumbent.min_cycle_time_s is None or score(incumbent)[0] > 1:
        return [i for i in order if scr.reachable[i]]
    bound = incumbent.min_cycle_time_s * (1 - max(gain, 1e-9))
    return [i for i in order if scr.able[i] and scr.least_cycle_time[i] < bound]


def grid(region: PlacementRegion, points: Sequence[int] = SCREEN_GRID) -> np.ndarray:
    """Offsets (N, 4) of a regular grid over the region's free coordinates.

    A coordinate whose range is empty keeps its single value; a full turn of yaw does
    not repeat its end point.
    """
    axes = []
    for k, (lo, hi, count) in enumerate(zip(region.low, region.high, points, strict=True)):
        if hi <= lo:
            axes.append(np.array([lo]))
        elif k == 3 and hi - lo >= 2 * math.pi - 1e-9:
            axes.append(np.linspace(lo, hi, count, endpoint=False))
        else:
            axes.append(np.linspace(lo, hi, count))
    return np.array(list(itertools.product(*axes)))


def _neighbours(offset: np.ndarray, step: np.ndarray, region: PlacementRegion) -> list:
    """The compass points ``offset ± step`` along each free coordinate, clipped to the region."""
    out = []
    for k in np.flatnonzero(region.free):
        for sign in (1.0, -1.0):
            x = np.array(offset, float)
            x[k] = np.clip(x[k] + sign * step[k], region.low[k], region.high[k])
            if np.abs(x - offset).max() > 1e-12:
                out.append(x)
    return out


class _Runner:
    """Full evaluations of one search: locally or on an executor, recorded as trials."""

    def __init__(self, robot: Robot, task: Task, nominal: np.ndarray,
                 region: PlacementRegion | None, motor: bool, executor: Executor | None,
                 robot_ref: str | None) -> None:
        self.robot, self.task, self.nominal, self.region = robot, task, nominal, region
        # only a robot given by name or file can be loaded on a worker
        self.motor, self.executor = motor, executor if robot_ref else None
        self.ref = robot_ref
        self.trials: list[Trial] = []
        self.seen: list[np.ndarray] = []

    def tried(self, offset: np.ndarray) -> bool:
        return any(np.abs(offset - s).max() < 1e-9 for s in self.seen)

    def _base(self, offset: np.ndarray) -> np.ndarray:
        return self.nominal if self.region is None else self.region.base(self.nominal, offset)

    def evaluate(self, offsets: np.ndarray) -> list[tuple[tuple, np.ndarray, Evaluation]]:
        """(score, offset, evaluation) for each offset, in order."""
        bases = [self._base(np.asarray(o, float)) for o in offsets]
        if self.executor is None:
            evs = [evaluate(self.robot, self.task, motor=self.motor, base=b) for b in bases]
        else:
            state = portable_task(self.task)
            futures = [self.executor.submit(evaluate_at, self.ref, state, b, self.motor)
                       for b in bases]
            evs = [f.result() for f in futures]
        out = []
        for offset, ev in zip(offsets, evs, strict=True):
            offset = np.asarray(offset, float)
            self.seen.append(offset)
            self.trials.append(Trial(tuple(float(v) for v in offset),
                                     verdict(ev.to_dict()), ev.min_cycle_time_s))
            out.append((score(ev) + (float(np.abs(offset).sum()),), offset, ev))
        return out

    def result(self, best: tuple, screened: int) -> Placement:
        _, offset, ev = best
        if self.region is not None and not ev.feasible and ev.reasons:
            first = ev.reasons[0]
            tried = (f"the best of {len(self.trials)} placements" if len(self.trials) > 1
                     else "the one placement")
            where = (f"{tried} evaluated ({screened} "
                     f"screened) in the region {self.region.describe()}")
            ev = _with_reasons(ev, (type(first)(first.kind, f"{first.message} [{where}]",
                                                first.time_s, first.joint, first.value),
                                    *ev.reasons[1:]))
        return Placement(ev, self._base(offset), offset, self.region, tuple(self.trials),
                         screened)


def _with_reasons(ev: Evaluation, reasons: tuple) -> Evaluation:
    return replace(ev, reasons=reasons)


def place_robot(robot: Robot, task: Task, place: bool | None = None, *, motor: bool = True,
                 executor: Executor | None = None, robot_ref: str | None = None) -> Placement:
    """``robot`` on ``task`` at its best placement, or at its fixed base.

    Args:
        robot: the robot.
        task: the task.
        place: None: search where the task gives this robot a region; False: the task's
            base only; True: search, and a task without a region is an error.
        motor: include drive-train terms where the robot has motor data.
        executor: see :func:`search_placement`.
        robot_ref: see :func:`search_placement`.

    Raises:
        SpecError: ``place`` is True and the task has no region for this robot.
    """
    region = task.placement_for(robot.name)
    if place and region is None:
        raise SpecError(task.source, "placement", f"no placement region for {robot.name} "
                        "(add placement: {x_m: [low, high], ...} to the task)")
    if place is False or region is None:
        base = task.base_for(robot.name)
        ev = evaluate(robot, task, motor=motor, base=base)
        return Placement(ev, base, np.zeros(4), None,
                         (Trial((0.0, 0.0, 0.0, 0.0), verdict(ev.to_dict()),
                                ev.min_cycle_time_s),))
    return search_placement(robot, task, region, motor=motor, executor=executor,
                            robot_ref=robot_ref)


# -- the placement map -------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PlacementMap:
    """The full objective over an x–y grid of the region, at the chosen z and yaw.

    Attributes:
        robot: robot name.
        x, y: offsets of the grid [m], (nx,) and (ny,).
        z, yaw: the fixed offset in z [m] and yaw [rad] (the chosen placement's).
        cycle_time: ``min_cycle_time_s`` [s] of each cell, NaN where there is none, (ny, nx).
        verdict: each cell's verdict (:data:`dynsim.evaluation.ranking.VERDICTS`), (ny, nx).
        chosen: the chosen placement's (x, y) offset [m], (2,).
    """

    robot: str
    x: np.ndarray
    y: np.ndarray
    z: float
    yaw: float
    cycle_time: np.ndarray
    verdict: np.ndarray
    chosen: np.ndarray


def placement_map(robot: Robot, task: Task, placement: Placement, points: int = 5, *,
                  motor: bool = True, executor: Executor | None = None,
                  robot_ref: str | None = None) -> PlacementMap:
    """Evaluate ``robot`` at every cell of a ``points`` × ``points`` grid of x and y.

    The grid spans the placement's region (a fixed coordinate keeps its one value) at
    the chosen placement's z and yaw. Cells the screen (:func:`screen`) cannot carry
    through the path are marked unreachable without more; every other cell costs one
    full evaluation (in parallel on ``executor``, as :func:`search_placement`).

    Raises:
        SpecError: the placement has no region.
    """
    region = placement.region
    if region is None:
        raise SpecError(task.source, "placement", f"{robot.name} was evaluated at a fixed "
                        "base: there is no region to map")
    xs, ys = (np.linspace(lo, hi, points) if hi > lo else np.array([lo])
              for lo, hi in (region.x, region.y))
    nominal = task.base_for(robot.name)
    runner = _Runner(robot, task, nominal, region, motor, executor, robot_ref)
    offsets = np.array([[x, y, placement.offset[2], placement.offset[3]] for y in ys
                        for x in xs])
    reached = screen(robot, task, region.base(nominal, offsets)).reachable
    times = np.full(len(offsets), np.nan)
    verdicts = np.full(len(offsets), VERDICTS[3], dtype=object)
    for (_, _, ev), k in zip(runner.evaluate(offsets[reached]), np.flatnonzero(reached),
                             strict=True):
        times[k] = np.nan if ev.min_cycle_time_s is None else ev.min_cycle_time_s
        verdicts[k] = verdict(ev.to_dict())
    times, verdicts = times.reshape(len(ys), len(xs)), verdicts.reshape(len(ys), len(xs))
    return PlacementMap(robot.name, xs, ys, float(placement.offset[2]),
                        float(placement.offset[3]), times, verdicts, placement.offset[:2].copy())
