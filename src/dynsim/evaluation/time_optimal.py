"""Time-optimal cycle time: TOPP-RA along the planned joint path, every drive limit held.

Each moving segment of a :class:`~dynsim.motion.plan.Motion` is a rest-to-rest traversal
of a fixed joint path q(r), r ∈ [0, 1]: q̇ = q′ṙ and q̈ = q′r̈ + q″ṙ², so in u = r̈ and
x = ṙ² the joint torques are τ = a u + b x + c + v √x, with a = M q′ (+ rotor inertia),
b = M q″ + C(q, q′)q′ (+ rotor inertia), c = g(q) + Coulomb friction and v = G²B q′
(viscous friction), all from dynsim's batched dynamics (hand path), and the speed limits
are x <= (q̇_max/|q′|)². TOPP-RA (:mod:`dynsim.evaluation._reachability`: its two passes
compiled; toppra's seidel solver gives the same answer on the same rows) finds the fastest
x(r) on the motion's own samples of the segment, with r̈ constant between gridpoints, so
each interval takes 2Δr / (ṙ_i + ṙ_i+1) (a quintic profile's first and last intervals,
~3e-4 of the mean, included: toppra found no traversal there, these passes do);
every limit is held at both sides of every gridpoint and at every interval's midpoint
(see :mod:`dynsim.evaluation._topp` for the discretisation, the exact treatment of
viscous friction by a Newton fixed point, and the tightening that catches anything the
coefficients miss). The segments are joined again with the task's dwells as they were.

The result checks itself: both dynamics backends recompute the torques at every check
sample (both sides of every gridpoint, every midpoint) from q̇ = q′ṙ, q̈ = q′r̈ + q″ṙ²;
``max_limit_ratio`` is the worst |τ|/τ_max or |q̇|/q̇_max they find.

Accuracy (default task, measured against plans with half and a quarter of the period):
the answer is the exact optimum of the gridded problem and converges to the continuous
one from above, to first order in the grid spacing (r̈ constant per interval holds a limit
at one point of it): 0.14% above the extrapolated limit for the PUMA 560, 0.02% for the
UR5. The midpoint interpolation matches the exact path to ~1e-10 (6-DOF arms). Between the
check samples the limits are not enforced; on a 1 ms re-plan of the same path they are
exceeded by at most ~3e-5 (speed, panda; 1e-5 for ur5 and puma560) and ~1e-6 (torque).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from dynsim.errors import ShapeError
from dynsim.evaluation._topp import PathDynamics, PathGrid, Retimed, path_grids, retime
from dynsim.motion.plan import Motion
from dynsim.serial.robot import BACKENDS, Robot

#: Timing label of a retimed motion, for figure titles (see :mod:`dynsim.plots.serial`).
TIMING = "time-optimal timing"

#: A limit within this fraction of its value counts as active (bang-bang evidence) [-].
ACTIVE_TOL = 1e-3


@dataclass(frozen=True, eq=False)
class TimeOptimal:
    """The fastest traversal of a motion's joint path within every torque and speed limit.

    Attributes:
        cycle_time_s: moving time + the task's dwells [s].
        moving_time_s: time spent moving [s].
        motion: the retimed motion: the same q path and dwells, new t, q̇, q̈, ṙ, r̈. r̈ is
            constant between gridpoints and jumps at them, so every interior gridpoint
            appears twice (arriving, leaving), and each segment's start once more than in
            the planned motion. ``time_scale`` is the ratio of the moving times.
        torques: hand-path torques along ``motion`` [N·m | N], (T, n).
        binding: the joint and limit active over most of the moving time, e.g.
            ``"shoulder torque"``, or None if none is.
        friction_iterations: TOPP-RA solves until the viscous friction assumed equalled
            that of the solution (the most of any segment; 1 without viscous friction).
        tightenings: re-solves after a check sample exceeded a limit (all segments).
        max_limit_ratio: worst |τ|/τ_max or |q̇|/q̇_max over the check samples by both
            backends, against the limits as scaled by ``limit_margin`` (<= 1 + 1e-6).
        limit_ratio: the same per backend, ``{"hand": ..., "pinocchio": ...}``.
        active_share: share of the moving time in intervals where a limit is active to
            :data:`ACTIVE_TOL` [-] (1 for a bang-bang solution).
        viscous_torques: viscous friction torques the last solve assumed at each sample of
            ``motion`` [N·m | N], (T, n) (zero without a drive model and at rest).
        limit_margin: factor every limit was scaled by.
        timing: :data:`TIMING`, for figure titles.
    """

    cycle_time_s: float
    moving_time_s: float
    motion: Motion
    torques: np.ndarray
    binding: str | None
    friction_iterations: int
    tightenings: int
    max_limit_ratio: float
    limit_ratio: dict[str, float]
    active_share: float
    viscous_torques: np.ndarray
    limit_margin: float = 1.0
    timing: str = TIMING

    def within_limits(self, tol: float = 1e-6) -> bool:
        """True if both backends hold every limit to ``tol`` (relative) at every check sample."""
        return self.max_limit_ratio <= 1.0 + tol


def time_optimal(robot: Robot, motion: Motion, motor: bool,
                 limit_margin: float = 1.0) -> TimeOptimal | None:
    """The time-optimal timing of ``motion``'s joint path (TOPP-RA), rest at every waypoint.

    Args:
        robot: the robot the motion was planned for.
        motion: a planned motion (:func:`dynsim.plan`), at any timing; its dwells are kept.
        motor: include the drive model (rotor inertia, viscous and Coulomb friction) where
            the robot has one.
        limit_margin: factor on every torque and speed limit (e.g. 0.9), in (0, 1].

    Returns:
        The :class:`TimeOptimal` result, or None if no traversal exists (the static torque
        alone reaches a limit somewhere on the path).

    Raises:
        ShapeError: a limit is not finite and positive, the margin is out of range, or the
            motion has no path derivatives.
        ConvergenceError: the friction fixed point or the tightening did not settle.
    """
    if not (math.isfinite(limit_margin) and 0.0 < limit_margin <= 1.0):
        raise ShapeError(f"limit_margin must be in (0, 1], got {limit_margin!r}")
    for what, values in (("effort", robot.effort_limits), ("velocity", robot.velocity_limits)):
        bad = [nm for nm, v in zip(robot.joint_names, values, strict=True)
               if not (np.isfinite(v) and v > 0)]
        if bad:
            raise ShapeError(f"{robot.name}: the time-optimal timing needs a finite positive "
                             f"{what} limit for every joint; none for {', '.join(bad)}")
    dyn = PathDynamics(robot, motion, motor and robot.has_drive_model, limit_margin)
    grids = path_grids(motion)
    solutions = retime(grids, dyn.coefficients(grids) if grids else [], dyn)
    if solutions is None:
        return None  # the static torque alone reaches a limit: no traversal
    retimed, viscous = _assemble(motion, grids, solutions)
    ratios = {"hand": max((_worst(s.torque_ratio, s.speed_ratio) for s in solutions),
                          default=0.0)}
    for backend in BACKENDS[1:]:
        ratios[backend] = dyn.worst_ratio(grids, solutions, backend)
    return TimeOptimal(
        cycle_time_s=retimed.duration, moving_time_s=retimed.moving_time, motion=retimed,
        torques=dyn.torques(retimed.q, retimed.qd, retimed.qdd),
        binding=_binding(robot, solutions),
        friction_iterations=max((s.friction_iterations for s in solutions), default=0),
        tightenings=sum(s.tightenings for s in solutions),
        max_limit_ratio=max(ratios.values()), limit_ratio=ratios,
        active_share=_active_share(solutions), viscous_torques=viscous,
        limit_margin=limit_margin)


def _worst(*ratios: np.ndarray) -> float:
    return float(max(r.max() for r in ratios))


def _assemble(motion: Motion, grids: list[PathGrid],
              solutions: list[Retimed]) -> tuple[Motion, np.ndarray]:
    """The retimed motion and the viscous torques assumed at its samples, (T, n).

    The planned samples in order, each moving segment replaced by its gridpoints on both
    sides (see :attr:`TimeOptimal.motion`) and each dwell shifted to its new start.
    """
    by_segment = {g.segment: (g, s) for g, s in zip(grids, solutions, strict=True)}
    n = motion.q.shape[1]
    keys = ("poses", "conditioning", "manipulability", "ik_error")
    pieces: list[dict[str, np.ndarray]] = []
    spans = np.full(np.shape(motion.segment_times), np.nan)
    clock, planned_end = 0.0, 0.0
    cuts = np.flatnonzero(np.diff(motion.segment) != 0) + 1
    for run in np.split(np.arange(len(motion.t)), cuts):
        k = int(motion.segment[run[0]])
        if k < 0:  # a dwell: the same samples, shifted to start where the motion ends now
            t = clock + motion.t[run] - planned_end
            zero = np.zeros((len(run), n))
            pieces.append({"src": run, "t": t, "segment": motion.segment[run],
                           "r": motion.r[run], "rd": motion.rd[run], "rdd": motion.rdd[run],
                           "dq_dr": motion.dq_dr[run], "d2q_dr2": motion.d2q_dr2[run],
                           "output": motion.output[run], "viscous": zero})
            clock, planned_end = float(t[-1]), float(motion.t[run[-1]])
            continue
        grid, sol = by_segment[k]
        point, side, src, output = _sides(grid, motion.output)
        times = np.r_[0.0, np.cumsum(sol.durations)]
        rd = sol.rd[point]
        rdd = np.where(side < 0, sol.u[np.maximum(point - 1, 0)],
                       sol.u[np.minimum(point, len(sol.u) - 1)])
        pieces.append({"src": src, "t": clock + times[point], "segment": np.full(len(src), k),
                       "r": grid.r[point], "rd": rd, "rdd": rdd, "dq_dr": grid.dq[point],
                       "d2q_dr2": grid.d2q[point], "output": output,
                       "viscous": sol.viscous[point]})
        spans[k] = (clock, clock + times[-1])
        clock, planned_end = clock + float(times[-1]), float(motion.t[run[-1]])
    for k in range(len(spans)):  # segments without samples (no motion) take no time
        if np.isnan(spans[k, 0]):
            spans[k] = spans[k - 1, 1] if k else 0.0
    cat = {key: np.concatenate([p[key] for p in pieces]) for key in pieces[0]}
    src = cat["src"]
    rd, rdd, dq, d2q = cat["rd"], cat["rdd"], cat["dq_dr"], cat["d2q_dr2"]
    moving = float(np.sum(spans[:, 1] - spans[:, 0]))
    planned = motion.moving_time or 0.0
    retimed = replace(
        motion, t=cat["t"], q=motion.q[src], qd=dq * rd[:, None],
        qdd=dq * rdd[:, None] + d2q * (rd**2)[:, None], segment=cat["segment"], r=cat["r"],
        rd=rd, rdd=rdd, dq_dr=dq, d2q_dr2=d2q, output=cat["output"], segment_times=spans,
        moving_time=moving, time_scale=motion.time_scale * (moving / planned if planned else 1.0),
        **{key: getattr(motion, key)[src] for key in keys if getattr(motion, key) is not None})
    return retimed, cat["viscous"]


def _sides(grid: PathGrid, output: np.ndarray):
    """Gridpoint, side (−1 arriving, +1 leaving), source sample and output flag of each sample.

    Gridpoint 0 is left, gridpoint N arrived at, every other one both; a phase switch's two
    planned samples give its two sides, a single sample serves both (its copy is not an
    output sample), and the start of a segment after the first is a copy of the previous
    sample.
    """
    last = len(grid.r) - 1
    point = np.r_[0, np.repeat(np.arange(1, last), 2), last]
    side = np.r_[1, np.tile([-1, 1], last - 1), -1]
    first = np.searchsorted(grid.point, point, side="left")  # grid.point is non-decreasing
    count = np.searchsorted(grid.point, point, side="right") - first
    own_first = grid.samples[np.minimum(first, len(grid.samples) - 1)]
    own_last = grid.samples[np.maximum(first + count - 1, 0)]
    arriving = (side < 0) | (count == 1) & (point == 0)  # a planned sample of its own
    src = np.where(count == 0, grid.start,  # the start of a later segment: the sample before
                   np.where(arriving | (count == 1), own_first, own_last))
    flag = (count > 0) & np.where(arriving, output[own_first], (count > 1) & output[own_last])
    return point, side, src, flag


def _interval_limits(sol: Retimed) -> tuple[np.ndarray, np.ndarray]:
    """Per interval, the worst ratio (N,) and its limit (N,): k·n + joint, k 0 torque, 1 speed."""
    both = np.stack([sol.torque_ratio.max(axis=0), sol.speed_ratio.max(axis=0)])  # (2, N, n)
    flat = both.transpose(1, 0, 2).reshape(len(sol.u), -1)
    limit = np.argmax(flat, axis=1)
    return flat[np.arange(len(limit)), limit], limit


def _binding(robot: Robot, solutions: list[Retimed]) -> str | None:
    """The limit active over most of the moving time ("<joint> torque|speed"), or None."""
    n = len(robot.joint_names)
    time = np.zeros(2 * n)
    for sol in solutions:
        worst, limit = _interval_limits(sol)
        active = worst >= 1.0 - ACTIVE_TOL
        time += np.bincount(limit[active], weights=sol.durations[active], minlength=2 * n)
    if not time.any():
        return None
    longest = int(np.argmax(time))
    return f"{robot.joint_names[longest % n]} {('torque', 'speed')[longest // n]}"


def _active_share(solutions: list[Retimed]) -> float:
    """Share of the moving time in intervals with a limit active to :data:`ACTIVE_TOL`."""
    active = total = 0.0
    for sol in solutions:
        worst, _ = _interval_limits(sol)
        dt = sol.durations
        active += float(dt[worst >= 1.0 - ACTIVE_TOL].sum())
        total += float(dt.sum())
    return active / total if total else 1.0
