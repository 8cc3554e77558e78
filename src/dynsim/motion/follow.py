"""Inverse kinematics along a path: one continuous branch from the first pose to the last.

:func:`screen_reach` refuses a path that provably leaves the arm's reach before anything
is solved; :func:`follow_path` keeps one IK branch over every sample, in closed form for
the arms that have one and by damped least squares through knots for the others.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from dynsim._jit import compiled
from dynsim.errors import UnreachableError
from dynsim.serial import ik
from dynsim.serial.robot import Robot
from dynsim.spatial import TWO_PI, wrap_angle

#: Pose error [m, rad] a joint path's samples are accepted within (:func:`ik.converged`).
PATH_TOL = 1e-10

#: IK solutions of the first pose that start a branch, nearest the seed first [-].
MAX_BRANCHES = 8

#: Time between the samples solved one after the other to keep the IK branch [s].
KNOT_SPACING_S = 0.05

#: Spacing of the knots of the quick first pass, whose levels below are solved all at once [s].
COARSE_KNOT_SPACING_S = 0.2

#: Knot spacing of the second attempt when the first looks too sparse [s].
FINE_KNOT_SPACING_S = 0.01

#: Largest distance [rad | m] of a sample's IK solution from the interpolation of its knots
#: before the knots are judged too sparse.
MAX_KNOT_DEVIATION = 0.2


def follow_path(robot: Robot, poses: np.ndarray, t: np.ndarray, seed=None,
                tol: float = PATH_TOL, max_branches: int = MAX_BRANCHES,
                knot_spacing: float = KNOT_SPACING_S) -> np.ndarray:
    """Joint vectors (T, n) for flange poses (T, 4, 4) on one continuous IK branch.

    The first joint path of :func:`path_branches`: the branch that starts nearest ``seed``
    among those that carry through the whole path.

    Raises:
        UnreachableError: no branch carries through; reports where the last one stopped.
    """
    return next(path_branches(robot, poses, t, seed, tol, max_branches, knot_spacing))


def path_branches(robot: Robot, poses: np.ndarray, t: np.ndarray, seed=None,
                  tol: float = PATH_TOL, max_branches: int = MAX_BRANCHES,
                  knot_spacing: float = KNOT_SPACING_S) -> Iterator[np.ndarray]:
    """Every continuous IK branch (T, n) through flange poses (T, 4, 4), nearest ``seed`` first.

    Every IK solution of the first pose (up to ``max_branches``, nearest ``seed`` first)
    starts a branch; those that carry through the whole path are yielded in that order,
    each computed only when asked for (so a caller that takes the first pays for one). A
    pose provably out of reach (:func:`screen_reach`) is refused before any solving.

    An arm with a closed form (:attr:`~dynsim.serial.robot.Robot.closed_form`) solves every
    branch at every sample at once; a branch is followed by taking at each sample the
    solution nearest the one before extrapolated by its last step (angles modulo 2π, then
    unwrapped to stay continuous),
    and it ends where no solution is left or a joint leaves its limits.

    Any other arm carries all branches together through knots every :data:`KNOT_SPACING_S`,
    each knot solved from the branch's previous knots (extrapolated), so no branch jumps
    between samples. A surviving branch is then solved at every sample at once from its
    knots interpolated; if a sample lands farther than :data:`MAX_KNOT_DEVIATION` from
    that interpolation (a sign that the knots were too sparse to pin the branch), the path
    is followed again with knots every :data:`FINE_KNOT_SPACING_S`.

    Raises:
        UnreachableError: (on the first ``next``) no branch carries through; reports where
            the last one stopped.
    """
    screen_reach(robot, poses[:1], t[:1])
    starts = start_branches(robot, poses[0], t[0], seed, tol)[:max_branches]
    if len(poses) == 1:  # a path that never moves
        yield from (start[None].copy() for start in starts)
        return
    branches = robot.ik_branches(poses)
    if branches is not None:  # exact and quick: it also finds where an unreachable path ends
        yield from _follow_branches(robot, poses, t, starts, branches, tol)
        return
    screen_reach(robot, poses, t)
    yield from _follow_knots(robot, poses, t, starts, tol, knot_spacing)


def start_branches(robot: Robot, pose: np.ndarray, time: float, seed=None,
                   tol: float = PATH_TOL) -> np.ndarray:
    """The IK solutions (k, n) of the path's first pose, nearest ``seed`` first.

    Raises:
        UnreachableError: the first pose cannot be reached; the message says so.
    """
    try:
        return robot.ik_solutions(pose, seed=seed, tol=tol)
    except UnreachableError as err:
        raise UnreachableError(f"{err} at the start of the path, t = {time:.3f} s",
                               pose=err.pose, position_error=err.position_error,
                               orientation_error=err.orientation_error,
                               time=float(time)) from err


def _follow_branches(robot: Robot, poses: np.ndarray, t: np.ndarray, starts: np.ndarray,
                     branches: np.ndarray, tol: float) -> Iterator[np.ndarray]:
    """Each start's closed-form branch that reaches the end of the path (see path_branches)."""
    farthest, found = (0, starts[0]), False
    for start in starts:
        q = _continue_branch(branches, start, robot.lower_limits, robot.upper_limits)
        if len(q) == len(poses):
            q, error = _polish(robot, poses, q)
            bad = np.flatnonzero(~ik.converged(error, tol))
            if not len(bad):
                found = True
                yield q
                continue
            q = q[:bad[0]]
        if len(q) > farthest[0]:
            farthest = (len(q), q[-1])
    if not found:
        k, last = farthest
        unreachable(robot, t[k], poses[k], _least_miss(robot, poses[k], last[None]))


def _least_miss(robot: Robot, pose: np.ndarray, attempts: np.ndarray) -> ik.IKResult:
    """The best IK within the limits from ``attempts`` (m, n): the least pose error there.

    From each attempt, a local minimum of |[Δp; Δθ]|² over the joint range (a bounded
    trust-region least squares run to convergence); the least of them. A number that does
    not depend on where an iteration stops, as the damped least squares' iterates beyond
    the reach do.
    """
    from scipy.optimize import least_squares  # only on the way to an error (0.2 s import)

    def error(x: np.ndarray) -> np.ndarray:
        return ik.pose_error(robot.forward_kinematics(x), pose)

    fits = [least_squares(error, q, bounds=(robot.lower_limits, robot.upper_limits),
                          xtol=1e-15, ftol=1e-15, gtol=1e-15) for q in attempts]
    best = min(fits, key=lambda fit: fit.cost)
    return ik.IKResult.of(best.x[None], error(best.x)[None], best.nfev)


def _polish(robot: Robot, poses: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``q`` refined where its flange misses the pose by more than :data:`ik.TOLERANCE`.

    A closed form on a structure that is only nearly ideal (axes a few 1e-12 rad off
    square) leaves such residuals; Gauss–Newton steps from there remove them.

    Returns:
        (q (T, n), the pose errors (T, 6) of the result).
    """
    error = ik.pose_error(robot.forward_kinematics(q), poses)
    miss = np.abs(error).max(axis=1) > ik.TOLERANCE
    if miss.any():
        q = q.copy()
        q[miss] = robot.solve_ik(poses[miss], q[miss]).q
        error[miss] = ik.pose_error(robot.forward_kinematics(q[miss]), poses[miss])
    return q, error


def _continue_branch(branches: np.ndarray, start: np.ndarray, lower: np.ndarray,
                     upper: np.ndarray) -> np.ndarray:
    """The continuous joint path (m, n), m <= T, from ``start`` through closed-form branches.

    ``branches`` (T, k, n) are every solution of every sample (NaN where none). The path
    takes at each sample the solution nearest the previous one extrapolated by its last
    step (angles modulo 2π: where two branches meet, as at a straight elbow, the one the
    path moves on along, not the one it would bounce back on), in one compiled pass over the
    samples (:func:`_branch_labels`). It stops before the first sample with no solution
    within :data:`MAX_KNOT_DEVIATION` of the previous one (its branch met the edge of the
    workspace) or outside the joint limits. A joint whose range holds more than
    a turn is shifted by whole turns if that keeps the whole path within its limits (the
    fewest turns from the start, which is the copy nearest the seed).
    """
    labels = np.empty(len(branches), dtype=np.int64)
    end = _branch_labels(np.ascontiguousarray(branches, dtype=float),
                         np.asarray(start, dtype=float), MAX_KNOT_DEVIATION, labels)
    raw = branches[np.arange(end), labels[:end]]
    missing = np.isnan(raw).any(axis=1)  # the branch's solution vanished, none other near
    raw = raw[:int(np.argmax(missing))] if missing.any() else raw
    steps = wrap_angle(np.diff(np.vstack([start, raw]), axis=0))
    q = raw + 2 * np.pi * np.round((start + np.cumsum(steps, axis=0) - raw) / (2 * np.pi))
    least = np.ceil((lower - q.min(axis=0)) / (2 * np.pi))  # whole turns that fit the range
    most = np.floor((upper - q.max(axis=0)) / (2 * np.pi))
    q = q + 2 * np.pi * np.where(least <= most, np.clip(0.0, least, most), 0.0)
    outside = ~np.all((q >= lower) & (q <= upper), axis=1)
    return q[:int(np.argmax(outside))] if outside.any() else q


@compiled
def _branch_labels(branches, start, max_jump, labels):
    """The solution index of every sample of the path from ``start`` (see _continue_branch).

    ``branches`` (T, k, n), NaN where missing. Sample j takes the solution nearest (squared
    distance of the angles modulo 2π, a missing one infinitely far) the path's sample j−1
    extrapolated by its last step (from ``start`` before sample 0), the first on a tie; where
    that is another index than sample j−1's and more than ``max_jump`` [rad] from its
    solution there (or every solution is missing), the path ends. Writes ``labels`` (T,) up
    to the end and returns the end, the number of samples kept.
    """
    count, k, n = branches.shape
    ahead = np.empty(n)
    for i in range(n):  # sample 0: the solution nearest the start itself
        ahead[i] = start[i]
    own = -1
    for j in range(count):
        nearest, least = 0, np.inf
        for c in range(k):
            d = 0.0
            for i in range(n):
                x = branches[j, c, i] - ahead[i]
                x -= TWO_PI * np.rint(x / TWO_PI)
                d += x * x
            if d < least:  # NaN (a missing solution) never is
                nearest, least = c, d
        if j > 0 and nearest != own:
            jump = 0.0
            for i in range(n):
                x = branches[j, nearest, i] - branches[j - 1, own, i]
                jump = max(jump, abs(x - TWO_PI * np.rint(x / TWO_PI)))
            if not (jump <= max_jump and least < np.inf):  # nothing near is left
                return j
        own = nearest
        labels[j] = own
        for i in range(n):  # the path here extrapolated by its last step
            last = branches[j, own, i]
            x = last - (start[i] if j == 0 else branches[j - 1, labels[j - 1], i])
            ahead[i] = last + (x - TWO_PI * np.rint(x / TWO_PI))
    return count


def _follow_knots(robot: Robot, poses: np.ndarray, t: np.ndarray, starts: np.ndarray,
                  tol: float, knot_spacing: float) -> Iterator[np.ndarray]:
    """Damped least squares through knots for arms without a closed form (see path_branches).

    First a quick pass for the first start (the branch wanted first): knots every
    :data:`COARSE_KNOT_SPACING_S` one after the other, then the knots every
    ``knot_spacing`` and then every sample, each level solved all at once from the level
    above interpolated. If every level converges within :data:`MAX_KNOT_DEVIATION` of its
    interpolation, that is the first branch, and the others are carried from the other
    starts; otherwise every start is carried through knots every ``knot_spacing`` one after
    the other (and every :data:`FINE_KNOT_SPACING_S` if those look too sparse).
    """
    if knot_spacing < COARSE_KNOT_SPACING_S:  # the first start: the one wanted first
        knots, qk, alive, _ = _carry(robot, poses, t, starts[:1], tol, COARSE_KNOT_SPACING_S,
                                     retry=False)
        if alive[0]:
            fine = _grid(t, knot_spacing)
            q_fine, ok = _fill(robot, poses, fine, knots, qk[:, 0], tol)
            if ok.all():
                q, ok = _fill(robot, poses, np.arange(len(poses)), fine, q_fine, tol)
                if ok.all():
                    yield q
                    if len(starts) > 1:
                        yield from _carried(robot, poses, t, starts[1:], tol, knot_spacing,
                                            quiet=True)
                    return
    yield from _carried(robot, poses, t, starts, tol, knot_spacing)


def _carried(robot: Robot, poses: np.ndarray, t: np.ndarray, starts: np.ndarray, tol: float,
             knot_spacing: float, quiet: bool = False) -> Iterator[np.ndarray]:
    """The starts carried through knots, each surviving branch solved at every sample.

    Raises:
        UnreachableError: none carries through (unless ``quiet``: a branch was found before).
    """
    knots, qk, alive, last = _carry(robot, poses, t, starts, tol, knot_spacing)
    found = False
    for b in np.flatnonzero(alive):
        guesses = _interpolate(np.arange(len(poses)), knots, qk[:, b])
        res = robot.solve_ik(poses, guesses)  # (a redundant arm is held near the guesses)
        bad = np.flatnonzero(~res.converged(tol))
        if np.abs(res.q - guesses).max() > MAX_KNOT_DEVIATION and \
                knot_spacing > FINE_KNOT_SPACING_S:
            again = starts[b:] if found else starts  # every start not yet yielded
            yield from _carried(robot, poses, t, again, tol, FINE_KNOT_SPACING_S,
                                quiet or found)
            return
        if not len(bad):
            found = True
            yield res.q
        else:
            last = (t[bad[0]], poses[bad[0]], res.q[bad[0]][None])
    if not (found or quiet):
        time, pose, attempts = last
        unreachable(robot, time, pose, _least_miss(robot, pose, attempts))


def _grid(t: np.ndarray, spacing: float) -> np.ndarray:
    """Indices of knots about ``spacing`` [s] apart, the first and the last sample included."""
    step = max(1, int(round(spacing / max(np.median(np.diff(t)), 1e-9))))
    return np.unique(np.r_[np.arange(0, len(t), step), len(t) - 1])


def _interpolate(at: np.ndarray, knots: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Joint vectors at the samples ``at`` interpolated linearly between knots (K, n)."""
    return np.stack([np.interp(at, knots, q[:, j]) for j in range(q.shape[1])], axis=1)


def _fill(robot: Robot, poses: np.ndarray, at: np.ndarray, knots: np.ndarray, qk: np.ndarray,
          tol: float) -> tuple[np.ndarray, np.ndarray]:
    """IK at the samples ``at``, all at once from the knots interpolated.

    Returns:
        (q (len(at), n), True where converged within :data:`MAX_KNOT_DEVIATION` of the guess).
    """
    guesses = _interpolate(at, knots, qk)
    res = robot.solve_ik(poses[at], guesses)
    near = np.abs(res.q - guesses).max(axis=1) <= MAX_KNOT_DEVIATION
    return res.q, res.converged(tol) & near


def _carry(robot: Robot, poses: np.ndarray, t: np.ndarray, starts: np.ndarray, tol: float,
           spacing: float, retry: bool = True
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple | None]:
    """Every start carried through knots ``spacing`` [s] apart, each from the ones before.

    A knot that does not converge from the extrapolated guess is retried from the previous
    knot with more iterations (``retry``) before its start is given up.

    Returns:
        (knot indices (K,), joint vectors (K, starts, n), which starts carried through,
        (time, pose, the failed attempts (m, n) there) of the last knot that failed, or
        None).
    """
    knots = _grid(t, spacing)
    qk = np.empty((len(knots), len(starts), robot.dof))
    qk[0] = starts
    alive = np.ones(len(starts), dtype=bool)
    last = None
    for k in range(1, len(knots)):
        guess = qk[k - 1] if k == 1 else 2 * qk[k - 1] - qk[k - 2]
        guess = np.clip(guess[alive], robot.lower_limits, robot.upper_limits)
        target = np.broadcast_to(poses[knots[k]], (len(guess), 4, 4))
        res = robot.solve_ik(target, guess, rest=qk[k - 1][alive])
        failed = ~res.converged(tol)
        if retry and failed.any():  # from the previous knot itself, with more iterations
            again = robot.solve_ik(target[failed], qk[k - 1][alive][failed], max_iter=200)
            res = _merge(res, failed, again)
        ok = res.converged(tol)
        idx = np.flatnonzero(alive)
        qk[k, idx] = res.q
        if not ok.all():
            last = (t[knots[k]], poses[knots[k]], res.q[~ok])
            alive[idx[~ok]] = False
        if not alive.any():
            break
    return knots, qk, alive, last


def _merge(res: ik.IKResult, mask: np.ndarray, again: ik.IKResult) -> ik.IKResult:
    """``res`` with the entries at ``mask`` replaced by ``again``."""
    q, pos, rot = res.q.copy(), res.position_error.copy(), res.orientation_error.copy()
    q[mask], pos[mask], rot[mask] = again.q, again.position_error, again.orientation_error
    return ik.IKResult(q, pos, rot, max(res.iterations, again.iterations))


def unreachable(robot: Robot, time: float, pose: np.ndarray, res: ik.IKResult) -> None:
    """Raise the UnreachableError of a path that leaves the workspace at ``time`` [s].

    Args:
        robot: the robot.
        time: where along the path [s].
        pose: the flange pose it cannot reach, (4, 4), base frame.
        res: the best IK attempt there, its first entry reported.
    """
    pos, rot = float(res.position_error[0]), float(res.orientation_error[0])
    raise UnreachableError(
        f"{robot.name}: the path leaves the reachable workspace at t = {time:.3f} s "
        f"(flange at {np.round(pose[:3, 3], 3).tolist()} m in the base frame; best IK within "
        f"the joint limits is off by {pos:.3g} m, {np.degrees(rot):.3g}°)",
        pose=pose, position_error=pos, orientation_error=rot, time=float(time))


def screen_reach(robot: Robot, poses: np.ndarray, t: np.ndarray) -> None:
    """Refuse a path at its first sample provably out of reach, before solving any IK.

    The point of :attr:`~dynsim.serial.robot.Robot.reach_sphere` fixed to the flange must
    lie in its sphere, a strict bound of the arm's reach: one vector operation over all
    samples.

    Args:
        robot: the robot.
        poses: flange poses in the base frame, (T, 4, 4).
        t: their times [s], (T,).

    Raises:
        UnreachableError: at the first sample outside, with how far outside (a lower bound
            of how far any joint vector leaves the flange-fixed point from its place).
    """
    centre, radius, point = robot.reach_sphere
    beyond = np.linalg.norm(poses[:, :3, :3] @ point + poses[:, :3, 3] - centre,
                            axis=1) - radius
    if not np.any(beyond > 0.0):
        return
    k = int(np.argmax(beyond > 0.0))
    when = "at the start of the path, t =" if k == 0 else "by t ="
    raise UnreachableError(
        f"{robot.name}: the path leaves the arm's reach {when} {t[k]:.3f} s (flange at "
        f"{np.round(poses[k, :3, 3], 3).tolist()} m in the base frame, at least "
        f"{beyond[k]:.3g} m beyond the arm's reach of {radius:.3g} m from its shoulder)",
        pose=poses[k], position_error=float(beyond[k]), time=float(t[k]))
