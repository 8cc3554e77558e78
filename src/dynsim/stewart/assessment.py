"""One platform held against a requirement sheet, line by line, each with its margin.

The lines (``Line.group`` in brackets; units SI):

* the rows of ``dynsim platform spec`` (:func:`dynsim.stewart.spec_sheet.spec_sheet`):
  per axis ``motion range`` [motion], ``acceleration`` [acceleration], ``velocity rms``
  [speed] and ``actuator force`` at the top of the band [force];
* ``motion box`` [motion]: the sheet's simultaneous box (vertices, edges, a grid), as the
  largest scale of the box the platform reaches (required 1);
* ``actuator stroke`` [stroke]: the largest ``|l − l_neutral|`` over the required motion
  (axis segments and box) against the sheet's actuator stroke;
* ``base joint angle``, ``platform joint angle`` [cones]: the largest universal-joint
  deflection over the required motion against the platform's cones;
* per axis ``actuator speed peak``, ``actuator speed rms`` [speed] and ``actuator force at
  corners`` [force]: at the corners of the required envelope
  (:func:`dynsim.stewart.demand.demanded_sinusoids`), with the sheet's payload, gravity and
  friction, against the sheet's ratings (``√2 v_rms`` peak, ``v_rms``, the dynamic force);
* ``condition number`` [conditioning]: the worst of the normalised Jacobian over the
  required motion (reported, not required);
* ``first natural frequency`` [first_mode]: the lowest first mode over home, the axis ends
  and the box vertices (:mod:`dynsim.stewart.modes`), against ``first_mode_min_Hz``;
* ``model agreement`` [model]: the closed-form actuator forces at the corners against
  Pinocchio's loop-closure model, and the stiffness and mass matrices against Pinocchio's,
  relative, at most :data:`CROSSCHECK_GATE` — as the serial compare gates its verdict.

``margin = available / required − 1`` for a line that needs ``available ≥ required`` (the
platform's capacity against the sheet's demand: positive is spare), ``required /
available − 1`` for one that needs ``available ≤ required``; a line passes when its margin is
at least ``−PASS_TOL``. A line the platform cannot be checked on (no mass properties, no leg
stiffness) fails with no margin and is listed first among the reasons.

A platform file without a stroke is held *with the sheet's actuators*: stroke ±
``actuator_stroke_m`` about its home leg lengths (the assessment says so in its warnings).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from dynsim.rigid import GRAVITY
from dynsim.spatial import Array
from dynsim.stewart.demand import (
    Sinusoid,
    axis_samples,
    box_samples,
    box_vertices,
    demanded_sinusoids,
)
from dynsim.stewart.dynamics import solve_closed_form
from dynsim.stewart.envelope import Envelope, vibration_envelope
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.jacobian import lengths_and_jacobian, singularity_measures
from dynsim.stewart.modes import cross_check as modes_cross_check
from dynsim.stewart.modes import natural_frequencies
from dynsim.stewart.requirements import AXES, Requirements
from dynsim.stewart.spec_sheet import (
    PASS_TOL,
    SpecRow,
    envelope_rows,
    force_rows,
    motion_rows,
)

#: Largest relative disagreement of the two dynamics paths (and of K, M) a platform may show.
CROSSCHECK_GATE = 1e-6

#: Line groups, in report order; ``margins`` has one entry per group that has a margin.
GROUPS = ("motion", "stroke", "cones", "acceleration", "speed", "force", "first_mode",
          "model", "conditioning")

_SPEC_GROUPS = {"motion range": "motion", "acceleration": "acceleration",
                "velocity rms": "speed", "actuator force": "force"}


@dataclass(frozen=True)
class Line:
    """One requirement line against what the platform provides.

    Attributes:
        group: one of :data:`GROUPS`.
        axis: ``x`` … ``yaw``, or ``all``.
        quantity: what is compared (e.g. ``actuator force at corners``).
        unit: SI unit of ``required`` and ``available``.
        required: the sheet's demand (or limit), None when only reported.
        available: what the platform gives (or needs, for an ``at most`` line).
        sense: ``">="`` (available must reach required) or ``"<="``.
        passed: True, False, or None when only reported.
        margin: see the module docstring; None when not computed.
        note: how the numbers were found.
        worst: where the line binds: e.g. ``{"pose": [...], "leg": 3, "limit": "stroke"}``.
    """

    group: str
    axis: str
    quantity: str
    unit: str
    required: float | None
    available: float | None
    sense: str = ">="
    passed: bool | None = None
    margin: float | None = None
    note: str = ""
    worst: dict | None = None

    @property
    def name(self) -> str:
        """``<axis> <quantity>`` (``all`` omitted)."""
        return self.quantity if self.axis == "all" else f"{self.axis} {self.quantity}"

    @property
    def reason(self) -> str:
        """One line saying why the line fails (or passes)."""
        if self.margin is None:
            return f"{self.name}: {self.note}"
        have, limit = ("available", "required") if self.sense == ">=" else ("needed", "allowed")
        text = (f"{self.name}: {self.available:.4g} {self.unit} {have}, {self.required:.4g} "
                f"{self.unit} {limit} (margin {self.margin:+.1%})")
        if self.note:
            text += f"; {self.note}"
        if self.worst and "pose" in self.worst and self.group in ("motion", "stroke", "cones"):
            where = f"worst pose {pose_text(self.worst['pose'])}"
            if "leg" in self.worst:
                where += f", leg {self.worst['leg']}"
            if self.worst.get("limit", "none") != "none":
                where += f" ({self.worst['limit']})"
            text += f"; {where}"
        return text

    def as_dict(self) -> dict[str, object]:
        """JSON row."""
        row = dataclasses.asdict(self)
        row["name"] = self.name
        return row


def pose_text(pose: list[float] | Array) -> str:
    """A pose in words: its non-zero axes in mm and degrees (``home`` if none)."""
    parts = [f"{a} {v * 1e3:+.4g} mm" if j < 3 else f"{a} {np.degrees(v):+.4g}°"
             for j, (a, v) in enumerate(zip(AXES, pose, strict=True)) if v != 0]
    return ", ".join(parts) or "home"


def checked(group: str, axis: str, quantity: str, unit: str, required: float,
            available: float, note: str = "", worst: dict | None = None,
            sense: str = ">=") -> Line:
    """A line held against a requirement (see the module docstring for the margin)."""
    required, available = float(required), float(available)
    with np.errstate(divide="ignore", invalid="ignore"):
        if sense == ">=":
            margin = available / required - 1.0 if required > 0 else np.inf
        else:
            margin = required / available - 1.0 if available > 0 else np.inf
    return Line(group, axis, quantity, unit, required, available, sense,
                bool(margin >= -PASS_TOL), float(margin), note, worst)


def reported(group: str, axis: str, quantity: str, unit: str, available: float | None,
             note: str = "", worst: dict | None = None) -> Line:
    """A line that is reported, not required."""
    return Line(group, axis, quantity, unit, None,
                None if available is None else float(available), note=note, worst=worst)


def unchecked(group: str, axis: str, quantity: str, problem: str) -> Line:
    """A required line that cannot be checked (it fails, with no margin)."""
    return Line(group, axis, quantity, "", None, None, passed=False, note=problem)


@dataclass(frozen=True, eq=False)
class SinusoidResult:
    """A demanded sinusoid and what it asks of the actuators.

    Attributes:
        sinusoid: the demand.
        peak_speed: max over legs and one period of ``|l̇|`` [m/s].
        rms_speed: max over legs of the r.m.s. ``l̇`` over the period [m/s].
        peak_force: max ``|τ|`` [N] (closed form), None without mass properties.
    """

    sinusoid: Sinusoid
    peak_speed: float
    rms_speed: float
    peak_force: float | None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return {**self.sinusoid.as_dict(), "peak_speed_m_s": self.peak_speed,
                "rms_speed_m_s": self.rms_speed, "peak_force_N": self.peak_force}


@dataclass(frozen=True, eq=False)
class Assessment:
    """A platform against a sheet: the lines, the verdict and the evidence.

    Attributes:
        name: the platform's name.
        sheet: the sheet's name.
        platform: the platform as held (with the sheet as its requirements, and the
            sheet's actuators when it had no stroke).
        lines: every line, spec rows first.
        metrics: headline numbers (SI): ``peak_force_N``, ``stroke_needed_m``,
            ``first_mode_Hz``, ``condition_max``, ``footprint_m2``, residuals.
        warnings: what was assumed or could not be done.
        sinusoids: the demanded sinusoids and their actuator demands.
        envelope: the vibration envelope (None in the fast mode).
    """

    name: str
    sheet: str
    platform: StewartPlatform
    lines: tuple[Line, ...]
    metrics: dict[str, float | None]
    warnings: tuple[str, ...] = ()
    sinusoids: tuple[SinusoidResult, ...] = ()
    envelope: Envelope | None = field(default=None, repr=False)

    @property
    def feasible(self) -> bool:
        """Every required line passes."""
        return all(line.passed is not False for line in self.lines)

    @property
    def failing(self) -> list[Line]:
        """Failing lines, worst first (unchecked ones first, then by margin)."""
        bad = [line for line in self.lines if line.passed is False]
        return sorted(bad, key=lambda line: (line.margin is not None, line.margin or 0.0))

    @property
    def reasons(self) -> list[str]:
        """One sentence per failing line, worst first."""
        return [line.reason for line in self.failing]

    @property
    def margins(self) -> dict[str, float | None]:
        """Smallest margin per group of :data:`GROUPS` (None: no checked line) and ``min``."""
        out: dict[str, float | None] = {}
        for group in GROUPS:
            values = [line.margin for line in self.lines
                      if line.group == group and line.margin is not None]
            out[group] = min(values) if values else None
        values = [v for v in out.values() if v is not None]
        out["min"] = min(values) if values else None
        return out

    def violation(self) -> float:
        """Total shortfall ``Σ max(0, −margin)`` over the failing lines (1 per unchecked)."""
        return float(sum(1.0 if line.margin is None else max(0.0, -line.margin)
                         for line in self.failing))

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: name, feasible, reasons, margins, metrics, lines, demands, warnings."""
        return {"name": self.name, "sheet": self.sheet, "feasible": self.feasible,
                "reasons": self.reasons, "margins": self.margins, "metrics": self.metrics,
                "warnings": list(self.warnings), "lines": [ln.as_dict() for ln in self.lines],
                "sinusoids": [s.as_dict() for s in self.sinusoids]}


def held_platform(platform: StewartPlatform,
                  req: Requirements) -> tuple[StewartPlatform, list[str]]:
    """The platform with ``req`` as its requirements (and the sheet's actuators if no stroke)."""
    changes: dict[str, object] = {"requirements": req}
    warnings = []
    if platform.stroke is None and req.actuator_stroke is not None:
        changes["stroke"] = StewartPlatform.about_neutral(platform.neutral_lengths,
                                                          req.actuator_stroke)
        warnings.append(f"no stroke in the platform's data: held with the sheet's actuators "
                        f"(±{req.actuator_stroke * 1e3:g} mm about the home leg lengths)")
    if platform.platform_mass is None:
        warnings.append("no mass properties: no dynamics")
    if platform.leg_stiffness is None:
        warnings.append("no leg stiffness: no natural frequencies")
    return dataclasses.replace(platform, **changes), warnings


def limit_usage(platform: StewartPlatform, poses: Array) -> tuple[Array, Array, list[str]]:
    """How much of its limits each pose uses: (T,) usage, (T,) leg, (T,) limit name.

    Usage is the largest of ``(l − l0) / (max − l0)`` or ``(l0 − l) / (l0 − min)`` (stroke)
    and ``angle / cone`` (joints) over the legs: 1 at a limit. 0 without limits.
    """
    legs, _, rot = platform.legs(poses)
    parts, names = [], []
    if platform.stroke is not None:
        lengths = np.linalg.norm(legs, axis=-1)
        d = lengths - platform.neutral_lengths
        up = platform.stroke[1] - platform.neutral_lengths
        down = platform.neutral_lengths - platform.stroke[0]
        parts.append(np.where(d >= 0, d / up, -d / down))
        names.append("stroke")
    base, plat = platform.joint_angles(poses)
    for limit, angles, name in ((platform.base_joint_limit, base, "base joint limit"),
                                (platform.platform_joint_limit, plat,
                                 "platform joint limit")):
        if limit is not None:
            parts.append(angles / limit)
            names.append(name)
    if not parts:
        zero = np.zeros(poses.shape[0])
        return zero, zero.astype(int), ["none"] * poses.shape[0]
    usage = np.stack(parts, axis=1)  # (T, K, 6)
    flat = usage.reshape(poses.shape[0], -1).argmax(axis=1)
    kind, leg = np.divmod(flat, 6)
    best = usage.reshape(poses.shape[0], -1).max(axis=1)
    return best, leg, [names[k] for k in kind]


def _worst(platform: StewartPlatform, poses: Array) -> dict:
    usage, leg, kind = limit_usage(platform, poses)
    k = int(np.argmax(usage))
    return {"pose": poses[k].tolist(), "leg": int(leg[k]), "limit": kind[k],
            "usage": float(usage[k])}


def box_scale(platform: StewartPlatform, samples: Array, top: float = 4.0,
              tol: float = 1e-4) -> float:
    """Largest scale s ≤ ``top`` at which every ``s · sample`` is within the limits (bisection)."""
    if platform.feasible(top * samples).all():
        return top
    lo, hi = 0.0, top
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if platform.feasible(mid * samples).all() else (lo, mid)
    return lo


def _spec_line(row: SpecRow, worst: dict | None = None) -> Line:
    return checked(_SPEC_GROUPS[row.quantity], row.axis, row.quantity, row.unit, row.required,
                   row.available, row.note, worst)


def _motion_lines(platform: StewartPlatform, req: Requirements, scan: int) -> list[Line]:
    lines = []
    for row in motion_rows(platform, scan):
        j = AXES.index(row.axis)
        ends = np.outer([-1.0, 1.0], np.eye(6)[j] * row.required)
        lines.append(_spec_line(row, _worst(platform, ends)))
    if req.motion_box is not None:
        samples = box_samples(req.motion_box)
        scale = box_scale(platform, samples)
        lines.append(checked("motion", "all", "motion box", "scale", 1.0, scale,
                             f"largest scale of the box reached ({samples.shape[0]} poses: "
                             "vertices, edges, grid)", _worst(platform, samples)))
    return lines


def _kinematic_lines(platform: StewartPlatform, req: Requirements,
                     poses: Array) -> tuple[list[Line], dict[str, float]]:
    """Stroke, joint cones and conditioning over the required motion."""
    lengths = platform.leg_lengths(poses)
    excursion = np.abs(lengths - platform.neutral_lengths)
    t, leg = np.unravel_index(int(np.argmax(excursion)), excursion.shape)
    need = float(excursion[t, leg])
    where = {"pose": poses[t].tolist(), "leg": int(leg)}
    lines = []
    note = f"largest |l − l_neutral| over {poses.shape[0]} required poses"
    if req.actuator_stroke is not None:
        lines.append(checked("stroke", "all", "actuator stroke", "m", req.actuator_stroke,
                             need, note, where, sense="<="))
    else:
        lines.append(reported("stroke", "all", "actuator stroke", "m", need, note, where))
    angles = platform.joint_angles(poses)
    metrics = {"stroke_needed_m": need}
    for (name, limit), values in zip((("base", platform.base_joint_limit),
                                      ("platform", platform.platform_joint_limit)), angles,
                                     strict=True):
        t, leg = np.unravel_index(int(np.argmax(values)), values.shape)
        where = {"pose": poses[t].tolist(), "leg": int(leg)}
        quantity = f"{name} joint angle"
        value = float(values[t, leg])
        metrics[f"{name}_joint_angle_rad"] = value
        if limit is None:
            lines.append(reported("cones", "all", quantity, "rad", value,
                                  "no joint limit given", where))
        else:
            lines.append(checked("cones", "all", quantity, "rad", limit, value,
                                 "largest deflection over the required poses", where, "<="))
    cond = np.atleast_1d(singularity_measures(platform, poses).condition)
    k = int(np.argmax(cond))
    metrics["condition_max"] = float(cond[k])
    lines.append(reported("conditioning", "all", "condition number", "-", float(cond[k]),
                          "worst normalised-Jacobian condition over the required poses",
                          {"pose": poses[k].tolist()}))
    return lines, metrics


def sinusoid_demands(platform: StewartPlatform, sinusoids: list[Sinusoid],
                     payload: object, phases: int = 64,
                     gravity: Array = GRAVITY) -> tuple[list[SinusoidResult], Array]:
    """Leg speeds and forces of each demanded sinusoid (closed form), and the samples' τ.

    Returns:
        The results and the closed-form forces (S, P, 6) [N] (empty without mass).
    """
    if not sinusoids:
        return [], np.zeros((0, phases, 6))
    samples = [s.samples(phases) for s in sinusoids]
    x, xd, xdd = (np.concatenate([part[k] for part in samples]) for k in range(3))
    _, jac = lengths_and_jacobian(platform, x)
    rates = np.einsum("tij,tj->ti", jac, xd).reshape(len(sinusoids), phases, 6)
    tau = None
    if platform.platform_mass is not None:
        tau = solve_closed_form(platform, x, xd, xdd, np.asarray(gravity, dtype=float),
                                payload).forces.reshape(len(sinusoids), phases, 6)
    results = [SinusoidResult(s, float(np.abs(rates[i]).max()),
                              float(np.sqrt(np.mean(rates[i] ** 2, axis=0)).max()),
                              None if tau is None else float(np.abs(tau[i]).max()))
               for i, s in enumerate(sinusoids)]
    return results, (np.zeros((0, phases, 6)) if tau is None else tau)


def _corner_lines(platform: StewartPlatform, req: Requirements,
                  results: list[SinusoidResult]) -> list[Line]:
    lines = []
    for j, axis in enumerate(AXES):
        mine = [r for r in results if r.sinusoid.axis == j]
        if not mine:
            continue
        if req.actuator_velocity_rms is not None:
            rating = req.actuator_velocity_rms
            for quantity, value, limit in (
                    ("actuator speed peak", lambda r: r.peak_speed, np.sqrt(2.0) * rating),
                    ("actuator speed rms", lambda r: r.rms_speed, rating)):
                top = max(mine, key=value)
                lines.append(checked("speed", axis, quantity, "m/s", limit, value(top),
                                     f"at the {top.sinusoid.label} "
                                     f"({top.sinusoid.frequency:.3g} Hz)", sense="<="))
        if req.actuator_force and platform.platform_mass is not None:
            top = max(mine, key=lambda r: r.peak_force)
            lines.append(checked("force", axis, "actuator force at corners", "N",
                                 req.actuator_force[0], top.peak_force,
                                 f"peak |τ| at the {top.sinusoid.label} "
                                 f"({top.sinusoid.frequency:.3g} Hz) vs the dynamic rating",
                                 sense="<="))
    return lines


def _mode_poses(req: Requirements) -> Array:
    poses = [np.zeros((1, 6))]
    if req.motion_range is not None:
        poses.append(np.concatenate([np.diag(req.motion_range), -np.diag(req.motion_range)]))
    if req.motion_box is not None:
        poses.append(box_vertices(req.motion_box))
    return np.unique(np.vstack(poses), axis=0)


def _mode_line(platform: StewartPlatform, req: Requirements,
               payload: object) -> tuple[Line, dict[str, float | None]]:
    name = "first natural frequency"
    problem = ("no leg stiffness (leg_stiffness_N_m)" if platform.leg_stiffness is None
               else "no mass properties (platform_body)" if platform.platform_mass is None
               else None)
    if problem is not None:
        if req.first_mode_min is not None:
            return unchecked("first_mode", "all", name, f"cannot check: {problem}"), {}
        return reported("first_mode", "all", name, "Hz", None, problem), {}
    poses = _mode_poses(req)
    first = natural_frequencies(platform, poses, payload)[:, 0]
    k = int(np.argmin(first))
    worst = {"pose": poses[k].tolist()}
    note = f"lowest first mode over {poses.shape[0]} poses (home, axis ends, box vertices)"
    metrics = {"first_mode_Hz": float(first[k]),
               "first_mode_home_Hz": float(first[np.all(poses == 0, axis=1)][0])}
    if req.first_mode_min is None:
        return reported("first_mode", "all", name, "Hz", first[k], note, worst), metrics
    return checked("first_mode", "all", name, "Hz", req.first_mode_min, first[k], note,
                   worst), metrics


def _model_line(platform: StewartPlatform, sinusoids: list[Sinusoid], tau: Array,
                payload: object, phases: int, every: int) -> tuple[Line, dict[str, float]]:
    """Closed form vs Pinocchio: the corner forces, K and M at home."""
    from dynsim.stewart.pinocchio_backend import pinocchio_model

    metrics: dict[str, float] = {}
    parts = []
    if platform.platform_mass is not None and sinusoids:
        picks = [s.samples(phases) for s in sinusoids]
        x, xd, xdd = (np.concatenate([p[k][::every] for p in picks]) for k in range(3))
        ref = pinocchio_model(platform).actuator_forces(x, xd, xdd, np.asarray(GRAVITY),
                                                        payload, True)
        mine = tau[:, ::every].reshape(-1, 6)
        metrics["force_residual"] = float(np.abs(mine - ref).max() / np.abs(ref).max())
        parts.append(f"forces at {x.shape[0]} corner samples")
    if platform.leg_stiffness is not None:
        res = modes_cross_check(platform, np.zeros(6), payload)
        metrics["stiffness_residual"] = res["stiffness"]
        parts.append("K")
        if "mass" in res:
            metrics["mass_residual"] = res["mass"]
            parts.append("M")
    if not metrics:
        return reported("model", "all", "model agreement", "-", None,
                        "nothing to cross-check"), metrics
    worst = max(metrics.values())
    return checked("model", "all", "model agreement", "-", CROSSCHECK_GATE, worst,
                   "closed form vs Pinocchio (relative): " + ", ".join(parts) + " at home",
                   sense="<="), metrics


def assess(platform: StewartPlatform, req: Requirements, envelope: bool = True,
           crosscheck: bool = True, phases: int = 64, crosscheck_every: int = 8,
           levels: int = 96, envelope_phases: int = 64, scan: int = 2048) -> Assessment:
    """Hold ``platform`` against every line of ``req`` (see the module docstring).

    Args:
        platform: the candidate.
        req: the sheet (its ``payload`` is carried).
        envelope: compute the vibration envelope and the spec's envelope rows
            (acceleration, velocity rms). Without it (the design search's fast mode) those
            rows are left out: the corner lines imply them (a demanded sinusoid produced
            within every limit lies under the envelope).
        crosscheck: compute the Pinocchio forces, stiffness and mass matrix, and gate on
            them.
        phases: phase samples per demanded sinusoid.
        crosscheck_every: Pinocchio takes every this-many-th phase of each sinusoid.
        levels: amplitude levels of the envelope (as ``platform spec``).
        envelope_phases: phase samples of the envelope (as ``platform spec``).
        scan: scan points per half-axis of the reachable-range search (as ``platform
            spec``; the design search scans coarser, then checks its answer at this one).
    """
    held, warnings = held_platform(platform, req)
    payload = req.payload
    dynamic = held.platform_mass is not None
    lines = _motion_lines(held, req, scan)
    env = None
    if dynamic and req.actuator_velocity_rms is not None and req.actuator_force:
        if envelope:
            env = vibration_envelope(held, payload=payload, levels=levels,
                                     phases=envelope_phases)
            lines += [_spec_line(r) for r in envelope_rows(held, env)]
        band = env.frequencies if env is not None else \
            np.array([] if req.frequency_range is None else req.frequency_range)
        if band.size:
            lines += [_spec_line(r) for r in force_rows(held, band, payload)]
    elif req.actuator_force and (req.acceleration is not None
                                 or req.angular_acceleration is not None):
        lines.append(unchecked("force", "all", "actuator force",
                               "cannot check: no mass properties (platform_body)"))
    poses = axis_samples(req)
    if req.motion_box is not None:
        poses = np.vstack([poses, box_samples(req.motion_box)])
    kin, metrics = _kinematic_lines(held, req, poses)
    lines += kin
    sinusoids = demanded_sinusoids(req)
    results, tau = sinusoid_demands(held, sinusoids, payload, phases)
    lines += _corner_lines(held, req, results)
    mode, mode_metrics = _mode_line(held, req, payload)
    lines.append(mode)
    metrics.update(mode_metrics)
    forces = [r.peak_force for r in results if r.peak_force is not None]
    metrics["peak_force_N"] = max(forces) if forces else None
    metrics["footprint_m2"] = held.footprint
    if crosscheck:
        model, residuals = _model_line(held, sinusoids, tau, payload, phases,
                                       crosscheck_every)
        lines.append(model)
        metrics.update(residuals)
    return Assessment(platform.name, req.name or "sheet", held, tuple(lines), metrics,
                      tuple(warnings), tuple(results), env)
