"""Velocity distributions: end values, limits, triangular case, continuity, derivatives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynsim.errors import ShapeError
from dynsim.motion.profiles import (
    QUINTIC_PEAK_ACCEL,
    QUINTIC_PEAK_SPEED,
    Quintic,
    Trapezoidal,
    joint_quintic,
    profile_from_limits,
)

PROFILES = [Trapezoidal(1.0, 0.5, 2.0), Trapezoidal(0.05, 0.5, 2.0), Trapezoidal(2.0, 1.0, 1.0),
            Quintic(0.3, 1.2), Quintic.from_limits(1.0, 0.5, 2.0),
            Quintic.from_limits(0.01, 0.5, 2.0)]


def grid(profile, n=20001):
    return np.linspace(0.0, profile.duration, n)


@pytest.mark.parametrize("profile", PROFILES)
def test_rest_to_rest_end_values(profile):
    s, sd, sdd = profile.evaluate([0.0, profile.duration])
    assert s[0] == 0.0 and math.isclose(s[1], profile.distance, rel_tol=0, abs_tol=1e-15)
    assert np.allclose(sd, 0.0, atol=1e-15)
    # at rest before the start and after the end: s holds, ṡ and s̈ are zero
    position, speed, accel = profile.evaluate([-1.0, profile.duration + 1.0])
    assert np.array_equal(position, [0.0, profile.distance])
    assert np.array_equal(speed, [0.0, 0.0]) and np.array_equal(accel, [0.0, 0.0])


@pytest.mark.parametrize("profile", PROFILES)
def test_continuity_and_derivatives(profile):
    t = grid(profile)
    h = t[1] - t[0]
    s, sd, sdd = profile.evaluate(t)
    # s and ṡ continuous: steps bounded by the largest derivative times h
    assert np.abs(np.diff(s)).max() <= profile.peak_speed * h * (1 + 1e-9)
    assert np.abs(np.diff(sd)).max() <= profile.peak_accel * h * (1 + 1e-9)
    assert np.abs(sdd).max() <= profile.peak_accel * (1 + 1e-12)
    # central differences: exact for piecewise quadratics except across a switch (<= a h / 4)
    sd_fd = (s[2:] - s[:-2]) / (2 * h)
    assert np.abs(sd_fd - sd[1:-1]).max() <= np.abs(sdd).max() * h
    sdd_fd = (sd[2:] - sd[:-2]) / (2 * h)
    # the trapezoid's s̈ jumps at its phase switches; exclude windows that contain one
    switches = ([profile.accel_time, profile.duration - profile.accel_time]
                if isinstance(profile, Trapezoidal) else [])
    smooth = np.ones(len(t) - 2, dtype=bool)
    for ts in switches:
        smooth &= ~((t[:-2] <= ts) & (ts <= t[2:]))
    assert smooth.sum() >= len(smooth) - 4
    assert np.abs(sdd_fd - sdd[1:-1])[smooth].max() < 1e-6 * max(1.0, np.abs(sdd).max())


def test_trapezoid_cruises_at_v_max_and_accelerates_at_a_max():
    p = Trapezoidal(1.0, 0.5, 2.0)
    assert p.peak_speed == 0.5 and p.accel_time == 0.25
    assert math.isclose(p.duration, 1.0 / 0.5 + 0.5 / 2.0)
    s, sd, sdd = p.evaluate(grid(p))
    assert sd.max() == 0.5 and np.abs(sdd).max() == 2.0
    assert math.isclose(p.evaluate(p.duration / 2)[1], 0.5)


def test_short_trapezoid_becomes_triangular():
    d, v, a = 0.05, 0.5, 2.0  # v²/a = 0.125 > d
    p = Trapezoidal(d, v, a)
    assert math.isclose(p.peak_speed, math.sqrt(d * a))
    assert math.isclose(p.duration, 2 * math.sqrt(d / a))
    s, sd, _ = p.evaluate(grid(p, 20001))
    assert math.isclose(sd.max(), math.sqrt(d * a), rel_tol=1e-12)
    assert sd.max() < v


def test_quintic_from_limits_is_shortest_within_both():
    for d, v, a, binding in [(1.0, 0.5, 2.0, "v"), (1.0, 5.0, 2.0, "a")]:
        p = Quintic.from_limits(d, v, a)
        peak_v = p.evaluate(p.duration / 2)[1]
        peak_a = abs(p.evaluate(p.duration * (3 - math.sqrt(3)) / 6)[2])
        assert peak_v <= v * (1 + 1e-12) and peak_a <= a * (1 + 1e-12)
        assert math.isclose(peak_v if binding == "v" else peak_a, v if binding == "v" else a)
        s, sd, sdd = p.evaluate(grid(p))
        assert sd.max() <= peak_v * (1 + 1e-12) and np.abs(sdd).max() <= peak_a * (1 + 1e-12)
    assert math.isclose(QUINTIC_PEAK_SPEED, 1.875) and math.isclose(QUINTIC_PEAK_ACCEL, 5.7735,
                                                                        rel_tol=1e-5)


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-4, 10.0), st.floats(1e-2, 10.0), st.floats(1e-2, 50.0),
       st.sampled_from(["trapezoidal", "quintic"]))
def test_limits_respected_for_any_segment(d, v, a, kind):
    p = profile_from_limits(kind, d, v, a)
    s, sd, sdd = p.evaluate(grid(p, 2001))
    assert math.isclose(s[-1], d, rel_tol=1e-12)
    assert sd.min() >= 0 and sd.max() <= v * (1 + 1e-12)
    assert np.abs(sdd).max() <= a * (1 + 1e-12)
    assert np.all(np.diff(s) >= 0)


@pytest.mark.parametrize("kind", ["trapezoidal", "quintic"])
def test_zero_distance_takes_no_time(kind):
    p = profile_from_limits(kind, 0.0, 1.0, 1.0)
    assert p.duration == 0.0
    for arr in p.evaluate(np.linspace(-1, 1, 5)):
        assert np.array_equal(arr, np.zeros(5))


@pytest.mark.parametrize("args", [(-1.0, 1.0, 1.0), (1.0, 0.0, 1.0), (1.0, 1.0, -2.0),
                                  (1.0, 1.0, math.inf), (math.nan, 1.0, 1.0)])
def test_bad_arguments_raise(args):
    with pytest.raises(ShapeError):
        Trapezoidal(*args)
    with pytest.raises(ShapeError):
        Quintic.from_limits(*args)


def test_quintic_needs_a_duration_and_unknown_kind_raises():
    with pytest.raises(ShapeError, match="duration_s"):
        Quintic(1.0, 0.0)
    with pytest.raises(ShapeError, match="unknown kind 's-curve'; available: trapezoidal, "
                       "quintic"):
        profile_from_limits("s-curve", 1.0, 1.0, 1.0)


def test_joint_quintic():
    q0, q1, duration = np.array([0.0, 1.0, -0.5]), np.array([1.0, -1.0, 0.5]), 2.0
    t = np.linspace(0, duration, 4001)
    q, qd, qdd = joint_quintic(q0, q1, duration, t)
    assert q.shape == qd.shape == qdd.shape == (4001, 3)
    assert np.allclose(q[0], q0, atol=0) and np.allclose(q[-1], q1, atol=1e-15)
    assert np.allclose(qd[[0, -1]], 0) and np.allclose(qdd[[0, -1]], 0)
    h = t[1] - t[0]
    assert np.abs((q[2:] - q[:-2]) / (2 * h) - qd[1:-1]).max() < 1e-6
    assert np.abs((qd[2:] - qd[:-2]) / (2 * h) - qdd[1:-1]).max() < 1e-5
    peak = np.abs(qd).max(axis=0)
    assert np.allclose(peak, QUINTIC_PEAK_SPEED * np.abs(q1 - q0) / duration)
    assert joint_quintic(q0, q1, duration, 1.0)[0].shape == (3,)
    with pytest.raises(ShapeError):
        joint_quintic(q0, q1[:2], duration, t)
    with pytest.raises(ShapeError):
        joint_quintic(q0, q1, 0.0, t)


def test_an_unlimited_speed_leaves_the_acceleration_limited_minimum_time():
    """v_max = inf: bang-bang at a_max (the triangle, t = 2 sqrt(d / a)) and the quintic whose
    peak |s̈| is a_max."""
    d, a = 0.8, 2.0
    tri = Trapezoidal(d, math.inf, a)
    assert tri.duration == pytest.approx(2.0 * math.sqrt(d / a), rel=1e-15)
    assert tri.peak_speed == pytest.approx(math.sqrt(d * a), rel=1e-15)
    quintic = Quintic.from_limits(d, math.inf, a)
    assert quintic.peak_accel == pytest.approx(a, rel=1e-14)
    assert profile_from_limits("quintic", d, math.inf, a).duration == quintic.duration
    for p in (tri, quintic):
        s, sd, sdd = p.evaluate(grid(p))
        assert s[-1] == pytest.approx(d, rel=1e-12) and np.abs(sdd).max() <= a * (1 + 1e-12)


@pytest.mark.parametrize(("make", "field", "message"), [
    (lambda: Trapezoidal(-1.0, 1.0, 1.0), "distance", "must be >= 0, got -1"),
    (lambda: Trapezoidal(1.0, 0.0, 1.0), "v_max", "must be > 0, got 0"),
    (lambda: Trapezoidal(1.0, -math.inf, 1.0), "v_max", "expected a finite number"),
    (lambda: Trapezoidal(1.0, 1.0, -2.0), "a_max", "must be > 0, got -2"),
    (lambda: Trapezoidal(1.0, 1.0, math.inf), "a_max", "expected a finite number, got inf"),
    (lambda: Trapezoidal(math.nan, 1.0, 1.0), "distance", "expected a finite number, got nan"),
    (lambda: Trapezoidal("1", 1.0, 1.0), "distance", "expected a number, got '1'"),
    (lambda: Trapezoidal(1.0, True, 1.0), "v_max", "expected a number, got True"),
    (lambda: Quintic(-1.0, 1.0), "distance", "must be >= 0"),
    (lambda: Quintic(1.0, -1.0), "duration_s", "must be >= 0"),
    (lambda: Quintic(1.0, math.nan), "duration_s", "expected a finite number"),
    (lambda: Quintic.from_limits(-1.0, 1.0, 1.0), "distance", "must be >= 0"),
    (lambda: Quintic.from_limits(1.0, 0.0, 1.0), "v_max", "must be > 0"),
    (lambda: Quintic.from_limits(1.0, 1.0, math.inf), "a_max", "expected a finite number"),
    (lambda: joint_quintic([0.0], [1.0], -1.0, 0.0), "duration", "must be > 0"),
    (lambda: joint_quintic([0.0], [math.nan], 1.0, 0.0), "q0, q1", "must be finite"),
    (lambda: joint_quintic([math.inf], [0.0], 1.0, 0.0), "q0, q1", "must be finite"),
    (lambda: joint_quintic([[0.0]], [[1.0]], 1.0, 0.0), "q0, q1", "expected two (n,) vectors"),
])
def test_bad_arguments_name_the_field_and_what_was_expected(make, field, message):
    with pytest.raises(ShapeError) as err:
        make()
    assert str(err.value).startswith(f"{field}: ") and message in str(err.value)
