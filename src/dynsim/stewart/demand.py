"""What a requirement sheet demands of a platform: poses to reach and sinusoids to produce.

**Motion.** ``motion_range`` asks for each axis alone (the others at home): the segment
``t · d_j e_j``, ``t ∈ [-1, 1]``, sampled by :func:`axis_samples`. ``motion_box`` asks for
every pose with ``|x_j| ≤ b_j`` for all axes at once; :func:`box_samples` takes its
vertices, points along every edge and a grid through the interior (orientations included:
the box is six-dimensional).

**Sinusoids** (the required vibration envelope). Per axis the sheet gives a displacement
``d`` (``motion_range``), an acceleration ``a`` and, for x, y and z, a velocity ``v``:
Table 1 rates the actuators at ``v_rms`` and dynsim reads it, as ``dynsim platform spec``
does, as each translation axis's r.m.s. velocity, ``v = √2 v_rms`` peak. The demanded
amplitude at frequency f is ``A(f) = min(d, v/ω, a/ω²)`` over the sheet's band
``[f_lo, f_hi]``, and its corners are the points checked (:func:`demanded_sinusoids`): the
band edges and, where the sheet gives a velocity, the displacement–velocity corner
``f = v / 2πd`` and the velocity–acceleration corner ``f = a / 2πv`` when they fall in the
band. Between corners the demanded leg speed is flat or falls and the inertial force grows
towards the velocity–acceleration corner and then stays, so the corners are where speed and
force peak. Without a velocity requirement (Table 1's rotations) only the band edges are
demanded: the displacement at the bottom (quasi-static) and the acceleration at the top,
each alone — the reading of ``platform spec``; the corner ``f = √(a/d) / 2π`` would ask for
``√(a d)``, a speed the sheet never states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.spatial import Array
from dynsim.stewart.requirements import AXES, Requirements


@dataclass(frozen=True)
class Sinusoid:
    """One demanded sinusoid ``X(t) = A sin(2π f t) e_axis`` about home.

    Attributes:
        axis: pose axis index 0–5.
        frequency: f [Hz].
        amplitude: A [m or rad].
        label: which point of the required envelope (``band bottom``, ``displacement–
            velocity corner``, ``velocity–acceleration corner``, ``band top``).
    """

    axis: int
    frequency: float
    amplitude: float
    label: str

    @property
    def velocity(self) -> float:
        """Peak velocity ``A ω`` [m/s or rad/s]."""
        return self.amplitude * 2 * np.pi * self.frequency

    @property
    def acceleration(self) -> float:
        """Peak acceleration ``A ω²`` [m/s² or rad/s²]."""
        return self.amplitude * (2 * np.pi * self.frequency) ** 2

    def samples(self, phases: int = 64) -> tuple[Array, Array, Array]:
        """Pose, pose rate and pose acceleration at ``phases`` phases of one period, (P, 6).

        The phases ``2π k / P`` include the peaks of displacement and velocity when P is a
        multiple of 4.
        """
        w = 2 * np.pi * self.frequency
        th = np.linspace(0.0, 2 * np.pi, phases, endpoint=False)
        unit = np.eye(6)[self.axis]
        x = self.amplitude * np.sin(th)[:, None] * unit
        xd = self.amplitude * w * np.cos(th)[:, None] * unit
        return x, xd, -w**2 * x

    def as_dict(self) -> dict[str, object]:
        """JSON-ready (SI units)."""
        return {"axis": AXES[self.axis], "label": self.label, "frequency_Hz": self.frequency,
                "amplitude": self.amplitude, "velocity": self.velocity,
                "acceleration": self.acceleration}


def required_limits(req: Requirements) -> Array:
    """Displacement, velocity and acceleration demanded per axis, (3, 6); NaN: not demanded.

    Rows: ``d`` [m, rad] (``motion_range``), ``v`` peak [m/s] (x, y, z: √2 ×
    ``actuator_velocity_rms``), ``a`` [m/s², rad/s²].
    """
    out = np.full((3, 6), np.nan)
    if req.motion_range is not None:
        out[0] = req.motion_range
    if req.actuator_velocity_rms is not None:
        out[1, :3] = np.sqrt(2.0) * req.actuator_velocity_rms
    if req.acceleration is not None:
        out[2, :3] = req.acceleration
    if req.angular_acceleration is not None:
        out[2, 3:] = req.angular_acceleration
    return out


def required_amplitude(req: Requirements, axis: int, frequencies: Array) -> Array:
    """``A(f) = min(d, v/ω, a/ω²)`` [m or rad] of one axis at (F,) frequencies [Hz].

    The terms the sheet does not give are left out; all absent gives NaN.
    """
    d, v, a = required_limits(req)[:, axis]
    w = 2 * np.pi * np.asarray(frequencies, dtype=float)
    terms = [np.full(w.shape, d), v / w, a / w**2]
    stack = np.stack([t for t in terms if not np.all(np.isnan(t))] or [np.full(w.shape, np.nan)])
    return stack.min(axis=0)


def demanded_sinusoids(req: Requirements) -> list[Sinusoid]:
    """The corners of the required envelope per axis (see the module docstring).

    Empty when the sheet gives no frequency band. An axis with neither displacement nor
    acceleration demands nothing.
    """
    if req.frequency_range is None:
        return []
    lo, hi = (float(f) for f in req.frequency_range)
    limits = required_limits(req)
    out = []
    for j in range(6):
        d, v, a = limits[:, j]
        if np.isnan(d) and np.isnan(a):
            continue
        points = [(lo, "band bottom"), (hi, "band top")]
        if not np.isnan(v):
            points += _corners(d, v, a)
        for f, label in sorted(points):
            if lo <= f <= hi:
                amp = float(required_amplitude(req, j, np.array([f]))[0])
                out.append(Sinusoid(j, float(f), amp, label))
    return out


def _corners(d: float, v: float, a: float) -> list[tuple[float, str]]:
    """Kinks of ``min(d, v/ω, a/ω²)`` [Hz]: crossings of two terms that are the minimum."""
    candidates = [((d, v), v / (2 * np.pi * d), "displacement–velocity corner"),
                  ((v, a), a / (2 * np.pi * v), "velocity–acceleration corner"),
                  ((d, a), np.sqrt(a / d) / (2 * np.pi), "displacement–acceleration corner")]
    out = []
    for pair, f, label in candidates:
        if np.isnan(pair).any() or not np.isfinite(f):
            continue
        w = 2 * np.pi * f
        terms = np.array([d, v / w, a / w**2])
        low = np.nanmin(terms)
        if np.sum(np.abs(terms[~np.isnan(terms)] - low) <= 1e-9 * low) >= 2:
            out.append((float(f), label))
    return out


def axis_samples(req: Requirements, points: int = 9) -> Array:
    """Poses along each required axis segment ``t d_j e_j``, t in [-1, 1], (N, 6) [m, rad].

    Args:
        req: the sheet (``motion_range``; none gives just home).
        points: samples per axis, odd so that home and both ends are included.
    """
    if req.motion_range is None:
        return np.zeros((1, 6))
    t = np.linspace(-1.0, 1.0, points)
    poses = [t[:, None] * d * np.eye(6)[j] for j, d in enumerate(req.motion_range) if d > 0]
    return np.unique(np.vstack([np.zeros((1, 6))] + poses), axis=0)


def box_samples(box: Array, grid: int = 3, edge_points: int = 9) -> Array:
    """Vertices, edge points and an interior grid of the box ``|x_j| ≤ box_j``, (N, 6).

    Axes with ``box_j = 0`` stay at home. ``grid`` points per axis (ends included, so the
    grid holds the vertices); ``edge_points`` per edge (ends included).
    """
    active = np.flatnonzero(np.asarray(box) > 0)
    n = active.size
    if n == 0:
        return np.zeros((1, 6))
    unit = np.linspace(-1.0, 1.0, grid)
    cube = np.stack(np.meshgrid(*([unit] * n), indexing="ij"), axis=-1).reshape(-1, n)
    corners = np.stack(np.meshgrid(*([[-1.0, 1.0]] * n), indexing="ij"), axis=-1).reshape(-1, n)
    t = np.linspace(-1.0, 1.0, edge_points)
    edges = []
    for k in range(n):  # edges along axis k: the other coordinates at ±1
        others = corners[corners[:, k] < 0]
        e = np.repeat(others, t.size, axis=0)
        e[:, k] = np.tile(t, others.shape[0])
        edges.append(e)
    local = np.unique(np.vstack([cube, corners] + edges), axis=0)
    poses = np.zeros((local.shape[0], 6))
    poses[:, active] = local * np.asarray(box)[active]
    return poses


def box_vertices(box: Array) -> Array:
    """The ``2^n`` vertices of the box over its n non-zero axes, (2^n, 6)."""
    return box_samples(box, grid=2, edge_points=2)
