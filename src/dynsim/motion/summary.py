"""A planned motion as a table and a summary: what ``dynsim motion`` writes, from Python.

:func:`motion_columns` lays out the joint trajectory and torques as named columns with the
unit in every name (``q_waist_rad``, ``tau_boom_N``); :func:`motion_summary` holds the
motion against the robot's limits (peak |τ| / effort limit, peak |q̇| / speed limit per
joint), reports the Jacobian conditioning and how far the two torque paths disagree.
"""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from dynsim.motion.plan import Motion
from dynsim.serial.crosscheck import relative_error
from dynsim.serial.robot import Robot


def _units(prismatic: bool) -> tuple[str, str, str, str]:
    """Column unit suffixes of (q, q̇, q̈, τ) for a sliding or a revolute joint."""
    return ("m", "m_s", "m_s2", "N") if prismatic else ("rad", "rad_s", "rad_s2", "N_m")


def motion_columns(robot: Robot, motion: Motion, tau: np.ndarray) -> dict[str, np.ndarray]:
    """The motion's output series as ordered columns: ``t_s``, then q, q̇, q̈, τ per joint.

    The rows are the samples on the task's ``sample_period_s`` grid (``motion.output``);
    the extra samples the limits are checked at (phase switches, refinement) are left out.

    Args:
        robot: the :class:`~dynsim.serial.robot.Robot` the motion was planned for.
        motion: a :class:`~dynsim.motion.plan.Motion`.
        tau: joint torques/forces [N·m | N], (T, n).

    Returns:
        Each column (T_out,): ``{"t_s": t, "q_<joint>_<rad|m>": ..., "qd_<joint>_<rad_s|m_s>": ...,
        "qdd_<joint>_<rad_s2|m_s2>": ..., "tau_<joint>_<N_m|N>": ...}`` in that order.
    """
    rows = slice(None) if motion.output is None else np.asarray(motion.output, bool)
    columns = {"t_s": np.asarray(motion.t)[rows]}
    units = [_units(p) for p in robot.prismatic]
    for k, (stem, values) in enumerate((("q", motion.q), ("qd", motion.qd),
                                        ("qdd", motion.qdd), ("tau", tau))):
        for i, name in enumerate(robot.joint_names):
            columns[f"{stem}_{name}_{units[i][k]}"] = np.asarray(values)[rows, i]
    return columns


def motion_csv(robot: Robot, motion: Motion, tau: np.ndarray) -> str:
    """:func:`motion_columns` as CSV text (header row of names; values to 17 digits)."""
    columns = motion_columns(robot, motion, tau)
    buf = io.StringIO()
    np.savetxt(buf, np.column_stack(list(columns.values())), delimiter=",",
               header=",".join(columns), comments="", fmt="%.17g")
    return buf.getvalue()


def motion_summary(robot: Robot, motion: Motion, tau: np.ndarray, reference: np.ndarray,
                   backend: str = "hand", motor: bool = False) -> dict[str, Any]:
    """JSON-ready summary of a motion held against the robot's limits.

    Args:
        robot: the :class:`~dynsim.serial.robot.Robot`.
        motion: its :class:`~dynsim.motion.plan.Motion`.
        tau: torques [N·m | N] of ``backend``, (T, n).
        reference: the same torques from the other backend, (T, n).
        backend: name of the backend that computed ``tau``.
        motor: whether ``tau`` includes the drive train (rotor inertia, friction).

    Returns:
        A dict with ``robot``, ``task``, ``duration_s``, ``samples``, per joint
        ``joints[name]`` = {peak_effort, effort_limit, effort_ratio (= max|τ| / limit),
        t_peak_effort_s, peak_speed, velocity_limit, speed_ratio (= max|q̇| / limit), unit
        names}, ``min_conditioning``, ``near_singular`` stretches (time [s] and
        conditioning of the worst sample of each), ``max_ik_error``, and
        ``torque_cross_check`` = max over samples of max|τ − reference| / max|reference|.
    """
    tau, reference = np.asarray(tau, float), np.asarray(reference, float)
    peak_tau, peak_qd = np.abs(tau).max(axis=0), np.abs(motion.qd).max(axis=0)
    k_tau = np.abs(tau).argmax(axis=0)
    joints = {}
    for i, name in enumerate(robot.joint_names):
        _, speed_unit, _, effort_unit = _units(bool(robot.prismatic[i]))
        effort_limit = float(robot.effort_limits[i])
        speed_limit = float(robot.velocity_limits[i])
        joints[name] = {
            "peak_effort": float(peak_tau[i]),
            "effort_limit": effort_limit,
            "effort_ratio": float(peak_tau[i] / effort_limit),
            "effort_unit": effort_unit,
            "t_peak_effort_s": float(motion.t[k_tau[i]]),
            "peak_speed": float(peak_qd[i]),
            "velocity_limit": speed_limit,
            "speed_ratio": float(peak_qd[i] / speed_limit),
            "speed_unit": speed_unit,
        }
    other = "pinocchio" if backend == "hand" else "hand"
    return {
        "robot": motion.robot,
        "task": motion.task,
        "duration_s": motion.duration,
        "samples": len(motion.t),
        "torque_backend": backend,
        "drive_model": ("rigid body + drive (rotor inertia, friction)" if motor
                        else "rigid body"),
        "torques": "with the task payload" + (", rotor inertia and friction" if motor
                                               else "; no motor inertia or friction"),
        "joints": joints,
        "min_conditioning": float(np.min(motion.conditioning)),
        "near_singular": [{"t_s": t, "conditioning": c} for t, c in motion.near_singular()],
        "max_ik_error": float(np.max(motion.ik_error)),
        "torque_cross_check": {
            "reference": other,
            "max_abs_error": float(np.abs(tau - reference).max()),
            "max_rel_error": relative_error(tau, reference),
        },
    }
