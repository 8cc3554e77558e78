"""Collisions along a motion: every sample checked, and the stretches between them certified.

Why the samples suffice. Between two samples t_k and t_k+1, no point of either body of
a pair moves faster than V (a bound from the joint speeds, see
``CollisionScene._speed_coefficients``), so the pair's distance d obeys
d(τ) >= d_k − V (τ − t_k) and d(τ) >= d_k+1 − V (t_k+1 − τ); the interval is clear if
d_k + d_k+1 > V Δt, i.e. if the clearance at the two ends minus the largest point speed
times half the time step stays positive. Each joint's speed on the interval is taken as
the largest of |Δq|/Δt (the joint path between samples as the straight line between them,
as OMPL and MoveIt validate motions) and |q̇| at either end (the evaluation grid has a
sample at every corner of the velocity profile, between which joint speeds change
smoothly). An interval that fails the test is bisected along that line until it passes
or a contact is found.

Conservative advancement makes this cheap: from a sample where the pair is d apart, the
next samples are certified without computing anything as long as the accumulated bound
∫V dt stays below d; only then is the distance computed again. The minimum clearance is
then made exact at the samples by computing the distance wherever the bound would allow
a smaller value than the smallest one found.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from dynsim._memo import IdentityMemo
from dynsim.geometry.bodies import payload_box
from dynsim.geometry.files import package_roots
from dynsim.motion.plan import Branch, Motion
from dynsim.serial.robot import Robot
from dynsim.specs.task import Task

if TYPE_CHECKING:  # the backend imports Pinocchio: only when a scene is built
    from dynsim.geometry.collision_pinocchio_backend import CollisionScene

#: Bisection depth of an interval the speed bound cannot certify (2⁻⁸ of a time step).
MAX_REFINEMENT = 8

#: Random configurations the allowed-collision matrix is sampled on (MoveIt's setup
#: assistant samples 10,000; 2,000 keeps a robot's matrix at ~0.1 s, computed once).
ACM_SAMPLES = 2000

#: Fraction of the random configurations in contact from which a link pair is "always" in
#: contact and not checked (MoveIt's ``min_collision_fraction``, 0.95).
ALWAYS_FRACTION = 0.95


@dataclass(frozen=True)
class Contact:
    """Two bodies in contact over a stretch of the motion.

    Attributes:
        bodies: the two bodies' names (URDF links, ``payload``, obstacle names).
        kind: ``self`` (two links), ``payload`` (the payload and a link) or ``obstacle``.
        time_s: time of the deepest penetration [s].
        start_s, end_s: first and last sample of the stretch in contact around it [s].
        penetration_m: the deepest penetration [m] (0: touching).
        stretches: how many separate stretches of the motion the pair is in contact.
        point_m: where, at the deepest penetration: the midpoint of the two bodies'
            deepest points, in the robot's base frame [m], (3,).
    """

    bodies: tuple[str, str]
    kind: str
    time_s: float
    start_s: float
    end_s: float
    penetration_m: float
    stretches: int = 1
    point_m: tuple[float, float, float] | None = None

    def message(self) -> str:
        """One sentence naming the bodies, the time and the penetration."""
        a, b = self.bodies
        what = {"self": f"self-collision: {a} and {b} touch",
                "payload": f"the payload touches {a}",
                "obstacle": f"{a} hits the obstacle {b!r}"}[self.kind]
        span = (f"in contact from t = {self.start_s:.3f} to {self.end_s:.3f} s"
                if self.end_s > self.start_s else "at one instant")
        if self.stretches > 1:
            span += f"; {self.stretches - 1} more stretch(es) in contact"
        return (f"{what} at t = {self.time_s:.3f} s, {self.penetration_m * 1e3:.1f} mm deep "
                f"({span})")


@dataclass(frozen=True, eq=False)
class PathClearance:
    """The collision check of one motion.

    Attributes:
        robot, task: names.
        contacts: every pair in contact (its deepest stretch), the deepest first.
        min_clearance_m: the smallest signed distance between a checked pair at a sample
            [m] (negative: the deepest penetration), or None if nothing is checked.
        closest: the pair at ``min_clearance_m`` and the time [s], or None.
        pairs: number of object pairs checked; ``excluded`` says which were not, and why.
        evaluations: distances computed (coal), out of ``pairs`` × samples.
        samples: samples of the motion.
        geometry: how the robot's collision geometry was simplified.
    """

    robot: str
    task: str
    contacts: tuple[Contact, ...]
    min_clearance_m: float | None
    closest: tuple[tuple[str, str], float] | None
    pairs: int
    evaluations: int
    samples: int
    geometry: str
    excluded: str = field(default=(
        f"adjacent links; link pairs in contact in none or in at least {ALWAYS_FRACTION:.0%} "
        f"of {ACM_SAMPLES} random configurations; the payload and its carrier link; the "
        "fixed base links and the obstacles"))

    @property
    def collision_free(self) -> bool:
        """True if no checked pair touches anywhere along the motion (between samples too)."""
        return not self.contacts

    def reasons(self) -> list[dict]:
        """One reason per pair in contact, deepest first, as :class:`Reason` fields."""
        return [dict(kind="collision", message=c.message(), time_s=c.time_s, joint=None,
                     value=c.penetration_m) for c in self.contacts]


def collision_scene(robot: Robot, motion: Motion | Branch, task: Task) -> CollisionScene:
    """The robot, the motion's payload and the task's obstacles, in the robot's base frame.

    Returns a :class:`~dynsim.geometry.collision_pinocchio_backend.CollisionScene`
    (Pinocchio is imported here, not when this module is).
    """
    from dynsim.geometry import collision_pinocchio_backend as backend

    arm = robot.pinocchio
    urdf = str(robot.urdf_path)
    geometry = backend.robot_geometry(urdf, tuple(map(str, package_roots(urdf))))
    flange = arm.model.frames[arm.frame_id]
    to_base = np.linalg.inv(motion.base)
    obstacles = [(o.name, o.kind, o.size, to_base @ o.pose) for o in task.obstacles]
    configurations = arm.to_pin_q(robot.random_configurations(ACM_SAMPLES, seed=0))
    return backend.CollisionScene(arm.model, geometry, robot.joint_names,
                                  (flange.parentJoint, flange.placement.homogeneous),
                                  payload_box(motion.payload), obstacles, configurations,
                                  ALWAYS_FRACTION)


#: The last checks, keyed by (robot, motion, task).
_CHECKS = IdentityMemo(16)
#: The last scenes, keyed by (robot, task, base, payload): the branches of one evaluation
#: share them.
_SCENES = IdentityMemo(4)


def check_motion(robot: Robot, motion: Motion | Branch, task: Task,
                 give_up_at_contact: bool = False) -> PathClearance | None:
    """Check ``motion`` of ``robot`` for collisions with itself, its payload and ``task``'s cell.

    Every sample is checked and every interval between samples certified (module doc).
    The last results are kept, so that :func:`collision_reasons`, :func:`min_clearance_m`
    and the 3-D page on the same objects compute it once.

    Args:
        robot: the robot.
        motion: its planned motion (or a :class:`~dynsim.motion.plan.Branch`, before its
            Motion is built: the check reads the joint path q, q̇ only).
        task: the task (its obstacles).
        give_up_at_contact: return None as soon as a sample is found in contact (for a
            motion that is dropped if it collides: its contacts are not measured); a motion
            with no sample in contact is checked in full all the same.
    """
    result = _CHECKS.get((robot, motion, task))
    if result is not None:
        return result
    scene = _SCENES.lookup((robot, task, motion.base, motion.payload),
                           lambda: collision_scene(robot, motion, task))
    result = _sweep(robot, motion, scene, give_up_at_contact)
    if result is None or isinstance(motion, Branch):  # not kept: a branch holds its
        return result  # kinematics; planned_motion gives the result to its Motion (remember)
    return _CHECKS.put((robot, motion, task), result)


def remember(robot: Robot, motion: Motion, task: Task, result: PathClearance) -> None:
    """Keep ``result`` as the check of ``motion`` (that of the branch it was built from)."""
    _CHECKS.put((robot, motion, task), result)


def collision_reasons(robot: Robot, motion: Motion, task: Task) -> list[dict]:
    """Why ``motion`` is infeasible for collisions: one dict per pair in contact.

    Each has the fields of :class:`dynsim.evaluation.metrics.Reason` (``kind`` is
    ``"collision"``, ``value`` the penetration [m]), deepest first; empty if collision-free.
    """
    return check_motion(robot, motion, task).reasons()


def min_clearance_m(robot: Robot, motion: Motion, task: Task) -> float | None:
    """The smallest distance [m] between checked bodies at the samples (< 0: penetration)."""
    return check_motion(robot, motion, task).min_clearance_m


def _sweep(robot: Robot, motion: Motion | Branch, scene: CollisionScene,
           give_up_at_contact: bool = False) -> PathClearance | None:
    n_pairs, samples = len(scene.pairs), len(motion.t)
    if n_pairs == 0:
        return PathClearance(robot.name, motion.task, (), None, None, 0, 0, samples,
                             scene.description)
    q_pin = robot.pinocchio.to_pin_q(motion.q)
    dt = np.diff(motion.t)[:, None]
    travel = np.maximum(np.abs(np.diff(motion.q, axis=0)),  # joint travel per interval
                        np.maximum(np.abs(motion.qd[:-1]), np.abs(motion.qd[1:])) * dt)
    step = travel @ scene.speed_coefficients.T  # bound on each pair's distance change, (T-1, P)
    bound = np.vstack([np.zeros((1, n_pairs)), np.cumsum(step, axis=0)]).T.copy()  # ∫V dt
    known: list[dict[int, float]] = [{} for _ in range(n_pairs)]  # sample -> distance
    schedule: dict[int, list[int]] = {0: list(range(n_pairs))}  # sample -> pairs due
    unchecked = [False] * n_pairs  # interval [k-1, k] not yet certified
    doubtful = []  # (pair, k): interval [k, k+1] that needs bisection
    rows, distance, last = list(bound), scene.distance, samples - 1
    for k in range(samples):
        now = schedule.pop(k, None)
        if not now:
            continue
        scene.place(q_pin[k])
        for p in now:
            d = distance(p)
            if d <= 0 and give_up_at_contact:
                return None
            seen = known[p]
            seen[k] = d
            if unchecked[p] and d > 0 and seen[k - 1] + d <= step[k - 1, p]:  # (seen[k−1] > 0)
                doubtful.append((p, k - 1))
            # the last sample the bound keeps clear, starting d apart at k
            row = rows[p]
            reach = int(row.searchsorted(row[k] + d)) - 1
            unchecked[p] = d > 0 and reach <= k
            if k < last:
                nxt = k + 1 if d <= 0 or reach <= k else min(reach, last)
                schedule.setdefault(nxt, []).append(p)
    extra = _refine(robot, motion, scene, doubtful, step)
    _exact_minimum(scene, q_pin, bound, known)
    return _result(robot, motion, scene, known, extra)


def _refine(robot: Robot, motion: Motion | Branch, scene: CollisionScene,
            doubtful: list[tuple[int, int]], step: np.ndarray) -> list[tuple[int, float, float]]:
    """Bisect the uncertified intervals; (pair, time, distance) of every contact found."""
    found = []
    for p, k in doubtful:
        stack = [(0.0, 1.0, None, None, 0)]
        while stack:
            lo, hi, d_lo, d_hi, depth = stack.pop()
            d_lo = d_lo if d_lo is not None else _distance_at(robot, motion, scene, p, k, lo)
            d_hi = d_hi if d_hi is not None else _distance_at(robot, motion, scene, p, k, hi)
            if min(d_lo, d_hi) <= 0:
                found.append((p, _time(motion, k, lo if d_lo <= d_hi else hi), min(d_lo, d_hi)))
                break
            if d_lo + d_hi > step[k, p] * (hi - lo):
                continue
            if depth >= MAX_REFINEMENT:  # within (d_lo + d_hi) / 2 of touching, unresolved
                found.append((p, _time(motion, k, (lo + hi) / 2), 0.0))
                break
            mid = (lo + hi) / 2
            d_mid = _distance_at(robot, motion, scene, p, k, mid)
            stack += [(lo, mid, d_lo, d_mid, depth + 1), (mid, hi, d_mid, d_hi, depth + 1)]
    return found


def _time(motion: Motion | Branch, k: int, f: float) -> float:
    return float(motion.t[k] + f * (motion.t[k + 1] - motion.t[k]))


def _distance_at(robot: Robot, motion: Motion | Branch, scene: CollisionScene, p: int, k: int,
                 f: float) -> float:
    q = motion.q[k] + f * (motion.q[k + 1] - motion.q[k])
    scene.place(robot.pinocchio.to_pin_q(q))
    return scene.distance(p)


def _exact_minimum(scene: CollisionScene, q_pin: np.ndarray, bound: np.ndarray,
                   known: list[dict]) -> None:
    """Compute the distance wherever the bound allows less than the smallest one known.

    Between two computed samples a and b of a pair, a sample s is at least
    max(d_a − (B_s − B_a), d_b − (B_b − B_s)) apart (B: the accumulated speed bound,
    ``bound`` (P, T)), and so at least (d_a + d_b − (B_b − B_a)) / 2 over the whole gap.
    One pass settles it: in a gap that lower bound falls then rises, so the samples below
    the least distance are one run, all computed; a sample left out keeps the side that
    held it above (the same numbers), and the least distance only falls.
    """
    count = [len(values) for values in known]
    pair = np.repeat(np.arange(len(known)), count)
    ks = np.fromiter(itertools.chain.from_iterable(known), dtype=int, count=len(pair))
    ds = np.fromiter(itertools.chain.from_iterable(v.values() for v in known), dtype=float,
                     count=len(pair))
    order = np.lexsort((ks, pair))  # by pair, then sample
    pair, ks, ds = pair[order], ks[order], ds[order]
    best, b = ds.min(), bound[pair, ks]
    gap_low = (ds[:-1] + ds[1:] - (b[1:] - b[:-1])) / 2
    gaps = np.flatnonzero((pair[1:] == pair[:-1]) & (gap_low < best) & (np.diff(ks) > 1))
    inside = ks[gaps + 1] - ks[gaps] - 1  # samples strictly inside each gap
    gap = np.repeat(gaps, inside)
    s = ks[gap] + 1 + np.arange(len(gap)) - np.repeat(np.cumsum(inside) - inside, inside)
    bs = bound[pair[gap], s]
    low = np.maximum(ds[gap] - (bs - b[gap]), ds[gap + 1] - (b[gap + 1] - bs))
    todo = np.flatnonzero(low < best)
    placed = -1
    for k, p in sorted(zip(s[todo].tolist(), pair[gap[todo]].tolist(), strict=True)):
        if k != placed:
            scene.place(q_pin[k])
            placed = k
        known[p][k] = scene.distance(p)


#: Distances [m] that differ by less are the same (rounding: coal's result at a configuration
#: depends in its last digits on what it computed before); the earliest of them is reported.
DISTANCE_TIE = 1e-12


def _first_least(items: list, key=lambda item: item):
    """The earliest of the ``items`` whose distance is the least to :data:`DISTANCE_TIE`.

    ``key(item)`` is (distance [m], time [s], ...): among the items within DISTANCE_TIE of
    the least distance, the one of the least (time, ...).
    """
    least = min(key(item)[0] for item in items)
    return min((item for item in items if key(item)[0] <= least + DISTANCE_TIE),
               key=lambda item: key(item)[1:])


def _result(robot: Robot, motion: Motion | Branch, scene: CollisionScene, known: list[dict],
            extra: list[tuple[int, float, float]]) -> PathClearance:
    t = motion.t
    contacts = []
    for p, values in enumerate(known):
        ks = np.array(sorted(k for k, d in values.items() if d <= 0), dtype=int)
        runs = np.split(ks, np.flatnonzero(np.diff(ks) > 1) + 1) if len(ks) else []
        stretches = [(float(t[r[0]]), float(t[r[-1]]),
                      _first_least([(values[k], float(t[k])) for k in r]))
                     for r in runs]  # (start, end, (deepest distance, its time))
        stretches += [(time, time, (d, time)) for q, time, d in extra if q == p]
        if not stretches:
            continue
        start, end, (d, when) = _first_least(stretches, key=lambda s: s[2])
        pair = scene.pairs[p]
        q = np.array([np.interp(when, t, motion.q[:, j]) for j in range(motion.q.shape[1])])
        scene.place(robot.pinocchio.to_pin_q(q))
        point = tuple(float(x) for x in scene.witness(p).mean(axis=0))
        contacts.append(Contact(pair.names, pair.kind, when, start, end, max(0.0, -d),
                                len(stretches), point))
    contacts.sort(key=lambda c: (-round(c.penetration_m / DISTANCE_TIE), c.time_s))
    candidates = [(d, float(t[k]), p) for p, v in enumerate(known) for k, d in v.items()]
    candidates += [(d, time, p) for p, time, d in extra]
    clearance, when, p = _first_least(candidates)
    return PathClearance(robot.name, motion.task, tuple(contacts), float(clearance),
                         (scene.pairs[p].names, when), len(scene.pairs),
                         sum(len(v) for v in known), len(t), scene.description)
