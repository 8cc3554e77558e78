"""Arm specs: a Denavit–Hartenberg table with link inertials, limits and motor data, from YAML.

The schema is documented in ``docs/arm_spec.md``. Angles in the file carry ``_deg`` or
``_rad``; lengths ``_m``; everything is converted once here to SI and radians.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from dynsim import fields as f
from dynsim._io import atomic_write_text, read_yaml
from dynsim.compile import check_urdf_output, render_xacro
from dynsim.errors import SpecError

CONVENTIONS = ("standard", "modified")
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")
JOINT_TYPES = ("revolute", "prismatic")


@dataclass(frozen=True)
class LinkInertial:
    """Rigid-body inertial of one link, in that link's DH frame.

    Attributes:
        mass: [kg], >= 0.
        com: centre of mass in the link frame [m], shape (3,).
        inertia: inertia tensor about the centre of mass, link-frame axes [kg·m²], (3, 3).
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    def __post_init__(self) -> None:
        f.number("", "mass_kg", self.mass, minimum=0.0)
        if np.shape(self.com) != (3,) or np.shape(self.inertia) != (3, 3):
            raise SpecError("", "link", "com must have shape (3,) and inertia (3, 3)")
        f.check_inertia("", "inertia_kg_m2", np.asarray(self.inertia))


@dataclass(frozen=True)
class MotorData:
    """Drive-train data of one joint, kept apart from the rigid body (motor side).

    Joint-side terms: reflected rotor inertia ``G² Jm``, viscous friction ``G² B`` and
    Coulomb friction ``|G| Tc`` (Tc chosen by the sign of the joint speed).

    Attributes:
        gear_ratio: G, motor speed / joint speed [-] (rad/m for a prismatic joint).
        rotor_inertia: Jm [kg·m²].
        viscous: B at the motor [N·m·s/rad].
        coulomb: (Tc for positive, Tc for negative joint speed) at the motor [N·m]; as in
            Corke's Robotics Toolbox the sign of the joint speed, not of the motor speed,
            picks the value (they differ when G < 0).
    """

    gear_ratio: float = 1.0
    rotor_inertia: float = 0.0
    viscous: float = 0.0
    coulomb: tuple[float, float] = (0.0, 0.0)

    @property
    def armature(self) -> float:
        """Reflected rotor inertia at the joint, ``G² Jm`` [kg·m²]."""
        return self.gear_ratio**2 * self.rotor_inertia


@dataclass(frozen=True)
class JointSpec:
    """One row of the DH table with its limits, link inertial and optional motor.

    Attributes:
        name: joint name.
        kind: ``"revolute"`` or ``"prismatic"``.
        a, d: DH link length and offset [m] (for a prismatic joint ``d`` is the offset added
            to the joint variable).
        alpha, theta: DH twist and joint-angle offset [rad] (for a revolute joint ``theta``
            is the offset added to the joint variable).
        lower, upper: joint range [rad] or [m].
        velocity: speed limit [rad/s] or [m/s].
        effort: torque [N·m] or force [N] limit.
        link: inertial of the link this joint moves.
        motor: drive-train data, or None.
    """

    name: str
    kind: str
    a: float
    alpha: float
    d: float
    theta: float
    lower: float
    upper: float
    velocity: float
    effort: float
    link: LinkInertial
    motor: MotorData | None = None


@dataclass(frozen=True)
class ArmSpec:
    """A serial arm described by a DH table.

    Attributes:
        name: robot name.
        convention: ``"standard"`` (A = Rz θ · Tz d · Tx a · Rx α) or ``"modified"``
            (A = Rx α · Tx a · Rz θ · Tz d).
        joints: the DH rows, base to tip.
        base: transform from the robot's mounting frame to DH frame 0, (4, 4).
        tool: transform from the last DH frame to the tool (flange) frame, (4, 4).
        path: the file the spec was read from, or None.
        description, sources: free text for people; sources are citations.
        rated_payload_kg: manufacturer's rated payload, or None.
        warnings: doubts about the data that every result for this arm must carry.
    """

    name: str
    convention: str
    joints: tuple[JointSpec, ...]
    base: np.ndarray = field(default_factory=lambda: np.eye(4))
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    path: Path | None = None
    description: str = ""
    sources: tuple[str, ...] = ()
    rated_payload_kg: float | None = None
    warnings: tuple[str, ...] = ()

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.joints)


_TOP_REQUIRED = ("name", "convention", "joints")
_TOP_OPTIONAL = ("description", "sources", "base", "tool", "rated_payload_kg", "assumptions",
                 "warnings")
_JOINT_REQUIRED = ("type", "a_m", "d_m", "limits", "link")
_JOINT_OPTIONAL = ("name", "alpha_deg", "alpha_rad", "theta_deg", "theta_rad", "motor", "note")
_LINK_REQUIRED = ("mass_kg", "com_m", "inertia_kg_m2")
#: ``collision_radius_m``: radius of the capsules drawn along the row's DH segments (read by
#: ``dh_arm.urdf.xacro``, which holds the default; 0 draws none).
_LINK_OPTIONAL = ("collision_radius_m",)
_LIMITS = {
    "revolute": (("lower_deg", "upper_deg", "velocity_deg_s", "effort_N_m"),
                 ("lower_rad", "upper_rad", "velocity_rad_s")),
    "prismatic": (("lower_m", "upper_m", "velocity_m_s", "effort_N"), ()),
}
_MOTOR_OPTIONAL = ("gear_ratio", "rotor_inertia_kg_m2", "viscous_N_m_s_rad", "coulomb_N_m", "note")


def load_arm_spec(path: str | Path) -> ArmSpec:
    """Read and validate an arm spec YAML file.

    Raises:
        SpecError: one line naming the file, the field and what was expected.
    """
    path = Path(path)
    return parse_arm_spec(read_yaml(path), source=str(path), path=path)


def parse_arm_spec(data: Any, source: str = "<arm spec>", path: Path | None = None) -> ArmSpec:
    """Validate an arm spec already parsed from YAML (a mapping) and build the ArmSpec."""
    data = f.mapping(source, "", data)
    f.check_keys(source, "", data, _TOP_REQUIRED, _TOP_OPTIONAL)
    convention = data["convention"]
    if convention not in CONVENTIONS:
        raise SpecError(source, "convention", f"expected one of {CONVENTIONS}, got {convention!r}")
    rows = data["joints"]
    if not isinstance(rows, list) or not rows:
        raise SpecError(source, "joints", "expected a non-empty list of joints")
    joints = tuple(_joint(source, f"joints[{i}]", row, i) for i, row in enumerate(rows))
    names = [j.name for j in joints]
    if len(set(names)) != len(names):
        raise SpecError(source, "joints", f"joint names must be unique, got {names}")
    reserved = {"base_joint", "tool_joint"} | {f"{n}_dh" for n in names}
    for i, name in enumerate(names):
        if name in reserved or not _NAME.fullmatch(name):
            raise SpecError(source, f"joints[{i}].name", f"{name!r} is reserved or not a plain "
                            "name (letters, digits, _ . -; the URDF adds <name>_dh, base_joint "
                            "and tool_joint)")
    if not _NAME.fullmatch(str(data["name"])):
        raise SpecError(source, "name", f"expected a plain name (letters, digits, _ . -, not "
                        f"starting with a dot), got {data['name']!r}")
    tool = f.placement(source, "tool", data.get("tool"))
    if (all(j.kind == "revolute" and j.a == 0.0 and j.d == 0.0 for j in joints)
            and not np.any(tool[:3, 3])):
        raise SpecError(source, "joints", "every a_m and d_m is 0 and the tool has no offset: "
                        "the arm has no length; expected a non-zero a_m or d_m, or "
                        "tool.position_m")
    sources = data.get("sources", ())
    if isinstance(sources, str):
        sources = (sources,)
    payload = data.get("rated_payload_kg")
    return ArmSpec(
        name=f.text(source, "name", data["name"]),
        convention=convention,
        joints=joints,
        base=f.placement(source, "base", data.get("base")),
        tool=tool,
        path=path,
        description=str(data.get("description", "")),
        sources=tuple(str(s) for s in sources),
        rated_payload_kg=None if payload is None else f.number(
            source, "rated_payload_kg", payload, minimum=0.0),
        warnings=tuple(f.text(source, f"warnings[{i}]", w)
                       for i, w in enumerate(_list(source, "warnings", data.get("warnings", [])))),
    )


def _list(source: str, field: str, value: Any) -> list:
    if not isinstance(value, list):
        raise SpecError(source, field, f"expected a list, got {value!r}")
    return value


def _joint(source: str, at: str, row: Any, index: int) -> JointSpec:
    row = f.mapping(source, at, row)
    f.check_keys(source, at, row, _JOINT_REQUIRED, _JOINT_OPTIONAL)
    kind = row["type"]
    if kind not in JOINT_TYPES:
        raise SpecError(source, f"{at}.type", f"expected one of {JOINT_TYPES}, got {kind!r}")
    lower, upper, velocity, effort = _limits(source, f"{at}.limits", row["limits"], kind)
    return JointSpec(
        name=f.text(source, f"{at}.name", row.get("name", f"joint{index + 1}")),
        kind=kind,
        a=f.number(source, f"{at}.a_m", row["a_m"]),
        alpha=f.angle(source, at, row, "alpha", default=0.0),
        d=f.number(source, f"{at}.d_m", row["d_m"]),
        theta=f.angle(source, at, row, "theta", default=0.0),
        lower=lower,
        upper=upper,
        velocity=velocity,
        effort=effort,
        link=_link(source, f"{at}.link", row["link"]),
        motor=None if row.get("motor") is None else _motor(source, f"{at}.motor", row["motor"]),
    )


def _limits(source: str, at: str, value: Any, kind: str) -> tuple[float, float, float, float]:
    data = f.mapping(source, at, value)
    main, alt = _LIMITS[kind]
    if kind == "revolute":
        f.check_keys(source, at, data, ("effort_N_m",), main[:3] + alt)
        lower = f.angle(source, at, data, "lower")
        upper = f.angle(source, at, data, "upper")
        velocity = _speed(source, at, data)
        effort = f.number(source, f"{at}.effort_N_m", data["effort_N_m"], exclusive_minimum=0.0)
    else:
        f.check_keys(source, at, data, main)
        lower = f.number(source, f"{at}.lower_m", data["lower_m"])
        upper = f.number(source, f"{at}.upper_m", data["upper_m"])
        velocity = f.number(source, f"{at}.velocity_m_s", data["velocity_m_s"],
                            exclusive_minimum=0.0)
        effort = f.number(source, f"{at}.effort_N", data["effort_N"], exclusive_minimum=0.0)
    if not lower < upper:
        lo, hi = (next(k for k in (f"{end}_deg", f"{end}_rad", f"{end}_m") if k in data)
                  for end in ("lower", "upper"))
        raise SpecError(source, at, f"lower limit must be below upper, got {lo} {data[lo]:g} "
                        f">= {hi} {data[hi]:g}")
    return lower, upper, velocity, effort


def _speed(source: str, at: str, data: Any) -> float:
    keys = [k for k in ("velocity_deg_s", "velocity_rad_s") if k in data]
    if len(keys) != 1:
        raise SpecError(source, f"{at}.velocity_deg_s",
                        "give exactly one of velocity_deg_s or velocity_rad_s")
    scale = math.pi / 180.0 if keys[0] == "velocity_deg_s" else 1.0
    return f.number(source, f"{at}.{keys[0]}", data[keys[0]], exclusive_minimum=0.0) * scale


def _link(source: str, at: str, value: Any) -> LinkInertial:
    data = f.mapping(source, at, value)
    f.check_keys(source, at, data, _LINK_REQUIRED, _LINK_OPTIONAL)
    if "collision_radius_m" in data:
        f.number(source, f"{at}.collision_radius_m", data["collision_radius_m"], minimum=0.0)
    return LinkInertial(
        mass=f.number(source, f"{at}.mass_kg", data["mass_kg"], minimum=0.0),
        com=f.vector(source, f"{at}.com_m", data["com_m"], 3),
        inertia=f.inertia(source, f"{at}.inertia_kg_m2", data["inertia_kg_m2"]),
    )


def _motor(source: str, at: str, value: Any) -> MotorData:
    data = f.mapping(source, at, value)
    f.check_keys(source, at, data, (), _MOTOR_OPTIONAL)
    coulomb = data.get("coulomb_N_m", [0.0, 0.0])
    if isinstance(coulomb, (int, float)) and not isinstance(coulomb, bool):
        coulomb = [coulomb, -coulomb]
    pos, neg = f.vector(source, f"{at}.coulomb_N_m", coulomb, 2)
    if pos < 0 or neg > 0:
        raise SpecError(source, f"{at}.coulomb_N_m",
                        "expected [Tc for positive speed >= 0, Tc for negative speed <= 0]")
    gear_ratio = f.number(source, f"{at}.gear_ratio", data.get("gear_ratio", 1.0))
    if gear_ratio == 0.0:
        raise SpecError(source, f"{at}.gear_ratio", "must be non-zero (motor speed / joint "
                        "speed; negative for a reversed drive)")
    return MotorData(
        gear_ratio=gear_ratio,
        rotor_inertia=f.number(source, f"{at}.rotor_inertia_kg_m2",
                               data.get("rotor_inertia_kg_m2", 0.0), minimum=0.0),
        viscous=f.number(source, f"{at}.viscous_N_m_s_rad", data.get("viscous_N_m_s_rad", 0.0),
                         minimum=0.0),
        coulomb=(float(pos), float(neg)),
    )


def compile_arm(spec_path: str | Path, output: str | Path | None = None,
                force: bool = False) -> Path:
    """Validate an arm spec and compile it to URDF with ``dh_arm.urdf.xacro`` (cached).

    Args:
        spec_path: the arm ``.yaml``.
        output: optional path to also write the URDF to (atomically).
        force: overwrite ``output`` even if it is not a URDF dynsim wrote.

    Returns:
        The URDF path (``output`` if given, else the cached file).

    Raises:
        DynsimError: ``output`` exists and is not an unedited dynsim URDF (without
            ``force``), or cannot be written.
    """
    if output is not None:
        check_urdf_output(output, force)
    spec = load_arm_spec(spec_path)
    cached = render_xacro("dh_arm.urdf.xacro", spec_path, spec.name)
    if output is None:
        return cached
    return atomic_write_text(output, cached.read_text(encoding="utf-8"))
