"""Requirement sheets: ``robots/requirements/<name>.yaml`` -> a validated :class:`Requirements`.

A sheet says what a platform must do; ``dynsim platform compare SHEET`` holds candidates
against it. The same fields make a platform file's ``requirements:`` block (read by
:func:`parse_requirements` too), so a platform may carry its own sheet. The schema is in
``docs/platform_spec.md``; units are in the key names:

.. code-block:: yaml

    name: vibration_table1
    sources: ["..."]
    payload: human                # human | none | {mass_kg, com_m, inertia_kg_m2} (in {B})
    platform_size_m: [1.2, 1.2]
    frequency_range_Hz: [0.1, 60.0]
    actuator_stroke_m: 0.135
    actuator_neutral_length_m: [1.453, 1.473]
    actuator_velocity_rms_m_s: 1.0
    actuator_dynamic_force_N: [20000.0, 40000.0]
    motion_range: {x_m: 0.1, y_m: 0.1, z_m: 0.1, roll_deg: 15, pitch_deg: 15, yaw_deg: 15}
    motion_box: {x_m: 0.02, roll_deg: 3}      # optional: simultaneous; absent axes 0
    g_m_s2: 9.8
    acceleration_g: {x: 5.0, y: 3.5, z: 8.0}
    angular_acceleration_rad_s2: {roll: 131.0, pitch: 125.0, yaw: 73.0}
    first_mode_min_Hz: 40.0                   # optional

Every error is one line naming the file and the field.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from dynsim._io import read_yaml
from dynsim.data import REQUIREMENTS_DIR, available, locate
from dynsim.errors import SpecError
from dynsim.fields import angle, check_keys, inertia, mapping, number, text, vector
from dynsim.rigid import Payload
from dynsim.stewart.requirements import AXES, Requirements

#: Keys of a requirement block (a sheet file adds :data:`_PROVENANCE`).
FIELDS = ("platform_size_m", "frequency_range_Hz", "actuator_stroke_m",
          "actuator_neutral_length_m", "actuator_velocity_rms_m_s", "actuator_dynamic_force_N",
          "motion_range", "motion_box", "acceleration_g", "g_m_s2",
          "angular_acceleration_rad_s2", "payload", "first_mode_min_Hz")
_PROVENANCE = ("description", "sources", "assumptions")


def available_sheets() -> list[str]:
    """Names of the bundled requirement sheets."""
    return available(REQUIREMENTS_DIR)


def load_requirements(name_or_path: str | os.PathLike[str]) -> Requirements:
    """Load a bundled sheet by name (e.g. ``"vibration_table1"``) or a sheet YAML file.

    Raises:
        UnknownRobotError: not a bundled name and not a file (lists the sheets).
        SpecError: the file is malformed (one line naming file and field).
    """
    path = locate(name_or_path, REQUIREMENTS_DIR, "requirement sheet")
    source = path.name
    data = mapping(source, "", read_yaml(path))
    check_keys(source, "", data, ("name",), FIELDS + _PROVENANCE)
    provenance = {"name": text(source, "name", data["name"]),
                  "description": str(data.get("description", ""))}
    for key in ("sources", "assumptions"):
        value = data.get(key, [])
        if not isinstance(value, list):
            raise SpecError(source, key, f"expected a list of strings, got {value!r}")
        provenance[key] = tuple(text(source, f"{key}[{i}]", v) for i, v in enumerate(value))
    body = {k: v for k, v in data.items() if k in FIELDS}
    return parse_requirements(source, body, "", **provenance)


def parse_requirements(source: str, value: Any, field: str = "requirements",
                       **provenance: Any) -> Requirements:
    """A requirement block (a mapping of :data:`FIELDS`) as :class:`Requirements`.

    Args:
        source: the file name, for errors.
        value: the parsed YAML mapping.
        field: where the block sits in the file (``""`` for a sheet file's top level).
        **provenance: ``name``, ``description``, ``sources``, ``assumptions``.
    """
    data = mapping(source, field, value)
    check_keys(source, field, data, (), FIELDS)

    def at(key: str) -> str:
        return f"{field}.{key}" if field else key

    kw: dict[str, Any] = dict(provenance)
    for key, attr in (("platform_size_m", "platform_size"),
                      ("frequency_range_Hz", "frequency_range")):
        if key in data:
            kw[attr] = vector(source, at(key), data[key], 2)
    if "actuator_stroke_m" in data:
        kw["actuator_stroke"] = number(source, at("actuator_stroke_m"),
                                       data["actuator_stroke_m"], exclusive_minimum=0.0)
    for key, attr in (("actuator_neutral_length_m", "actuator_neutral_lengths"),
                      ("actuator_dynamic_force_N", "actuator_force")):
        if key in data:
            kw[attr] = _number_list(source, at(key), data[key])
    if "actuator_velocity_rms_m_s" in data:
        kw["actuator_velocity_rms"] = number(source, at("actuator_velocity_rms_m_s"),
                                             data["actuator_velocity_rms_m_s"], minimum=0.0)
    if "motion_range" in data:
        kw["motion_range"] = _motion(source, at("motion_range"), data["motion_range"], True)
    if "motion_box" in data:
        kw["motion_box"] = _motion(source, at("motion_box"), data["motion_box"], False)
    g = number(source, at("g_m_s2"), data.get("g_m_s2", 9.80665), exclusive_minimum=0.0)
    for key, attr, axes, scale in (("acceleration_g", "acceleration", AXES[:3], g),
                                   ("angular_acceleration_rad_s2", "angular_acceleration",
                                    AXES[3:], 1.0)):
        if key in data:
            acc = mapping(source, at(key), data[key])
            check_keys(source, at(key), acc, axes)
            kw[attr] = scale * np.array([number(source, f"{at(key)}.{a}", acc[a], minimum=0.0)
                                         for a in axes])
    if "payload" in data:
        kw["payload"] = _payload(source, at("payload"), data["payload"])
    if "first_mode_min_Hz" in data:
        kw["first_mode_min"] = number(source, at("first_mode_min_Hz"),
                                      data["first_mode_min_Hz"], exclusive_minimum=0.0)
    try:
        return Requirements(**kw)
    except SpecError as err:
        raise SpecError(source, at(err.field), err.problem) from err


def _motion(source: str, field: str, value: Any, every_axis: bool) -> np.ndarray:
    """``{x_m y_m z_m roll_|pitch_|yaw_deg|rad}`` -> (6,); all required if ``every_axis``."""
    motion = mapping(source, field, value)
    keys = [f"{a}_m" for a in AXES[:3]]
    angles = [f"{a}_{u}" for a in AXES[3:] for u in ("deg", "rad")]
    check_keys(source, field, motion, keys if every_axis else (),
               angles if every_axis else keys + angles)
    out = [number(source, f"{field}.{k}", motion.get(k, 0.0), minimum=0.0) for k in keys]
    out += [angle(source, field, motion, a, None if every_axis else 0.0) for a in AXES[3:]]
    if np.any(np.array(out[3:]) < 0):
        raise SpecError(source, field, "angles must be >= 0")
    if not every_axis and not any(out):
        raise SpecError(source, field, "give at least one axis > 0")
    return np.array(out)


def _payload(source: str, field: str, value: Any) -> Payload | str | None:
    """``human``, ``none`` or ``{mass_kg, com_m, inertia_kg_m2}``."""
    if value in ("human", "none"):
        return None if value == "none" else "human"
    if not isinstance(value, Mapping):
        raise SpecError(source, field, f"expected human, none or {{mass_kg, com_m, "
                        f"inertia_kg_m2}}, got {value!r}")
    check_keys(source, field, value, ("mass_kg",), ("com_m", "inertia_kg_m2"))
    mass = number(source, f"{field}.mass_kg", value["mass_kg"], minimum=0.0)
    com = vector(source, f"{field}.com_m", value.get("com_m", [0.0, 0.0, 0.0]), 3)
    tensor = (inertia(source, f"{field}.inertia_kg_m2", value["inertia_kg_m2"])
              if "inertia_kg_m2" in value else None)
    return Payload(mass=mass, com=com, inertia=tensor)


def _number_list(source: str, field: str, value: Any) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise SpecError(source, field, f"expected a list of numbers, got {value!r}")
    return tuple(number(source, f"{field}[{i}]", v, minimum=0.0) for i, v in enumerate(value))
