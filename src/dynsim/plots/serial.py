"""Figures of a serial arm's motion: joint angles, torques, torque–speed plane, stick figure.

These are the results of paper 1 (Figs. 5–7): joint angles and torques against time, and
each joint's operating points in the torque–speed plane held against the drive's
capability. Revolute joints are drawn in degrees, r.p.m. and N·m; prismatic joints in mm,
mm/s and N. Inputs are SI (rad, rad/s, m, m/s, N·m, N). Every title says which timing of
the motion it shows (``timing``: the task as specified, scaled, time-optimal), since the
same path at another speed has other torques. Every function returns a
:class:`~dynsim.plots._figure.Figure`; nothing touches pyplot.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.path import Path as PolygonPath

from dynsim.errors import ShapeError
from dynsim.plots._figure import (
    Figure,
    joint_grid,
    joint_units,
    per_joint,
    series,
    times,
    titled,
)

SPECIFIED = "specified timing"
"""The default ``timing`` label: the motion at the task's own speeds."""

_LIMIT = {"color": "tab:red", "linestyle": "--", "linewidth": 1.0}


def _bounds(ax: Axes, low: float, high: float) -> None:
    """Dashed limit lines at the finite bounds; the allowed band shaded if both are finite."""
    for value in (low, high):
        if np.isfinite(value):
            ax.axhline(value, **_LIMIT)
    if np.isfinite(low) and np.isfinite(high):
        ax.axhspan(low, high, color="tab:green", alpha=0.06, linewidth=0)


def _limit(values: np.ndarray | None, i: int, missing: float = np.inf) -> float:
    """Limit i of an optional limit array; ``missing`` where there is none."""
    return missing if values is None else float(values[i])


def joint_angles(t, q, joint_names: Sequence[str], prismatic=None, lower=None, upper=None,
                 title: str | None = None, timing: str | None = SPECIFIED,
                 figure: Figure | None = None) -> Figure:
    """Joint positions against time, one subplot per joint (paper 1, Figs. 5/6).

    Args:
        t: sample times [s], (T,).
        q: joint positions [rad | m], (T, n).
        joint_names: the n joint names (subplot titles).
        prismatic: bool mask (n,), True where the joint slides (plotted in mm); None: all
            revolute (plotted in degrees).
        lower: lower joint limits [rad | m], (n,), drawn dashed where finite.
        upper: upper joint limits [rad | m], (n,), drawn dashed where finite.
        title: figure title.
        timing: which timing of the motion this is, appended to the title in parentheses
            (e.g. "scaled ×0.83", "time-optimal"); None: no label.
        figure: a per-joint figure made before, to draw into again if it has the same
            grid of panels (see :func:`~dynsim.plots._figure.joint_grid`).

    Returns:
        The figure; axis i holds one line (t, q[:, i] in deg | mm) and the limit lines.
    """
    t = times(t)
    n = len(joint_names)
    q = series(q, n, "q", len(t))
    lower, upper = per_joint(lower, n, "lower"), per_joint(upper, n, "upper")
    fig, axes = joint_grid(joint_names, titled(title, timing), xlabel="time [s]", figure=figure)
    for i, (ax, unit) in enumerate(zip(axes, joint_units(prismatic, n), strict=True)):
        ax.plot(t, q[:, i] * unit.position_scale, color="tab:blue")
        _bounds(ax, _limit(lower, i, -np.inf) * unit.position_scale,
                _limit(upper, i) * unit.position_scale)
        quantity = "position" if unit.position_unit == "mm" else "angle"
        ax.set_ylabel(f"{quantity} [{unit.position_unit}]")
    return fig


def joint_torques(t, tau, joint_names: Sequence[str], prismatic=None, effort_limits=None,
                  reference=None, reference_label: str = "Pinocchio", label: str = "hand",
                  title: str | None = None, timing: str | None = SPECIFIED,
                  figure: Figure | None = None) -> Figure:
    """Joint torques (forces for prismatic joints) against time (paper 1, Fig. 6).

    Args:
        t: sample times [s], (T,).
        tau: joint torques [N·m | N], (T, n).
        joint_names: the n joint names.
        prismatic: bool mask (n,), True where the joint slides; None: all revolute.
        effort_limits: drive limits [N·m | N], (n,), drawn as ±limit dashed lines.
        reference: the same torques from a second backend, (T, n), overlaid dashed.
        reference_label: legend label of ``reference``.
        label: legend label of ``tau``.
        title: figure title.
        timing: which timing of the motion this is, appended to the title in parentheses
            (e.g. "scaled ×0.83", "time-optimal"); None: no label.
        figure: a per-joint figure made before, to draw into again if it has the same
            grid of panels (see :func:`~dynsim.plots._figure.joint_grid`).

    Returns:
        The figure; axis i holds the line (t, tau[:, i]), then (t, reference[:, i]) if given.
    """
    t = times(t)
    n = len(joint_names)
    tau = series(tau, n, "tau", len(t))
    reference = None if reference is None else series(reference, n, "reference", len(t))
    limits = per_joint(effort_limits, n, "effort_limits")
    fig, axes = joint_grid(joint_names, titled(title, timing), xlabel="time [s]", figure=figure)
    for i, (ax, unit) in enumerate(zip(axes, joint_units(prismatic, n), strict=True)):
        ax.plot(t, tau[:, i], color="tab:blue", label=label)
        if reference is not None:
            ax.plot(t, reference[:, i], color="tab:orange", linestyle="--", label=reference_label)
        _bounds(ax, -_limit(limits, i), _limit(limits, i))
        ax.set_ylabel(unit.effort_label)
    if reference is not None:
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside upper right", ncols=2)
    return fig


def torque_difference(t, tau, reference, joint_names: Sequence[str], prismatic=None,
                      label: str = "hand", reference_label: str = "Pinocchio",
                      title: str | None = None, timing: str | None = SPECIFIED,
                      figure: Figure | None = None) -> Figure:
    """|tau − reference| against time on a log scale: how far two backends disagree.

    Args:
        t: sample times [s], (T,).
        tau: joint torques [N·m | N], (T, n).
        reference: the same torques from a second backend, (T, n).
        joint_names: the n joint names.
        prismatic: bool mask (n,), True where the joint slides; None: all revolute.
        label: name of the ``tau`` backend (in the axis label).
        reference_label: name of the ``reference`` backend.
        title: figure title.
        timing: which timing of the motion this is, appended to the title in parentheses
            (e.g. "scaled ×0.83", "time-optimal"); None: no label.
        figure: a per-joint figure made before, to draw into again if it has the same
            grid of panels (see :func:`~dynsim.plots._figure.joint_grid`).

    Returns:
        The figure; axis i holds the points (t, |tau[:, i] − reference[:, i]|), log scale
        where any difference is positive, titled with the largest difference.
    """
    t = times(t)
    n = len(joint_names)
    diff = np.abs(series(tau, n, "tau", len(t)) - series(reference, n, "reference", len(t)))
    fig, axes = joint_grid(joint_names, titled(title, timing), xlabel="time [s]", figure=figure)
    for i, (ax, unit) in enumerate(zip(axes, joint_units(prismatic, n), strict=True)):
        ax.plot(t, diff[:, i], color="tab:purple", linestyle="none", marker=".", markersize=3)
        if np.any(diff[:, i] > 0):
            ax.set_yscale("log")
        ax.set_title(f"{joint_names[i]}: max {diff[:, i].max():.1e} {unit.effort_unit}",
                     fontsize="medium")
        ax.set_ylabel(f"|{label} − {reference_label}| [{unit.effort_unit}]")
    return fig


Envelope = Callable[[np.ndarray], np.ndarray] | np.ndarray | None
"""A drive envelope of one joint, in plotted units: a vectorised ``f(|speed|) -> |torque|
max`` (symmetric in the four quadrants), or a closed boundary polygon (k, 2) of
(speed, torque) points, or None for the limit rectangle."""


def _envelope(ax: Axes, spec: Envelope, speed_max: float, effort_max: float,
              extent: float) -> Callable[[np.ndarray, np.ndarray], np.ndarray] | None:
    """Draw one joint's drive envelope on ``ax`` and return its membership test.

    Args:
        ax: the joint's axes.
        spec: the joint's envelope (see :data:`Envelope`).
        speed_max: speed limit in plotted units (inf: none).
        effort_max: torque | force limit (inf: none).
        extent: largest |speed| of the motion, how far a curve is drawn without a limit.

    Returns:
        ``inside(speed, effort) -> bool array``, or None if there is no envelope.
    """
    style = {"color": "tab:green", "linewidth": 1.2}
    if spec is None:
        if not (np.isfinite(speed_max) or np.isfinite(effort_max)):
            return None
        if np.isfinite(speed_max) and np.isfinite(effort_max):
            corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1], [1, 1]])
            boundary = corners * [speed_max, effort_max]
        else:
            boundary = None
            for value, line in ((speed_max, ax.axvline), (effort_max, ax.axhline)):
                if np.isfinite(value):
                    line(value, **style)
                    line(-value, **style)

        def inside(w, e):
            return (np.abs(w) <= speed_max) & (np.abs(e) <= effort_max)
    elif callable(spec):
        end = speed_max if np.isfinite(speed_max) else 1.05 * max(extent, 1e-9)
        s = np.linspace(0.0, end, 200)
        f = np.clip(np.broadcast_to(np.asarray(spec(s), dtype=float), s.shape), 0.0, None)
        boundary = np.concatenate([np.c_[s, f], np.c_[s, -f][::-1], np.c_[-s, -f],
                                   np.c_[-s, f][::-1]])

        def inside(w, e):
            return (np.abs(w) <= speed_max) & (np.abs(e) <= np.asarray(spec(np.abs(w))))
    else:
        boundary = np.asarray(spec, dtype=float)
        if boundary.ndim != 2 or boundary.shape[1] != 2 or len(boundary) < 3:
            raise ShapeError(f"an envelope polygon must have shape (k>=3, 2), "
                             f"got {boundary.shape}")
        polygon = PolygonPath(boundary, closed=False)

        def inside(w, e):
            return polygon.contains_points(np.c_[w, e])
    if boundary is not None:
        ax.fill(boundary[:, 0], boundary[:, 1], color="tab:green", alpha=0.08, linewidth=0)
        ax.plot(*np.vstack([boundary, boundary[:1]]).T, **style)
    return inside


def torque_speed(qd, tau, joint_names: Sequence[str], prismatic=None, velocity_limits=None,
                 effort_limits=None, envelope: Sequence[Envelope] | None = None,
                 title: str | None = None, timing: str | None = SPECIFIED,
                 figure: Figure | None = None) -> Figure:
    """Each joint's operating points in the torque–speed plane (paper 1, Fig. 7).

    The drive envelope of joint i is ``envelope[i]`` if given (see :data:`Envelope`, in
    r.p.m. and N·m, or mm/s and N), else the rectangle |speed| <= velocity limit,
    |torque| <= effort limit (a side is left open where a limit is missing or infinite).
    Points outside the envelope are marked red and counted in the subplot title.

    Args:
        qd: joint velocities [rad/s | m/s], (T, n).
        tau: joint torques [N·m | N], (T, n).
        joint_names: the n joint names.
        prismatic: bool mask (n,), True where the joint slides; None: all revolute.
        velocity_limits: [rad/s | m/s], (n,).
        effort_limits: [N·m | N], (n,).
        envelope: per-joint envelopes, length n (entries may be None).
        title: figure title.
        timing: which timing of the motion this is, appended to the title in parentheses
            (e.g. "scaled ×0.83", "time-optimal"); None: no label.
        figure: a per-joint figure made before, to draw into again if it has the same
            grid of panels (see :func:`~dynsim.plots._figure.joint_grid`).

    Returns:
        The figure; axis i holds the motion's line (qd[:, i] in r.p.m. | mm/s, tau[:, i]),
        the envelope, and a red scatter of the points outside it.
    """
    n = len(joint_names)
    qd = series(qd, n, "qd")
    tau = series(tau, n, "tau", len(qd))
    speed_limits = per_joint(velocity_limits, n, "velocity_limits")
    limits = per_joint(effort_limits, n, "effort_limits")
    if envelope is not None and len(envelope) != n:
        raise ShapeError(f"envelope must give one entry per joint ({n}), got {len(envelope)}")
    fig, axes = joint_grid(joint_names, titled(title, timing), figure=figure)
    for i, (ax, unit) in enumerate(zip(axes, joint_units(prismatic, n), strict=True)):
        speed = qd[:, i] * unit.speed_scale
        ax.plot(speed, tau[:, i], color="tab:blue", linewidth=0.8, marker=".", markersize=2)
        inside = _envelope(ax, None if envelope is None else envelope[i],
                           _limit(speed_limits, i) * unit.speed_scale, _limit(limits, i),
                           float(np.max(np.abs(speed), initial=0.0)))
        if inside is not None:
            out = ~inside(speed, tau[:, i])
            ax.scatter(speed[out], tau[:, i][out], color="red", s=10, zorder=3)
            ax.set_title(f"{joint_names[i]}: {int(out.sum())} of {len(out)} outside",
                         fontsize="medium", color="red" if out.any() else "black")
        ax.set_xlabel(f"speed [{unit.speed_unit}]")
        ax.set_ylabel(unit.effort_label)
    return fig


def stick_figure(robot, q, instants: int = 5, tool_path=None, title: str | None = None,
                 t=None, timing: str | None = SPECIFIED, tool=None) -> Figure:
    """A 3-D stick figure of the arm at a few instants of a motion, in the robot base frame.

    Each instant is one polyline base origin → joint-frame origins → flange origin (→ the
    TCP, with a ``tool``), from :meth:`dynsim.Robot.state` (joint frames and flange); early
    instants pale blue, late ones dark. Axes are equally scaled.

    Args:
        robot: a :class:`dynsim.Robot` .
        q: joint positions [rad | m], (T, n) or (n,).
        instants: how many instants, evenly spaced over the samples (at most T).
        tool_path: tool positions [m] in the base frame, (K, 3), drawn dashed.
        title: figure title.
        t: sample times [s], (T,), for the legend (else sample indices).
        timing: which timing of the motion this is, appended to the title in parentheses
            (e.g. "scaled ×0.83", "time-optimal"); None: no label.
        tool: the TCP in the flange frame, (4, 4) (a task's ``tool``): each polyline goes
            on to the TCP, so it meets the tool path.

    Returns:
        The figure; its 3-D axes hold one polyline per instant, then the tool path.
    """
    q = np.asarray(q, dtype=float)
    q = series(q[None] if q.ndim == 1 else q, robot.dof, "q")
    if instants < 1:
        raise ShapeError(f"instants must be at least 1, got {instants}")
    t = None if t is None else times(t)
    if t is not None and len(t) != len(q):
        raise ShapeError(f"t must have shape ({len(q)},), got {t.shape}")
    picks = np.unique(np.linspace(0, len(q) - 1, min(instants, len(q))).round().astype(int))
    state = robot.state(q[picks])
    frames, flange = state.frames, state.flange
    ends = [flange[:, None, :3, 3]]
    if tool is not None and not np.allclose(tool, np.eye(4)):
        ends.append((flange @ np.asarray(tool, dtype=float))[:, None, :3, 3])
    points = np.concatenate([np.zeros((len(picks), 1, 3)), frames[..., :3, 3], *ends], axis=1)
    fig = Figure(figsize=(6.4, 6.0), layout="constrained")
    ax = fig.add_subplot(projection="3d")
    colours = matplotlib.colormaps["Blues"]
    for k, (sample, polyline) in enumerate(zip(picks, points, strict=True)):
        fade = k / (len(picks) - 1) if len(picks) > 1 else 1.0
        ax.plot(*polyline.T, marker="o", markersize=3, linewidth=2.0,
                color=colours(0.3 + 0.7 * fade),
                label=f"t = {t[sample]:.2f} s" if t is not None else f"sample {sample}")
    cloud = points.reshape(-1, 3)
    if tool_path is not None:
        path = series(tool_path, 3, "tool_path")
        ax.plot(*path.T, color="0.3", linestyle="--", linewidth=1.0, label="tool path")
        cloud = np.vstack([cloud, path])
    centre = (cloud.max(axis=0) + cloud.min(axis=0)) / 2
    half = max(float(np.max(cloud.max(axis=0) - cloud.min(axis=0))) / 2, 1e-3)
    ax.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
           zlim=(centre[2] - half, centre[2] + half), xlabel="x [m]", ylabel="y [m]",
           zlabel="z [m]")
    ax.set_box_aspect((1, 1, 1))
    ax.legend(fontsize="small", loc="upper left")
    ax.set_title(titled(title or f"{robot.name}: arm at {len(picks)} instants", timing))
    return fig
