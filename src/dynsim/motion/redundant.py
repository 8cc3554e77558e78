"""Redundant arms: the joint path as the integral of its rates, solved segment by segment.

Along each segment of the path (its drive parameter r from 0 to 1) the joints follow

    dq/dr = J⁺X′ + (I − J⁺J) k (q_start − q)

with X′ = dX/dr the flange's twist per unit r and k = :data:`NULL_SPACE_GAIN`: the
minimum-norm rates that move the flange along the path, plus a self-motion pulling the
arm toward its start configuration per unit of path, not of time (so a retimed motion
keeps its joint path and the arm rests whenever the flange does).

The law is integrated by Picard iteration on Chebyshev nodes (a spectral collocation):
the rates at all nodes of a window are evaluated at once, integrated exactly as the
interpolating polynomial, and the iteration repeats until the nodes stop moving; a window
that does not settle is halved. The samples are read from the polynomials and put onto
the commanded poses by minimum-norm Newton steps ``Δq = J⁺e`` (which leave the
self-motion alone), all samples at once.
"""

from __future__ import annotations

from collections.abc import Iterator
from functools import lru_cache

import numpy as np
from numpy.polynomial import chebyshev

from dynsim.errors import UnreachableError
from dynsim.motion.cartesian import CartesianPath
from dynsim.motion.drive import Drive
from dynsim.motion.follow import MAX_BRANCHES, PATH_TOL, screen_reach, start_branches, unreachable
from dynsim.serial import ik
from dynsim.serial.robot import Robot


class _LimitReached(UnreachableError):
    """The integrated path runs into a joint limit (another start may not)."""


#: Null-space gain pulling a redundant arm toward its start configuration, per unit of the
#: path parameter r (each segment runs r from 0 to 1) [-]: the self-motion belongs to the
#: path, not to the timing, so a retimed motion keeps the same joint path and the arm is
#: still whenever the flange is.
NULL_SPACE_GAIN = 1.0

#: Degree of the polynomial per window (Chebyshev–Lobatto nodes: one more) [-].
DEGREE = 32

#: Picard iterations a window may take to settle before it is halved [-].
ITERATIONS = 40

#: Change of the nodes [rad | m] below which the iteration has settled.
SETTLED = 1e-12

#: Halvings of a window before it is stepped through sample by sample instead [-].
SPLITS = 4

#: Newton steps onto the commanded pose per sample [-].
NEWTON_STEPS = 6


def follow_redundant(robot: Robot, path: CartesianPath, seed=None,
                     max_branches: int = MAX_BRANCHES, tol: float = PATH_TOL) -> np.ndarray:
    """Joint path (T, n) of a redundant arm: the first of :func:`redundant_branches`."""
    return next(redundant_branches(robot, path, seed, max_branches, tol))


def redundant_branches(robot: Robot, path: CartesianPath, seed=None,
                       max_branches: int = MAX_BRANCHES,
                       tol: float = PATH_TOL) -> Iterator[np.ndarray]:
    """Joint paths (T, n) of a redundant arm from each IK start it can be integrated from.

    The IK solutions of the first pose (up to ``max_branches``, nearest ``seed`` first) are
    tried in turn as the start of :func:`integrate_redundant`, once the path has passed
    :func:`~dynsim.motion.follow.screen_reach`; each that carries through is yielded when
    asked for. A start whose path runs into a joint limit gives way to the next; a path
    that leaves the workspace ends the search (the self-motion of another start does not
    bring a pose the arm cannot reach within reach).

    Raises:
        UnreachableError: no start carries through; the error of the one that got farthest.
    """
    screen_reach(robot, path.poses[:1], path.t[:1])
    starts = start_branches(robot, path.poses[0], path.t[0], seed, tol)[:max_branches]
    screen_reach(robot, path.poses, path.t)
    failure, found = None, False
    for start in starts:
        try:
            q = integrate_redundant(robot, path, start, tol)
        except _LimitReached as err:  # another start may keep clear of the limit
            if failure is None or err.time > failure.time:  # (a limit is met at some time)
                failure = err
            continue
        found = True
        yield q
    if not found:
        raise failure


def integrate_redundant(robot: Robot, path: CartesianPath, start: np.ndarray,
                        tol: float = PATH_TOL) -> np.ndarray:
    """Joint path (T, n) of a redundant arm as the integral of its path derivative.

    ``dq/dr = J⁺X′ + N k (q_start − q)`` per segment (see the module docstring), from
    ``start`` at the first sample; dwells and segments that take no time keep q. Every
    sample is then put onto its commanded pose to ``tol`` by minimum-norm Newton steps.

    Raises:
        UnreachableError: the path leaves the joint limits, or a sample cannot be put onto
            its pose; with the time and the remaining error.
    """
    count, n = len(path.t), robot.dof
    q = np.empty((count, n))  # every sample lies on a segment or its dwell
    here = np.asarray(start, float)
    for k, drive in enumerate(path.drives):
        on = np.flatnonzero((path.segment == k) & ~path.at_rest)
        if len(on):
            q[on] = _segment(robot, path, drive, on, here, start, tol)
            q[on] = _onto_path(robot, path, on, q[on], tol)
            _within_limits(robot, path, on, q[on])
            here = q[on[-1]]
        q[(path.segment == k) & path.at_rest] = here
    return q


def rates(robot: Robot, q: np.ndarray, start: np.ndarray, twist: np.ndarray) -> np.ndarray:
    """``J⁺v + (I − J⁺J) k (q_start − q)`` at joint vectors q (m, n) for twists v (m, 6).

    Written ``z + Jᵀ(JJᵀ)⁻¹(v − J z)`` with ``z = k (q_start − q)``, for a full-rank J.
    """
    jac = robot.state(q).jacobian
    jt = np.swapaxes(jac, -1, -2)
    pull = NULL_SPACE_GAIN * (start - q)
    rest = twist - (jac @ pull[..., None])[..., 0]
    return pull + (jt @ np.linalg.solve(jac @ jt, rest[..., None]))[..., 0]


@lru_cache(maxsize=4)
def _collocation(degree: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Nodes, integration matrix and coefficient map of Chebyshev–Lobatto collocation.

    Returns:
        The degree + 1 nodes on [0, 1]; the matrix S with ``∫₀^{r_j} p = (S F)_j`` for the
        polynomial p through values F at the nodes; the map from values to coefficients.
    """
    x = -np.cos(np.pi * np.arange(degree + 1) / degree)
    to_coefficients = np.linalg.inv(chebyshev.chebvander(x, degree))
    integrals = np.stack([0.5 * chebyshev.chebval(x, chebyshev.chebint(e, lbnd=-1))
                          for e in np.eye(degree + 1)], axis=1)
    return (x + 1.0) / 2.0, integrals @ to_coefficients, to_coefficients


def _segment(robot: Robot, path: CartesianPath, drive: Drive, on: np.ndarray, here: np.ndarray,
             start: np.ndarray, tol: float) -> np.ndarray:
    """The joint vectors at the samples ``on`` of one segment, from ``here`` at r = 0."""
    r = path.r[on]
    out = np.empty((len(on), robot.dof))
    windows = [(0.0, 1.0, 0)]
    while windows:
        r0, r1, depth = windows.pop(0)
        coefficients = _window(robot, drive, r0, r1, here, start)
        if coefficients is None and depth < SPLITS:
            mid = 0.5 * (r0 + r1)
            windows[:0] = [(r0, mid, depth + 1), (mid, r1, depth + 1)]
            continue
        inside = (r >= r0) & (r <= r1)
        if coefficients is None:  # sample by sample: gets through, or says where it stops
            here = _step_through(robot, path, drive, on[inside], r0, r1, here, start, out,
                                 np.flatnonzero(inside), tol)
            continue
        out[inside] = chebyshev.chebval(2.0 * (r[inside] - r0) / (r1 - r0) - 1.0,
                                        coefficients).T
        here = chebyshev.chebval(1.0, coefficients)
    return out


def _window(robot: Robot, drive: Drive, r0: float, r1: float, here: np.ndarray,
            start: np.ndarray) -> np.ndarray | None:
    """Chebyshev coefficients (degree + 1, n) of q over [r0, r1] from q(r0) = ``here``.

    None if the Picard iteration does not settle within :data:`ITERATIONS`.
    """
    nodes, integrate, to_coefficients = _collocation(DEGREE)
    r = r0 + (r1 - r0) * nodes
    twist = drive.velocity(r)
    q = np.broadcast_to(here, (len(r), len(here)))
    change = np.inf
    with np.errstate(all="ignore"):
        for _ in range(ITERATIONS):
            try:
                nxt = here + (r1 - r0) * (integrate @ rates(robot, q, start, twist))
            except np.linalg.LinAlgError:  # J lost rank: a singularity inside the window
                return None
            if not np.all(np.isfinite(nxt)):
                return None
            change, q, last = np.abs(nxt - q).max(), nxt, change
            if change < SETTLED:
                return to_coefficients @ q
            if change > last:  # Picard contracts from the first steps on, or not at all
                return None
    return None


def _step_through(robot: Robot, path: CartesianPath, drive: Drive, samples: np.ndarray,
                  r0: float, r1: float, here: np.ndarray, start: np.ndarray, out: np.ndarray,
                  slots: np.ndarray, tol: float) -> np.ndarray:
    """Heun steps from r0 over the ``samples`` (written to ``out[slots]``) to r1.

    For a short window near a singularity, where the Picard iteration does not settle:
    each step is put onto its pose by Newton steps, which fail (UnreachableError, with the
    sample) where the path leaves the workspace. Returns q at r1.
    """
    r_prev, q = r0, here
    for k, slot in zip(samples, slots, strict=True):
        q = _heun(robot, drive, q, r_prev, path.r[k], start)
        q = out[slot] = _onto_path(robot, path, np.array([k]), q[None], tol)[0]
        r_prev = path.r[k]
    return _heun(robot, drive, q, r_prev, r1, start) if r1 > r_prev else q


def _heun(robot: Robot, drive: Drive, q: np.ndarray, r0: float, r1: float,
          start: np.ndarray) -> np.ndarray:
    """One Heun step of the law from q at r0 to r1."""
    twist = drive.velocity(np.array([r0, r1]))
    first = rates(robot, q[None], start, twist[:1])[0]
    ahead = q + (r1 - r0) * first
    return q + 0.5 * (r1 - r0) * (first + rates(robot, ahead[None], start, twist[1:])[0])


def _onto_path(robot: Robot, path: CartesianPath, on: np.ndarray, q: np.ndarray,
               tol: float) -> np.ndarray:
    """``q`` at the samples ``on`` moved onto their poses by minimum-norm Newton steps."""
    poses = path.poses[on]
    q = q.copy()
    todo = np.arange(len(on))
    for _ in range(NEWTON_STEPS):
        state = robot.state(q[todo])
        err = ik.pose_error(state.flange, poses[todo])
        miss = np.abs(err).max(axis=1) >= tol
        if not miss.any():
            return q
        todo, err, jac = todo[miss], err[miss], state.jacobian[miss]
        jt = np.swapaxes(jac, -1, -2)
        q[todo] += (jt @ np.linalg.solve(jac @ jt, err[..., None]))[..., 0]
    err = ik.pose_error(robot.forward_kinematics(q[todo]), poses[todo])
    bad = np.abs(err).max(axis=1) >= tol
    if not bad.any():
        return q
    k = int(np.argmax(bad))
    first = int(todo[k])
    unreachable(robot, path.t[on[first]], poses[first],
                ik.IKResult.of(q[first][None], err[k][None], NEWTON_STEPS))


def _within_limits(robot: Robot, path: CartesianPath, on: np.ndarray, q: np.ndarray) -> None:
    """Raise at the first sample ``on`` where a joint is outside its limits."""
    outside = (q < robot.lower_limits) | (q > robot.upper_limits)
    if not outside.any():
        return
    k = int(np.argmax(outside.any(axis=1)))
    j = int(np.argmax(outside[k]))
    time = float(path.t[on[k]])
    raise _LimitReached(
        f"{robot.name}: following the path, joint {robot.joint_names[j]} reaches its "
        f"limit at t = {time:.3f} s (redundancy resolved by minimum-norm rates "
        "pulled toward the start configuration)", pose=path.poses[on[k]], time=time)
