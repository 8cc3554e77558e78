"""TOPP-RA on one rest-to-rest segment of a planned joint path (see :mod:`.time_optimal`).

A segment's path q(r) is known at its gridpoints (the motion's samples) with q′ and q″,
and at the midpoint of every interval by quintic Hermite interpolation. Along it, with
u = r̈ and x = ṙ², the joint torques are

    τ = a u + b x + c + v √x,

and the time-optimal parameterisation holds every torque and speed limit at three check
samples per interval, all with the interval's constant u: the leaving side of its first
gridpoint (x_i), the arriving side of its second (x_i + 2Δu) and its midpoint
(x_i + Δu, as x is linear in r when u is constant). All three are linear in (u, x_i), so
they are one stage of TOPP-RA's canonical linear form (the second one is toppra's own
"interpolation" discretisation; the midpoint is the same idea at half the step), and
the speed limit at the midpoint is the row x_i + Δu <= (q̇_max/|q′|)². Every gridpoint is
a stage; the passes over them are :mod:`dynsim.evaluation._reachability`'s. The LP is
solved within limits shrunk by :data:`SOLVER_SLACK`, so that rounding (and the tolerance
of another LP solver, ~1e-8 of a limit, toppra's in the tests) never shows as an excess.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from dynsim.errors import ConvergenceError, ShapeError
from dynsim.motion.plan import Motion
from dynsim.serial.robot import Robot

#: Largest difference between the viscous friction torques a solve assumed and those of
#: its solution, relative to the torque limit, at which the fixed point has converged [-].
FRICTION_TOL = 1e-10

#: Largest excess of a limit at a check sample (hand path, relative) accepted without
#: tightening [-]; the two backends agree to ~1e-9, so both hold the limits to ~1e-8.
LIMIT_TOL = 1e-9

#: Relative shrink of every limit inside the LP, above its solver's tolerance [-].
SOLVER_SLACK = 1e-7

#: Most TOPP-RA solves per segment (friction fixed point and tightening together).
MAX_SOLVES = 40

#: Two samples of a segment closer than this in r are the same gridpoint (phase switches).
SAME_R = 1e-12

#: Bound on x = ṙ² where no joint moves (q′ = 0) [1/s²] (the passes bound |u| by 1e8).
X_CAP = 1e7


@dataclass(frozen=True, eq=False)
class PathGrid:
    """One moving segment on its gridpoints, and the motion samples that show them.

    Attributes:
        segment: the segment's index.
        r: gridpoints, strictly increasing from 0 to 1, (N+1,).
        q, dq, d2q: q, q′, q″ at the gridpoints, (N+1, n).
        samples: indices of the motion's samples of this segment, in order.
        point: gridpoint of each of those samples.
        start: index of the motion sample at r = 0 (the previous sample for k > 0).
    """

    segment: int
    r: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    d2q: np.ndarray
    samples: np.ndarray
    point: np.ndarray
    start: int

    @cached_property
    def points(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, q′, q″ at the gridpoints then the interval midpoints in r, each (2N+1, n).

        Computed once per grid (not to be written to).

        At the midpoints, the quintic matching q, q′, q″ at both ends of an interval of
        length h (error O(h⁶) in q, O(h⁵) in q′, O(h⁴) in q″):
        q = (q₀+q₁)/2 + 5h(q₀′−q₁′)/32 + h²(q₀″+q₁″)/64,
        q′ = 15(q₁−q₀)/(8h) − 7(q₀′+q₁′)/16 + h(q₁″−q₀″)/32,
        q″ = 3(q₁′−q₀′)/(2h) − (q₀″+q₁″)/4.
        """
        h = np.diff(self.r)[:, None]
        q0, q1, d0, d1, s0, s1 = (self.q[:-1], self.q[1:], self.dq[:-1], self.dq[1:],
                                  self.d2q[:-1], self.d2q[1:])
        q = 0.5 * (q0 + q1) + 5.0 / 32.0 * h * (d0 - d1) + h**2 / 64.0 * (s0 + s1)
        dq = 15.0 / 8.0 * (q1 - q0) / h - 7.0 / 16.0 * (d0 + d1) + h / 32.0 * (s1 - s0)
        d2q = 1.5 * (d1 - d0) / h - 0.25 * (s0 + s1)
        return np.vstack([self.q, q]), np.vstack([self.dq, dq]), np.vstack([self.d2q, d2q])


def points_x(x: np.ndarray) -> np.ndarray:
    """The squared speed ṙ² at the gridpoints then the midpoints (2N+1,), from x (N+1,)."""
    return np.r_[x, 0.5 * (x[:-1] + x[1:])]


def path_grids(motion: Motion) -> list[PathGrid]:
    """The gridpoints of every moving segment of ``motion`` (those with samples).

    The samples of a segment deduplicated on r (a phase switch appears twice); r = 0 of a
    segment after the first is the motion's previous sample (same pose and q), where q′
    and q″ are those of the segment's first sample Taylor-extrapolated by its r (a few 1e-4
    on the default task: error ~r²·q‴ in q′; q″ enters at rest only times ṙ² = 0).

    Raises:
        ShapeError: the motion has no path derivatives (not planned by dynsim.plan).
    """
    if motion.segment is None or motion.dq_dr is None:
        raise ShapeError(f"{motion.robot}: the motion carries no path derivatives "
                         "(plan it with dynsim.plan)")
    grids = []
    for k in np.unique(motion.segment[motion.segment >= 0]):
        idx = np.flatnonzero(motion.segment == k)
        r = motion.r[idx]
        new = np.r_[True, np.diff(r) > SAME_R]
        point = np.cumsum(new) - 1
        first = idx[new]
        q, dq, d2q, rr = motion.q[first], motion.dq_dr[first], motion.d2q_dr2[first], r[new]
        start = int(idx[0])
        if rr[0] > SAME_R:
            start = int(idx[0]) - 1
            q = np.vstack([motion.q[start], q])
            dq = np.vstack([dq[0] - rr[0] * d2q[0], dq])
            d2q = np.vstack([d2q[0], d2q])
            rr = np.r_[0.0, rr]
            point = point + 1
        rr[0], rr[-1] = 0.0, 1.0
        grids.append(PathGrid(int(k), rr, q, dq, d2q, idx, point, start))
    return grids


@dataclass(frozen=True, eq=False)
class Coefficients:
    """τ = a u + b x + c + v √x at a segment's points (gridpoints, then midpoints).

    Attributes:
        a, b, c, v: each (2N+1, n) [N·m per unit]; ``c`` has the Coulomb friction of the
            direction of travel (so at the two ends it is the torque just after the start
            and just before the arrival).
        rest: c at the two ends at rest itself (friction off, as inverse dynamics gives
            it at q̇ = 0), (2, n), or None without a drive model.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    v: np.ndarray
    rest: np.ndarray | None


@dataclass(frozen=True, eq=False)
class Retimed:
    """One segment retimed.

    Attributes:
        x: ṙ² at the gridpoints [1/s²], (N+1,).
        u: r̈ on the intervals [1/s²], (N,).
        viscous: viscous friction torques the last solve assumed at the points [N·m | N],
            (2N+1, n).
        torque_ratio, speed_ratio: hand-path |τ|/τ_max and |q̇|/q̇_max at the check
            samples, (3, N, n) (see :meth:`PathDynamics.ratios`).
        spans: Δr of the intervals, (N,).
        friction_iterations: solves until the friction fixed point first converged.
        tightenings: re-solves after a check sample exceeded a limit.
    """

    x: np.ndarray
    u: np.ndarray
    viscous: np.ndarray
    torque_ratio: np.ndarray
    speed_ratio: np.ndarray
    spans: np.ndarray
    friction_iterations: int
    tightenings: int

    @property
    def rd(self) -> np.ndarray:
        """ṙ at the gridpoints [1/s], (N+1,)."""
        return np.sqrt(self.x)

    @property
    def durations(self) -> np.ndarray:
        """Time of each interval [s], (N,): 2Δr / (ṙ_i + ṙ_i+1) (u constant, x linear in r)."""
        rd = self.rd
        return 2.0 * self.spans / (rd[:-1] + rd[1:])


class PathDynamics:
    """A robot's dynamics and limits along planned paths, with the motion's gravity and payload.

    Attributes:
        robot: the robot.
        motor: whether the drive model is included.
        torque, speed: the limits held, (n,) [N·m | N], [rad/s | m/s].
    """

    def __init__(self, robot: Robot, motion: Motion, motor: bool, margin: float) -> None:
        self.robot, self.motor = robot, motor
        self._kw = {"gravity": motion.gravity, "payload": motion.payload, "motor": motor}
        self.torque = robot.effort_limits * margin
        self.speed = robot.velocity_limits * margin

    def torques(self, q, qd, qdd, backend: str = "hand") -> np.ndarray:
        """Inverse dynamics along (q, q̇, q̈), (T, n) [N·m | N]."""
        return self.robot.inverse_dynamics(q, qd, qdd, backend=backend, **self._kw)

    def coefficients(self, grids: list[PathGrid]) -> list[Coefficients]:
        """a, b, c, v (and c at rest) of every segment, batched over all their points.

        ``torque_parts(q, q′, q″)`` gives c (static), v (viscous) and b (inertial); a is
        the inertial torque of q̈ = q′ at rest, ``inverse_dynamics(q, 0, q′)`` without
        gravity (friction is off at q̇ = 0).
        """
        pts = [g.points for g in grids]
        q, dq, d2q = (np.vstack([p[k] for p in pts]) for k in range(3))
        parts = self.robot.torque_parts(q, dq, d2q, **self._kw)
        zero = np.zeros_like(q)
        a = self.robot.inverse_dynamics(q, zero, dq, **{**self._kw, "gravity": np.zeros(3)})
        cuts = np.cumsum([len(p[0]) for p in pts])[:-1]
        split = [np.split(x, cuts) for x in (a, parts.inertial, parts.static, parts.viscous)]
        ends = np.vstack([g.q[[0, -1]] for g in grids])
        rest = [None] * len(grids)
        if self.motor:
            rest = np.split(self.torques(ends, np.zeros_like(ends), np.zeros_like(ends)),
                            len(grids))
        return [Coefficients(*co) for co in zip(*split, rest, strict=True)]

    def ratios(self, checks: list[tuple[PathGrid, np.ndarray, np.ndarray]],
               backend: str = "hand") -> list[tuple[np.ndarray, np.ndarray]]:
        """|τ|/τ_max and |q̇|/q̇_max at the check samples of retimed segments, each (3, N, n).

        ``checks``: (grid, x, u) of each segment, all in one batch of ``backend``'s inverse
        dynamics. Rows: the leaving side of gridpoint i, the arriving side of gridpoint
        i + 1, the midpoint of interval i; all with the interval's u. The torques are
        recomputed from q̇ = q′ṙ, q̈ = q′u + q″x.
        """
        if not checks:
            return []
        states = [check_states(*check) for check in checks]
        q, qd, qdd = (np.vstack([st[k] for st in states]) for k in range(3))
        tau = self.torques(q, qd, qdd, backend)
        cuts = np.cumsum([len(st[0]) for st in states])[:-1]
        shapes = [(3, len(u), q.shape[1]) for _, _, u in checks]
        return [((np.abs(t) / self.torque).reshape(shape), (np.abs(v) / self.speed).reshape(shape))
                for t, v, shape in zip(np.split(tau, cuts), np.split(qd, cuts), shapes,
                                       strict=True)]

    def worst_ratio(self, grids: list[PathGrid], solutions: list[Retimed], backend: str) -> float:
        """The largest of :meth:`ratios` over every segment (0 without any)."""
        ratios = self.ratios([(g, s.x, s.u) for g, s in zip(grids, solutions, strict=True)],
                             backend)
        return max((float(max(t.max(), v.max())) for t, v in ratios), default=0.0)


def check_states(grid: PathGrid, x: np.ndarray, u: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇ = q′ṙ, q̈ = q′u + q″x at a retimed segment's check samples, each (3N, n).

    In the order of :meth:`PathDynamics.ratios`: the leaving sides of gridpoints 0 … N−1,
    the arriving sides of 1 … N, the midpoints; all with their interval's u.
    """
    q, dq, d2q = grid.points
    count = len(u)
    rows = np.r_[np.arange(count), np.arange(1, count + 1), count + 1 + np.arange(count)]
    xs = points_x(x)[rows][:, None]
    us = np.tile(u, 3)[:, None]
    return q[rows], dq[rows] * np.sqrt(xs), dq[rows] * us + d2q[rows] * xs


def retime(grids: list[PathGrid], cos: list[Coefficients], dyn: PathDynamics
           ) -> list[Retimed] | None:
    """The time-optimal x(r) of each segment, or None if one of them cannot be traversed.

    None when the static torque alone (gravity, payload weight, Coulomb friction) reaches
    a limit somewhere on a path: the arm could not even be held there.

    Each segment is solved by :func:`_settle`; the solutions the segments ask to have
    checked are checked together, in one batch of the hand path per round
    (:meth:`PathDynamics.ratios`).

    Raises:
        ConvergenceError: see :func:`_settle`.
    """
    if any(not _holdable(co, dyn) for co in cos):
        return None
    runs = [_settle(grid, co, dyn) for grid, co in zip(grids, cos, strict=True)]
    asked = {k: next(run) for k, run in enumerate(runs)}  # (grid, x, u) to check
    done: dict[int, Retimed] = {}
    while asked:
        for k, check in zip(list(asked), dyn.ratios(list(asked.values())), strict=True):
            try:
                asked[k] = runs[k].send(check)
            except StopIteration as settled:
                done[k] = settled.value
                del asked[k]
    return [done[k] for k in range(len(runs))]


def _holdable(co: Coefficients, dyn: PathDynamics) -> bool:
    """Whether the static torques of a segment (at rest at its ends too) are within limits."""
    static = co.c if co.rest is None else np.vstack([co.c, co.rest])
    return not np.any(np.abs(static) >= dyn.torque * (1.0 - SOLVER_SLACK))


def _settle(grid: PathGrid, co: Coefficients, dyn: PathDynamics
            ) -> Generator[tuple[PathGrid, np.ndarray, np.ndarray], tuple, Retimed]:
    """The solves of one segment, as a generator: it yields each (grid, x, u) to check.

    It is sent the check's ratios (:meth:`PathDynamics.ratios`) and returns, as its value,
    the settled :class:`Retimed`.

    Viscous friction v√x enters each solve linearised at the previous solution's ṙ
    (:func:`linearised`: a Newton iteration; the first solve takes it as zero), until the
    torques assumed equal those of the solution (:data:`FRICTION_TOL`). At that fixed point
    the linearised constraints equal the true ones in value and slope along the solution,
    so it is the time-optimal solution of the true problem, not of an approximation. Then
    the hand path recomputes the torques at every check sample; an interval over a limit
    (anything the coefficients do not model) tightens that limit at its points and the
    segment is solved again: no limit is ever loosened.

    Raises:
        ConvergenceError: no settled solution within :data:`MAX_SOLVES`, or TOPP-RA failed
            although the arm can be held at rest everywhere on the path.
    """
    count = len(grid.r) - 1
    torque = np.tile(dyn.torque * (1.0 - SOLVER_SLACK), (2 * count + 1, 1))
    speed = np.tile(dyn.speed * (1.0 - SOLVER_SLACK), (2 * count + 1, 1))
    rd = np.zeros(2 * count + 1)
    dq = grid.points[1]
    solves = friction_iterations = tightenings = 0
    while solves < MAX_SOLVES:
        friction = linearised(co.v, rd)
        solves += 1
        solved = _solve(grid, co, friction, torque, speed, dq)
        if solved is None or np.any(solved[0][1:-1] <= 0.0):
            raise ConvergenceError(
                f"{dyn.robot.name}: segment {grid.segment}: TOPP-RA found no traversal "
                f"(solve {solves}) although the static torques are within the limits",
                iterations=solves)
        x, u = solved
        xp = points_x(x)
        viscous = friction[1] + friction[0] * xp[:, None]
        rd = np.sqrt(xp)
        if np.max(np.abs(co.v * rd[:, None] - viscous) / dyn.torque) > FRICTION_TOL:
            continue  # the viscous torques assumed are not yet those of the solution
        friction_iterations = friction_iterations or solves
        tau_ratio, speed_ratio = yield grid, x, u
        over = [_excess(tau_ratio), _excess(speed_ratio)]
        if over[0] is None and over[1] is None:
            return Retimed(x, u, viscous, tau_ratio, speed_ratio, np.diff(grid.r),
                           friction_iterations, tightenings)
        for factor, limit in zip(over, (torque, speed), strict=True):
            if factor is not None:
                limit /= factor
        tightenings += 1
    raise ConvergenceError(
        f"{dyn.robot.name}: segment {grid.segment}: the time-optimal timing did not settle "
        f"in {MAX_SOLVES} TOPP-RA solves", iterations=solves)


def linearised(v: np.ndarray, rd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The viscous torque v·√x as ``offset + slope·x``, tangent at ṙ = ``rd``.

    The tangent of √x at x₀ = ṙ₀² is ṙ₀/2 + x/(2ṙ₀), exact in value and slope at x₀;
    where ṙ₀ = 0 the term is taken as zero.

    Args:
        v: viscous torque per unit ṙ at each point, (P, n).
        rd: ṙ₀ at each point, (P,).

    Returns:
        (slope, offset), each (P, n).
    """
    inv = np.divide(0.5, rd, out=np.zeros_like(rd), where=rd > 0.0)
    return v * inv[:, None], v * (0.5 * rd)[:, None]


def _excess(ratio: np.ndarray) -> np.ndarray | None:
    """Per point and joint, the factor (>= 1) its limit must shrink by, or None if none.

    ``ratio`` (3, N, n) at the check samples of each interval; an interval over its limit
    by a factor e tightens its two gridpoints and its midpoint by e (and 10 × LIMIT_TOL,
    so that the limit ends within the tolerance); a few re-solves settle even a 20% excess.
    """
    worst = ratio.max(axis=0)  # (N, n)
    if worst.max() <= 1.0 + LIMIT_TOL:
        return None
    over = np.where(worst > 1.0 + LIMIT_TOL, worst * (1.0 + 10 * LIMIT_TOL), 1.0)
    count = len(worst)
    factor = np.ones((2 * count + 1, worst.shape[1]))
    factor[:count] = over
    factor[1:count + 1] = np.maximum(factor[1:count + 1], over)
    factor[count + 1:] = over
    return factor


def _solve(grid: PathGrid, co: Coefficients, friction: tuple[np.ndarray, np.ndarray],
           torque: np.ndarray, speed: np.ndarray, dq: np.ndarray
           ) -> tuple[np.ndarray, np.ndarray] | None:
    """One TOPP-RA solve from rest to rest; (x at the gridpoints, u per interval) or None.

    The arguments are :func:`stage_problem`'s.
    """
    from dynsim.evaluation._reachability import parameterize  # numba: only when asked

    x = parameterize(*stage_problem(grid, co, friction, torque, speed, dq))
    if x is None:
        return None
    return x, np.diff(x) / (2.0 * np.diff(grid.r))


def stage_problem(grid: PathGrid, co: Coefficients, friction: tuple[np.ndarray, np.ndarray],
                  torque: np.ndarray, speed: np.ndarray, dq: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A segment's LP for TOPP-RA's passes: (a, b, c, x bounds, r).

    The rows a, b, c of :func:`_stage_rows`, the bounds on x at the gridpoints (0, and
    (q̇_max/|q′|)² or :data:`X_CAP`), (N+1, 2), and the gridpoints r.

    Args:
        grid: the segment.
        co: its torque coefficients.
        friction: (slope, offset) of the viscous torques taken as ``offset + slope·x``,
            each (2N+1, n).
        torque: the torque limits held at each point, (2N+1, n) [N·m | N].
        speed: the speed limits held at each point, (2N+1, n) [rad/s | m/s].
        dq: q′ at each point, (2N+1, n).
    """
    with np.errstate(divide="ignore"):
        x_max = np.minimum(np.min((speed / np.abs(dq)) ** 2, axis=1), X_CAP)
    points = len(grid.r)
    a, b, c = _stage_rows(grid, co, friction, torque, x_max)
    return a, b, c, np.column_stack([np.zeros(points), x_max[:points]]), grid.r


def _stage_rows(grid: PathGrid, co: Coefficients, friction: tuple[np.ndarray, np.ndarray],
                torque: np.ndarray, x_max: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The stage rows a, b, c, each (N+1, 6n+1): an interval's check samples in (u, x_i).

    Each row is ``a u + b x_i + c <= 1``. A check sample at distance d in r from gridpoint
    i has x = x_i + 2 d u (u is constant on the interval), so its torque τ = A u + B x + C
    gives the row (A + 2 d B) u + B x_i + C, divided by the limit, once for +τ_max and once
    (negated) for −τ_max: at the leaving side of gridpoint i (d = 0), the arriving side of
    i + 1 (d = h) and the midpoint (d = h/2), whose speed x_i + h u <= x_max is the last
    column (the gridpoints' speeds are the bounds on x). At the two ends the arm is at
    rest, where the friction is off, and just after or before it, where it is on: the rows
    there hold both (the larger c against +τ_max, the smaller against −τ_max). The last
    stage has no rows (zeros: 0 <= 1); x = 0 there.
    """
    count = len(grid.r) - 1
    slope, offset = friction
    a, b, c = co.a / torque, (co.b + slope) / torque, (co.c + offset) / torque
    c_up, c_low = c.copy(), c.copy()
    if co.rest is not None:
        ends = [0, count]
        c_up[ends] = np.maximum(c[ends], co.rest / torque[ends])
        c_low[ends] = np.minimum(c[ends], co.rest / torque[ends])
    h = np.diff(grid.r)[:, None]
    middle = count + 1 + np.arange(count)
    columns: tuple[list, list, list] = ([], [], [])
    for point, d in ((np.arange(count), 0.0), (np.arange(1, count + 1), h), (middle, 0.5 * h)):
        ka, kb = a[point] + 2.0 * d * b[point], b[point]
        for out, upper, lower in zip(columns, (ka, kb, c_up[point]), (-ka, -kb, -c_low[point]),
                                     strict=True):
            out += [upper, lower]
    speed = (h / x_max[middle, None], 1.0 / x_max[middle, None], np.zeros((count, 1)))
    return tuple(np.vstack([np.hstack([*cols, extra]), np.zeros((1, 6 * a.shape[1] + 1))])
                 for cols, extra in zip(columns, speed, strict=True))
