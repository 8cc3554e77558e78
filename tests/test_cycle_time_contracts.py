"""The speed-up bound's contract on cases solved by hand: small drives, rest samples,
binding joint and sample, peaks between samples, and no warnings."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from dynsim.evaluation.cycle_time import max_speed_scale
from dynsim.serial.interface import TorqueParts


def _bound(static, viscous, inertial, limit, qd=None, vmax=None, t=None, segment=None):
    """max_speed_scale of (T, n) torque parts given as nested lists."""
    parts = TorqueParts(*(np.array(x, dtype=float) for x in (static, viscous, inertial)))
    qd = np.zeros_like(parts.static) if qd is None else np.array(qd, dtype=float)
    vmax = np.full(parts.static.shape[1], 1e9) if vmax is None else np.array(vmax, float)
    return max_speed_scale(parts, qd, np.array(limit, dtype=float), vmax, t, segment)


def test_a_small_wrist_drive_is_bound_where_its_torque_reaches_the_limit():
    """Torques well under 1 N·m (b² − 4ac < 1): 0.1 s² = 0.5 at s = √5; 0.1 + 0.05 s = 0.3
    at s = 4 (and on the negative side alike)."""
    assert _bound([[0.0]], [[0.0]], [[0.1]], [0.5]).speed_scale == pytest.approx(np.sqrt(5))
    assert _bound([[0.1]], [[0.05]], [[0.0]], [0.3]).speed_scale == pytest.approx(4.0)
    assert _bound([[-0.1]], [[-0.05]], [[0.0]], [0.3]).speed_scale == pytest.approx(4.0)


def test_rest_samples_and_unloaded_joints_raise_no_warning_and_bind_nothing():
    """Joint 0 carries nothing (all parts 0, never moving); joint 1 rests, accelerates, then
    cruises (inertial part exactly 0). The bound is joint 1's at its accelerating sample,
    found without a RuntimeWarning."""
    static = [[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]]
    viscous = [[0.0, 0.0], [0.0, 2.0], [0.0, 2.0]]
    inertial = [[0.0, 0.0], [0.0, 3.0], [0.0, 0.0]]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bound = _bound(static, viscous, inertial, [5.0, 10.0])
    # 1 + 2 s + 3 s² = 10 at s = (−2 + √112) / 6; the cruise alone would allow 4.5
    assert bound.speed_scale == pytest.approx((-2 + np.sqrt(112)) / 6)
    assert (bound.joint, bound.sample, bound.limit) == (1, 1, "torque")


@pytest.mark.parametrize(("static", "viscous", "inertial", "speed_scale"), [
    (10.0, 0.0, -1.0, np.sqrt(20.0)),  # 10 − s² leaves +10 inwards: −10 binds at s = √20
    (10.0, -2.0, 0.0, 10.0),           # 10 − 2 s: −10 at s = 10
    (-10.0, 2.0, 1.0, -1.0 + np.sqrt(21.0)),  # −10 + 2 s + s² = 10
    (10.0, 0.0, 1.0, 0.0),             # 10 + s²: over the limit at any speed-up
    (10.0, 1.0, -5.0, 0.0),            # 10 + s − 5 s²: over it at first
    (-10.0, -1.0, 0.0, 0.0),           # −10 − s
    (10.0 * (1 + 5e-7), 0.0, -1.0, np.sqrt(20.0 + 5e-6)),  # over it within LIMIT_TOL
    (10.0 * (1 + 5e-7), 0.0, 1.0, 0.0),
])
def test_gravity_on_the_limit_is_within_it_until_the_motion_pushes_it_out(
        static, viscous, inertial, speed_scale):
    """τ(s) = τ₀ + s τ₁ + s² τ₂ against ±10 N·m with |τ₀| on the limit: the bound is 0 if
    the motion pushes the torque outward, else where it reaches the opposite limit."""
    bound = _bound([[static]], [[viscous]], [[inertial]], [10.0])
    assert (bound.limit, bound.joint, bound.sample) == ("torque", 0, 0)
    assert bound.speed_scale == pytest.approx(speed_scale, abs=1e-12)


def test_gravity_over_the_limit_names_its_joint_and_sample():
    static = [[1.0, 2.0], [3.0, 15.0]]  # joint 1 needs 150 % of its limit at sample 1
    bound = _bound(static, np.zeros((2, 2)), np.ones((2, 2)), [10.0, 10.0])
    assert (bound.speed_scale, bound.joint, bound.sample, bound.limit) == \
        (0.0, 1, 1, "static torque")


def _smooth_case():
    """A joint whose speed |q̇| = 1 − 4 (t − 0.3)² peaks between samples (at t = 0.3)."""
    t = np.array([0.0, 0.25, 0.5, 0.75])
    qd = (1.0 - 4.0 * (t - 0.3) ** 2)[:, None]
    return t, qd, np.zeros(4, dtype=int)


def test_the_speed_bound_is_the_limit_over_the_peak_speed_between_samples():
    """The sampled peak is 0.99 at t = 0.25; the true one 1.0 at t = 0.3: with a 2 rad/s
    limit the path may run exactly twice as fast."""
    t, qd, seg = _smooth_case()
    zero = np.zeros_like(qd)
    bound = _bound(zero, zero, zero, [1.0], qd=qd, vmax=[2.0], t=t, segment=seg)
    assert (bound.limit, bound.joint, bound.sample) == ("speed", 0, 1)
    assert bound.speed_scale == pytest.approx(2.0, rel=1e-12)
    # without times the samples are one time unit apart: the same parabola, the same peak
    on_index = _bound(zero, zero, zero, [1.0], qd=qd, vmax=[2.0], segment=seg)
    assert on_index.speed_scale == pytest.approx(2.0, rel=1e-12)


def test_the_torque_bound_is_refined_between_samples():
    """An inertial torque 4 (1 − (t − 0.33)²) N·m against 1 N·m: s*(t) = 1 / √(4 (1 − (t −
    0.33)²)), least (0.5) at t = 0.33, between the samples; the refined bound is within
    O(h³) of it, below the sampled least."""
    t = np.linspace(0.0, 1.0, 21)
    a = (4.0 * (1.0 - (t - 0.33) ** 2))[:, None]
    zero = np.zeros_like(a)
    sampled = float(np.min(1.0 / np.sqrt(a)))
    bound = _bound(zero, zero, a, [1.0], t=t, segment=np.zeros(21, dtype=int))
    assert bound.speed_scale < sampled - 1e-5
    assert bound.speed_scale == pytest.approx(0.5, abs=1e-5)


def test_a_peak_next_to_the_first_sample_is_refined_too():
    from dynsim.evaluation.cycle_time import refine_peak

    t = np.linspace(0.0, 1.0, 11)
    y = 1.0 - (t - 0.13) ** 2  # peak between samples 1 and 2, largest sample 1
    assert int(np.argmax(y)) == 1
    assert refine_peak(t, np.zeros(11, dtype=int), y, 1) == pytest.approx(1.0, rel=1e-12)


def test_a_sample_without_a_bound_counts_as_twice_the_least_one():
    """refine_least's stand-in for an infinite neighbour (see its docstring)."""
    from dynsim.evaluation.cycle_time import refine_least

    t, seg = np.linspace(0.0, 1.0, 5), np.zeros(5, dtype=int)
    y = np.array([3.0, np.inf, 0.8, 1.2, 2.0])
    stand_in = np.where(np.isfinite(y), y, 1.6)
    assert refine_least(t, seg, y, 2) == refine_least(t, seg, stand_in, 2) < 0.8


def test_a_peak_next_to_the_last_sample_or_after_a_rest_is_refined():
    from dynsim.evaluation.cycle_time import refine_peak

    t = np.linspace(0.0, 1.0, 11)
    y = 1.0 - (t - 0.87) ** 2  # largest sample 9, the one before the last
    assert int(np.argmax(y)) == 9
    assert refine_peak(t, np.zeros(11, dtype=int), y, 9) == pytest.approx(1.0, rel=1e-12)
    y = 1.0 - (t - 0.23) ** 2  # largest sample 2; sample 0 is at rest, 1.. move
    moving = np.r_[-1, np.zeros(10, dtype=int)]
    assert refine_peak(t, moving, y, 2) == pytest.approx(1.0, rel=1e-12)


def test_a_peak_midway_between_two_equal_samples_is_found():
    """1 − (t − 0.375)² on a 0.25 s grid: samples 1 and 2 are equal (0.984375); the peak
    between them is 1."""
    from dynsim.evaluation.cycle_time import refine_peak

    t = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    y = 1.0 - (t - 0.375) ** 2
    assert y[1] == y[2] and int(np.argmax(y)) == 1
    assert refine_peak(t, np.zeros(5, dtype=int), y, 1) == 1.0


def test_flat_series_and_repeated_times_are_left_alone_without_warnings():
    """A constant ratio (a cruise) has no peak between samples; a peak on a repeated time
    (a phase switch sampled twice) is the sample itself."""
    from dynsim.evaluation.cycle_time import refine_peak

    seg = np.zeros(5, dtype=int)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert refine_peak(np.linspace(0.0, 1.0, 5), seg, np.full(5, 0.7), 2) == 0.7
        t = np.array([0.0, 0.25, 0.25, 0.5, 0.75])
        y = np.array([0.5, 0.9, 1.0, 0.8, 0.4])
        assert refine_peak(t, seg, y, 2) == 1.0  # the neighbour before it: the same time
        t = np.array([0.0, 0.25, 0.5, 0.5, 0.75])
        assert refine_peak(t, seg, y, 2) == 1.0  # the neighbour after it: the same time


def test_torque_parts_default_to_the_rigid_body_as_inverse_dynamics_does(robot_by_name):
    import dynsim
    from dynsim.evaluation.cycle_time import torque_parts

    puma = robot_by_name("puma560")  # has drive data: rotor inertia and friction
    motion = dynsim.plan(puma, dynsim.load_task("default"))
    rigid = puma.inverse_dynamics(motion.q, motion.qd, motion.qdd, gravity=motion.gravity,
                                  payload=motion.payload)
    np.testing.assert_allclose(torque_parts(puma, motion).at(1.0), rigid, rtol=1e-12,
                               atol=1e-9)
    assert not np.allclose(torque_parts(puma, motion, motor=True).at(1.0), rigid)


@pytest.mark.parametrize("unit", [1e-15, 1e-9, 1e9])
def test_the_bound_does_not_depend_on_the_torque_unit(unit):
    """Torques and limits in another unit (mN·m, MN·m, ...) give the same speed-up: every
    case of this file's first test, and a cruise at the limit with its viscous part."""
    cases = [([[0.0]], [[0.0]], [[0.1]], [0.5], np.sqrt(5)),
             ([[0.1]], [[0.05]], [[0.0]], [0.3], 4.0),
             ([[1.0]], [[2.0]], [[3.0]], [10.0], (-2 + np.sqrt(112)) / 6)]
    for static, viscous, inertial, limit, speed_scale in cases:
        scaled = _bound(*(unit * np.array(x) for x in (static, viscous, inertial, limit)))
        assert scaled.speed_scale == pytest.approx(speed_scale, rel=1e-12)


def test_a_torque_that_dips_to_the_opposite_limit_binds_where_it_first_reaches_it():
    """τ(s) = −9.5 − 1.5 s + s² against ±10 N·m reaches −10 at s = 0.5 (and leaves it at
    s = 1); the +10 side only at s ≈ 5.2."""
    bound = _bound([[-9.5]], [[-1.5]], [[1.0]], [10.0])
    assert (bound.limit, bound.joint, bound.sample) == ("torque", 0, 0)
    assert bound.speed_scale == pytest.approx(0.5, rel=1e-12)


def test_a_joint_resting_on_its_limit_binds_nothing_and_a_small_drive_its_opposite_limit():
    """Joint 0 holds exactly its 10 N·m limit and does not move (its torque never changes):
    no bound. Joint 1, a 0.5 N·m drive on its limit, is pulled inward by −0.2 s: it binds
    where 0.5 − 0.2 s reaches −0.5, at s = 5. No RuntimeWarning either way."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        bound = _bound([[10.0, 0.5]], [[0.0, -0.2]], [[0.0, 0.0]], [10.0, 0.5])
    assert (bound.limit, bound.joint, bound.sample) == ("torque", 1, 0)
    assert bound.speed_scale == pytest.approx(5.0, rel=1e-12)
