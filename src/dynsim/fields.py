"""Field readers and value checks (bottom layer): strict keys, finite numbers, units in key names.

Every reader takes the ``source`` (file name) and a dotted ``field`` path so that an error
names both, e.g. ``puma560.yaml: joints[2].link.mass_kg: must be >= 0, got -1``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from dynsim.errors import ShapeError, SpecError
from dynsim.rigid import INERTIA_KEYS, check_inertia, inertia_from_entries
from dynsim.spatial import is_rigid, pose_to_matrix

#: Unit suffixes of an angle and their factor to [rad] (``lower_deg``, ``rpy_rad``).
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
#: Unit suffixes of an angular speed and their factor to [rad/s] (``velocity_deg_s``).
SPEED_UNITS = {"deg_s": math.pi / 180.0, "rad_s": 1.0}
#: Unit suffixes of an angular acceleration and their factor to [rad/s²].
ACCEL_UNITS = {"deg_s2": math.pi / 180.0, "rad_s2": 1.0}


def mapping(source: str, field: str, value: Any) -> Mapping[str, Any]:
    """``value`` as a mapping, or a SpecError."""
    if not isinstance(value, Mapping):
        raise SpecError(source, field, f"expected a mapping, got {type(value).__name__}")
    return value


def check_keys(
    source: str,
    field: str,
    data: Mapping[str, Any],
    required: Iterable[str] = (),
    optional: Iterable[str] = (),
) -> None:
    """Reject unknown keys (e.g. a key without its unit suffix), then missing required keys.

    Every missing key is named in one message, so a file is fixed in one pass.
    """
    required, optional = list(required), list(optional)
    allowed = set(required) | set(optional)
    for key in data:
        if key not in allowed:
            hint = [k for k in sorted(allowed) if k.split("_")[0] == str(key).split("_")[0]]
            expected = f" (did you mean {' or '.join(hint)}?)" if hint else ""
            raise SpecError(
                source, _join(field, str(key)),
                f"unknown field{expected}; allowed: {', '.join(sorted(allowed))}",
            )
    missing = [key for key in required if key not in data]
    if missing:
        more = f", and so are {', '.join(missing[1:])}" if missing[1:] else ""
        raise SpecError(source, _join(field, missing[0]), f"missing required field{more}")


def number(
    source: str,
    field: str,
    value: Any,
    *,
    minimum: float | None = None,
    exclusive_minimum: float | None = None,
) -> float:
    """A finite real number, optionally bounded below."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = ""
        if isinstance(value, str):
            try:
                float(value)
                hint = (" (YAML reads a number like 1e-3 or 1.0e300 as text: write the "
                        "mantissa with a dot and the exponent with a sign, 1.0e-3, 1.0e+300)")
            except ValueError:
                pass
        raise SpecError(source, field, f"expected a number, got {value!r}{hint}")
    x = float(value)
    if not math.isfinite(x):
        raise SpecError(source, field, f"expected a finite number, got {value!r}")
    if minimum is not None and x < minimum:
        raise SpecError(source, field, f"must be >= {minimum:g}, got {x:g}")
    if exclusive_minimum is not None and x <= exclusive_minimum:
        raise SpecError(source, field, f"must be > {exclusive_minimum:g}, got {x:g}")
    return x


def vector(source: str, field: str, value: Any, length: int | None, *,
           exclusive_minimum: float | None = None) -> np.ndarray:
    """A list of ``length`` finite numbers (any non-empty list if None) as a float array."""
    if not isinstance(value, (list, tuple)) or not value or length not in (None, len(value)):
        size = "" if length is None else f"{length} "
        raise SpecError(source, field, f"expected a list of {size}numbers, got {value!r}")
    return np.array([number(source, f"{field}[{i}]", v, exclusive_minimum=exclusive_minimum)
                     for i, v in enumerate(value)])


def _unit_key(source: str, field: str, data: Mapping[str, Any], stem: str,
              units: Mapping[str, float]) -> str | None:
    """The one of ``<stem>_<unit>`` (unit in ``units``) present in ``data``, or None."""
    keys = [f"{stem}_{u}" for u in units if f"{stem}_{u}" in data]
    if len(keys) > 1:
        raise SpecError(source, _join(field, stem), f"give one of {' or '.join(keys)}, not both")
    return keys[0] if keys else None


def angle(source: str, field: str, data: Mapping[str, Any], stem: str,
          default: float | None = None, *, units: Mapping[str, float] = ANGLE_UNITS,
          positive: bool = False) -> float:
    """Read ``<stem>_deg`` or ``<stem>_rad`` (or another of ``units``) from ``data`` in SI.

    Exactly one may be given. ``units`` maps the allowed suffixes to their SI factor
    (:data:`SPEED_UNITS` reads ``<stem>_deg_s`` or ``<stem>_rad_s`` as [rad/s]);
    ``positive`` requires a value > 0.
    """
    key = _unit_key(source, field, data, stem, units)
    if key is None:
        if default is None:
            names = " or ".join(f"{stem}_{u}" for u in units)
            raise SpecError(source, _join(field, f"{stem}_{next(iter(units))}"),
                            f"missing required field ({names})")
        return default
    value = number(source, _join(field, key), data[key],
                   exclusive_minimum=0.0 if positive else None)
    return value * units[key[len(stem) + 1:]]


def angle_vector(source: str, field: str, data: Mapping[str, Any], stem: str,
                 length: int | None, default: np.ndarray | None = None, *,
                 units: Mapping[str, float] = ANGLE_UNITS,
                 exclusive_minimum: float | None = None) -> np.ndarray:
    """Read a list ``<stem>_deg`` or ``<stem>_rad`` (or another of ``units``) in SI units.

    As :func:`angle`; ``length`` None accepts any non-empty list.
    """
    key = _unit_key(source, field, data, stem, units)
    if key is None:
        if default is None:
            raise SpecError(source, _join(field, f"{stem}_{next(iter(units))}"),
                            "missing required field")
        return np.array(default, dtype=float)
    values = vector(source, _join(field, key), data[key], length,
                    exclusive_minimum=exclusive_minimum)
    return values * units[key[len(stem) + 1:]]


def placement(source: str, field: str, value: Any) -> np.ndarray:
    """``{position_m: [x, y, z], rpy_deg|rpy_rad: [r, p, y]}`` -> (4, 4) transform."""
    if value is None:
        return np.eye(4)
    data = mapping(source, field, value)
    check_keys(source, field, data, optional=("position_m", "rpy_deg", "rpy_rad"))
    pos = vector(source, _join(field, "position_m"), data.get("position_m", [0, 0, 0]), 3)
    rpy = angle_vector(source, field, data, "rpy", 3, default=np.zeros(3))
    return pose_to_matrix(pos, rpy)


def text(source: str, field: str, value: Any) -> str:
    """A non-empty string."""
    if not isinstance(value, str) or not value.strip():
        raise SpecError(source, field, f"expected a non-empty string, got {value!r}")
    return value


def _join(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


def inertia(source: str, field: str, value: Any) -> np.ndarray:
    """An inertia tensor about the centre of mass [kg·m²], URDF keys ``ixx ixy ixz iyy iyz izz``.

    Checks that it is physically realisable: principal moments >= 0 and each at most the
    sum of the other two (triangle inequality), to a relative tolerance of 1e-9.

    Returns:
        The symmetric (3, 3) tensor.
    """
    data = mapping(source, field, value)
    check_keys(source, field, data, required=INERTIA_KEYS)
    v = {k: number(source, _join(field, k), data[k]) for k in INERTIA_KEYS}
    tensor = inertia_from_entries(**v)
    check_inertia(source, field, tensor)
    return tensor


# -- checks of values passed from Python (ShapeError: no file to name) -------------------------
def frozen_array(owner: str, name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """``value`` as a read-only float array of ``shape`` with finite entries, or a SpecError."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise SpecError(owner, name, f"expected numbers of shape {shape}") from err
    if arr.shape != shape:
        raise SpecError(owner, name, f"expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise SpecError(owner, name, "expected finite numbers")
    arr.setflags(write=False)
    return arr


def rigid_pose(name: str, pose: Any) -> np.ndarray:
    """``pose`` as a read-only (4, 4) float array, or ShapeError if it is not a rigid transform."""
    try:
        p = np.array(pose, dtype=float)
    except (TypeError, ValueError) as err:
        raise ShapeError(f"{name}: expected a finite rigid (4, 4) transform") from err
    if p.shape != (4, 4) or not is_rigid(p):
        raise ShapeError(f"{name}: expected a finite rigid (4, 4) transform "
                         f"(orthonormal rotation, det +1), got shape {p.shape}")
    p.setflags(write=False)
    return p


def spec_pose(source: str, field: str, pose: Any) -> np.ndarray:
    """``pose`` if it is a finite rigid (4, 4) transform, else SpecError naming the field."""
    try:
        return rigid_pose(field, pose)
    except ShapeError as err:
        raise SpecError(source, field, "expected a finite rigid (4, 4) transform") from err


def gravity(value: Any) -> np.ndarray:
    """Gravity [m/s²] as a (3,) float array, or ShapeError."""
    g = np.asarray(value, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise ShapeError(f"gravity: expected 3 finite numbers [m/s²], got {np.ravel(g).tolist()}")
    return g


def batch(value: Any, width: int, name: str) -> tuple[np.ndarray, bool]:
    """Check ``value`` is (width,) or (T, width) and finite; return it as (T, width) and a flag.

    Raises:
        ShapeError: wrong shape or non-finite entries.
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != width:
        raise ShapeError(f"{name}: expected shape ({width},) or (T, {width}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name}: expected finite numbers")
    return arr.reshape(-1, width), arr.ndim == 1
