"""The velocity distribution along one segment of a Cartesian path (the seed's Fig. 4)."""

from __future__ import annotations

import numpy as np

from dynsim.errors import DynsimError
from dynsim.plots._figure import Figure


def segment_profile(path, segment: int, title: str | None = None) -> Figure:
    """Distance, speed and acceleration along segment ``segment`` of a CartesianPath vs time.

    For a segment that moves the tool centre point (TCP), s is the distance along the
    straight line [m] (s = L r, ṡ and s̈ the projections of the TCP's velocity and
    acceleration on it);
    for a pure reorientation, the angle turned [deg] (Θ r) and its rates.
    """
    if not 0 <= segment < len(path.drives):
        raise DynsimError(f"segment must be in [0, {len(path.drives) - 1}], got {segment}")
    path = path.tcp()  # the straight line the task's profile runs along
    drive = path.drives[segment]
    on = (path.segment == segment) & ~path.at_rest
    t = path.t[on] - path.t[on][0]
    if drive.length > 0:
        direction = (drive.end[:3, 3] - drive.start[:3, 3]) / drive.length
        s = drive.length * path.r[on]
        rates = path.twist[on, :3] @ direction, path.accel[on, :3] @ direction
        labels, total = ("s [m]", "ṡ [m/s]", "s̈ [m/s²]"), f"L = {drive.length:.3f} m"
    else:
        s = np.degrees(drive.angle * path.r[on])
        omega = path.twist[on, 3:]
        axis = omega[np.argmax(np.linalg.norm(omega, axis=1))]
        axis = axis / max(np.linalg.norm(axis), 1e-300)
        rates = np.degrees(omega @ axis), np.degrees(path.accel[on, 3:] @ axis)
        labels = ("angle [deg]", "angular speed [deg/s]", "angular accel. [deg/s²]")
        total = f"Θ = {np.degrees(drive.angle):.1f}°"
    fig = Figure(figsize=(6.4, 5.4), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    for ax, y, label in zip(axes, (s, *rates), labels, strict=True):
        ax.plot(t, y)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel(f"time from the start of segment {segment} [s]")
    fig.suptitle(title or f"segment {segment}: {total}, peak {labels[1].split(' [')[0]} "
                 f"{np.abs(rates[0]).max():.3g}")
    return fig
