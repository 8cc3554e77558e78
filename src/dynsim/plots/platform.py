"""Figures of parallel platforms: 3-D view, workspace, FK convergence, singularities, dynamics.

Every function builds its own Figure (Agg-safe, nothing is shown) and returns it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import DynsimError
from dynsim.plots._figure import Figure
from dynsim.stewart.demand import demanded_sinusoids, required_amplitude, required_limits
from dynsim.stewart.envelope import REGIMES, Envelope
from dynsim.stewart.forward import ForwardKinematicsResult
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.jacobian import singularity_measures
from dynsim.stewart.requirements import AXES, Requirements
from dynsim.stewart.simulate import Simulation
from dynsim.stewart.workspace import Workspace


def plot_platform(platform: StewartPlatform, pose: ArrayLike | None = None) -> Figure:
    """3-D view of the base, the platform and the legs at ``pose`` (default home) [m]."""
    x = np.zeros(6) if pose is None else np.asarray(pose, dtype=float)
    legs = platform.leg_vectors(x)
    base = platform.base_anchors
    top = base + legs
    fig = Figure(figsize=(6, 5))
    ax = fig.add_subplot(projection="3d")
    for points, colour, label in ((base, "tab:gray", "base joints"),
                                  (top, "tab:blue", "platform joints")):
        ax.scatter(*points.T, color=colour, label=label)
    ring = np.vstack([top, top[:1]])
    ax.plot(*ring.T, color="tab:blue", lw=1)
    for i in range(6):
        ax.plot(*np.stack([base[i], top[i]]).T, color="tab:orange", lw=2)
        ax.text(*top[i], str(i), fontsize=8)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    everything = np.vstack([base, top])
    centre, half = everything.mean(axis=0), np.ptp(everything, axis=0).max() / 2
    ax.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half),
           zlim=(centre[2] - half, centre[2] + half))
    ax.set_title(f"{platform.name} at pose {np.round(x, 4).tolist()}")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def plot_workspace_sections(workspace: Workspace) -> Figure:
    """The three central sections (z = 0, y = 0, x = 0) of a workspace, in [mm]."""
    fig = Figure(figsize=(13, 4))
    for k, normal in enumerate(("z", "y", "x")):
        ax = fig.add_subplot(1, 3, k + 1)
        u, v, mask = workspace.section(normal, 0.0)
        names = [a for a in AXES[:3] if a != normal]
        ax.contourf(u * 1e3, v * 1e3, mask.T.astype(float), levels=[0.5, 1.5],
                    colors=["tab:blue"], alpha=0.6)
        ax.contour(u * 1e3, v * 1e3, mask.T.astype(float), levels=[0.5], colors="k")
        ax.set_xlabel(f"{names[0]} [mm]")
        ax.set_ylabel(f"{names[1]} [mm]")
        ax.set_title(f"section {normal} = 0")
        ax.set_aspect("equal")
    rpy = np.degrees(workspace.rpy).round(2).tolist()
    fig.suptitle(f"constant-orientation workspace (rpy {rpy} deg), "
                 f"volume {workspace.volume * 1e3:.2f} L")
    fig.tight_layout()
    return fig


def plot_convergence(result: ForwardKinematicsResult) -> Figure:
    """Leg-length residual per Newton iteration (log scale) of a forward-kinematics solve."""
    hist = np.asarray(result.history)
    fig = Figure(figsize=(5, 3.5))
    ax = fig.add_subplot()
    ax.semilogy(np.arange(hist.shape[0]), hist, marker="o")
    ax.set_xlabel("Newton iteration")
    ax.set_ylabel("max |l(X) - l*| [m]")
    ax.set_title("forward kinematics convergence")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def plot_singularity_map(platform: StewartPlatform, axes: tuple[str, str] = ("roll", "pitch"),
                         extent: tuple[float, float] = (np.pi / 2, np.pi / 2),
                         resolution: int = 101) -> Figure:
    """Inverse condition number of the normalised Jacobian over two pose axes (others at home).

    Args:
        platform: the platform.
        axes: two pose axis names, e.g. ``("roll", "pitch")`` or ``("x", "z")``.
        extent: half ranges [m or rad] of the two axes about home.
        resolution: grid points per axis.
    """
    if len(axes) != 2 or any(a not in AXES for a in axes) or axes[0] == axes[1]:
        raise DynsimError(f"axes must be two different names of {', '.join(AXES)}, got {axes}")
    i, j = AXES.index(axes[0]), AXES.index(axes[1])
    u = np.linspace(-extent[0], extent[0], resolution)
    v = np.linspace(-extent[1], extent[1], resolution)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    poses = np.zeros((uu.size, 6))
    poses[:, i], poses[:, j] = uu.ravel(), vv.ravel()
    ic = singularity_measures(platform, poses).inverse_condition.reshape(uu.shape)
    scale = [1e3 if a in AXES[:3] else 180 / np.pi for a in axes]
    units = ["mm" if a in AXES[:3] else "deg" for a in axes]
    fig = Figure(figsize=(5.5, 4.5))
    ax = fig.add_subplot()
    mesh = ax.pcolormesh(u * scale[0], v * scale[1], ic.T, shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="1 / condition number")
    ax.set_xlabel(f"{axes[0]} [{units[0]}]")
    ax.set_ylabel(f"{axes[1]} [{units[1]}]")
    ax.set_title(f"{platform.name}: distance to singularity")
    fig.tight_layout()
    return fig


_REGIME_COLOURS = {"stroke": "tab:blue", "velocity": "tab:orange", "force": "tab:red"}


def plot_envelope(envelope: Envelope, requirements: Requirements | None = None) -> Figure:
    """Log–log amplitude envelope per axis, coloured by the limiting regime.

    Amplitudes in [mm] for x, y, z and [deg] for roll, pitch, yaw. With ``requirements``
    the required motion range and acceleration are drawn as dashed lines.
    """
    fig = Figure(figsize=(13, 7))
    freq = envelope.frequencies
    for j, axis in enumerate(AXES):
        ax = fig.add_subplot(2, 3, j + 1)
        scale, unit = (1e3, "mm") if j < 3 else (180 / np.pi, "deg")
        amp = envelope.amplitude[j] * scale
        ax.loglog(freq, amp, color="k", lw=1)
        for k, name in enumerate(REGIMES):
            sel = envelope.regime[j] == k
            if sel.any():
                ax.scatter(freq[sel], amp[sel], s=6, color=_REGIME_COLOURS[name],
                           label=f"{name}-limited")
        if requirements is not None:
            if requirements.motion_range is not None:
                ax.axhline(requirements.motion_range[j] * scale, ls="--", color="gray",
                           lw=0.8, label="required range")
            acc = requirements.acceleration if j < 3 else requirements.angular_acceleration
            if acc is not None:
                ax.loglog(freq, acc[j % 3] / (2 * np.pi * freq) ** 2 * scale, ls=":",
                          color="gray", lw=0.8, label="required acceleration")
        ax.set_title(axis)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"amplitude [{unit}]")
        ax.grid(True, which="both", alpha=0.3)
        if j == 0:
            ax.legend(fontsize=7)
    fig.suptitle(f"vibration envelope (peak speed {envelope.velocity_limit:.3g} m/s, "
                 f"peak force {envelope.force_limit / 1e3:.3g} kN, payload "
                 f"{envelope.payload})")
    fig.tight_layout()
    return fig


def plot_actuator_forces(times: ArrayLike, forces: dict[str, ArrayLike],
                         title: str = "actuator forces") -> Figure:
    """Actuator forces [kN] against time, one panel per leg, one line per named series.

    Args:
        times: (T,) [s].
        forces: label -> (T, 6) forces [N], e.g. ``{"closed form": τ1, "pinocchio": τ2}``.
        title: figure title.
    """
    t = np.asarray(times, dtype=float)
    fig = Figure(figsize=(12, 6))
    styles = ["-", "--", ":", "-."]
    for i in range(6):
        ax = fig.add_subplot(2, 3, i + 1)
        for k, (label, tau) in enumerate(forces.items()):
            ax.plot(t, np.asarray(tau)[:, i] / 1e3, ls=styles[k % 4], label=label)
        ax.set_title(f"leg {i}")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("force [kN]")
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def plot_energy(simulation: Simulation) -> Figure:
    """Energy account of a forward simulation: ΔE, actuator work − loss, and the residual."""
    sim = simulation
    energy = sim.kinetic + sim.potential
    fig = Figure(figsize=(10, 3.5))
    ax = fig.add_subplot(1, 2, 1)
    ax.plot(sim.times, energy - energy[0], label="ΔE (kinetic + potential)")
    ax.plot(sim.times, sim.work - sim.loss, ls="--", label="actuator work − friction loss")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("energy [J]")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax = fig.add_subplot(1, 2, 2)
    ax.plot(sim.times, sim.energy_residual)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("residual [J]")
    ax.set_title("energy balance residual")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_envelope_comparison(envelopes: Mapping[str, Envelope], sheet: Requirements,
                             axes: Sequence[str] = AXES) -> Figure:
    """Several platforms' vibration envelopes overlaid, one panel per axis, the demand marked.

    Amplitude [mm or deg] against frequency [Hz], log–log: one line per platform (its
    largest sinusoid within stroke, speed and force), the sheet's required amplitude
    ``min(d, v/ω, a/ω²)`` dashed where the sheet gives a velocity (otherwise the required
    range and ``a/ω²`` apart, each demanded alone), and the demanded corner points
    (:func:`dynsim.stewart.demand.demanded_sinusoids`) as black diamonds.

    Args:
        envelopes: platform name -> its envelope (the sheet's payload and ratings).
        sheet: the requirement sheet.
        axes: the pose axes to draw, default all six (``x`` … ``yaw``).
    """
    if not axes or any(a not in AXES for a in axes):
        raise DynsimError(f"axes must be names of {', '.join(AXES)}, got {list(axes)}")
    cols = min(len(axes), 3)
    rows = -(-len(axes) // cols)
    fig = Figure(figsize=(4.6 * cols, 3.6 * rows))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.08, top=0.9, wspace=0.28,
                        hspace=0.38)
    demanded = demanded_sinusoids(sheet)
    for n, axis in enumerate(axes):
        j = AXES.index(axis)
        ax = fig.add_subplot(rows, cols, n + 1)
        _envelope_panel(ax, envelopes, sheet, j, [s for s in demanded if s.axis == j])
        if n == 0 or (j >= 3 and AXES.index(axes[n - 1]) < 3):
            ax.legend(fontsize=6)
    fig.suptitle(f"vibration envelopes against {sheet.name or 'the sheet'} (payload "
                 f"{sheet.payload_name}); diamonds: the demanded corners", fontsize=10)
    return fig


def _envelope_panel(ax, envelopes: Mapping[str, Envelope], sheet: Requirements, j: int,
                    points: Sequence) -> None:
    """One axis of :func:`plot_envelope_comparison`."""
    scale, unit = (1e3, "mm") if j < 3 else (180 / np.pi, "deg")
    for name, env in envelopes.items():
        ax.loglog(env.frequencies, env.amplitude[j] * scale, lw=1.5, label=name)
    if sheet.frequency_range is not None:
        freq = np.logspace(*np.log10(sheet.frequency_range), 100)
        d, v, a = required_limits(sheet)[:, j]
        if not np.isnan(v):
            ax.loglog(freq, required_amplitude(sheet, j, freq) * scale, ls="--", color="k",
                      lw=1, label="required min(d, v/ω, a/ω²)")
        else:  # no velocity: each demanded alone (see dynsim.stewart.demand)
            if not np.isnan(d):
                ax.axhline(d * scale, ls=":", color="k", lw=1, label="required range")
            if not np.isnan(a):
                need = a / (2 * np.pi * freq) ** 2
                keep = need <= 3 * d if not np.isnan(d) else np.ones(freq.shape, bool)
                ax.loglog(freq[keep], need[keep] * scale, ls="-.", color="k", lw=0.8,
                          label="required acceleration a/ω²")
    if points:
        ax.scatter([s.frequency for s in points], [s.amplitude * scale for s in points],
                   marker="D", color="k", zorder=5, label="demanded corners")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"{AXES[j]} amplitude [{unit}]")
    ax.set_title(AXES[j], fontsize=9)
    ax.grid(True, which="major", alpha=0.3)


def plot_margins(rows: Sequence[Mapping]) -> Figure:
    """Each platform's smallest margin per line group, as grouped bars (clipped at ±100 %).

    The model-agreement gate is left out (its margin is the gate over a round-off residual).

    Args:
        rows: ranking rows with ``name`` and ``margins`` (group -> margin or None), e.g.
            ``PlatformComparison.rows``.
    """
    groups = [g for g in ("motion", "stroke", "cones", "acceleration", "speed", "force",
                          "first_mode")
              if any(r["margins"].get(g) is not None for r in rows)]
    fig = Figure(figsize=(max(6.0, 1.2 * len(groups) + 2), 4))
    ax = fig.add_subplot()
    width = 0.8 / max(len(rows), 1)
    x = np.arange(len(groups))
    for k, row in enumerate(rows):
        values = [row["margins"].get(g) for g in groups]
        shown = [np.nan if v is None else float(np.clip(v, -1.0, 1.0)) for v in values]
        bars = ax.bar(x + (k - (len(rows) - 1) / 2) * width, np.array(shown) * 100, width,
                      label=f"{row['name']} ({'feasible' if row['feasible'] else 'infeasible'})")
        ax.bar_label(bars, labels=["" if v is None else f"{v:+.0%}" for v in values],
                     fontsize=6)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xticks(x, groups)
    ax.set_ylabel("smallest margin [%] (clipped at ±100)")
    ax.set_title("margins per line group (negative: the line fails)")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=7)
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.1, top=0.9)
    return fig


def plot_design_front(force: ArrayLike, footprint: ArrayLike, feasible: ArrayLike,
                      front: ArrayLike, chosen: int | None = None,
                      title: str = "design search") -> Figure:
    """Peak actuator force against footprint of every evaluated design, the front marked.

    Args:
        force: peak actuator force of each design [N], (N,).
        footprint: floor area of each design [m²], (N,).
        feasible: whether each design meets the sheet, (N,) bool.
        front: indices of the non-dominated feasible designs.
        chosen: index of the chosen design.
        title: figure title.
    """
    f, a = np.asarray(force, dtype=float), np.asarray(footprint, dtype=float)
    ok = np.asarray(feasible, dtype=bool)
    idx = np.asarray(front, dtype=int)
    fig = Figure(figsize=(6, 4.5))
    ax = fig.add_subplot()
    ax.scatter(a[~ok], f[~ok] / 1e3, s=6, color="0.75", label="infeasible")
    ax.scatter(a[ok], f[ok] / 1e3, s=10, color="tab:blue", label="feasible")
    if idx.size:
        order = idx[np.argsort(a[idx])]
        ax.plot(a[order], f[order] / 1e3, "-o", color="tab:red", ms=4, label="front")
    if chosen is not None:
        ax.scatter([a[chosen]], [f[chosen] / 1e3], marker="*", s=180, color="gold",
                   edgecolor="k", zorder=5, label="chosen")
    ax.set_xlabel("footprint [m²]")
    ax.set_ylabel("peak actuator force [kN]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
