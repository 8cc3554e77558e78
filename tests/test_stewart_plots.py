from __future__ import annotations

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, VIBRATION
from matplotlib.figure import Figure

from dynsim import DynsimError
from dynsim.plots.platform import (
    plot_convergence,
    plot_platform,
    plot_singularity_map,
    plot_workspace_sections,
)
from dynsim.spatial import rpy_to_matrix
from dynsim.stewart import forward_kinematics
from dynsim.stewart.jacobian import singularity_measures
from dynsim.stewart.workspace import constant_orientation_workspace


def test_figures_are_built(tmp_path):
    result = forward_kinematics(VIBRATION, VIBRATION.leg_lengths([0.05, 0, 0, 0, 0.1, 0]))
    figures = [
        plot_platform(VIBRATION, [0, 0, 0.05, 0.1, 0, 0]),
        plot_workspace_sections(constant_orientation_workspace(VIBRATION, resolution=11)),
        plot_convergence(result),
        plot_singularity_map(HEXAPOD, ("roll", "yaw"), resolution=11),
    ]
    for k, fig in enumerate(figures):
        assert isinstance(fig, Figure) and fig.axes
        fig.savefig(tmp_path / f"{k}.png")
    line = figures[2].axes[0].lines[0]
    np.testing.assert_allclose(line.get_xdata(), np.arange(result.iterations + 1))
    np.testing.assert_allclose(line.get_ydata(), result.history)


def test_platform_view_draws_each_leg_from_its_base_joint_to_its_platform_joint():
    pose = np.array([0.02, -0.03, 0.05, 0.1, -0.05, 0.08])
    (ax,) = plot_platform(VIBRATION, pose).axes
    # the platform joints at the pose: p_B + R p_i, p_B = translation + home height
    top = pose[:3] + [0.0, 0.0, VIBRATION.home_height] \
        + VIBRATION.platform_anchors @ rpy_to_matrix(pose[3:]).T
    ring, *legs = ax.get_lines()
    np.testing.assert_allclose(np.array(ring.get_data_3d()).T, np.vstack([top, top[:1]]),
                               atol=1e-12)
    assert len(legs) == 6
    for i, leg in enumerate(legs):
        ends = np.array(leg.get_data_3d()).T
        np.testing.assert_allclose(ends, [VIBRATION.base_anchors[i], top[i]], atol=1e-12)
    assert [t.get_text() for t in ax.texts] == [str(i) for i in range(6)]


def test_workspace_sections_are_the_three_central_planes():
    workspace = constant_orientation_workspace(VIBRATION, resolution=11)
    fig = plot_workspace_sections(workspace)
    assert [ax.get_title() for ax in fig.axes] == ["section z = 0", "section y = 0",
                                                   "section x = 0"]
    assert [(ax.get_xlabel(), ax.get_ylabel()) for ax in fig.axes] == [
        ("x [mm]", "y [mm]"), ("x [mm]", "z [mm]"), ("y [mm]", "z [mm]")]
    assert f"volume {workspace.volume * 1e3:.2f} L" in fig.get_suptitle()


def test_singularity_map_plots_the_inverse_condition_number_on_its_grid():
    fig = plot_singularity_map(HEXAPOD, ("x", "pitch"), extent=(0.2, 0.5), resolution=7)
    ax = fig.axes[0]
    values = ax.collections[0].get_array().reshape(7, 7)  # rows: pitch, columns: x
    u, v = np.linspace(-0.2, 0.2, 7), np.linspace(-0.5, 0.5, 7)
    poses = np.zeros((7, 7, 6))
    poses[..., 0], poses[..., 4] = u[None, :], v[:, None]
    expected = singularity_measures(HEXAPOD, poses.reshape(-1, 6)).inverse_condition
    np.testing.assert_allclose(values, expected.reshape(7, 7), rtol=1e-12)
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [mm]", "pitch [deg]")
    assert ax.get_xlim() == pytest.approx((-200.0 - 1e3 * 0.2 / 6, 200.0 + 1e3 * 0.2 / 6))


def test_singularity_map_rejects_bad_axes():
    with pytest.raises(DynsimError, match="axes"):
        plot_singularity_map(HEXAPOD, ("roll", "roll"))
