"""The Cartesian path of a task: straight drive-transform segments timed by a profile, sampled.

Each segment ``P_k -> P_k+1`` is Paul's drive (:class:`~dynsim.motion.drive.Drive`) with
``r(t)`` from a rest-to-rest profile of the task's kind over r ∈ [0, 1]. Its limits in r
are the tighter of the linear and the angular ones::

    ṙ <= min(v / L, ω_max / Θ),   r̈ <= min(a / L, α_max / Θ)

(L the segment length [m], Θ = sqrt(θ² + φ²) its angular length [rad]), so the duration
is the shortest meeting both, at least the longer of what each alone needs; a pure
rotation still moves. Tool speed is ``L ṙ`` and angular speed ``Θ ṙ`` exactly. The angular
acceleration is ``ω_r r̈ + (dω_r/dr) ṙ²``; the limit bounds its tangential part ``Θ r̈``,
the second (normal) part ``θ φ ṙ²`` appears only when a segment both swings and twists.

Velocities and accelerations are analytic (chain rule on the drive's r-derivatives):
``V = V_r ṙ``, ``A = V_r r̈ + A_r ṙ²``.

With a task ``tool`` the waypoints are poses of the tool centre point (TCP): the TCP runs
the straight lines and the profile above, and the path describes the flange that holds it,
``T_flange = T_tcp · tool⁻¹``, its twist and acceleration by
:func:`~dynsim.spatial.offset_motion` (:meth:`CartesianPath.with_tool`, the one place
that converts; :meth:`CartesianPath.tcp` is the TCP's own path).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from dynsim._memo import IdentityMemo
from dynsim.errors import ShapeError, SpecError
from dynsim.fields import rigid_pose
from dynsim.motion.drive import Drive
from dynsim.motion.profiles import Profile, profile_from_limits
from dynsim.spatial import Array, inverse, offset_motion
from dynsim.specs.task import Task

_ZERO = 1e-12  # segments shorter than this [m] and turning less [rad] take no time


@dataclass(frozen=True, eq=False)
class CartesianPath:
    """A task's motion sampled in time, in the work-cell frame (or another, see below).

    The samples describe the flange: the frame that holds the task's TCP at ``tool``
    (identity: the flange runs the straight lines itself). Twist convention:
    ``twist = [v; ω]`` with v = dp/dt the velocity of the frame's origin and ω its angular
    velocity (``Ṙ = [ω]x R``), both expressed in the path's reference frame (Pinocchio's
    LOCAL_WORLD_ALIGNED). ``accel = [a; α]`` with a = d²p/dt² (classical acceleration of
    the origin, not spatial) and α = dω/dt.

    Samples are uniform within each segment and each dwell, at most
    :data:`MAX_EVALUATION_STEP` apart (the task's ``sample_period`` divided evenly until it
    is), at least :data:`MIN_SEGMENT_STEPS` per moving segment, and include every segment
    end exactly and every phase switch of the velocity
    profile twice, once with each one-sided acceleration; times never decrease (they repeat
    only at a switch). ``output`` marks the samples on the task's own period.

    Attributes:
        t: sample times [s], shape (T,), t[0] = 0.
        poses: flange poses, shape (T, 4, 4) (``poses[i] = drives[segment[i]].pose(r[i])``).
        twist: ``[v; ω]`` [m/s, rad/s], shape (T, 6).
        accel: ``[a; α]`` [m/s², rad/s²], shape (T, 6).
        r: drive parameter of each sample within its segment, shape (T,).
        rd, rdd: its first and second time derivatives [1/s, 1/s²], shape (T,).
        segment: index of the segment each sample lies on (dwell samples: the segment
            just finished), shape (T,).
        at_rest: True for dwell samples, shape (T,).
        output: True for the samples on the task's ``sample_period`` grid, shape (T,).
        waypoint_ids: task waypoint index of each visit, shape (K,) (cycles repeat them).
        waypoint_times: arrival time [s] at each visit, shape (K,).
        segment_times: [start, end] [s] of each motion (without its dwell), shape (K-1, 2).
        drives: the drive of each segment, visit k -> k+1, length K-1 (each moves the TCP
            and describes the flange, with the same ``tool``).
        time_scale: factor by which time was stretched from the task's own timing.
        tool: the TCP's pose in the flange frame, (4, 4) (the task's ``tool``).
    """

    t: Array
    poses: Array
    twist: Array
    accel: Array
    r: Array
    rd: Array
    rdd: Array
    segment: np.ndarray
    at_rest: np.ndarray
    output: np.ndarray
    waypoint_ids: np.ndarray
    waypoint_times: Array
    segment_times: Array
    drives: tuple[Drive, ...]
    time_scale: float = 1.0
    tool: Array = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        n = len(self.t)
        shapes = {"t": (n,), "poses": (n, 4, 4), "twist": (n, 6), "accel": (n, 6), "r": (n,),
                  "rd": (n,), "rdd": (n,), "segment": (n,), "at_rest": (n,), "output": (n,),
                  "waypoint_ids": (len(self.waypoint_ids),),
                  "waypoint_times": (len(self.waypoint_ids),),
                  "segment_times": (len(self.drives), 2)}
        for name, shape in shapes.items():
            value = np.asarray(getattr(self, name))
            if value.shape != shape:
                raise ShapeError(f"CartesianPath.{name}: expected shape {shape}, got {value.shape}")
            value.setflags(write=False)
        if len(self.waypoint_ids) != len(self.drives) + 1:
            raise ShapeError("CartesianPath: need one more waypoint visit than segments")
        if n == 0 or np.any(np.diff(self.t) < 0):
            raise ShapeError("CartesianPath.t: must be non-empty and non-decreasing")
        object.__setattr__(self, "tool", rigid_pose("CartesianPath.tool", self.tool))

    @property
    def duration(self) -> float:
        """Total time [s], including dwells."""
        return float(self.t[-1])

    def time_scaled(self, k: float) -> CartesianPath:
        """The same path run ``k`` times slower: ``t -> k t``, twist ÷ k, accel ÷ k².

        The samples stay on the same points of the path (poses unchanged), so a joint
        trajectory found for one scale serves every scale: ``q̇ ÷ k``, ``q̈ ÷ k²``. The
        time step becomes ``k`` times the task's sample period.

        Args:
            k: time stretch factor, > 0 (k < 1 runs faster).
        """
        if not (math.isfinite(k) and k > 0):
            raise ShapeError(f"time_scale: must be a finite number > 0, got {k!r}")
        return replace(self, t=self.t * k, twist=self.twist / k, accel=self.accel / k**2,
                       rd=self.rd / k, rdd=self.rdd / k**2,
                       waypoint_times=self.waypoint_times * k,
                       segment_times=self.segment_times * k, time_scale=self.time_scale * k)

    def path_derivatives(self) -> tuple[Array, Array]:
        """``dX/dr`` and ``d²X/dr²`` of every sample as twists [m, rad] and [m, rad], (T, 6).

        The geometric derivatives along each segment's drive parameter r (zero at rest):
        ``twist = dX/dr · ṙ`` and ``accel = dX/dr · r̈ + d²X/dr² · ṙ²``.
        """
        first, second = np.zeros((len(self.t), 6)), np.zeros((len(self.t), 6))
        for k, drive in enumerate(self.drives):
            on = (self.segment == k) & ~self.at_rest
            if on.any():
                first[on], second[on] = drive.velocity(self.r[on]), drive.acceleration(self.r[on])
        return first, second

    def in_frame(self, frame: Array) -> CartesianPath:
        """The path expressed in a fixed ``frame`` (e.g. a robot base), given in this path's frame.

        Args:
            frame: pose (4, 4) of the new reference frame in the current one.

        Returns:
            Poses ``frame⁻¹ · P``; twist and accel rotated by ``Rᵀ`` (same physical motion).
        """
        frame = rigid_pose("frame", frame)
        rt = frame[:3, :3].T
        rotate = np.kron(np.eye(2), rt)  # block-diag(Rᵀ, Rᵀ) acting on [v; ω]
        return replace(self, poses=inverse(frame) @ self.poses, twist=self.twist @ rotate.T,
                       accel=self.accel @ rotate.T,
                       drives=tuple(Drive(inverse(frame) @ d.start, inverse(frame) @ d.end,
                                          d.tool) for d in self.drives))

    def with_tool(self, tool: Array) -> CartesianPath:
        """The same motion described by the frame that holds the TCP at ``tool`` instead.

        The TCP is ``F · self.tool`` for the frame F the samples describe; the result
        describes ``G = F · self.tool · tool⁻¹`` (poses, twists and accelerations by
        :func:`~dynsim.spatial.offset_motion`, the drives with the new ``tool``): the
        TCP's path becomes the flange's with the task's tool, and back with the identity.

        Args:
            tool: pose (4, 4) of the TCP in the new frame.
        """
        tool = rigid_pose("tool", tool)
        if np.array_equal(tool, self.tool):
            return self
        offset = self.tool @ inverse(tool)
        poses, twist, accel = offset_motion(self.poses, self.twist, self.accel, offset)
        return replace(self, poses=poses, twist=twist, accel=accel, tool=tool,
                       drives=tuple(Drive(d.start, d.end, tool) for d in self.drives))

    def tcp(self) -> CartesianPath:
        """The TCP's own path: the straight lines of the task (``with_tool(identity)``)."""
        return self.with_tool(np.eye(4))


def cartesian_path(task: Task, time_scale: float = 1.0) -> CartesianPath:
    """Sample the motion of ``task`` in its work-cell frame: the flange that moves its TCP.

    The waypoints (TCP poses) are visited in order ``task.cycles`` times (a final-to-first
    segment joins consecutive cycles; it is empty when the list already ends where it
    starts), each segment a straight line of the TCP. The tool rests ``task.dwell[k]``
    after arriving at waypoint k (not at the very start). A segment between equal poses
    takes no time and adds no dwell. The TCP's path is sampled, then described by the
    flange (:meth:`CartesianPath.with_tool` with ``task.tool``).

    Args:
        task: the job.
        time_scale: stretch factor k on the task's own timing; see
            :meth:`CartesianPath.time_scaled`.

    Returns:
        The sampled :class:`CartesianPath` (the same object for the same task: a placement
        search or a sweep plans one task at many bases; its arrays are read-only).
    """
    path = _PATHS.lookup((task,), lambda: _sampled(task))
    return path if time_scale == 1.0 else path.time_scaled(time_scale)


#: The last tasks' paths, keyed by the task.
_PATHS = IdentityMemo(16)


def _sampled(task: Task) -> CartesianPath:
    if task.cycles * len(task.waypoints) > MAX_SAMPLES:
        raise SpecError(task.source, "cycles", f"{task.cycles} cycles of {len(task.waypoints)} "
                        f"waypoints: at most {MAX_SAMPLES:,} samples are allowed")
    ids = np.tile(np.arange(len(task.waypoints)), task.cycles)
    poses = task.waypoints[ids]
    drives = tuple(Drive(a, b) for a, b in zip(poses[:-1], poses[1:], strict=True))
    _check_size(task, drives, ids)
    pieces: list[dict[str, np.ndarray]] = []
    times, spans, clock = [0.0], [], 0.0
    period = task.sample_period
    for j, drive in enumerate(drives):
        profile = _segment_profile(task, drive)
        duration = profile.duration
        spans.append((clock, clock + duration))
        if duration > 0.0:
            _check_move_time(task, int(ids[j + 1]), duration, clock)
            pieces.append(_motion(drive, profile, j, clock, period, not pieces))
            clock += duration
        times.append(clock)
        rest = float(task.dwell[ids[j + 1]])
        if duration > 0.0 and rest > 0.0:
            pieces.append(_dwell(drive.end, j, clock, rest, period))
            clock += rest
    if not pieces:  # every waypoint the same: one sample at rest
        pieces.append(_dwell(task.waypoints[0], 0, 0.0, 0.0, period))
    cat = {key: np.concatenate([p[key] for p in pieces]) for key in pieces[0]}
    return CartesianPath(
        t=cat["t"], poses=cat["poses"], twist=cat["twist"], accel=cat["accel"], r=cat["r"],
        rd=cat["rd"], rdd=cat["rdd"], segment=cat["segment"], at_rest=cat["at_rest"],
        output=cat["output"], waypoint_ids=ids,
        waypoint_times=np.array(times), segment_times=np.array(spans).reshape(-1, 2),
        drives=drives,
    ).with_tool(task.tool)


#: Most samples a sampled path may have (a guard against a mistyped period or duration).
MAX_SAMPLES = 2_000_000


def _check_size(task: Task, drives: tuple[Drive, ...], ids: np.ndarray) -> None:
    """Refuse a task whose sampled path would exceed :data:`MAX_SAMPLES`."""
    moving = sum(_segment_profile(task, d).duration for d in drives)
    total = moving + float(np.sum(task.dwell[ids[1:]]))
    step = _evaluation_step(task.sample_period)[0]
    if not math.isfinite(total) or total / step > MAX_SAMPLES:
        raise SpecError(task.source, "sample_period_s",
                        f"the path lasts {total:.3g} s: at {step:g} s per sample "
                        f"that is more than {MAX_SAMPLES:,} samples (check the period, the "
                        "accelerations, the dwells and the cycles)")


#: Shortest move [s], and shortest relative to the time it starts at: a shorter one cannot
#: be sampled in floating point (or is a mistyped speed or acceleration).
MIN_MOVE_S, MIN_MOVE_RELATIVE = 1e-9, 1e-9


def _check_move_time(task: Task, waypoint: int, duration: float, start: float) -> None:
    """Refuse a move too short to sample at its start time (its times would not advance)."""
    if duration < max(MIN_MOVE_S, MIN_MOVE_RELATIVE * start):
        raise SpecError(task.source, f"waypoints[{waypoint}]",
                        f"the move there takes {duration:.3g} s, too short to sample at "
                        f"t = {start:.6g} s; expected a speed_m_s and accel_m_s2 (and "
                        "angular limits) that make each move last a measurable time")


def _segment_profile(task: Task, drive: Drive) -> Profile:
    """Profile of r over [0, 1] within the task's linear and angular limits (or empty)."""
    length, turn = drive.length, drive.angle
    if length <= _ZERO and turn <= _ZERO:
        return profile_from_limits(task.profile, 0.0, 1.0, 1.0)
    v_r = min(task.speed / length if length > _ZERO else math.inf,
              task.angular_speed / turn if turn > _ZERO else math.inf)
    a_r = min(task.accel / length if length > _ZERO else math.inf,
              task.angular_accel / turn if turn > _ZERO else math.inf)
    return profile_from_limits(task.profile, 1.0, v_r, a_r)


#: Longest time step [s] between the samples the limits are checked at, whatever the task's
#: own ``sample_period_s`` (which then only sets the output series).
MAX_EVALUATION_STEP = 0.005


#: Fewest time steps of a moving segment, however short or fast its nominal profile: its
#: samples are the gridpoints of its time-optimal timing too, whose error grows with their
#: spacing in r (UR5 on the default task at 100 m/s: 5 samples a segment, 14 % too slow).
MIN_SEGMENT_STEPS = 64


def _evaluation_step(period: float) -> tuple[float, int]:
    """(step [s], m): the task period split into m equal steps of at most the maximum."""
    m = max(1, math.ceil(period / MAX_EVALUATION_STEP - 1e-9))
    return period / m, m


def _steps(start: float, duration: float, period: float, include_start: bool,
           least: int = 1) -> tuple[Array, Array, np.ndarray]:
    """Local and absolute times over (start, start + duration] and the output flags.

    Steps of at most :data:`MAX_EVALUATION_STEP`, the task ``period`` split evenly, and at
    least ``least`` of them (each output period split further); the output samples are
    those at most ``period`` apart. The end is exact and always output; ``include_start``
    adds the start itself. A zero duration gives one sample.
    """
    if duration == 0.0:
        return np.zeros(1), np.full(1, start), np.ones(1, dtype=bool)
    step, m = _evaluation_step(period)
    n_out = max(1, math.ceil(duration / period - 1e-9))
    m = max(m, math.ceil(least / n_out))
    n = n_out * m
    k = np.arange(0 if include_start else 1, n + 1)
    frac = k / n
    return frac * duration, start + frac * duration, (k % m == 0)


def _motion(drive: Drive, profile: Profile, index: int, start: float, period: float,
            include_start: bool) -> dict[str, np.ndarray]:
    """Samples of one moving segment, both sides of each phase switch.

    Twist and acceleration by the chain rule on the drive's r-derivatives.
    """
    local, _, output = _steps(0.0, profile.duration, period, include_start,
                              MIN_SEGMENT_STEPS)
    side = np.zeros(len(local))
    for switch in profile.switch_times:  # the switch twice: the phase before, the one after
        at = int(np.searchsorted(local, switch))
        local = np.insert(local, [at, at], switch)
        side = np.insert(side, [at, at], [-1.0, 1.0])
        output = np.insert(output, [at, at], False)
        near = [k for k in (at - 1, at + 2) if 0 <= k < len(local)
                and abs(local[k] - switch) <= 1e-12 * profile.duration]
        for k in sorted(near, reverse=True):  # a grid point on the switch: keep the pair only
            output[at if k < at else at + 1] |= output[k]
            local, side, output = (np.delete(x, k) for x in (local, side, output))
    r, rd, rdd = profile.evaluate(local, side)
    vel_r, acc_r = drive.velocity(r), drive.acceleration(r)
    return {"t": start + local, "poses": drive.pose(r), "twist": vel_r * rd[:, None],
            "accel": vel_r * rdd[:, None] + acc_r * (rd**2)[:, None], "r": r, "rd": rd,
            "rdd": rdd, "segment": np.full(len(local), index),
            "at_rest": np.zeros(len(local), dtype=bool), "output": output}


def _dwell(pose: Array, index: int, start: float, duration: float, period: float,
           include_start: bool = False) -> dict[str, np.ndarray]:
    """Samples at rest at ``pose`` over (start, start + duration]."""
    _, t, output = _steps(start, duration, period, include_start)
    n = len(t)
    return {"t": t, "poses": np.broadcast_to(pose, (n, 4, 4)).copy(),
            "twist": np.zeros((n, 6)), "accel": np.zeros((n, 6)), "r": np.ones(n),
            "rd": np.zeros(n), "rdd": np.zeros(n), "segment": np.full(n, index),
            "at_rest": np.ones(n, dtype=bool), "output": output}
