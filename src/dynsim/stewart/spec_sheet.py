"""The full requirement check of Table 1: motion, acceleration, velocity and force per axis.

Rows (units: m, m/s, m/s², N for x, y, z; rad, rad/s² for roll, pitch, yaw):

* ``motion range`` — required ± range vs the reachable range (stroke and joint limits).
* ``acceleration`` — required peak (Table 1) vs the largest peak acceleration ``A ω²`` on
  the vibration envelope within the required frequency band (stroke, velocity and force
  limits, payload included).
* ``velocity rms`` (x, y, z only) — Table 1's 1000 mm/s r.m.s. is an *actuator* rating;
  read as the r.m.s. velocity the platform should reach along each translation axis, vs the
  largest ``A ω / √2`` on the envelope in the band. The envelope itself is capped by that
  actuator rating, so this row checks how the layout carries the rating to each axis (an
  orthogonal layout, where one leg moves with each axis, passes with zero margin by
  construction); it is a consistency check, not an independent requirement. (For rotations
  Table 1 gives no velocity.)
* ``actuator force`` — required: the peak actuator force needed to produce the required
  peak acceleration as a sinusoid at the top of the band (where it needs the least
  displacement and velocity, so this is a necessary condition); available: the dynamic
  rating (the first of ``requirements.actuator_force``, 20 kN).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from dynsim.errors import DynsimError
from dynsim.rigid import Payload
from dynsim.spatial import Array
from dynsim.stewart.envelope import REGIMES, Envelope, peak_forces, vibration_envelope
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.requirements import AXES
from dynsim.stewart.spec_check import check_motion_ranges

#: Relative slack for "available equals required" (grid interpolation).
PASS_TOL = 1e-6


@dataclass(frozen=True)
class SpecRow:
    """One requirement against what the platform provides (SI units).

    Attributes:
        axis: x, y, z, roll, pitch or yaw.
        quantity: ``motion range``, ``acceleration``, ``velocity rms`` or ``actuator force``.
        unit: SI unit of required and available.
        required, available: the numbers.
        passed: whether available meets required.
        note: how ``available`` was found (frequency, limiting regime).
    """

    axis: str
    quantity: str
    unit: str
    required: float
    available: float
    passed: bool
    note: str = ""

    def as_dict(self) -> dict[str, object]:
        """JSON row: axis, quantity, unit, required, available, pass, note."""
        row = asdict(self)
        row["pass"] = row.pop("passed")
        return row


def _row(axis: str, quantity: str, unit: str, required: float, available: float,
         at_least: bool, note: str) -> SpecRow:
    ok = available >= required * (1 - PASS_TOL) if at_least \
        else available <= required * (1 + PASS_TOL)
    return SpecRow(axis, quantity, unit, float(required), float(available), bool(ok), note)


def spec_sheet(platform: StewartPlatform, payload: None | str | Payload = "human",
               envelope: Envelope | None = None) -> list[SpecRow]:
    """Check every Table 1 requirement of ``platform`` (see the module docstring).

    Args:
        platform: the platform with ``requirements``.
        payload: default the seated human.
        envelope: a precomputed :func:`vibration_envelope` (same payload), to reuse.

    Raises:
        DynsimError: the platform has no requirements.
    """
    if platform.requirements is None:
        raise DynsimError(f"{platform.name}: no requirements to check")
    env = vibration_envelope(platform, payload=payload) if envelope is None else envelope
    return (motion_rows(platform) + envelope_rows(platform, env)
            + force_rows(platform, env.frequencies, payload))


def required_acceleration(platform: StewartPlatform) -> Array | None:
    """Required peak acceleration per pose axis (6,) [m/s², rad/s²], NaN where not required.

    None when the platform's requirements give neither linear nor angular accelerations.
    """
    req = platform.requirements
    if req is None or (req.acceleration is None and req.angular_acceleration is None):
        return None
    return np.concatenate([np.full(3, np.nan) if req.acceleration is None
                           else req.acceleration,
                           np.full(3, np.nan) if req.angular_acceleration is None
                           else req.angular_acceleration])


def motion_rows(platform: StewartPlatform, scan: int = 2048) -> list[SpecRow]:
    """The ``motion range`` rows: required ± range vs the reachable range, per axis.

    Args:
        platform: the platform with requirements.
        scan: scan points per half-axis of the reachable-range search.
    """
    req = platform.requirements
    if req is None or req.motion_range is None:
        return []
    rows = []
    for c in check_motion_ranges(platform, scan=scan):
        unit = "m" if c.axis in AXES[:3] else "rad"
        rows.append(_row(c.axis, "motion range", unit, c.required, min(c.upper, -c.lower),
                         True, "reachable ± range from home"))
    return rows


def envelope_rows(platform: StewartPlatform, env: Envelope) -> list[SpecRow]:
    """The ``acceleration`` and ``velocity rms`` rows, read from the vibration envelope."""
    req = platform.requirements
    accel = required_acceleration(platform)
    freq = env.frequencies
    rows: list[SpecRow] = []
    for j, axis in enumerate(AXES):
        unit = "m/s^2" if j < 3 else "rad/s^2"
        if accel is None or np.isnan(accel[j]):
            continue
        k = int(np.argmax(env.acceleration[j]))
        rows.append(_row(axis, "acceleration", unit, accel[j], env.acceleration[j, k], True,
                         f"peak of the envelope at {freq[k]:.3g} Hz "
                         f"({REGIMES[env.regime[j, k]]}-limited)"))
    if req is not None and req.actuator_velocity_rms is not None:
        for j, axis in enumerate(AXES[:3]):
            rms = env.velocity[j] / np.sqrt(2.0)
            k = int(np.argmax(rms))
            rows.append(_row(axis, "velocity rms", "m/s", req.actuator_velocity_rms, rms[k],
                             True, f"largest A·ω/√2 on the envelope, at {freq[k]:.3g} Hz"))
    return rows


def force_rows(platform: StewartPlatform, frequencies: Array,
               payload: None | str | Payload = "human") -> list[SpecRow]:
    """The ``actuator force`` rows: the required acceleration at the top of the band.

    Args:
        platform: the platform with requirements and mass properties.
        frequencies: the envelope's frequencies [Hz]; the top one is used.
        payload: default the seated human.
    """
    req = platform.requirements
    accel = required_acceleration(platform)
    if req is None or not req.actuator_force or accel is None:
        return []
    top = float(np.max(frequencies))
    axes = np.flatnonzero(~np.isnan(accel))
    amps = accel[axes] / (2 * np.pi * top) ** 2
    needs = peak_forces(platform, axes, amps, top, payload)
    return [_row(AXES[j], "actuator force", "N", need, req.actuator_force[0], True,
                 f"peak |τ| needed for the required acceleration at {top:.3g} Hz "
                 f"(amplitude {amp:.3g}) vs the dynamic rating")
            for j, amp, need in zip(axes, amps, needs, strict=True)]
