"""_topp's parts against their contracts, each computed independently of the code's formulas.

- The stage rows (``a u + b x_i + c <= 1``) of a grid with intervals of 1e-6 among others,
  on the PUMA 560 with its drive model, gravity and payload: at any (u, x_i) of each
  interval they take the values ±τ/τ_max of its check samples (full inverse dynamics at
  q̇ = q′ṙ, q̈ = q′u + q″x, x = ṙ² on the interval's line in r), and x/x_max of its
  midpoint; at the two ends both the torque at rest (friction off) and the one just after
  the start or before the arrival (friction on).
- ``retime``: None when the arm cannot be held at rest at an end; a solve that stops
  inside the segment is no traversal; at most MAX_SOLVES solves; the tightening count; the
  same answer in any torque unit; the segments checked together, one batch per round,
  each settling as it would alone; None before any solve when a segment cannot be held.
- ``path_grids``: the gridpoints of a planned multi-segment motion and the Taylor start of
  a later segment.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import ConvergenceError, ShapeError
from dynsim.evaluation import _topp
from dynsim.evaluation.time_optimal import _active_share, _binding
from dynsim.serial.robot import Robot

#: the path: q0 + D r + W sin(π r), every joint moving (q′ away from 0 at both ends)
STEP = np.array([0.4, -0.3, 0.3, 0.5, 0.4, 0.6])  # [rad]
WAVE = np.array([0.05, 0.04, -0.05, 0.1, -0.1, 0.1])  # [rad]


def _grid(q0: np.ndarray) -> _topp.PathGrid:
    """Uniform gridpoints with short intervals among them: four of 1e-6 after r = 1/2 and
    one after r = 3/4 (as short as a quintic profile's first, relative to the others)."""
    r = np.unique(np.r_[np.linspace(0.0, 1.0, 41), 0.5 + 1e-6 * np.arange(1, 5), 0.75 + 1e-6])
    q = q0 + r[:, None] * STEP + np.sin(np.pi * r)[:, None] * WAVE
    dq = STEP + np.pi * np.cos(np.pi * r)[:, None] * WAVE
    d2q = -np.pi**2 * np.sin(np.pi * r)[:, None] * WAVE
    index = np.arange(len(r))
    return _topp.PathGrid(0, r, q, dq, d2q, index, index, 0)


@pytest.fixture(scope="module")
def puma(robot_by_name):
    robot = robot_by_name("puma560")
    motion = dynsim.plan(robot, dynsim.load_task("default"))  # its gravity and payload
    assert robot.has_drive_model and motion.payload is not None
    return robot, motion, _grid(motion.q[0])


def _torque(robot, motion, q, qd, qdd):
    return robot.inverse_dynamics(q, qd, qdd, gravity=motion.gravity, payload=motion.payload,
                                   motor=True)


def _just_moving(robot, motion, q, dq, qdd):
    """The torque as q̇ = q′ṙ → 0⁺ (Coulomb friction on): Richardson's limit of ṙ, 2ṙ."""
    rd = 1e-8 / np.abs(dq).min()
    return (2 * _torque(robot, motion, q, dq * rd, qdd)
            - _torque(robot, motion, q, dq * 2 * rd, qdd))


def test_stage_rows_are_the_check_samples_limit_ratios(puma):
    robot, motion, grid = puma
    rng = np.random.default_rng(7)
    count, n = len(grid.r) - 1, robot.dof
    # any x(r) from rest to rest, linear on each interval, and each interval's u
    x = np.r_[0.0, rng.uniform(0.5, 3.0, count - 1), 0.0]
    u_all = np.diff(x) / (2 * np.diff(grid.r))
    dyn = _topp.PathDynamics(robot, motion, True, 1.0)
    (co,) = dyn.coefficients([grid])
    # viscous friction tangent at this x (exact there), any limits per point
    friction = _topp.linearised(co.v, np.sqrt(_topp.points_x(x)))
    limit = robot.effort_limits * rng.uniform(0.5, 1.5, (2 * count + 1, n))
    x_max = rng.uniform(1.0, 4.0, 2 * count + 1)
    a, b, c = _topp._stage_rows(grid, co, friction, limit, x_max)
    assert not (a[-1].any() or b[-1].any() or c[-1].any())  # x_N = 0 is set: no rows
    q, dq, d2q = grid.points
    xs = _topp.points_x(x)
    for s in range(count):
        u = u_all[s]
        values = a[s] * u + b[s] * x[s] + c[s]
        mid = count + 1 + s
        expected = [xs[mid] / x_max[mid]]  # the midpoint's speed
        for p in (s, s + 1, mid):  # the interval's torque check samples
            rd = np.sqrt(xs[p])
            tau = _torque(robot, motion, q[p], dq[p] * rd, dq[p] * u + d2q[p] * xs[p])
            if p in (0, count):  # at rest: friction off; just after or before: on
                moving = _just_moving(robot, motion, q[p], dq[p], dq[p] * u)
                upper, lower = np.maximum(tau, moving), np.minimum(tau, moving)
            else:
                upper = lower = tau
            expected += list(upper / limit[p]) + list(-lower / limit[p])
        np.testing.assert_allclose(np.sort(values), np.sort(expected), rtol=1e-12, atol=1e-12,
                                   err_msg=f"stage {s}")


def _worst_ratio(robot, motion, grid, x, stage):
    """The largest |τ|/τ_max or |q̇|/q̇_max at the check samples of one interval of a
    profile x (N+1,) linear in r on each: full inverse dynamics, both torques at the ends."""
    count = len(grid.r) - 1
    u = (x[stage + 1] - x[stage]) / (2 * (grid.r[stage + 1] - grid.r[stage]))
    at = np.r_[stage, stage + 1, count + 1 + stage]  # its gridpoints, its midpoint
    q, dq, d2q = (v[at] for v in grid.points)
    xs = _topp.points_x(x)[at][:, None]
    tau = [_torque(robot, motion, q, dq * np.sqrt(xs), dq * u + d2q * xs)]
    ends = np.isin(at, [0, count])
    if ends.any():
        tau.append(_just_moving(robot, motion, q[ends], dq[ends], dq[ends] * u))
    speed = np.abs(dq) * np.sqrt(xs) / robot.velocity_limits
    return max(max((np.abs(t) / robot.effort_limits).max() for t in tau), speed.max())


def test_the_timing_is_tight_no_gridpoint_can_go_faster(puma):
    """With gravity, Coriolis terms, the payload and the drive model: the retimed x holds
    every limit, and x raised by 1e-5 at any gridpoint (its neighbours kept, x linear in r
    on each interval) exceeds one at a check sample of the two intervals beside it: the
    profile is the pointwise largest feasible one, so none can be faster."""
    robot, motion, grid = puma
    dyn = _topp.PathDynamics(robot, motion, True, 1.0)
    (sol,) = _topp.retime([grid], dyn.coefficients([grid]), dyn)
    count = len(grid.r) - 1
    assert max(_worst_ratio(robot, motion, grid, sol.x, s) for s in range(count)) <= 1.0
    for i in range(1, count):
        x = sol.x.copy()
        x[i] *= 1 + 1e-5
        worst = max(_worst_ratio(robot, motion, grid, x, s) for s in (i - 1, i))
        assert worst > 1.0, (i, worst)


def test_no_traversal_when_the_arm_cannot_be_held_at_rest_at_an_end(puma):
    """Coulomb friction against gravity: moving, the shoulder needs less torque than at
    rest at the arrival. A limit between the two is held on the way but not at rest."""
    robot, motion, grid = puma
    count = len(grid.r) - 1
    q, dq, _ = grid.points
    at_rest = _torque(robot, motion, grid.q[[0, count]], 0.0, 0.0)
    moving = _just_moving(robot, motion, q, dq, 0.0)
    held = np.maximum(np.abs(at_rest[0]), np.abs(moving).max(axis=0))
    j = 1
    assert abs(at_rest[1, j]) > 1.1 * held[j]  # the design of the path
    # a static torque within the LP's slack of the limit counts as reaching it
    for scale, traversable in ((0.5 * (abs(at_rest[1, j]) + held[j]), False),
                               (abs(at_rest[1, j]) * (1 + 0.5 * _topp.SOLVER_SLACK), False),
                               (1.05 * abs(at_rest[1, j]), True)):
        limits = robot.effort_limits.copy()
        limits[j] = scale
        weak = robot.with_limits(effort_limits=limits)
        dyn = _topp.PathDynamics(weak, motion, True, 1.0)
        sol = _topp.retime([grid], dyn.coefficients([grid]), dyn)
        assert (sol is not None) == traversable


def _scaled(robot: Robot, s: float) -> Robot:
    """The same arm with every mass, inertia, drive friction and torque limit times s."""
    ch = robot.chain
    chain = replace(ch, masses=s * ch.masses, inertias=s * ch.inertias, armature=s * ch.armature,
                    viscous=s * ch.viscous, coulomb=s * ch.coulomb,
                    effort_limits=s * ch.effort_limits)
    return Robot(chain, robot.urdf_path, robot.tool_frame, tool=robot.tool, reach_m=robot.reach_m)


def test_the_timing_does_not_depend_on_the_torque_unit(puma):
    """Every torque times 1000 (mN·m instead of N·m, the payload left out): the same x, in
    the same number of friction iterations (the fixed point's tolerance is relative)."""
    robot, motion, grid = puma
    bare = replace(motion, payload=None)
    results = []
    for arm in (robot, _scaled(robot, 1e3)):
        dyn = _topp.PathDynamics(arm, bare, True, 1.0)
        results += _topp.retime([grid], dyn.coefficients([grid]), dyn)
    one, milli = results
    assert one.friction_iterations > 2  # the viscous friction takes a few Newton steps
    assert milli.friction_iterations == one.friction_iterations
    np.testing.assert_allclose(milli.x, one.x, rtol=1e-9)
    np.testing.assert_allclose(milli.viscous, 1e3 * one.viscous, rtol=1e-9, atol=1e-9)


# -- retime's solve loop, on the UR5's last joint alone (see test_topp_optimality) ---------

@pytest.fixture(scope="module")
def turn(robot_by_name):
    """The UR5 turning its last joint by 0.2 rad without gravity, on 40 uniform intervals,
    its torque limit that of 10 rad/s² (the speed limit out of reach, as in
    test_topp_optimality: a double integrator)."""
    ur5 = robot_by_name("ur5")
    motion = replace(dynsim.plan(ur5, dynsim.load_task("default")), gravity=np.zeros(3),
                     payload=None)
    limits = ur5.effort_limits.copy()
    limits[-1] = 10.0 * ur5.mass_matrix(motion.q[0])[-1, -1]
    robot = ur5.with_limits(effort_limits=limits)
    r = np.linspace(0.0, 1.0, 41)
    step = np.zeros(robot.dof)
    step[-1] = 0.2
    q = motion.q[0] + r[:, None] * step
    index = np.arange(len(r))
    grid = _topp.PathGrid(0, r, q, np.tile(step, (len(r), 1)), np.zeros_like(q), index, index, 0)
    dyn = _topp.PathDynamics(robot, motion, False, 1.0)
    return grid, dyn, dyn.coefficients([grid])[0], motion


def _recording(monkeypatch, fail):
    """Replace _topp._solve by one that counts its calls and lets ``fail`` alter its result."""
    calls, solve = [], _topp._solve

    def recorded(*args):
        calls.append(1)
        return fail(solve(*args))

    monkeypatch.setattr(_topp, "_solve", recorded)
    return calls


@pytest.mark.parametrize("where", [1, -2])
def test_a_solve_that_stops_inside_the_segment_is_no_traversal(monkeypatch, turn, where):
    """x = 0 at a gridpoint inside the segment would take forever there: an error."""
    grid, dyn, co, _ = turn

    def stall(got):
        got[0][where] = 0.0
        return got

    calls = _recording(monkeypatch, stall)
    with pytest.raises(ConvergenceError, match="TOPP-RA found no traversal"):
        _topp.retime([grid], [co], dyn)
    assert len(calls) == 1


def test_no_traversal_raises(monkeypatch, turn):
    grid, dyn, co, _ = turn
    calls = _recording(monkeypatch, lambda got: None)
    with pytest.raises(ConvergenceError, match="TOPP-RA found no traversal") as err:
        _topp.retime([grid], [co], dyn)
    assert len(calls) == 1 and err.value.iterations == 1
    assert str(err.value).startswith("ur5: segment 0: ") and "(solve 1)" in str(err.value)


class _Failing(_topp.PathDynamics):
    """A check stricter on each call (every ratio × 1.5^call) for its first ``times``, or
    on the first call only, scaled to a worst ratio of ``worst``."""

    def __init__(self, *args, times: int = 1, worst: float | None = None) -> None:
        super().__init__(*args)
        self.times, self.worst, self.calls = times, worst, 0

    def ratios(self, checks, backend="hand"):
        self.calls += 1
        ((torque, speed),) = super().ratios(checks, backend)
        factor = 1.5**self.calls if self.calls <= self.times else 1.0
        if self.worst is not None and self.calls == 1:
            factor = self.worst / max(torque.max(), speed.max())
        return [(torque * factor, speed * factor)]


@pytest.mark.parametrize(("excess", "tightenings"), [(0.5, 0), (2.0, 1)])
def test_an_excess_within_limit_tol_is_accepted(turn, excess, tightenings):
    """A check sample over its limit by at most LIMIT_TOL is accepted as it is; one further
    over tightens the limits once."""
    grid, plain, co, motion = turn
    dyn = _Failing(plain.robot, motion, False, 1.0, worst=1 + excess * _topp.LIMIT_TOL)
    (sol,) = _topp.retime([grid], [co], dyn)
    assert (sol.tightenings, dyn.calls) == (tightenings, tightenings + 1)


def test_the_tightenings_are_counted(turn):
    grid, plain, co, motion = turn
    dyn = _Failing(plain.robot, motion, False, 1.0, times=3)
    (sol,) = _topp.retime([grid], [co], dyn)
    assert (sol.tightenings, dyn.calls, sol.friction_iterations) == (3, 4, 1)
    assert sol.torque_ratio.max() <= 1 + 1e-9  # the last check passed as it was


def test_at_most_max_solves(turn):
    grid, plain, co, motion = turn
    dyn = _Failing(plain.robot, motion, False, 1.0, times=10**6)
    with pytest.raises(ConvergenceError, match="did not settle in 40 TOPP-RA solves") as err:
        _topp.retime([grid], [co], dyn)
    assert dyn.calls == _topp.MAX_SOLVES == err.value.iterations == 40
    assert str(err.value).startswith("ur5: segment 0: the time-optimal timing")


class _StricterOn(_topp.PathDynamics):
    """Records the segments of every batch of checks; segment ``segment``'s torques 20 %
    higher on its first ``times`` checks (as a mismodelled drive would give)."""

    def __init__(self, *args, segment: int, times: int) -> None:
        super().__init__(*args)
        self.segment, self.times, self.batches, self.seen = segment, times, [], 0

    def ratios(self, checks, backend="hand"):
        self.batches.append([grid.segment for grid, _, _ in checks])
        ratios = super().ratios(checks, backend)
        for (grid, _, _), (torque, _) in zip(checks, ratios, strict=True):
            if grid.segment == self.segment:
                self.seen += 1
                torque *= 1.2 if self.seen <= self.times else 1.0
        return ratios


def test_the_segments_are_checked_together_and_each_settles_as_alone(robot_by_name):
    """Three segments solved at once: every round of checks is one batch of the hand path,
    of the segments not yet settled (the middle one, checked stricter twice, re-solves
    while the others are done), and each segment's answer is the one it has solved alone,
    to the bit."""
    ur5 = robot_by_name("ur5")
    motion = dynsim.plan(ur5, dynsim.load_task("default"))
    grids = _topp.path_grids(motion)[:3]
    middle = grids[1].segment

    def dynamics():
        return _StricterOn(ur5, motion, True, 1.0, segment=middle, times=2)

    dyn = dynamics()
    together = _topp.retime(grids, dyn.coefficients(grids), dyn)
    segments = [g.segment for g in grids]
    assert dyn.batches == [segments, [middle], [middle]]
    assert [s.tightenings for s in together] == [0, 2, 0]
    for grid, sol in zip(grids, together, strict=True):
        alone = dynamics()
        (single,) = _topp.retime([grid], alone.coefficients([grid]), alone)
        for field in ("x", "u", "viscous", "torque_ratio", "speed_ratio"):
            np.testing.assert_array_equal(getattr(sol, field), getattr(single, field))
        assert (sol.friction_iterations, sol.tightenings) == (single.friction_iterations,
                                                              single.tightenings)


def test_no_segment_is_solved_when_a_later_one_cannot_be_held(robot_by_name):
    """A shoulder torque limit that holds the first segment's static torques but not those
    of the segment that needs the most: no traversal of the motion (None), found before
    any segment is solved or checked."""
    ur5 = robot_by_name("ur5")
    motion = dynsim.plan(ur5, dynsim.load_task("default"))
    grids = _topp.path_grids(motion)
    held = [np.abs(np.vstack([co.c, co.rest])[:, 1]).max()
            for co in _topp.PathDynamics(ur5, motion, True, 1.0).coefficients(grids)]
    assert held[0] < max(held)
    limits = ur5.effort_limits.copy()
    limits[1] = 0.5 * (held[0] + max(held))
    dyn = _StricterOn(ur5.with_limits(effort_limits=limits), motion, True, 1.0, segment=-1,
                      times=0)
    assert _topp.retime(grids, dyn.coefficients(grids), dyn) is None
    assert dyn.batches == []


def test_an_interval_where_no_limit_is_active_is_not_counted(turn):
    """Three equal intervals of the double integrator: full acceleration, coasting (u = 0,
    no torque), full braking; the coasting interval takes h/ṙ and each other 2h/ṙ, so a
    limit is active over 4/5 of the time."""
    start, dyn, _, _ = turn
    r = np.linspace(0.0, 1.0, 4)
    step = start.dq[0]
    q = start.q[0] + r[:, None] * step
    index = np.arange(4)
    grid = _topp.PathGrid(0, r, q, np.tile(step, (4, 1)), np.zeros_like(q), index, index, 0)
    (sol,) = _topp.retime([grid], dyn.coefficients([grid]), dyn)
    assert sol.u[1] == pytest.approx(0.0, abs=1e-6 * abs(sol.u[0]))
    assert _active_share([sol]) == pytest.approx(0.8, rel=1e-6)


# -- path_grids ------------------------------------------------------------------------

@pytest.fixture(scope="module")
def planned(robot_by_name):
    """The UR5 over waypoints 0, 1, 2 of the default task, dwelling 0.1 s at 1."""
    ur5, task = robot_by_name("ur5"), dynsim.load_task("default")
    job = replace(task, waypoints=task.waypoints[:3], dwell=np.array([0.0, 0.1, 0.0]))
    return dynsim.plan(ur5, job)


def test_path_grids_are_each_segment_s_samples_from_rest_to_rest(planned):
    """r from 0 to 1 strictly increasing (a phase switch's two samples are one gridpoint),
    each sample on its gridpoint with its q; r = 0 of a later segment is the sample before
    its first (where the arm rests, the same q)."""
    grids = _topp.path_grids(planned)
    assert [g.segment for g in grids] == [0, 1]
    for g in grids:
        own = np.flatnonzero(planned.segment == g.segment)
        np.testing.assert_array_equal(g.samples, own)
        assert g.r[0] == 0.0 and g.r[-1] == 1.0 and np.all(np.diff(g.r) > _topp.SAME_R)
        assert len(np.unique(np.round(planned.r[own], 12))) == len(g.r) - (g.segment > 0)
        np.testing.assert_allclose(g.r[g.point], planned.r[own], rtol=0, atol=1e-12)
        np.testing.assert_array_equal(g.q[g.point], planned.q[own])
        assert g.start == (own[0] if g.segment == 0 else own[0] - 1)
        np.testing.assert_array_equal(g.q[0], planned.q[g.start])
        assert planned.r[g.start] == (0.0 if g.segment == 0 else 1.0)


def test_a_later_segment_starts_with_the_first_order_taylor_step_back_to_rest(planned):
    """With q′(r) = A + 2Br + 3Cr² (a cubic path, q‴ = 6C) on every sample, q′ at r = 0 of a
    segment whose first sample is at r₁ is the Taylor step q′(r₁) − r₁q″(r₁) = A − 3Cr₁²
    (Lagrange's remainder), and q″ there is q″(r₁)."""
    n = planned.q.shape[1]
    A, B, C = (np.linspace(0.5, 1.5, n) * k for k in (1.0, -0.7, 2.3))
    r = planned.r[:, None]
    cubic = replace(planned, dq_dr=A + 2 * B * r + 3 * C * r**2, d2q_dr2=2 * B + 6 * C * r)
    later = _topp.path_grids(cubic)[1]
    r1 = planned.r[later.samples[0]]
    assert r1 > 1e-6
    np.testing.assert_allclose(later.dq[0], A - 3 * C * r1**2, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(later.d2q[0], 2 * B + 6 * C * r1, rtol=1e-12)


def test_a_motion_without_path_derivatives_is_refused(planned):
    with pytest.raises(ShapeError) as err:
        _topp.path_grids(replace(planned, dq_dr=None))
    assert str(err.value) == ("ur5: the motion carries no path derivatives (plan it with "
                              "dynsim.plan)")


def test_the_binding_limit_is_the_longest_active_over_all_segments(turn):
    """Two segments: in the first (20 intervals) the last joint's torque is active, in the
    second (2 intervals) the first joint's speed: the first is active the longest."""
    grid, dyn, co, _ = turn
    (sol,) = _topp.retime([grid], [co], dyn)
    n = dyn.robot.dof
    second = replace(sol, x=sol.x[:3], u=sol.u[:2], spans=sol.spans[:2],
                     torque_ratio=np.zeros((3, 2, n)), speed_ratio=np.zeros((3, 2, n)))
    second.speed_ratio[..., 0] = 1.0
    names = dyn.robot.joint_names
    assert _binding(dyn.robot, [second]) == f"{names[0]} speed"
    assert _binding(dyn.robot, [sol, second]) == f"{names[-1]} torque"
    assert _binding(dyn.robot, [second, sol]) == f"{names[-1]} torque"
