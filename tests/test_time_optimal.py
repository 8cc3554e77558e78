"""Time-optimal timing (TOPP-RA): checked against physics and contracts, not its own formulas.

Oracles: the uniformly scaled cycle time (any feasible timing bounds the optimum from
above); the time at the speed limits alone (bounds it from below); full inverse dynamics of
the retimed motion by both backends; the scaling laws of rigid-body dynamics without
gravity; a finer plan of the same path; the kinematics of the retimed samples themselves.
"""

from dataclasses import replace

import numpy as np
import pytest

import dynsim
from dynsim.errors import ShapeError
from dynsim.evaluation.metrics import evaluate
from dynsim.evaluation.time_optimal import TIMING, time_optimal

FEASIBLE = ["ur5", "ur10", "puma560", "panda"]
_CACHE: dict = {}


@pytest.fixture(scope="module")
def task():
    return dynsim.load_task("default")


@pytest.fixture(scope="module")
def solved(robot_by_name, task):
    """name -> (robot, scaled evaluation, time-optimal result), each computed once."""

    def get(name):
        if name not in _CACHE:
            robot = robot_by_name(name)
            ev = evaluate(robot, task, crosscheck=False)
            _CACHE[name] = robot, ev, time_optimal(robot, ev.motion, motor=True)
        return _CACHE[name]

    return get


def _ratios(robot, motion, backend, limit_scale=1.0):
    """|τ|/τ_max and |q̇|/q̇_max at every sample of a motion, by full inverse dynamics."""
    tau = robot.inverse_dynamics(motion.q, motion.qd, motion.qdd, backend=backend,
                                 gravity=motion.gravity, payload=motion.payload,
                                 motor=robot.has_drive_model)
    return (np.abs(tau) / (robot.effort_limits * limit_scale),
            np.abs(motion.qd) / (robot.velocity_limits * limit_scale))


def _speed_bound(motion, robot):
    """Moving time at the speed limits alone: Σ ∫ max_j |q′_j| / q̇_max,j dr (a lower bound)."""
    total = 0.0
    for k in np.unique(motion.segment[motion.segment >= 0]):
        on = motion.segment == k
        r, rate = motion.r[on], np.max(np.abs(motion.dq_dr[on]) / robot.velocity_limits, axis=1)
        total += float(np.sum(0.5 * (rate[1:] + rate[:-1]) * np.diff(r)))
    return total


@pytest.mark.parametrize("name", FEASIBLE)
def test_between_uniform_scaling_and_the_speed_limits_alone(solved, name):
    robot, ev, best = solved(name)
    assert best is not None and best.within_limits()
    dwell = ev.motion.duration - ev.motion.moving_time
    assert best.cycle_time_s - best.moving_time_s == pytest.approx(dwell, abs=1e-12)
    assert best.cycle_time_s <= ev.min_cycle_time_s * (1 + 1e-9)
    # no timing can beat every joint at its speed limit (the trapezoid's error is ~1e-6 here)
    assert best.moving_time_s >= _speed_bound(ev.motion, robot) * (1 - 1e-4)
    assert best.timing == TIMING


@pytest.mark.parametrize("name", FEASIBLE)
@pytest.mark.parametrize("backend", ["hand", "pinocchio"])
def test_limits_held_and_one_active_at_every_instant(solved, name, backend):
    robot, _, best = solved(name)
    fast = best.motion
    torque, speed = _ratios(robot, fast, backend)
    worst = np.maximum(torque, speed).max(axis=1)
    assert worst.max() <= 1 + 1e-6
    assert best.limit_ratio[backend] <= 1 + 1e-6
    # bang-bang: on every interval between two samples of a moving segment, a limit is
    # active at one of its ends (to 1e-3), but on isolated intervals where the active set
    # switches (accelerating to braking), each between two active ones
    for k in np.unique(fast.segment[fast.segment >= 0]):
        idx = np.flatnonzero(fast.segment == k)
        starts = idx[:-1][np.diff(fast.t[idx]) > 0]
        active = np.maximum(worst[starts], worst[starts + 1]) >= 1 - 1e-3
        lone = np.flatnonzero(~active)
        assert lone.size <= 2, (k, lone)
        assert np.all((lone > 0) & (lone < len(active) - 1)), (k, lone)
        assert np.all(active[lone - 1] & active[lone + 1]), (k, lone)
    assert best.active_share >= 0.99
    joint, limit = best.binding.rsplit(" ", 1)
    j = robot.joint_names.index(joint)
    assert (torque if limit == "torque" else speed)[:, j].max() >= 1 - 1e-6


def test_retimed_motion_is_a_motion(solved):
    _, ev, best = solved("ur5")
    fast, planned = best.motion, ev.motion
    assert np.all(np.diff(fast.t) >= 0)
    on = fast.segment >= 0
    assert np.allclose(fast.qd[on], fast.dq_dr[on] * fast.rd[on, None], rtol=0, atol=1e-12)
    # r̈ is constant from each sample to the next: ṙ and r follow
    dt, rdd = np.diff(fast.t), fast.rdd[:-1]
    same = (fast.segment[1:] == fast.segment[:-1]) & on[1:]
    assert np.allclose((fast.rd[:-1] + rdd * dt)[same], fast.rd[1:][same], atol=1e-9)
    r_next = fast.r[:-1] + fast.rd[:-1] * dt + 0.5 * rdd * dt**2
    assert np.allclose(r_next[same], fast.r[1:][same], atol=1e-9)
    # and q̇, q̈ integrate to q: over each interval (smooth inside, one-sided q̈ at its ends)
    # Δq = Δt (q̇₀ + q̇₁)/2 + Δt² (q̈₀ − q̈₁)/12 + O(Δt⁵)
    step = np.flatnonzero(same & (dt > 0))
    h = dt[step, None]
    trapezoid = h / 2 * (fast.qd[step] + fast.qd[step + 1]) \
        + h**2 / 12 * (fast.qdd[step] - fast.qdd[step + 1])
    moved = fast.q[step + 1] - fast.q[step]
    assert np.abs(moved - trapezoid).max() <= 1e-6 * np.abs(moved).max()
    # the same path, the same dwells, at most as long
    assert np.array_equal(np.unique(fast.q, axis=0), np.unique(planned.q, axis=0))
    rest = fast.segment < 0
    assert rest.sum() == (planned.segment < 0).sum()
    assert np.all(fast.qd[rest] == 0) and np.all(fast.qdd[rest] == 0)
    spans = fast.segment_times
    assert fast.moving_time == pytest.approx(np.sum(spans[:, 1] - spans[:, 0]), rel=1e-12)
    assert np.all(spans[:, 1] - spans[:, 0] <= np.diff(planned.segment_times, axis=1)[:, 0])


def test_the_answer_depends_on_the_path_not_on_its_planned_timing(solved):
    robot, ev, best = solved("ur10")
    slow = time_optimal(robot, ev.motion.time_scaled(2.5), motor=True)
    assert slow.moving_time_s == pytest.approx(best.moving_time_s, rel=1e-12)
    assert np.allclose(slow.motion.qd, best.motion.qd, rtol=0, atol=1e-12)


def test_midpoints_match_a_finer_plan_and_hold_the_limits(solved, robot_by_name, task):
    """The midpoint interpolation against the true path: a plan with half the period.

    In a cruise phase r is linear in t, so the finer plan's extra samples fall on the r
    midpoints of the coarse grid; there q, q′, q″ are exact (IK), and the limits must hold
    with the retimed ṙ² = the mean of the ends and r̈ that of the interval.
    """
    robot, ev, best = solved("ur5")
    fine = dynsim.plan(robot, replace(task, sample_period=task.sample_period / 2))
    fast = best.motion
    checked = 0
    for k in np.unique(fast.segment[fast.segment >= 0]):
        on = fast.segment == k
        r, rd = np.unique(np.c_[fast.r[on], fast.rd[on]], axis=0).T
        mid = 0.5 * (r[:-1] + r[1:])
        sel = np.flatnonzero(fine.segment == k)
        at = np.clip(np.searchsorted(fine.r[sel], mid), 0, len(sel) - 1)
        hit = np.abs(fine.r[sel][at] - mid) < 1e-12
        if not hit.any():
            continue
        i, s = np.flatnonzero(hit), sel[at[hit]]
        x = 0.5 * (rd[i] ** 2 + rd[i + 1] ** 2)
        u = (rd[i + 1] ** 2 - rd[i] ** 2) / (2 * np.diff(r)[i])
        qd = fine.dq_dr[s] * np.sqrt(x)[:, None]
        qdd = fine.dq_dr[s] * u[:, None] + fine.d2q_dr2[s] * x[:, None]
        for backend in ("hand", "pinocchio"):
            tau = robot.inverse_dynamics(fine.q[s], qd, qdd, backend=backend,
                                         gravity=fine.gravity, payload=fine.payload)
            assert (np.abs(tau) / robot.effort_limits).max() <= 1 + 1e-6
        assert (np.abs(qd) / robot.velocity_limits).max() <= 1 + 1e-6
        checked += len(s)
    assert checked > 200


def test_a_limit_the_coefficients_miss_is_tightened_until_held(solved):
    """The safety net: a check stricter than the torque model (here: 20% more torque on
    joint 1, as a mismodelled drive would give) makes the segment re-solve until it holds."""
    from dynsim.evaluation import _topp

    robot, ev, _ = solved("ur5")

    class Stricter(_topp.PathDynamics):
        def ratios(self, checks, backend="hand"):
            ratios = super().ratios(checks, backend)
            for torque, _ in ratios:
                torque[..., 1] *= 1.2
            return ratios

    dyn, plain = Stricter(robot, ev.motion, False, 1.0), _topp.PathDynamics(robot, ev.motion,
                                                                            False, 1.0)
    grid = _topp.path_grids(ev.motion)[2]
    co = dyn.coefficients([grid])[0]
    (loose,), (strict,) = _topp.retime([grid], [co], plain), _topp.retime([grid], [co], dyn)
    assert loose.tightenings == 0 and strict.tightenings >= 1
    assert strict.torque_ratio.max() <= 1 + 1e-9  # the stricter check, held
    assert strict.torque_ratio[..., 1].max() >= 1 - 1e-3  # and binding
    assert strict.durations.sum() > loose.durations.sum()


def _frictionless(robot, scale_torque=1.0, scale_speed=1.0):
    return robot.with_limits(effort_limits=robot.effort_limits * scale_torque,
                             velocity_limits=robot.velocity_limits * scale_speed)


@pytest.mark.parametrize("k", [2**0.5, 0.6])
def test_limits_times_k2_and_k_run_k_times_faster_without_gravity(solved, k):
    """Without gravity or friction τ ∝ ṙ², r̈ and q̇ ∝ ṙ: limits × (k², k) give times ÷ k."""
    robot, ev, _ = solved("ur5")
    free = replace(ev.motion, gravity=np.zeros(3))
    one = time_optimal(robot, free, motor=False)
    scaled = time_optimal(_frictionless(robot, k**2, k), free, motor=False)
    assert scaled.moving_time_s == pytest.approx(one.moving_time_s / k, rel=1e-6)
    assert scaled.binding == one.binding


def test_torque_limits_alone_doubled_shorten_by_less_than_sqrt2(solved):
    """Doubling only the torque limits helps less than doubling them with speed × √2."""
    robot, ev, _ = solved("ur10")
    free = replace(ev.motion, gravity=np.zeros(3))
    one = time_optimal(robot, free, motor=False)
    torque_only = time_optimal(_frictionless(robot, 2.0, 1.0), free, motor=False)
    assert one.moving_time_s / 2**0.5 < torque_only.moving_time_s <= one.moving_time_s


def test_friction_fixed_point_converges(solved):
    robot, _, best = solved("puma560")
    assert robot.has_drive_model
    fast = best.motion
    parts = robot.torque_parts(fast.q, fast.qd, fast.qdd, gravity=fast.gravity,
                               payload=fast.payload, motor=True)
    assert np.abs(parts.viscous).max() > 1e-2 * robot.effort_limits.min()  # it matters
    assert np.abs(best.viscous_torques - parts.viscous).max() <= 1e-9 * robot.effort_limits.min()
    assert 1 < best.friction_iterations <= 8


def test_drive_model_changes_the_answer(solved):
    robot, ev, with_drive = solved("puma560")
    rigid = time_optimal(robot, ev.motion, motor=False)
    assert rigid.friction_iterations == 1 and not np.any(rigid.viscous_torques)
    assert rigid.cycle_time_s != pytest.approx(with_drive.cycle_time_s, rel=1e-4)
    # each is feasible only under its own model: the rigid timing is checked with the drive
    torque, speed = _ratios(robot, rigid.motion, "hand")
    assert rigid.within_limits() and max(torque.max(), speed.max()) > 1 + 1e-6


def test_limit_margin_holds_the_scaled_limits(solved):
    robot, ev, best = solved("ur10")
    slow = time_optimal(robot, ev.motion, motor=True, limit_margin=0.9)
    torque, speed = _ratios(robot, slow.motion, "pinocchio", limit_scale=0.9)
    assert max(torque.max(), speed.max()) <= 1 + 1e-6 and slow.within_limits()
    assert slow.moving_time_s > best.moving_time_s


def test_no_traversal_when_gravity_alone_exceeds_a_limit(robot_by_name, task):
    robot = robot_by_name("stanford_arm")
    ev = evaluate(robot, task, crosscheck=False)
    assert any(r.kind == "static torque" for r in ev.reasons)
    assert time_optimal(robot, ev.motion, motor=True) is None


def test_bad_input_is_refused_in_one_line(solved):
    robot, ev, _ = solved("ur5")
    for margin in (0.0, 1.5, float("nan")):
        with pytest.raises(ShapeError, match="limit_margin"):
            time_optimal(robot, ev.motion, motor=True, limit_margin=margin)
    unlimited = robot.with_limits(effort_limits=np.r_[np.inf, robot.effort_limits[1:]])
    with pytest.raises(ShapeError, match=robot.joint_names[0]) as err:
        time_optimal(unlimited, ev.motion, motor=True)
    assert "\n" not in str(err.value)
    with pytest.raises(ShapeError, match="path derivatives"):
        time_optimal(robot, replace(ev.motion, dq_dr=None), motor=True)


@pytest.mark.parametrize("name", ["xarm7", "kinova_gen2", "ur10"])
def test_a_quintic_start_is_timed_optimally_and_holds_every_limit(robot_by_name, name):
    """A quintic profile starts as r ∝ t³: the first interval of each segment is ~3e-4 of
    the mean, where toppra's solver found no traversal (xarm7, kinova_gen2, and the next
    few intervals for the UR10). The timing is time-optimal, holds every limit at every
    sample (full inverse dynamics, both backends) and lies between the speed limits alone
    and the fastest uniform scaling."""
    from dynsim.evaluation import _topp

    robot, task = robot_by_name(name), dynsim.load_task("bench_top")
    ev = evaluate(robot, task, base=task.base_for(name), crosscheck=False, collisions=False)
    assert ev.cycle_time_method == "time-optimal"
    best = ev.time_optimal
    for grid in _topp.path_grids(ev.motion):
        assert np.diff(grid.r).min() < 1e-3 * np.diff(grid.r).mean()  # the cubic ends
    for backend in ("hand", "pinocchio"):
        torque, speed = _ratios(robot, best.motion, backend)
        assert max(torque.max(), speed.max()) <= 1 + 1e-6
    fast = best.motion
    moving = fast.segment >= 0
    np.testing.assert_allclose(fast.qd[moving], fast.dq_dr[moving] * fast.rd[moving, None],
                               rtol=0, atol=1e-12)
    assert _speed_bound(ev.motion, robot) * (1 - 1e-4) <= best.moving_time_s
    assert best.cycle_time_s <= ev.scaled_cycle_time_s * (1 + 1e-9)




@pytest.mark.parametrize("name", ["ur5", "puma560"])
def test_the_minimum_cycle_time_does_not_depend_on_the_nominal_speed(robot_by_name, name):
    """The same path at a nominal speed 125 × the default (accelerations 125² ×): each move
    takes a few ms, but the time-optimal timing is that of the path, not of its nominal
    profile (within the grid's first-order error: 0.04 % for the UR5, 0.23 % for the PUMA;
    with a segment's samples at the nominal 5 ms it was 14 % and 24 % too slow)."""
    robot, task = robot_by_name(name), dynsim.load_task("default")
    k = 125.0
    fast = replace(task, speed=task.speed * k, accel=task.accel * k**2,
                   angular_speed=task.angular_speed * k, angular_accel=task.angular_accel * k**2)
    times = [evaluate(robot, t, crosscheck=False, collisions=False).min_cycle_time_s
             for t in (task, fast)]
    assert times[1] == pytest.approx(times[0], rel=5e-3)
