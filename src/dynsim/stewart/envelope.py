"""Vibration envelope: the largest sinusoid a platform can produce per axis and frequency.

For pose axis j and frequency f the motion is ``X(t) = A sin(2π f t) e_j`` about home. The
amplitude A is limited by

* **stroke**: the reachable range along the axis (stroke and joint limits, both signs),
  from :func:`dynsim.stewart.workspace.reachable_ranges`;
* **actuator velocity**: peak leg speed ``max_t,i |L̇_i| ≤ √2 · v_rms`` (Table 1 rates the
  actuators by their r.m.s. velocity; for a sinusoid peak = √2 · r.m.s.);
* **actuator force**: peak ``max_t,i |τ_i| ≤ F_dyn`` from the full closed-form dynamics
  (legs, platform, payload, gravity, friction).

Structure used (no bisection): along the path ``x(θ) = A sin θ e_j`` the leg rates are
``L̇ = ω · J(x) x'(θ)`` and the forces are exactly quadratic in ω,
``τ = G + ω Q + ω² P`` (G gravity, Q viscous friction, P inertia and velocity products) at
each (A, θ). So one amplitude grid (geometric, ``levels`` values up to the stroke limit) ×
``phases`` phase samples, with three dynamics evaluations per sample (ω = 0, 1, 2 give
G, Q, P), serves every frequency; the limiting amplitude is then found on the grid and
interpolated log–log between the two bracketing levels. The phase sampling under-reads
peaks by at most ``1 − cos(π / phases)`` (0.1 % at 64 phases).

Half the phases suffice: the phase ``π − θ`` has the pose and acceleration of ``θ`` and the
opposite velocity, so its forces are ``G − ω Q + ω² P`` and its leg rates the opposite of
``θ``'s. The terms are computed on the phases with ``cos θ ≥ 0`` only, and the peak over a
phase and its mirror is ``|G + ω² P| + ω |Q|`` (``max(|a + b|, |a − b|) = |a| + |b|``).
With an even ``phases`` that is exactly the full grid of ``phases`` samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import DynsimError
from dynsim.fields import gravity as check_gravity
from dynsim.rigid import GRAVITY, Payload
from dynsim.spatial import Array
from dynsim.stewart.dynamics import solve_closed_form
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.jacobian import lengths_and_jacobian
from dynsim.stewart.requirements import AXES
from dynsim.stewart.workspace import reachable_ranges

REGIMES = ("stroke", "velocity", "force")


@dataclass(frozen=True, eq=False)
class Envelope:
    """Largest sinusoidal amplitude per axis and frequency, and what limits it.

    Attributes:
        frequencies: (F,) [Hz].
        amplitude: (6, F) [m for x, y, z; rad for roll, pitch, yaw].
        limits: (3, 6, F) amplitude allowed by stroke, velocity and force (∞: not limiting).
        regime: (6, F) index into :data:`REGIMES` of the limiting one.
        velocity_limit: peak actuator speed allowed [m/s].
        force_limit: peak actuator force allowed [N].
        payload: the payload the forces were computed with.
    """

    frequencies: Array
    amplitude: Array
    limits: Array
    regime: Array
    velocity_limit: float
    force_limit: float
    payload: object

    @property
    def omega(self) -> Array:
        """Angular frequencies (F,) [rad/s]."""
        return 2 * np.pi * self.frequencies

    @property
    def velocity(self) -> Array:
        """Peak velocity amplitude ``A ω`` (6, F) [m/s or rad/s]."""
        return self.amplitude * self.omega

    @property
    def acceleration(self) -> Array:
        """Peak acceleration amplitude ``A ω²`` (6, F) [m/s² or rad/s²]."""
        return self.amplitude * self.omega**2

    def regime_names(self, axis: str) -> list[str]:
        """Limiting regime per frequency for one axis."""
        return [REGIMES[k] for k in self.regime[AXES.index(axis)]]


def _crossing(values: Array, levels: Array, limit: Array) -> Array:
    """Largest level with ``values <= limit``, log–log interpolated; ∞ if never exceeded.

    Args:
        values: (F, K) a quantity increasing with the level, per frequency.
        levels: (K,) increasing amplitudes.
        limit: (F,) the allowed value.
    """
    over = values > limit[:, None]
    first = np.where(over.any(axis=1), np.argmax(over, axis=1), levels.size)
    out = np.full(values.shape[0], np.inf)
    inside = (first > 0) & (first < levels.size)
    out[first == 0] = 0.0
    f = np.nonzero(inside)[0]
    k = first[f]
    lo, hi = values[f, k - 1], values[f, k]
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = np.log(limit[f] / lo) / np.log(hi / lo)
    frac = np.clip(np.nan_to_num(frac, nan=0.0), 0.0, 1.0)
    out[f] = np.exp(np.log(levels[k - 1]) + frac * np.log(levels[k] / levels[k - 1]))
    return out


def _peak_force(g: Array, q: Array, p: Array, omega: Array, block: int = 16) -> Array:
    """Peak ``|G ± ω Q + ω² P|`` over phases, their mirrors and legs, (F, K), in blocks.

    ``|G + ω² P| + ω |Q|``: the larger of a phase's and its mirror's (module docstring).

    Args:
        g: gravity term G (K, Θ, 6) [N].
        q: friction term Q (K, Θ, 6) [N·s].
        p: inertia term P (K, Θ, 6) [N·s²].
        omega: (F,) [rad/s].
        block: frequencies per block (keeps the temporaries small).
    """
    out = np.empty((omega.size, g.shape[0]))
    for lo in range(0, omega.size, block):
        w = omega[lo:lo + block, None, None, None]
        out[lo:lo + block] = (np.abs(g + w * w * p) + w * np.abs(q)).max(axis=(2, 3))
    return out


def path_terms(platform: StewartPlatform, axis: int, amplitudes: Array, phases: Array,
               gravity: Array, payload: None | str | Payload) -> tuple[Array, Array]:
    """Leg-rate shape ``J x'`` (K, Θ, 6) and force coefficients ``(G, Q, P)`` (3, K, Θ, 6).

    Args:
        platform: the platform (mass properties required).
        axis: pose axis index 0–5 (x, y, z, roll, pitch, yaw).
        amplitudes: (K,) amplitudes A [m or rad].
        phases: (Θ,) phases θ [rad] of ``x = A sin θ``.
        gravity: (3,) [m/s²].
        payload: ``None``, ``"human"`` or a :class:`dynsim.Payload`.

    Returns:
        ``(J x' [m/rad of phase], (G, Q, P) [N, N·s, N·s²])`` so that at angular frequency ω
        ``L̇ = ω J x'`` and ``τ = G + ω Q + ω² P``.
    """
    shape = (amplitudes.size, phases.size)
    a, th = np.meshgrid(amplitudes, phases, indexing="ij")
    unit = np.eye(6)[axis]
    x = (a * np.sin(th)).reshape(-1, 1) * unit
    dx = (a * np.cos(th)).reshape(-1, 1) * unit
    ddx = -x
    rate_shape = np.einsum("tij,tj->ti", lengths_and_jacobian(platform, x)[1], dx)
    taus = [solve_closed_form(platform, x, w * dx, w**2 * ddx, gravity, payload).forces
            for w in (0.0, 1.0, 2.0)]
    g, t1, t2 = taus
    p = (t2 - 2 * t1 + g) / 2
    q = t1 - g - p
    return rate_shape.reshape(shape + (6,)), np.stack([g, q, p]).reshape((3,) + shape + (6,))


def vibration_envelope(platform: StewartPlatform, frequencies: ArrayLike | None = None,
                       payload: None | str | Payload = "human",
                       velocity_limit_rms: float | None = None,
                       force_limit: float | None = None,
                       gravity: ArrayLike = GRAVITY, levels: int = 96,
                       phases: int = 64) -> Envelope:
    """The vibration envelope of a platform (see the module docstring for the method).

    Args:
        platform: the platform (stroke and mass properties required).
        frequencies: (F,) [Hz]; default 200 log-spaced over the required frequency range
            (0.1–60 Hz when the platform has none).
        payload: default the seated human.
        velocity_limit_rms: actuator r.m.s. speed [m/s]; default Table 1's
            ``requirements.actuator_velocity_rms``. Peak allowed = √2 × this.
        force_limit: peak actuator force [N]; default the dynamic rating, the first of
            ``requirements.actuator_force`` (20 kN for the vibration simulator).
        gravity: (3,) [m/s²].
        levels: amplitude grid size per axis.
        phases: phase samples per period.

    Raises:
        DynsimError: a limit is missing.
    """
    req = platform.requirements
    if frequencies is None:
        band = (0.1, 60.0) if req is None or req.frequency_range is None \
            else tuple(req.frequency_range)
        frequencies = np.logspace(np.log10(band[0]), np.log10(band[1]), 200)
    freq = np.asarray(frequencies, dtype=float).ravel()
    if freq.size == 0 or np.any(~np.isfinite(freq)) or np.any(freq <= 0):
        raise DynsimError("frequencies must be positive finite numbers [Hz]")
    if velocity_limit_rms is None:
        velocity_limit_rms = None if req is None else req.actuator_velocity_rms
    if force_limit is None and req is not None and req.actuator_force:
        force_limit = req.actuator_force[0]
    if velocity_limit_rms is None or force_limit is None or platform.stroke is None:
        raise DynsimError(f"{platform.name}: the envelope needs a stroke, an actuator "
                          "velocity and an actuator force limit")
    g = check_gravity(gravity)
    v_peak = np.sqrt(2.0) * float(velocity_limit_rms)
    ranges = reachable_ranges(platform)
    stroke = np.minimum(ranges[:, 1], -ranges[:, 0])
    omega = 2 * np.pi * freq
    theta = np.linspace(0.0, 2 * np.pi, phases, endpoint=False)
    theta = theta[np.cos(theta) >= -1e-12]  # the others mirror these (module docstring)
    limits = np.full((3, 6, freq.size), np.inf)
    for j in range(6):
        grid = stroke[j] * np.logspace(-6, 0, levels)
        rate_shape, (gg, qq, pp) = path_terms(platform, j, grid, theta, g, payload)
        limits[0, j] = stroke[j]
        speed = np.abs(rate_shape).max(axis=(1, 2))  # (K,): peak |L̇| / ω
        limits[1, j] = _crossing(omega[:, None] * speed[None], grid, np.full(freq.size, v_peak))
        peak = _peak_force(gg, qq, pp, omega)
        limits[2, j] = _crossing(peak, grid, np.full(freq.size, float(force_limit)))
    amplitude = limits.min(axis=0)
    return Envelope(frequencies=freq, amplitude=amplitude, limits=limits,
                    regime=limits.argmin(axis=0), velocity_limit=v_peak,
                    force_limit=float(force_limit), payload=payload)


def peak_force(platform: StewartPlatform, axis: int, amplitude: float, frequency: float,
               payload: None | str | Payload = "human",
               gravity: ArrayLike = GRAVITY, phases: int = 256) -> float:
    """Peak |τ| [N] over one period of ``A sin(2π f t)`` on one axis (full dynamics).

    Args:
        platform: the platform (mass properties required).
        axis: pose axis index 0–5 (x, y, z, roll, pitch, yaw).
        amplitude: A [m or rad].
        frequency: f [Hz].
        payload: default the seated human.
        gravity: (3,) [m/s²].
        phases: samples per period.
    """
    return float(peak_forces(platform, [axis], [amplitude], frequency, payload, gravity,
                             phases)[0])


def peak_forces(platform: StewartPlatform, axes: ArrayLike, amplitudes: ArrayLike,
                frequency: float, payload: None | str | Payload = "human",
                gravity: ArrayLike = GRAVITY, phases: int = 256) -> Array:
    """Peak |τ| [N] of ``A_k sin(2π f t)`` on each axis ``k`` (one dynamics call), (K,).

    Args:
        platform: the platform (mass properties required).
        axes: (K,) pose axis indices 0–5.
        amplitudes: (K,) amplitudes [m or rad].
        frequency: f [Hz].
        payload: default the seated human.
        gravity: (3,) [m/s²].
        phases: samples per period.
    """
    w = 2 * np.pi * frequency
    th = np.linspace(0.0, 2 * np.pi, phases, endpoint=False)
    unit = np.eye(6)[np.asarray(axes, dtype=int)] * np.asarray(amplitudes, float)[:, None]
    x = (np.sin(th)[None, :, None] * unit[:, None, :]).reshape(-1, 6)
    xd = (w * np.cos(th)[None, :, None] * unit[:, None, :]).reshape(-1, 6)
    tau = solve_closed_form(platform, x, xd, -w**2 * x, check_gravity(gravity), payload).forces
    return np.abs(tau).reshape(unit.shape[0], -1).max(axis=1)
