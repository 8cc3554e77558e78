"""The placement screen: cheap verdicts on many candidate base poses at once.

Inverse kinematics at the ends, the middle and the cruise ends of every segment of the
task's path, batched across all candidates, starting on the IK branch the plan starts on
(:func:`start_solutions`) and carried from sample to sample; a reached candidate gets an
optimistic speed-limited cycle time and the static torque gravity and the payload ask
(:class:`Screen`). Kinematics and gravity only: no full evaluation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.errors import UnreachableError
from dynsim.evaluation.metrics import MAX_BRANCHES
from dynsim.motion.cartesian import cartesian_path
from dynsim.rigid import GRAVITY, Payload
from dynsim.serial import ik
from dynsim.serial.robot import Robot
from dynsim.spatial import inverse
from dynsim.specs.task import Task

#: IK tolerance of the screen [m, rad]: coarse, a screen only ranks candidates.
SCREEN_TOL = 1e-8


@dataclass(frozen=True, eq=False)
class Screen:
    """Cheap verdicts on candidate base poses (kinematics and gravity only).

    Attributes:
        reached: fraction of the coarse samples one IK branch carried through, (C,)
            (1: every sample reached within the joint limits).
        error: pose error [m + rad] at the first sample not reached, 0 where all were, (C,).
        cycle_time: the cycle time [s] at which the fastest joint, per the joint rates at
            the coarse samples, meets its (margined) speed limit, dwells kept, (C,); inf
            where not all samples were reached. An estimate of ``min_cycle_time_s`` where
            a speed limit binds.
        static_ratio: worst |gravity and payload torque| / margined limit at the samples,
            (C,); inf where not all were reached.
        least_cycle_time: a lower bound [s] on the cycle time of any timing of the joint
            path, the time-optimal one included: per segment, the slowest joint's travel
            through the coarse samples (at most its travel along the path) at its
            (margined) speed limit, dwells kept, (C,); inf where not all were reached.
    """

    reached: np.ndarray
    error: np.ndarray
    cycle_time: np.ndarray
    static_ratio: np.ndarray
    least_cycle_time: np.ndarray

    @property
    def reachable(self) -> np.ndarray:
        """True where every coarse sample was reached, (C,)."""
        return self.reached >= 1.0

    @property
    def able(self) -> np.ndarray:
        """Reached and able to hold the static load at every coarse sample, (C,)."""
        return self.reachable & (self.static_ratio <= 1.0)

    def order(self) -> np.ndarray:
        """Candidate indices, most promising first.

        Reached and able to hold the static load: by estimated cycle time; reached but not:
        by the static ratio; the rest: the farthest along the path first, then the
        smallest error. Ties keep the candidates' order.
        """
        klass = np.where(self.able, 0, np.where(self.reachable, 1, 2))
        value = np.where(self.able, self.cycle_time,
                         np.where(self.reachable, self.static_ratio, self.error))
        return np.lexsort((np.arange(len(klass)), value, -self.reached, klass))


@dataclass(frozen=True, eq=False)
class CoarsePath:
    """A task's path at a few points per moving segment (the screen's samples).

    Attributes:
        poses: flange poses in the cell frame (those that put the task's TCP on its
            path), (M, 4, 4).
        tangent: ``dX/dr`` [m, rad] of each point's segment at it, cell frame, (M, 6).
        rate: ṙ [1/s] of the task's profile at each point, (M,).
        moving_time: time spent moving [s].
        dwell_time: time at rest [s].
        segments: moving segments (each has the same number of points).
    """

    poses: np.ndarray
    tangent: np.ndarray
    rate: np.ndarray
    moving_time: float
    dwell_time: float
    segments: int = 0


def coarse_path(task: Task) -> CoarsePath:
    """The ends, the middle and the ends of the cruise (the fastest stretch) of each segment.

    Where the profile has no cruise (the speed peaks once), the quarter points instead.
    """
    path = cartesian_path(task)
    poses, tangent, rate = [], [], []
    for k, drive in enumerate(path.drives):
        on = (path.segment == k) & ~path.at_rest
        if path.segment_times[k, 1] <= path.segment_times[k, 0] or not on.any():
            continue
        r_seg, rd_seg = path.r[on], np.abs(path.rd[on])
        fast = r_seg[rd_seg >= rd_seg.max() * (1 - 1e-6)]
        cruise = [fast.min(), fast.max()] if fast.max() - fast.min() > 0.05 else [0.25, 0.75]
        r = np.array([0.0, cruise[0], 0.5, cruise[1], 1.0])
        poses.append(drive.pose(r))
        tangent.append(drive.velocity(r))
        rate.append(np.interp(r, r_seg, rd_seg))
    moving = float(np.sum(path.segment_times[:, 1] - path.segment_times[:, 0]))
    if not poses:  # a path that never moves: its first pose only
        return CoarsePath(path.poses[:1], np.zeros((1, 6)), np.zeros(1), 0.0, path.duration)
    return CoarsePath(np.concatenate(poses), np.concatenate(tangent), np.concatenate(rate),
                      moving, path.duration - moving, len(poses))


def screen(robot: Robot, task: Task, bases: np.ndarray, branches: int = MAX_BRANCHES,
           gravity: np.ndarray | tuple = GRAVITY) -> Screen:
    """Screen candidate base poses (C, 4, 4) (cell frame) for ``task``, all at once.

    The first pose is solved for every candidate as :meth:`Robot.ik_solutions` solves it
    for :func:`dynsim.plan` (:func:`start_solutions`); up to ``branches`` of those
    solutions, nearest mid-range first, are each carried through the coarse samples
    (:func:`coarse_path`) from the previous solution, every candidate and branch in one
    batched solve per sample (as many branches as the evaluation may choose among,
    :data:`~dynsim.evaluation.metrics.MAX_BRANCHES`: it takes the nearest collision-free
    one). A candidate's estimates come from its first surviving branch (the one the plan
    prefers), its joint rates per unit of r from ``q′ = J⁺ dX/dr``; its lower bound is the
    least over the surviving branches, so it holds whichever the evaluation takes.
    """
    bases = np.asarray(bases, float).reshape(-1, 4, 4)
    coarse = coarse_path(task)
    count, m, n = len(bases), len(coarse.poses), robot.dof
    targets = inverse(bases)[:, None] @ coarse.poses[None]  # (C, M, 4, 4), robot base frames
    starts, err0 = start_solutions(robot, targets[:, 0])
    owner = np.array([c for c in range(count) for _ in starts[c][:branches]], dtype=int)
    path_q = np.full((len(owner), m, n), np.nan)
    if len(owner):
        path_q[:, 0] = np.concatenate([s[:branches] for s in starts if len(s)])
    found = np.array([len(s) > 0 for s in starts])
    reached = np.where(found, 1, 0) / m
    error = np.where(found, 0.0, err0)
    alive = np.ones(len(owner), dtype=bool)
    for k in range(1, m):
        rows = np.flatnonzero(alive)
        if not len(rows):
            break
        res = robot.solve_ik(targets[owner[rows], k], path_q[rows, k - 1])
        conv = res.converged(SCREEN_TOL)
        path_q[rows[conv], k] = res.q[conv]
        np.maximum.at(reached, owner[rows[conv]], (k + 1) / m)
        for row, e in zip(rows[~conv], res.position_error[~conv] + res.orientation_error[~conv],
                          strict=True):
            c = owner[row]
            if reached[c] <= k / m + 1e-12:  # this sample is the candidate's frontier
                error[c] = e if error[c] == 0.0 else min(error[c], e)
        alive[rows[~conv]] = False
    error[reached >= 1.0] = 0.0
    cycle, static, least = (np.full(count, np.inf) for _ in range(3))
    for c in range(count):
        survivors = np.flatnonzero((owner == c) & alive)
        if len(survivors):
            q = path_q[survivors[0]]
            cycle[c] = _speed_bound_cycle(robot, task, coarse, q, bases[c])
            static[c] = _static_ratio(robot, task, q, bases[c], gravity)
            least[c] = min(_travel_bound_cycle(robot, task, coarse, path_q[b])
                           for b in survivors)
    return Screen(reached, error, cycle, static, least)


#: Random IK starts :meth:`Robot.ik_solutions` uses by default (and their seed): the screen
#: starts from the same ones so that it finds the branch the plan starts on.
IK_RESTARTS = 32


def start_solutions(robot: Robot, poses: np.ndarray, tol: float = 1e-10
                    ) -> tuple[list[np.ndarray], np.ndarray]:
    """IK solutions within limits of flange poses (C, 4, 4), nearest mid-range first.

    The numerical solver runs from mid-range and the seeded random starts of
    :meth:`Robot.ik_solutions` (its first attempt), for every pose in one batched solve,
    each revolute joint taken at its copy (2π apart) nearest mid-range, as
    :meth:`Robot.ik_solutions` takes it; arms with a closed form (PUMA and UR types) use
    :meth:`Robot.ik_solutions` itself.

    Returns:
        Per pose its distinct solutions (k, n) (k = 0: none found), and the smallest
        remaining pose error [m + rad] of each pose's attempts, (C,).
    """
    count, n = len(poses), robot.dof
    if robot.closed_form is not None:
        out, err = [], np.zeros(count)
        for c, pose in enumerate(poses):
            try:
                out.append(robot.ik_solutions(pose))
            except UnreachableError as exc:
                out.append(np.zeros((0, n)))
                err[c] = (exc.position_error or 0.0) + (exc.orientation_error or 0.0)
        return out, err
    q, ok, err = _numerical_starts(robot, poses, IK_RESTARTS, tol)
    again = np.flatnonzero(~ok.any(axis=1))  # as ik_solutions: a wider search where none
    if len(again):
        q2, ok2, err2 = _numerical_starts(robot, poses[again], 8 * IK_RESTARTS, tol)
        q, ok = list(q), list(ok)
        for i, c in enumerate(again):
            q[c], ok[c], err[c] = q2[i], ok2[i], min(err[c], err2[i])
    lo, hi = robot.lower_limits, robot.upper_limits
    scale = np.where(np.isfinite(hi - lo), hi - lo, 2 * np.pi)
    out = []
    turns = ~robot.prismatic  # a revolute joint's copies 2π apart: the nearest mid-range
    for c in range(count):
        x = q[c][ok[c]]
        x[:, turns] = ik.wrap_into_limits(x[:, turns], robot.mid_range[turns], lo[turns],
                                          hi[turns])
        x = x[np.argsort((((x - robot.mid_range) / scale) ** 2).sum(axis=1), kind="stable")]
        kept: list[np.ndarray] = []
        for y in x:
            if all(np.abs(y - z).max() > 1e-6 for z in kept):
                kept.append(y)
        out.append(np.array(kept).reshape(-1, n))
    return out, np.where([o.any() for o in ok], 0.0, err)


def _numerical_starts(robot: Robot, poses: np.ndarray, restarts: int, tol: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Damped least squares from mid-range and ``restarts`` random starts, all poses at once.

    The starts are seeded as :meth:`Robot.ik_solutions` seeds them.

    Returns:
        (solutions (C, G, n), converged (C, G), least pose error [m + rad] per pose (C,)).
    """
    count = len(poses)
    guesses = np.vstack([robot.mid_range, robot.random_configurations(restarts, seed=restarts)])
    res = robot.solve_ik(np.repeat(poses, len(guesses), axis=0), np.tile(guesses, (count, 1)),
                         rest=np.tile(robot.mid_range, (count * len(guesses), 1)))
    ok = res.converged(tol).reshape(count, -1)
    err = (res.position_error + res.orientation_error).reshape(count, -1).min(axis=1)
    return res.q.reshape(count, len(guesses), robot.dof), ok, err


def _speed_bound_cycle(robot: Robot, task: Task, coarse: CoarsePath, q: np.ndarray,
                       base: np.ndarray) -> float:
    """Cycle time [s] of the uniform time scaling at which the fastest joint meets its limit.

    Joint rates ``q̇ = J⁺ dX/dr · ṙ`` (base frame) at the coarse samples against the
    margined speed limits.
    """
    rot = np.kron(np.eye(2), base[:3, :3].T)  # [v; ω] from the cell to the base frame
    jac = robot.state(q).jacobian
    dq_dr = (np.linalg.pinv(jac) @ (coarse.tangent @ rot.T)[..., None])[..., 0]
    ratio = np.abs(dq_dr) * coarse.rate[:, None] / (robot.velocity_limits
                                                         * task.limit_margin)
    worst = float(ratio.max())
    return coarse.moving_time * worst + coarse.dwell_time


def _travel_bound_cycle(robot: Robot, task: Task, coarse: CoarsePath, q: np.ndarray) -> float:
    """A lower bound [s] on the cycle time of any timing of the joint path through ``q``.

    A joint that travels ``L`` [rad | m] at most ``v`` fast needs ``L / v``; the travel
    between the coarse samples of a segment is at most the travel along it (the triangle
    inequality), so each segment takes at least its slowest joint's sampled travel at
    its speed limit.
    """
    if not coarse.segments:  # a path that never moves
        return coarse.dwell_time
    per = len(coarse.poses) // coarse.segments
    travel = np.abs(np.diff(q.reshape(coarse.segments, per, -1), axis=1)).sum(axis=1)
    moving = (travel / (robot.velocity_limits * task.limit_margin)).max(axis=1).sum()
    return float(moving) + coarse.dwell_time


def _static_ratio(robot: Robot, task: Task, q: np.ndarray, base: np.ndarray,
                  gravity) -> float:
    """Worst |τ| / margined limit of gravity and the payload alone along q (M, n)."""
    payload = (Payload(task.payload_mass, task.payload_com, task.payload_inertia)
               if task.payload_mass > 0 else None)
    g = base[:3, :3].T @ np.asarray(gravity, float)
    tau = robot.inverse_dynamics(q, np.zeros_like(q), np.zeros_like(q), gravity=g,
                                 payload=payload)
    return float(np.max(np.abs(tau) / (robot.effort_limits * task.limit_margin)))
