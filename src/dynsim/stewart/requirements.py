"""A platform's requirement sheet (the seed's Table 1), in SI units.

A sheet is read from a platform file's ``requirements:`` block or from a requirement file of
its own (``robots/requirements/<name>.yaml``, :mod:`dynsim.specs.requirements`); both give a
:class:`Requirements`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.errors import SpecError
from dynsim.fields import frozen_array, number
from dynsim.rigid import Payload
from dynsim.spatial import Array

#: Pose axis names, in the order of the pose vector.
AXES = ("x", "y", "z", "roll", "pitch", "yaw")


@dataclass(frozen=True, eq=False)
class Requirements:
    """What a platform must do. Every field is optional (``None``: not required).

    Attributes:
        motion_range: symmetric motion range ± about home per pose axis, (6,)
            [m, m, m, rad, rad, rad].
        acceleration: peak linear acceleration per axis x, y, z, (3,) [m/s²].
        angular_acceleration: peak angular acceleration roll, pitch, yaw, (3,) [rad/s²].
        actuator_stroke: actuator stroke ± about the neutral length [m].
        actuator_neutral_lengths: the actuators' neutral length classes [m].
        actuator_velocity_rms: actuator velocity, r.m.s. [m/s].
        actuator_force: dynamic force classes of the actuators [N] (e.g. (20e3, 40e3)).
        frequency_range: excitation frequency band (2,) [Hz].
        platform_size: moving platform size (2,) [m].
        payload: what the platform carries while it is held against the sheet: ``"human"``
            (the seated subject, :func:`dynsim.stewart.payload.seated_human`), ``None`` or a
            :class:`dynsim.Payload` in {B}.
        first_mode_min: lowest first natural frequency allowed [Hz] over the motion.
        motion_box: simultaneous motion ± about home per pose axis, (6,) [m, rad]: every
            pose with ``|x_j| <= motion_box[j]`` for all j at once (``motion_range`` asks for
            each axis alone, the others at home).
        name, description, sources, assumptions: provenance of a sheet file (text).
    """

    motion_range: Array | None = None
    acceleration: Array | None = None
    angular_acceleration: Array | None = None
    actuator_stroke: float | None = None
    actuator_neutral_lengths: tuple[float, ...] | None = None
    actuator_velocity_rms: float | None = None
    actuator_force: tuple[float, ...] | None = None
    frequency_range: Array | None = None
    platform_size: Array | None = None
    payload: Payload | str | None = "human"
    first_mode_min: float | None = None
    motion_box: Array | None = None
    name: str = ""
    description: str = ""
    sources: tuple[str, ...] = ()
    assumptions: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        shapes = {"motion_range": (6,), "acceleration": (3,), "angular_acceleration": (3,),
                  "frequency_range": (2,), "platform_size": (2,), "motion_box": (6,)}
        for name, shape in shapes.items():
            value = getattr(self, name)
            if value is not None:
                arr = frozen_array("Requirements", name, value, shape)
                if np.any(arr < 0):
                    raise SpecError("Requirements", name, "must be >= 0")
                object.__setattr__(self, name, arr)
        band = self.frequency_range
        if band is not None and not 0 < band[0] < band[1]:
            raise SpecError("Requirements", "frequency_range",
                            f"expected 0 < low < high [Hz], got {band.tolist()}")
        for name in ("actuator_force", "actuator_neutral_lengths"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, tuple(float(f) for f in value))
        if not (self.payload is None or self.payload == "human"
                or isinstance(self.payload, Payload)):
            raise SpecError("Requirements", "payload",
                            f"expected 'human', None or a dynsim.Payload, got {self.payload!r}")
        if self.first_mode_min is not None:
            object.__setattr__(self, "first_mode_min", number(
                "Requirements", "first_mode_min", self.first_mode_min, exclusive_minimum=0.0))
        for name in ("sources", "assumptions"):
            object.__setattr__(self, name, tuple(getattr(self, name)))

    @property
    def payload_name(self) -> str:
        """The payload in words: ``human``, ``none`` or ``<mass> kg``."""
        if self.payload is None:
            return "none"
        if isinstance(self.payload, Payload):
            return f"{self.payload.mass:g} kg"
        return str(self.payload)

