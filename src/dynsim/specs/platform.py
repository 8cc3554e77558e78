"""Platform specs: ``robots/platforms/<name>.yaml`` -> a validated :class:`StewartPlatform`.

The schema is documented in ``docs/platform_spec.md``. Every error is one line naming the
file and the field, e.g. ``vibration_simulator.yaml: base_anchors_m[3]: expected a list of
3 numbers, got [0.1, 0.2]``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from dynsim._io import read_yaml
from dynsim.data import PLATFORMS_DIR, available, locate
from dynsim.errors import SpecError
from dynsim.fields import (
    angle,
    check_keys,
    inertia,
    mapping,
    number,
    text,
    vector,
)
from dynsim.rigid import inertia_entries
from dynsim.specs.requirements import parse_requirements
from dynsim.stewart.geometry import LegBody, StewartPlatform, home_leg_vectors

_TOP_REQUIRED = ("name", "base_anchors_m", "platform_anchors_m", "home_height_m")
_TOP_OPTIONAL = ("description", "sources", "assumptions", "dimensions_mm", "stroke",
                 "joint_limits", "platform_body", "lower_leg", "upper_leg", "friction",
                 "leg_stiffness_N_m", "requirements")
#: Where a StewartPlatform attribute comes from in the YAML (for constructor errors).
_FIELD_OF = {"base_anchors": "base_anchors_m", "platform_anchors": "platform_anchors_m",
             "home_height": "home_height_m", "stroke": "stroke",
             "base_joint_limit": "joint_limits.base_max_deg",
             "platform_joint_limit": "joint_limits.platform_max_deg",
             "platform_inertia": "platform_body.inertia_kg_m2",
             "leg_stiffness": "leg_stiffness_N_m"}


def available_platforms() -> list[str]:
    """Names of the preset platforms."""
    return available(PLATFORMS_DIR)


def load_platform(name_or_path: str | os.PathLike[str]) -> StewartPlatform:
    """Load a preset platform by name (e.g. ``"vibration_simulator"``) or a platform YAML file.

    Raises:
        UnknownRobotError: not a preset name and not a file (lists the presets).
        SpecError: the file is malformed (one line naming file and field).
    """
    path = locate(name_or_path, PLATFORMS_DIR, "platform")
    return parse_platform(read_yaml(path), path.name)


def parse_platform(data: Any, source: str) -> StewartPlatform:
    """Build a platform from parsed YAML ``data``; ``source`` names the file in errors."""
    data = mapping(source, "", data)
    check_keys(source, "", data, _TOP_REQUIRED, _TOP_OPTIONAL)
    base = _anchors(source, "base_anchors_m", data["base_anchors_m"])
    plat = _anchors(source, "platform_anchors_m", data["platform_anchors_m"])
    home = number(source, "home_height_m", data["home_height_m"], exclusive_minimum=0.0)
    if "dimensions_mm" in data:  # provenance only; must still be numbers
        dims = mapping(source, "dimensions_mm", data["dimensions_mm"])
        for key, value in dims.items():
            number(source, f"dimensions_mm.{key}", value)
    kwargs: dict[str, Any] = {
        "name": text(source, "name", data["name"]),
        "description": str(data.get("description", "")),
        "sources": _texts(source, "sources", data.get("sources", [])),
        "assumptions": _texts(source, "assumptions", data.get("assumptions", [])),
    }
    if "stroke" in data:
        kwargs["stroke"] = _stroke(source, data["stroke"], base, plat, home)
    if "joint_limits" in data:
        kwargs.update(_joint_limits(source, data["joint_limits"]))
    if "platform_body" in data:
        body = mapping(source, "platform_body", data["platform_body"])
        check_keys(source, "platform_body", body, ("mass_kg", "com_m", "inertia_kg_m2"),
                   ("assumed",))
        kwargs["platform_mass"] = number(source, "platform_body.mass_kg", body["mass_kg"],
                                         exclusive_minimum=0.0)
        kwargs["platform_com"] = vector(source, "platform_body.com_m", body["com_m"], 3)
        kwargs["platform_inertia"] = inertia(source, "platform_body.inertia_kg_m2",
                                             body["inertia_kg_m2"])
    for key in ("lower_leg", "upper_leg"):
        if key in data:
            kwargs[key] = _leg(source, key, data[key])
    if "friction" in data:
        fric = mapping(source, "friction", data["friction"])
        check_keys(source, "friction", fric, (),
                   ("viscous_N_s_m", "joint_viscous_N_m_s_rad", "assumed"))
        for key, attr in (("viscous_N_s_m", "viscous_friction"),
                          ("joint_viscous_N_m_s_rad", "joint_friction")):
            if key in fric:
                kwargs[attr] = number(source, f"friction.{key}", fric[key], minimum=0.0)
    if "leg_stiffness_N_m" in data:
        kwargs["leg_stiffness"] = _per_leg(source, "leg_stiffness_N_m", data["leg_stiffness_N_m"])
    if "requirements" in data:
        kwargs["requirements"] = parse_requirements(source, data["requirements"])
    try:
        return StewartPlatform(base_anchors=base, platform_anchors=plat, home_height=home,
                               **kwargs)
    except SpecError as err:
        raise SpecError(source, _FIELD_OF.get(err.field, err.field), err.problem) from err


def _anchors(source: str, field: str, value: Any) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 6:
        raise SpecError(source, field, f"expected a list of 6 points [x, y, z], got {value!r}")
    return np.array([vector(source, f"{field}[{i}]", row, 3) for i, row in enumerate(value)])


def _texts(source: str, field: str, value: Any) -> tuple[str, ...]:
    if not isinstance(value, list):
        raise SpecError(source, field, f"expected a list of strings, got {value!r}")
    return tuple(text(source, f"{field}[{i}]", v) for i, v in enumerate(value))


def _per_leg(source: str, field: str, value: Any) -> np.ndarray:
    """A number (all legs) or a list of 6 numbers."""
    if isinstance(value, list):
        return vector(source, field, value, 6)
    return np.full(6, number(source, field, value))


def _stroke(source: str, value: Any, base: np.ndarray, plat: np.ndarray,
            home: float) -> np.ndarray:
    data = mapping(source, "stroke", value)
    keys = ("neutral_length_m", "stroke_m", "min_length_m", "max_length_m", "assumed")
    check_keys(source, "stroke", data, (), keys)
    if "stroke_m" in data:
        if "min_length_m" in data or "max_length_m" in data:
            raise SpecError(source, "stroke", "give stroke_m or min_length_m/max_length_m, "
                            "not both")
        if "neutral_length_m" in data:
            neutral = _per_leg(source, "stroke.neutral_length_m", data["neutral_length_m"])
        else:  # the legs' lengths at home
            neutral = np.linalg.norm(home_leg_vectors(base, plat, home), axis=1)
        half = _per_leg(source, "stroke.stroke_m", data["stroke_m"])
        if np.any(half <= 0):
            raise SpecError(source, "stroke.stroke_m", "must be > 0")
        return StewartPlatform.about_neutral(neutral, half)
    for key in ("min_length_m", "max_length_m"):
        if key not in data:
            raise SpecError(source, f"stroke.{key}",
                            "missing required field (or give stroke_m)")
    return np.stack([_per_leg(source, "stroke.min_length_m", data["min_length_m"]),
                     _per_leg(source, "stroke.max_length_m", data["max_length_m"])])


def _joint_limits(source: str, value: Any) -> dict[str, float]:
    data = mapping(source, "joint_limits", value)
    check_keys(source, "joint_limits", data, (),
               ("base_max_deg", "base_max_rad", "platform_max_deg", "platform_max_rad",
                "assumed"))
    out = {}
    for stem, attr in (("base_max", "base_joint_limit"),
                       ("platform_max", "platform_joint_limit")):
        if f"{stem}_deg" in data or f"{stem}_rad" in data:
            out[attr] = angle(source, "joint_limits", data, stem)
    return out


def _leg(source: str, field: str, value: Any) -> LegBody:
    data = mapping(source, field, value)
    keys = ("mass_kg", "com_from_joint_m", "inertia_transverse_kg_m2", "inertia_axial_kg_m2")
    check_keys(source, field, data, keys, ("assumed",))
    mass, com, it, ia = (number(source, f"{field}.{k}", data[k], minimum=0.0) for k in keys)
    try:
        return LegBody(mass, com, it, ia)
    except SpecError as err:
        key = {"mass": keys[0], "inertia_axial": keys[3]}.get(err.field, err.field)
        raise SpecError(source, f"{field}.{key}", err.problem) from err


def describe(platform: StewartPlatform) -> Mapping[str, Any]:
    """A JSON-ready summary of a platform (SI units): geometry, stroke, limits, provenance."""
    return {
        "name": platform.name,
        "description": platform.description,
        "home_height_m": platform.home_height,
        "base_anchors_m": platform.base_anchors.tolist(),
        "platform_anchors_m": platform.platform_anchors.tolist(),
        "neutral_lengths_m": platform.neutral_lengths.tolist(),
        "stroke_m": None if platform.stroke is None else platform.stroke.tolist(),
        "base_joint_limit_rad": platform.base_joint_limit,
        "platform_joint_limit_rad": platform.platform_joint_limit,
        "has_mass_properties": platform.platform_mass is not None,
        "sources": list(platform.sources),
        "assumptions": list(platform.assumptions),
    }


def platform_spec(platform: StewartPlatform) -> dict[str, Any]:
    """The platform as a platform-file mapping that :func:`parse_platform` reads back.

    Geometry, stroke (as ``min_length_m``/``max_length_m``), joint limits, mass properties,
    friction, leg stiffness and provenance; the requirements are not written (a sheet is
    its own file).
    """
    out: dict[str, Any] = {"name": platform.name}
    if platform.description:
        out["description"] = platform.description
    out["sources"] = list(platform.sources)
    out["assumptions"] = list(platform.assumptions)
    out["home_height_m"] = float(platform.home_height)
    out["base_anchors_m"] = platform.base_anchors.tolist()
    out["platform_anchors_m"] = platform.platform_anchors.tolist()
    if platform.stroke is not None:
        out["stroke"] = {"min_length_m": platform.stroke[0].tolist(),
                         "max_length_m": platform.stroke[1].tolist()}
    _given(out, "joint_limits", base_max_rad=platform.base_joint_limit,
           platform_max_rad=platform.platform_joint_limit)
    if platform.platform_mass is not None:
        com = np.zeros(3) if platform.platform_com is None else platform.platform_com
        tensor = np.zeros((3, 3)) if platform.platform_inertia is None \
            else platform.platform_inertia
        out["platform_body"] = {"mass_kg": float(platform.platform_mass),
                                "com_m": [float(c) for c in com],
                                "inertia_kg_m2": inertia_entries(tensor)}
    for key in ("lower_leg", "upper_leg"):
        leg = getattr(platform, key)
        if leg is not None:
            out[key] = {"mass_kg": leg.mass, "com_from_joint_m": leg.com_from_joint,
                        "inertia_transverse_kg_m2": leg.inertia_transverse,
                        "inertia_axial_kg_m2": leg.inertia_axial}
    _given(out, "friction", viscous_N_s_m=platform.viscous_friction,
           joint_viscous_N_m_s_rad=platform.joint_friction)
    if platform.leg_stiffness is not None:
        out["leg_stiffness_N_m"] = platform.leg_stiffness.tolist()
    return out


def _given(out: dict[str, Any], section: str, **values: float | None) -> None:
    """Put the values that are not None into ``out[section]`` (nothing if none is given)."""
    kept = {key: float(value) for key, value in values.items() if value is not None}
    if kept:
        out[section] = kept
