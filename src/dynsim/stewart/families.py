"""Design families: a platform built from a handful of design variables.

Each family maps named variables (units in the names: ``_m``, ``_deg``) to a
:class:`StewartPlatform`; everything the variables do not set — platform body, leg bodies,
friction, leg stiffness — comes from a *template* platform (by default the vibration
simulator, i.e. the same plate and the same actuators).

* ``hexapod``: the symmetric 6-6 Gough–Stewart platform of the MathWorks demo
  (``robots/platforms/symmetric_hexapod.yaml``): base joints on a circle of radius
  ``base_radius_m`` at ``120° k ∓ base_half_angle_deg``, platform joints on
  ``platform_radius_m`` at ``120° k + 60° ∓ platform_half_angle_deg``, each base pair
  spreading to two neighbouring platform pairs; ``home_height_m``; stroke ± ``stroke_m``
  about the home lengths; both joints' cones ``cone_deg``.
* ``orthogonal``: the seed's layout (``robots/platforms/vibration_simulator.yaml``, Table 2):
  three vertical legs on a circle of radius ``a3_m`` (base joints on pedestals ``a4_m``
  high), two x legs ``±a2_m`` apart in y from a side frame at ``a7_m`` to platform joints at
  ``a5_m``, one y leg from ``a9_m`` to ``a6_m``; home height ``a8_m``; ``stroke_m``,
  ``cone_deg`` (by default fixed at Table 1's ±135 mm and the simulator's assumed 30°, so
  that the search varies Table 2's dimensions). (``a1`` is the plate's half width, a
  property of the template's plate.)

A variable whose default bounds are equal is fixed unless the caller widens them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from dynsim.errors import DynsimError
from dynsim.spatial import Array
from dynsim.stewart.geometry import StewartPlatform


@dataclass(frozen=True)
class Variable:
    """A design variable: its name (unit in the name), default bounds and factor to SI.

    Attributes:
        name: e.g. ``base_radius_m`` or ``cone_deg``.
        lower, upper: default bounds, in the unit of the name.
        scale: factor from the name's unit to SI (π/180 for ``_deg``).
    """

    name: str
    lower: float
    upper: float
    scale: float = 1.0


@dataclass(frozen=True)
class Family:
    """A design family: its variables and the function that builds a platform from them."""

    name: str
    description: str
    variables: tuple[Variable, ...]
    geometry: Callable[[Mapping[str, float]], dict]

    @property
    def names(self) -> tuple[str, ...]:
        """Variable names, in order."""
        return tuple(v.name for v in self.variables)

    def build(self, values: Mapping[str, float], template: StewartPlatform,
              name: str | None = None) -> StewartPlatform:
        """The platform for ``values`` (units of the names), with the template's bodies.

        Raises:
            DynsimError: a variable is missing or unknown.
            SpecError: the geometry is invalid (coincident joints, stroke beyond the legs).
        """
        missing = set(self.names) - set(values)
        extra = set(values) - set(self.names)
        if missing or extra:
            raise DynsimError(f"{self.name}: variables must be {', '.join(self.names)}; "
                              f"missing {sorted(missing)}, unknown {sorted(extra)}")
        si = {v.name: float(values[v.name]) * v.scale for v in self.variables}
        geo = self.geometry(si)
        neutral = np.linalg.norm(geo["platform_anchors"] + [0.0, 0.0, geo["home_height"]]
                                 - geo["base_anchors"], axis=1)
        text = ", ".join(f"{k} = {float(values[k]):.6g}" for k in self.names)
        return dataclasses.replace(
            template, base_anchors=geo["base_anchors"],
            platform_anchors=geo["platform_anchors"], home_height=geo["home_height"],
            stroke=StewartPlatform.about_neutral(neutral, si["stroke_m"]),
            base_joint_limit=si["cone_deg"], platform_joint_limit=si["cone_deg"],
            name=name or f"{self.name}_design", requirements=None,
            description=f"{self.description} ({text})",
            sources=(f"dynsim design family '{self.name}': {text}",),
            assumptions=(f"platform body, leg bodies, friction and leg stiffness are those of "
                         f"the template platform '{template.name}', with the assumptions its "
                         "file states about them",))


def _circle(radius: float, angles: Array) -> Array:
    """Points at ``angles`` [rad] on a circle of ``radius`` [m] in the plane z = 0, (N, 3)."""
    a = np.asarray(angles, dtype=float)
    return np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros_like(a)], axis=1)


def _hexapod(v: Mapping[str, float]) -> dict:
    k = np.repeat(np.radians([0.0, 120.0, 240.0]), 2)
    sign = np.tile([-1.0, 1.0], 3)
    base = _circle(v["base_radius_m"], k + sign * v["base_half_angle_deg"])
    top = _circle(v["platform_radius_m"], k + np.pi / 3 + sign * v["platform_half_angle_deg"])
    return {"base_anchors": base, "platform_anchors": np.roll(top, 1, axis=0),
            "home_height": v["home_height_m"]}


def _orthogonal(v: Mapping[str, float]) -> dict:
    tri = _circle(v["a3_m"], np.radians([0.0, 120.0, 240.0]))
    a2, a8 = v["a2_m"], v["a8_m"]
    base = np.vstack([tri + [0.0, 0.0, v["a4_m"]],
                      [[v["a7_m"], a2, a8], [v["a7_m"], -a2, a8], [0.0, v["a9_m"], a8]]])
    plat = np.vstack([tri, [[v["a5_m"], a2, 0.0], [v["a5_m"], -a2, 0.0], [0.0, v["a6_m"], 0.0]]])
    return {"base_anchors": base, "platform_anchors": plat, "home_height": a8}


_DEG = np.pi / 180.0

FAMILIES = {
    "hexapod": Family(
        "hexapod", "symmetric 6-6 hexapod",
        (Variable("base_radius_m", 0.6, 1.6), Variable("platform_radius_m", 0.3, 0.9),
         Variable("base_half_angle_deg", 3.0, 25.0, _DEG),
         Variable("platform_half_angle_deg", 3.0, 25.0, _DEG),
         Variable("home_height_m", 0.8, 2.0), Variable("stroke_m", 0.05, 0.135),
         Variable("cone_deg", 15.0, 45.0, _DEG)),
        _hexapod),
    "orthogonal": Family(
        "orthogonal", "orthogonal six-actuator layout of seed paper 2 (Table 2's a2-a9)",
        (Variable("a2_m", 0.15, 0.45), Variable("a3_m", 0.3, 0.6),
         Variable("a4_m", 0.1, 0.4), Variable("a5_m", 0.5, 0.9),
         Variable("a6_m", 0.5, 0.9), Variable("a7_m", 1.7, 2.6),
         Variable("a8_m", 1.3, 2.0), Variable("a9_m", 1.7, 2.6),
         Variable("stroke_m", 0.135, 0.135), Variable("cone_deg", 30.0, 30.0, _DEG)),
        _orthogonal),
}


def family(name: str) -> Family:
    """The family called ``name``; DynsimError listing the families otherwise."""
    if name not in FAMILIES:
        raise DynsimError(f"unknown design family {name!r}; available: {', '.join(FAMILIES)}")
    return FAMILIES[name]
