"""Task files: the working conditions a robot is ranked for (waypoints, speeds, payload).

Schema (units in the key names; ``?`` marks optional keys, with their defaults)::

    name: pick-and-place
    description?: ""
    waypoints:                        # >= 2 poses in the work-cell frame, visited in order:
      - {position_m: [x, y, z], rpy_deg|rpy_rad: [r, p, y], dwell_s?: <task dwell_s>}
                                      # flange poses, or TCP poses when ``tool`` is given
    tool?: {position_m: [0, 0, 0], rpy_deg: [0, 0, 0]}   # the TCP in the flange frame
    speed_m_s: 0.5                    # cruise speed of the tool origin along each segment
    accel_m_s2: 2.0
    angular_speed_deg_s|_rad_s?: 180  # cruise limit on the tool's angular speed
    angular_accel_deg_s2|_rad_s2?: 720
    profile?: trapezoidal             # or quintic
    dwell_s?: 0                       # pause after arriving at each waypoint
    payload_kg?: 0                    # with payload_com_m? [0, 0, 0] in the flange frame and
    payload_inertia_kg_m2?: {ixx: 0, ixy: 0, ixz: 0, iyy: 0, iyz: 0, izz: 0}   # about the COM
    sample_period_s?: 0.005
    base?: {position_m: [0, 0, 0], rpy_deg: [0, 0, 0]}   # robot base in the cell
    bases?: {<robot name>: {position_m: ..., rpy_deg: ...}}   # per-robot base override
    placement?:                       # region searched for the best base (offsets from the
      x_m: [-0.2, 0.2]                # robot's base pose, cell frame; each key optional,
      y_m: [-0.2, 0.2]                # default [0, 0]: no change)
      z_m: [0.0, 0.0]
      yaw_deg|yaw_rad: [-90, 90]      # about the vertical through the base origin
    placements?: {<robot name>: {x_m: ..., ...} | null}   # per-robot region replacing
                                      # ``placement`` (null: that robot's base is fixed)
    cycles?: 1
    obstacles?:                       # fixed bodies of the cell, checked along the path
      - {name: pallet, box_m: [sx, sy, sz], position_m: [x, y, z], rpy_deg?: [r, p, y]}
                                      # a box: its edge lengths and its centre's pose
      - {name: floor, plane_z_m: -0.4}   # the half-space below z (a cell-frame height)

A task file whose waypoints are all the same pose (no motion) is refused. The path
starts at rest at the first waypoint, so a ``dwell_s`` given on it is refused
unless later cycles arrive there again; a ``dwell_s`` given on a waypoint equal to the one
before it (where the tool never arrives) is refused too: no dwell is silently dropped.
A ``bases`` or ``placements`` key must name a candidate robot (checked by
:meth:`Task.check_bases`).

With a ``tool`` every candidate drives the TCP (the point ``tool`` in its flange frame)
along the straight lines between the waypoints; its flange goes to ``T_tcp · tool⁻¹``
(:mod:`dynsim.motion.cartesian`). The tool has no mass of its own and no collision body:
add its mass to the payload (``payload_com_m`` and the inertia are in the flange frame).

Bundled tasks live in ``dynsim/robots/tasks/<name>.yaml``; ``docs/task.md`` describes every
field for users.
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numpy as np

from dynsim._io import read_yaml
from dynsim.data import TASKS_DIR, available, locate
from dynsim.errors import SpecError
from dynsim.fields import (
    ACCEL_UNITS,
    SPEED_UNITS,
    angle,
    angle_vector,
    check_keys,
    inertia,
    mapping,
    number,
    placement,
    spec_pose,
    text,
    vector,
)
from dynsim.spatial import Array, matrix_to_rpy, pose_to_matrix, rotation_error

#: Velocity distributions a task may ask for (implemented in :mod:`dynsim.motion.profiles`).
PROFILE_KINDS = ("trapezoidal", "quintic")

DEFAULT_ANGULAR_SPEED = math.radians(180.0)  # [rad/s]
DEFAULT_ANGULAR_ACCEL = math.radians(720.0)  # [rad/s²]
DEFAULT_SAMPLE_PERIOD = 0.005  # [s]

#: Poses closer than this in position [m] and in rotation [rad] are the same pose (the
#: segment between them takes no time, as in :mod:`dynsim.motion.cartesian`).
SAME_POSE_TOLERANCE = 1e-12

_REQUIRED = ("name", "waypoints", "speed_m_s", "accel_m_s2")
_OPTIONAL = ("description", "angular_speed_deg_s", "angular_speed_rad_s",
             "angular_accel_deg_s2", "angular_accel_rad_s2", "profile", "dwell_s",
             "payload_kg", "payload_com_m", "payload_inertia_kg_m2", "sample_period_s",
             "base", "bases", "cycles", "limit_margin", "obstacles", "placement",
             "placements", "tool")

#: Kinds of obstacle a task may declare: a box, or the half-space below a height.
OBSTACLE_KINDS = ("box", "halfspace")


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A fixed body of the work cell.

    Attributes:
        name: unique name, used in collision reasons.
        kind: ``"box"`` or ``"halfspace"`` (everything below the height ``pose[2, 3]``).
        size: box edge lengths [m], (3,); zeros for a half-space.
        pose: the box centre's pose, or the plane's (identity rotation, origin at the
            height), in the cell frame, (4, 4).
    """

    name: str
    kind: str
    size: Array
    pose: Array

    def __post_init__(self) -> None:
        where = f"obstacles.{self.name}"
        text("", "obstacles.name", self.name)
        if self.kind not in OBSTACLE_KINDS:
            raise SpecError("", where, f"unknown kind {self.kind!r}; available: "
                            f"{', '.join(OBSTACLE_KINDS)}")
        size = _frozen(self.size)
        if size.shape != (3,) or not np.all(np.isfinite(size)) or (
                self.kind == "box" and not np.all(size > 0)):
            raise SpecError("", f"{where}.box_m", f"expected 3 finite sizes > 0, got {size}")
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "pose", _frozen(spec_pose("", where, self.pose)))

    @property
    def height(self) -> float:
        """Height of a half-space's boundary plane in the cell frame [m]."""
        return float(self.pose[2, 3])

#: Every top-level field a task file may hold.
TASK_FIELDS = _REQUIRED + _OPTIONAL

#: Keys of a placement region and the unit factor of each to SI ([m] or [rad]).
_REGION_KEYS = {"x_m": 1.0, "y_m": 1.0, "z_m": 1.0, "yaw_deg": math.pi / 180.0,
                "yaw_rad": 1.0}


@dataclass(frozen=True)
class PlacementRegion:
    """Where a robot's base may go: offsets from its base pose, searched for the best one.

    Each attribute is an interval ``(low, high)``; ``low == high`` fixes that coordinate.
    The base pose at offset ``(dx, dy, dz, ψ)`` is the nominal base translated by
    ``(dx, dy, dz)`` in the cell frame and turned by ψ about the cell's vertical through
    its origin (see :meth:`base`).

    Attributes:
        x, y, z: translation ranges in the cell frame [m].
        yaw: rotation range about the vertical [rad], at most one turn wide.
    """

    x: tuple[float, float] = (0.0, 0.0)
    y: tuple[float, float] = (0.0, 0.0)
    z: tuple[float, float] = (0.0, 0.0)
    yaw: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for key in ("x", "y", "z", "yaw"):
            lo, hi = (float(v) for v in getattr(self, key))
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise SpecError("", f"placement.{key}", f"expected [low, high] with finite "
                                f"low <= high, got {[lo, hi]}")
            object.__setattr__(self, key, (lo, hi))
        if self.yaw[1] - self.yaw[0] > 2 * math.pi + 1e-12:
            raise SpecError("", "placement.yaw", "the yaw range is wider than one turn")

    @property
    def low(self) -> Array:
        """Lower corner ``[x, y, z, yaw]`` [m, m, m, rad], (4,)."""
        return np.array([self.x[0], self.y[0], self.z[0], self.yaw[0]])

    @property
    def high(self) -> Array:
        """Upper corner ``[x, y, z, yaw]`` [m, m, m, rad], (4,)."""
        return np.array([self.x[1], self.y[1], self.z[1], self.yaw[1]])

    @property
    def free(self) -> np.ndarray:
        """True for the coordinates the region lets vary, (4,)."""
        return self.high > self.low

    def contains(self, offset: np.ndarray, tol: float = 1e-12) -> bool:
        """Whether the offset ``[dx, dy, dz, ψ]`` (4,) lies in the region."""
        offset = np.asarray(offset, float)
        return bool(np.all(offset >= self.low - tol) and np.all(offset <= self.high + tol))

    def base(self, nominal: Array, offset: np.ndarray) -> Array:
        """Base pose(s) (..., 4, 4) at offset(s) ``[dx, dy, dz, ψ]`` (..., 4) from ``nominal``."""
        offset = np.asarray(offset, float)
        c, s = np.cos(offset[..., 3]), np.sin(offset[..., 3])
        turn = np.zeros(offset.shape[:-1] + (3, 3))
        turn[..., 0, 0], turn[..., 0, 1], turn[..., 1, 0], turn[..., 1, 1] = c, -s, s, c
        turn[..., 2, 2] = 1.0
        out = np.zeros(offset.shape[:-1] + (4, 4))
        out[..., :3, :3] = turn @ nominal[:3, :3]
        out[..., :3, 3] = nominal[:3, 3] + offset[..., :3]
        out[..., 3, 3] = 1.0
        return out

    def describe(self) -> str:
        """The region in words, e.g. ``x ∈ [-0.2, 0.2] m, y ∈ [-0.2, 0.2] m, yaw ∈ [-90, 90]°``."""
        parts = [f"{k} ∈ [{lo:.3g}, {hi:.3g}] m" for k, (lo, hi) in
                 (("x", self.x), ("y", self.y), ("z", self.z)) if hi > lo]
        if self.yaw[1] > self.yaw[0]:
            lo, hi = np.degrees(self.yaw)
            parts.append(f"yaw ∈ [{lo:.3g}, {hi:.3g}]°")
        return ", ".join(parts) or "the base pose only"

    def to_dict(self) -> dict:
        """The region as written in a task file (``x_m``, ``y_m``, ``z_m``, ``yaw_deg``)."""
        return {"x_m": list(self.x), "y_m": list(self.y), "z_m": list(self.z),
                "yaw_deg": [math.degrees(v) for v in self.yaw]}


@dataclass(frozen=True, eq=False)
class Task:
    """A job: tool waypoints in the work-cell frame and the conditions to move through them.

    Attributes:
        name: task name.
        waypoints: TCP poses in the cell frame, shape (K, 4, 4), K >= 2 (flange poses when
            ``tool`` is the identity).
        speed: cruise speed of the TCP [m/s].
        accel: acceleration limit of the TCP [m/s²].
        angular_speed: cruise limit on the tool's angular speed [rad/s].
        angular_accel: limit on the tool's angular acceleration along the path [rad/s²].
        profile: velocity distribution, one of ``PROFILE_KINDS``.
        dwell: pause after arriving at each waypoint [s], shape (K,) (none at the start).
        payload_mass: payload [kg] carried at the flange (the tool's own mass included).
        payload_com: payload centre of mass in the flange frame [m], shape (3,).
        payload_inertia: payload inertia about its COM, flange axes [kg·m²], (3, 3).
        sample_period: longest time step of the sampled path [s].
        base: default robot base pose in the cell, shape (4, 4).
        bases: per-robot base poses overriding ``base``, name -> (4, 4).
        cycles: how many times the waypoint sequence is run.
        placement: region searched for the best base pose, or None (the base is fixed).
        placements: per-robot regions overriding ``placement``, name -> region.
        limit_margin: fraction of every torque and speed limit a robot may use, in (0, 1]
            (0.9: keep 10 % in reserve); both cycle times honour it.
        obstacles: fixed bodies of the cell the robot and its payload must not touch.
        description: free text.
        source: file the task came from (for error messages), or "".
        tool: pose of the tool centre point (TCP) in the flange frame, (4, 4); identity:
            the waypoints are flange poses.
    """

    name: str
    waypoints: Array
    speed: float
    accel: float
    angular_speed: float = DEFAULT_ANGULAR_SPEED
    angular_accel: float = DEFAULT_ANGULAR_ACCEL
    profile: str = "trapezoidal"
    dwell: Array | None = None
    payload_mass: float = 0.0
    payload_com: Array = field(default_factory=lambda: np.zeros(3))
    payload_inertia: Array = field(default_factory=lambda: np.zeros((3, 3)))
    sample_period: float = DEFAULT_SAMPLE_PERIOD
    base: Array = field(default_factory=lambda: np.eye(4))
    bases: Mapping[str, Array] = field(default_factory=dict)
    cycles: int = 1
    limit_margin: float = 1.0
    obstacles: tuple[Obstacle, ...] = ()
    description: str = ""
    source: str = ""
    placement: PlacementRegion | None = None
    placements: Mapping[str, PlacementRegion] = field(default_factory=dict)
    tool: Array = field(default_factory=lambda: np.eye(4))

    def __post_init__(self) -> None:
        src = self.source
        text(src, "name", self.name)
        wp = _frozen(self.waypoints)
        if wp.ndim != 3 or wp.shape[1:] != (4, 4) or len(wp) < 2:
            raise SpecError(src, "waypoints", f"need at least 2 poses, got shape {wp.shape}")
        for i, pose in enumerate(wp):
            spec_pose(src, f"waypoints[{i}]", pose)
        object.__setattr__(self, "waypoints", wp)
        for key, value in (("speed_m_s", self.speed), ("accel_m_s2", self.accel),
                           ("angular_speed", self.angular_speed),
                           ("angular_accel", self.angular_accel),
                           ("sample_period_s", self.sample_period)):
            number(src, key, value, exclusive_minimum=0.0)
        if self.profile not in PROFILE_KINDS:
            raise SpecError(src, "profile", f"unknown profile {self.profile!r}; "
                            f"available: {', '.join(PROFILE_KINDS)}")
        dwell = np.zeros(len(wp)) if self.dwell is None else _frozen(self.dwell)
        if dwell.shape != (len(wp),) or not np.all(np.isfinite(dwell)) or np.any(dwell < 0):
            raise SpecError(src, "dwell_s", f"need {len(wp)} finite values >= 0, got {dwell}")
        object.__setattr__(self, "dwell", _frozen(dwell))
        number(src, "payload_kg", self.payload_mass, minimum=0.0)
        com, tensor = _frozen(self.payload_com), _frozen(self.payload_inertia)
        if com.shape != (3,) or not np.all(np.isfinite(com)):
            raise SpecError(src, "payload_com_m", f"expected 3 finite numbers, got {com}")
        if tensor.shape != (3, 3) or not np.all(np.isfinite(tensor)):
            raise SpecError(src, "payload_inertia_kg_m2", "expected a finite (3, 3) tensor")
        object.__setattr__(self, "payload_com", com)
        object.__setattr__(self, "payload_inertia", tensor)
        object.__setattr__(self, "base", spec_pose(src, "base", self.base))
        object.__setattr__(self, "tool", spec_pose(src, "tool", self.tool))
        bases = {str(k): spec_pose(src, f"bases.{k}", v) for k, v in
                 self.bases.items()}
        object.__setattr__(self, "bases", MappingProxyType(bases))
        if not all(isinstance(o, Obstacle) for o in self.obstacles):
            raise SpecError(src, "obstacles", "expected Obstacle values")
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        if isinstance(self.cycles, bool) or not isinstance(self.cycles, (int, np.integer)) \
                or self.cycles < 1:
            raise SpecError(src, "cycles", f"expected an integer >= 1, got {self.cycles!r}")
        regions = {"placement": self.placement} | {f"placements.{k}": v for k, v in
                                                   self.placements.items()}
        for where, region in regions.items():
            if region is not None and not isinstance(region, PlacementRegion):
                raise SpecError(src, where, f"expected a PlacementRegion, got "
                                f"{type(region).__name__}")
        object.__setattr__(self, "placements", MappingProxyType(
            {str(k): v for k, v in self.placements.items()}))

    def tool_dict(self) -> dict[str, list[float]]:
        """The tool as a task file writes it: ``{position_m: [x, y, z], rpy_deg: [r, p, y]}``."""
        rpy = np.degrees(matrix_to_rpy(self.tool[:3, :3]))
        return {"position_m": [round(float(v), 12) for v in self.tool[:3, 3]],
                "rpy_deg": [round(float(v), 9) + 0.0 for v in rpy]}

    def describe_tool(self) -> str:
        """The tool in words for reports, or "" when the waypoints are flange poses."""
        if np.array_equal(self.tool, np.eye(4)):
            return ""
        tool = self.tool_dict()
        return (f"Tool: TCP at {tool['position_m']} m, rpy {tool['rpy_deg']}° in the flange "
                "frame; the waypoints are TCP poses.")

    def check_bases(self, robots: Iterable[str]) -> None:
        """Refuse a ``bases`` or ``placements`` entry naming none of ``robots`` (unused).

        Such an entry would silently not apply.

        Args:
            robots: the names a ``bases`` key may take (the candidates and the catalog).

        Raises:
            SpecError: names the entry, with the closest name ("did you mean").
        """
        known = sorted(set(robots))
        for key, names in (("bases", self.bases), ("placements", self.placements)):
            for name in names:
                if name not in known:
                    close = difflib.get_close_matches(name, known, n=1)
                    hint = f" (did you mean {close[0]}?)" if close else ""
                    raise SpecError(self.source, f"{key}.{name}", f"no candidate robot is "
                                    f"named {name!r}{hint}; expected one of {', '.join(known)}")

    def base_for(self, robot_name: str) -> Array:
        """Base pose (4, 4) of ``robot_name`` in the cell: its ``bases`` entry or ``base``."""
        return self.bases.get(robot_name, self.base)

    def placement_for(self, robot_name: str) -> PlacementRegion | None:
        """The region searched for ``robot_name``'s base (None: the base is fixed).

        Its ``placements`` entry, else ``placement``.
        """
        return self.placements.get(robot_name, self.placement)


def parse_task(data: Any, source: str = "") -> Task:
    """Build a :class:`Task` from parsed YAML ``data``; errors name ``source`` and the field."""
    data = mapping(source, "", data)
    check_keys(source, "", data, required=_REQUIRED, optional=_OPTIONAL)
    dwell = number(source, "dwell_s", data.get("dwell_s", 0.0), minimum=0.0)
    raw = data["waypoints"]
    if not isinstance(raw, list) or len(raw) < 2:
        raise SpecError(source, "waypoints", f"expected a list of at least 2 poses, got {raw!r}")
    poses, dwells = [], []
    for i, item in enumerate(raw):
        where = f"waypoints[{i}]"
        wp = mapping(source, where, item)
        check_keys(source, where, wp, required=("position_m",),
                   optional=("rpy_deg", "rpy_rad", "dwell_s"))
        pos = vector(source, f"{where}.position_m", wp["position_m"], 3)
        poses.append(pose_to_matrix(pos, angle_vector(source, where, wp, "rpy", 3)))
        dwells.append(number(source, f"{where}.dwell_s", wp.get("dwell_s", dwell), minimum=0.0))
    if all(same_pose(poses[0], pose) for pose in poses[1:]):
        raise SpecError(source, "waypoints", f"all {len(poses)} waypoints are the same pose: "
                        "the task has no motion; expected at least two different poses")
    _check_dwells(source, raw, poses, data.get("cycles", 1))
    mass = number(source, "payload_kg", data.get("payload_kg", 0.0), minimum=0.0)
    if mass == 0.0:
        for key in ("payload_com_m", "payload_inertia_kg_m2"):
            if key in data:
                raise SpecError(source, key, "given without payload_kg")
    com = vector(source, "payload_com_m", data.get("payload_com_m", [0, 0, 0]), 3)
    tensor = (inertia(source, "payload_inertia_kg_m2", data["payload_inertia_kg_m2"])
              if "payload_inertia_kg_m2" in data else np.zeros((3, 3)))
    bases = mapping(source, "bases", data.get("bases", {}) or {})
    return Task(
        name=text(source, "name", data["name"]),
        description=str(data.get("description", "") or ""),
        waypoints=np.array(poses),
        dwell=np.array(dwells),
        speed=_positive(source, "speed_m_s", data["speed_m_s"]),
        accel=_positive(source, "accel_m_s2", data["accel_m_s2"]),
        angular_speed=angle(source, "", data, "angular_speed", DEFAULT_ANGULAR_SPEED,
                            units=SPEED_UNITS, positive=True),
        angular_accel=angle(source, "", data, "angular_accel", DEFAULT_ANGULAR_ACCEL,
                            units=ACCEL_UNITS, positive=True),
        profile=text(source, "profile", data.get("profile", "trapezoidal")),
        payload_mass=mass,
        payload_com=com,
        payload_inertia=tensor,
        sample_period=_positive(source, "sample_period_s",
                                data.get("sample_period_s", DEFAULT_SAMPLE_PERIOD)),
        base=placement(source, "base", data.get("base")),
        bases={str(k): placement(source, f"bases.{k}", mapping(source, f"bases.{k}", v))
               for k, v in bases.items()},
        cycles=data.get("cycles", 1),
        limit_margin=_margin(source, data.get("limit_margin", 1.0)),
        obstacles=_obstacles(source, data.get("obstacles", [])),
        source=source,
        placement=_region(source, "placement", data.get("placement")),
        placements={str(k): _region(source, f"placements.{k}", v) for k, v in
                    mapping(source, "placements", data.get("placements", {}) or {}).items()},
        tool=placement(source, "tool", data.get("tool")),
    )


def _obstacles(source: str, value: Any) -> tuple[Obstacle, ...]:
    """The ``obstacles`` list: boxes (``box_m`` + pose) and half-spaces (``plane_z_m``)."""
    if not isinstance(value, list):
        raise SpecError(source, "obstacles", f"expected a list of obstacles, got {value!r}")
    out: list[Obstacle] = []
    for i, item in enumerate(value):
        at = f"obstacles[{i}]"
        data = mapping(source, at, item)
        if ("box_m" in data) == ("plane_z_m" in data):
            raise SpecError(source, at, "give exactly one of box_m (a box) or plane_z_m "
                            "(the half-space below a height)")
        if "box_m" in data:
            check_keys(source, at, data, ("name", "box_m", "position_m"), ("rpy_deg", "rpy_rad"))
            size = vector(source, f"{at}.box_m", data["box_m"], 3, exclusive_minimum=0.0)
            pose = placement(source, at, {k: v for k, v in data.items()
                                          if k in ("position_m", "rpy_deg", "rpy_rad")})
            kind = "box"
        else:
            check_keys(source, at, data, ("name", "plane_z_m"))
            size, pose, kind = np.zeros(3), np.eye(4), "halfspace"
            pose[2, 3] = number(source, f"{at}.plane_z_m", data["plane_z_m"])
        name = text(source, f"{at}.name", data["name"])
        if name in [o.name for o in out]:
            raise SpecError(source, f"{at}.name", f"obstacle names must be unique; {name!r} "
                            "is given twice")
        out.append(Obstacle(name, kind, size, pose))
    return tuple(out)


def _region(source: str, where: str, value: Any) -> PlacementRegion | None:
    """A ``placement:`` mapping (see the module schema) as a region; None if absent."""
    if value is None:
        return None
    data = mapping(source, where, value)
    check_keys(source, where, data, optional=tuple(_REGION_KEYS))
    if "yaw_deg" in data and "yaw_rad" in data:
        raise SpecError(source, f"{where}.yaw_deg", "give one of yaw_deg or yaw_rad, not both")
    ranges = {}
    for key, factor in _REGION_KEYS.items():
        if key not in data:
            continue
        lo, hi = vector(source, f"{where}.{key}", data[key], 2) * factor
        if lo > hi:
            raise SpecError(source, f"{where}.{key}", f"expected [low, high] with low <= high, "
                            f"got {data[key]!r}")
        ranges[key.split("_")[0]] = (lo, hi)
    try:
        return PlacementRegion(**ranges)
    except SpecError as err:
        raise SpecError(source, f"{where}.{err.field.split('.')[-1]}", err.problem) from err


def _margin(source: str, value: Any) -> float:
    margin = number(source, "limit_margin", value, exclusive_minimum=0.0)
    if margin > 1.0:
        raise SpecError(source, "limit_margin", f"must be <= 1 (a fraction of each limit), "
                        f"got {margin:g}")
    return margin


def load_task(name_or_path: str | os.PathLike[str]) -> Task:
    """Load a bundled task by name (``"default"``) or a task YAML file by path.

    Raises:
        UnknownRobotError: ``name_or_path`` is neither a file nor a bundled task name.
        SpecError: the file is malformed; the message names the file and the field.
    """
    path = locate(name_or_path, TASKS_DIR, "task")
    if not path.is_file():
        raise SpecError(str(path), "", "is a folder; expected a task .yaml file"
                        if path.is_dir() else "no such task file")
    return parse_task(read_yaml(path), source=str(path))


def available_tasks() -> list[str]:
    """Names of the bundled tasks."""
    return available(TASKS_DIR)


def _positive(source: str, field_name: str, value: Any) -> float:
    return number(source, field_name, value, exclusive_minimum=0.0)


def same_pose(a: Array, b: Array) -> bool:
    """Whether two poses (4, 4) are the same within :data:`SAME_POSE_TOLERANCE`."""
    return bool(np.linalg.norm(a[:3, 3] - b[:3, 3]) <= SAME_POSE_TOLERANCE
                and rotation_error(a[:3, :3], b[:3, :3]) <= SAME_POSE_TOLERANCE)


def _check_dwells(source: str, raw: list, poses: list[Array], cycles: Any) -> None:
    """Refuse a waypoint's own ``dwell_s`` > 0 where the tool never arrives (it would be lost).

    The path starts at rest at waypoint 0 (arrived at again only by later cycles, after a
    closing move), and a waypoint equal to the one before is not arrived at either.
    """
    for i, item in enumerate(raw):
        if not isinstance(item.get("dwell_s"), (int, float)) or item["dwell_s"] <= 0:
            continue
        where = f"waypoints[{i}].dwell_s"
        if i == 0 and (cycles == 1 or same_pose(poses[-1], poses[0])):
            raise SpecError(source, where, "the path starts at rest at the first waypoint and "
                            "never arrives there again, so this dwell would not happen; put the "
                            "pause on the last waypoint, or remove it")
        if i > 0 and same_pose(poses[i - 1], poses[i]):
            raise SpecError(source, where, f"the same pose as waypoints[{i - 1}], so the tool "
                            f"never arrives here and this dwell would not happen; put it on "
                            f"waypoints[{i - 1}]")


def _frozen(value: Any) -> Array:
    arr = np.array(value, dtype=float)
    arr.setflags(write=False)
    return arr
