"""Minimum feasible cycle time by exact uniform time scaling (no blind search).

Running a path ``s`` times faster (speed scale s = 1/k for a time stretch k) scales
q̇ by s and q̈ by s², so each joint torque splits exactly into

    τ(s) = τ₀ + s τ₁ + s² τ₂

with τ₀ the speed-independent part (gravity, payload weight, Coulomb friction — its sign
follows q̇, which does not change for s > 0), τ₁ the viscous friction and τ₂ the inertial,
Coriolis and centrifugal part (and reflected rotor inertia). For each sample and joint the
largest s with |τ(s')| <= τ_max for every s' in [0, s] is the first positive root of
``τ₂ s² + τ₁ s + τ₀ ∓ τ_max = 0``; speed limits give s <= q̇_max / |q̇|. The minimum over
samples and joints is exact, and names the binding joint, sample and limit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.motion.plan import Motion
from dynsim.serial.interface import TorqueParts
from dynsim.serial.robot import Robot


def torque_parts(robot: Robot, motion: Motion, motor: bool = False) -> TorqueParts:
    """Split the hand-path inverse dynamics of ``motion`` into τ₀, τ₁, τ₂.

    Args:
        robot: the robot.
        motion: a motion at its nominal timing.
        motor: include drive-train terms (rotor inertia, viscous and Coulomb friction).
    """
    return robot.torque_parts(motion.q, motion.qd, motion.qdd, gravity=motion.gravity,
                              payload=motion.payload, motor=motor)


@dataclass(frozen=True)
class ScaleBound:
    """The fastest uniform speed-up that keeps every joint within its limits.

    Attributes:
        speed_scale: s* (> 1: the path can run faster than specified; < 1: slower needed;
            0: infeasible at any speed; inf: nothing limits it).
        joint: index of the binding joint, or -1.
        sample: index of the binding sample, or -1.
        limit: ``"torque"``, ``"speed"``, ``"static torque"`` (gravity alone exceeds the
            limit: infeasible at any speed) or ``"none"``.
    """

    speed_scale: float
    joint: int
    sample: int
    limit: str


def _first_positive_root(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Smallest root > 0 of a s² + b s + c = 0 elementwise (inf if none)."""
    out = np.full(np.broadcast(a, b, c).shape, np.inf)
    tiny = 1e-14 * (np.abs(a) + np.abs(b) + np.abs(c) + 1e-300)
    quad = np.abs(a) > tiny
    lin = ~quad & (np.abs(b) > tiny)
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        # numerically stable pair of roots
        qv = -0.5 * (b + np.copysign(sq, b))
        r1 = np.where(quad, qv / a, np.inf)
        r2 = np.where(quad & (qv != 0), c / qv, np.inf)
        for r in (r1, r2):
            ok = quad & (disc >= 0) & (r > 0)
            out = np.where(ok, np.minimum(out, r), out)
        rl = np.where(lin, -c / b, np.inf)
        out = np.where(lin & (rl > 0), np.minimum(out, rl), out)
    return out


#: Relative excess over a limit still counted as on it: the interpolation error of a peak
#: between samples (:func:`refine_peak`) is far below it, a real excess far above.
LIMIT_TOL = 1e-6


def refine_peak(t: np.ndarray, segment: np.ndarray | None, y: np.ndarray, k: int) -> float:
    """The maximum of a smooth series near its largest sample ``k``, between the samples.

    The parabola through samples k−1, k, k+1 gives the peak to O(h³) when the three lie on
    one moving segment at distinct times (not across a phase switch, where the sampled
    corner is the peak itself) and ``y[k]`` is a local maximum; otherwise ``y[k]``.

    Args:
        t: sample times [s], (T,).
        segment: moving-segment index per sample (−1 at rest), (T,), or None.
        y: the series, (T,).
        k: index of its largest sample.
    """
    if segment is None or not 0 < k < len(t) - 1:
        return float(y[k])
    tt, yy = t[k - 1:k + 2], y[k - 1:k + 2]
    if not (tt[0] < tt[1] < tt[2]) or segment[k] < 0 or \
            not segment[k - 1] == segment[k] == segment[k + 1] or yy[1] < max(yy[0], yy[2]):
        return float(y[k])
    h0, h1 = tt[1] - tt[0], tt[2] - tt[1]
    d0, d1 = (yy[1] - yy[0]) / h0, (yy[2] - yy[1]) / h1
    curvature = (d1 - d0) / (h0 + h1)  # y ≈ y1 + b (τ − t1) + curvature (τ − t1)²
    if curvature >= 0:
        return float(y[k])
    b = d0 + curvature * h0  # slope at t1
    shift = -b / (2 * curvature)
    if not -h0 <= shift <= h1:
        return float(y[k])
    return float(max(y[k], yy[1] + b * shift + curvature * shift**2))


def refine_least(t: np.ndarray, segment: np.ndarray | None, y: np.ndarray, k: int) -> float:
    """The minimum of a smooth series near its least (finite) sample ``k``, between samples.

    :func:`refine_peak` of −y; infinite samples (no bound there) stand in as twice ``y[k]``.
    """
    finite = np.where(np.isfinite(y), y, 2 * y[k])
    return -refine_peak(t, segment, -finite, k)


#: Relative difference below which two samples' ratios are the same peak (rounding).
PEAK_TIE = 1e-12


def peak_ratios(t: np.ndarray, segment: np.ndarray | None,
                ratio: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each joint's peak of ``ratio`` (T, n) >= 0, refined between samples, and its sample.

    The sample is the first within :data:`PEAK_TIE` (relative) of the largest: a path that
    repeats itself (cycles, a return along the same line) reaches one peak more than once,
    equal but for rounding, and which is reported must not depend on the rounding.
    """
    top = ratio.max(axis=0)
    worst = np.argmax(ratio >= top * (1.0 - PEAK_TIE), axis=0)
    peaks = np.array([refine_peak(t, segment, ratio[:, j], int(k)) for j, k in enumerate(worst)])
    return np.maximum(peaks, top), worst  # never below a sample, whichever was the first


def max_speed_scale(parts: TorqueParts, qd: np.ndarray, effort_limits: np.ndarray,
                    velocity_limits: np.ndarray, t: np.ndarray | None = None,
                    segment: np.ndarray | None = None) -> ScaleBound:
    """The largest s such that every speed-up s' <= s keeps |τ| <= τ_max and |q̇| <= q̇_max.

    With the sample times ``t`` and moving segments ``segment`` of the motion, each joint's
    binding value is refined between samples (:func:`refine_peak`). A sample whose static
    torque is on its limit (to :data:`LIMIT_TOL`) binds at s = 0 if the motion pushes the
    torque further out, and only at the opposite limit if it pulls it in.
    """
    limit = np.asarray(effort_limits, float)
    ratio0 = np.abs(parts.static) / limit
    if np.any(ratio0 > 1.0 + LIMIT_TOL):
        k, j = np.unravel_index(np.argmax(ratio0), ratio0.shape)
        return ScaleBound(0.0, int(j), int(k), "static torque")
    upper = _first_positive_root(parts.inertial, parts.viscous, parts.static - limit)
    lower = _first_positive_root(parts.inertial, parts.viscous, parts.static + limit)
    s_torque = np.minimum(upper, lower)
    # on a limit at rest (|τ₀| >= τ_max, to LIMIT_TOL): no speed-up if the motion pushes the
    # torque further out; if it pulls it in, only the opposite limit can bind
    on = ratio0 >= 1.0
    if on.any():
        outward = np.sign(parts.static) * np.where(parts.viscous != 0, parts.viscous,
                                                   parts.inertial)
        opposite = np.where(parts.static > 0, lower, upper)
        s_torque = np.where(on, np.where(outward > 0, 0.0, opposite), s_torque)
    with np.errstate(divide="ignore"):
        s_speed = np.where(np.abs(qd) > 0, np.asarray(velocity_limits, float) / np.abs(qd),
                           np.inf)
    times = np.arange(len(qd), dtype=float) if t is None else t
    best = []
    for kind, bound in (("torque", s_torque), ("speed", s_speed)):
        for j in range(bound.shape[1]):
            k = int(np.argmin(bound[:, j]))
            if not np.isfinite(bound[k, j]):
                continue
            if kind == "speed":  # the peak speed, refined, sets the bound
                peak = refine_peak(times, segment, np.abs(qd[:, j]), k)
                value = float(velocity_limits[j]) / peak
            else:
                value = refine_least(times, segment, bound[:, j], k)
            best.append((value, j, k, kind))
    if not best:
        return ScaleBound(np.inf, -1, -1, "none")
    value, j, k, kind = min(best)
    return ScaleBound(float(value), int(j), int(k), kind)
