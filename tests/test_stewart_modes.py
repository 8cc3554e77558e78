"""stewart/modes.py: the 6x6 stiffness and the natural frequencies, against hand-built systems."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, VIBRATION, general_platform

from dynsim import SpecError
from dynsim.cli import main
from dynsim.stewart import natural_frequencies, stiffness, stiffness_matrix
from dynsim.stewart.modes import cross_check, mass_matrix, modes


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    """Rz(y) Ry(p) Rx(r), written out here (not dynsim's)."""
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _exp(w: np.ndarray) -> np.ndarray:
    """Rodrigues: the rotation by the rotation vector w."""
    angle = np.linalg.norm(w)
    if angle == 0:
        return np.eye(3)
    k = w / angle
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * kx + (1 - np.cos(angle)) * kx @ kx


def _spring_wrench(platform, k, rest, origin, rot):
    """Wrench [f; m] of six axial springs on the platform, about its origin, base axes."""
    arms = platform.platform_anchors @ rot.T
    legs = origin + arms - platform.base_anchors
    length = np.linalg.norm(legs, axis=1)
    force = (-k * (length - rest))[:, None] * legs / length[:, None]
    return np.concatenate([force.sum(axis=0), np.cross(arms, force).sum(axis=0)])


def _vertical_legs() -> tuple:
    xy = np.array([[0.9, 0.1], [0.2, 0.7], [-0.6, 0.5], [-0.8, -0.3], [-0.1, -0.9], [0.6, -0.5]])
    anchors = np.column_stack([xy, np.zeros(6)])
    k = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]) * 1e6
    platform = dataclasses.replace(general_platform(), base_anchors=anchors,
                                   platform_anchors=anchors, home_height=1.2,
                                   leg_stiffness=k, name="vertical")
    return platform, xy, k


def test_parallel_legs_translational_block_is_the_hand_sum():
    platform, xy, k = _vertical_legs()
    u = np.array([0.0, 0.0, 1.0])
    hand = sum(ki * np.outer(u, u) for ki in k)
    stiff = stiffness_matrix(platform, np.zeros(6))
    np.testing.assert_allclose(stiff[:3, :3], hand, rtol=0, atol=1e-9 * k.sum())
    # the rest by hand too: a vertical leg at (x, y) gives r × u = (y, -x, 0)
    moment = np.column_stack([xy[:, 1], -xy[:, 0], np.zeros(6)])
    np.testing.assert_allclose(stiff[3:, 3:], (k[:, None] * moment).T @ moment, atol=1e-3)
    np.testing.assert_allclose(stiff[:3, 3:], np.outer(u, k @ moment), atol=1e-3)


CASES = [("vibration_simulator", VIBRATION), ("symmetric_hexapod", HEXAPOD),
         ("general_6_6", dataclasses.replace(
             general_platform(), leg_stiffness=np.linspace(2e6, 7e6, 6)))]


@pytest.mark.parametrize("name,platform", CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("pose", [np.zeros(6), np.array([0.02, -0.03, 0.01, 0.08, -0.05,
                                                         0.12])], ids=["home", "moved"])
def test_stiffness_times_displacement_is_the_change_of_the_spring_wrench(name, platform, pose):
    k = platform.leg_stiffness
    rot, origin = _rpy(*pose[3:]), pose[:3] + [0, 0, platform.home_height]
    rest = np.linalg.norm(origin + platform.platform_anchors @ rot.T - platform.base_anchors,
                          axis=1)
    stiff = stiffness_matrix(platform, pose)
    h = 1e-6
    fd = np.empty((6, 6))
    for j in range(6):
        d = h * np.eye(6)[j]
        plus = _spring_wrench(platform, k, rest, origin + d[:3], _exp(d[3:]) @ rot)
        minus = _spring_wrench(platform, k, rest, origin - d[:3], _exp(-d[3:]) @ rot)
        fd[:, j] = -(plus - minus) / (2 * h)
    assert np.abs(stiff - fd).max() <= 1e-6 * np.abs(stiff).max()
    np.testing.assert_allclose(stiff, stiff.T, rtol=0, atol=1e-9 * np.abs(stiff).max())
    assert np.linalg.eigvalsh(stiff).min() > -1e-9 * np.abs(stiff).max()


def test_massless_legs_frequencies_are_the_hand_mass_spring_system():
    """Table 2's orthogonal layout, COM at the origin: K and M are diagonal by hand."""
    kv, kx, ky = 3.0e7, 2.0e7, 1.1e7
    mass, inertia = 300.0, np.array([35.0, 42.0, 61.0])
    platform = dataclasses.replace(VIBRATION, lower_leg=None, upper_leg=None,
                                   platform_mass=mass, platform_com=np.zeros(3),
                                   platform_inertia=np.diag(inertia),
                                   leg_stiffness=[kv, kv, kv, kx, kx, ky])
    a2, a3 = 0.3, 0.5  # Table 2: x legs ±a2 apart; vertical legs on a circle of radius a3
    hand_k = np.array([2 * kx, ky, 3 * kv, 1.5 * kv * a3**2, 1.5 * kv * a3**2, 2 * kx * a2**2])
    hand_m = np.array([mass, mass, mass, *inertia])
    expected = np.sort(np.sqrt(hand_k / hand_m) / (2 * np.pi))
    got = natural_frequencies(platform, np.zeros(6), payload=None)
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    result = stiffness(platform, payload=None)
    axes = ["x", "y", "z", "roll", "pitch", "yaw"]
    assert result.dominant_axes() == [axes[j] for j in np.argsort(hand_k / hand_m)]


def test_frequencies_with_an_offset_com_solve_the_textbook_rigid_body():
    """COM off the origin, full inertia, no leg masses: M from the rigid-body formula."""
    scipy_linalg = pytest.importorskip("scipy.linalg")
    com, mass = np.array([0.04, -0.03, 0.2]), 280.0
    inertia = np.array([[30.0, 1.0, -2.0], [1.0, 38.0, 0.5], [-2.0, 0.5, 55.0]])
    platform = dataclasses.replace(VIBRATION, lower_leg=None, upper_leg=None,
                                   platform_mass=mass, platform_com=com,
                                   platform_inertia=inertia)
    cx = np.array([[0, -com[2], com[1]], [com[2], 0, -com[0]], [-com[1], com[0], 0]])
    hand_m = np.block([[mass * np.eye(3), -mass * cx], [mass * cx, inertia - mass * cx @ cx]])
    hand_k = stiffness_matrix(platform, np.zeros(6))
    expected = np.sqrt(scipy_linalg.eigh(hand_k, hand_m, eigvals_only=True)) / (2 * np.pi)
    np.testing.assert_allclose(mass_matrix(platform, np.zeros(6), payload=None), hand_m,
                               rtol=0, atol=1e-9 * mass)
    np.testing.assert_allclose(natural_frequencies(platform, np.zeros(6), payload=None),
                               expected, rtol=1e-9)


@pytest.mark.parametrize("name,platform", CASES[:2], ids=[c[0] for c in CASES[:2]])
def test_modes_solve_the_eigenproblem_and_are_mass_normalised(name, platform):
    result = stiffness(platform, [0.01, 0.0, -0.02, 0.05, 0.0, -0.1])
    k, m, f, phi = (result.stiffness_matrix, result.mass_matrix, result.natural_frequencies,
                    result.mode_shapes)
    assert np.all(np.diff(f) >= 0)
    residual = k @ phi - m @ phi * (2 * np.pi * f) ** 2
    assert np.abs(residual).max() <= 1e-8 * np.abs(k).max()
    np.testing.assert_allclose(phi.T @ m @ phi, np.eye(6), atol=1e-9)


@pytest.mark.parametrize("name,platform", CASES[:2], ids=[c[0] for c in CASES[:2]])
def test_stiffness_and_mass_agree_with_pinocchio(name, platform):
    for pose in (np.zeros(6), np.array([0.03, 0.02, -0.04, -0.1, 0.06, 0.15])):
        residuals = cross_check(platform, pose, payload="human")
        assert residuals["stiffness"] <= 1e-6 and residuals["mass"] <= 1e-9


def test_batched_frequencies_match_one_pose_at_a_time():
    poses = np.array([[0, 0, 0, 0, 0, 0], [0.05, 0, 0, 0, 0.1, 0], [0, 0, 0, 0, 0, 0.2]])
    batch = natural_frequencies(VIBRATION, poses)
    for pose, row in zip(poses, batch, strict=True):
        np.testing.assert_allclose(row, natural_frequencies(VIBRATION, pose), rtol=1e-12)
    f, phi = modes(stiffness_matrix(VIBRATION, poses), mass_matrix(VIBRATION, poses))
    assert f.shape == (3, 6) and phi.shape == (3, 6, 6)


def test_leg_stiffness_is_one_number_or_six():
    assert np.all(dataclasses.replace(HEXAPOD, leg_stiffness=5e6).leg_stiffness == 5e6)
    for bad in ([1.0, 2.0], -1.0, [1e6] * 5 + [0.0]):
        with pytest.raises(SpecError, match="leg_stiffness"):
            dataclasses.replace(HEXAPOD, leg_stiffness=bad)


def test_cli_stiffness_json(capsys):
    code = main(["platform", "stiffness", "vibration_simulator", "--rpy-deg", "0", "0", "5",
                 "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and np.shape(data["stiffness_matrix"]) == (6, 6)
    freq = data["natural_frequencies_Hz"]
    assert freq == sorted(freq) and len(data["modes"]) == 6
    assert all(len(m["shape"]) == 6 for m in data["modes"])
    pose = np.array([0, 0, 0, 0, 0, np.radians(5)])
    np.testing.assert_allclose(data["stiffness_matrix"], stiffness_matrix(VIBRATION, pose))


def test_cli_stiffness_without_leg_stiffness_is_bad_input(capsys, tmp_path):
    path = tmp_path / "bare.yaml"
    path.write_text("name: bare\nhome_height_m: 1.0\n"
                    "base_anchors_m: [[1,0,0],[0.5,0.8,0],[-0.5,0.8,0],[-1,0,0],[-0.5,-0.8,0],"
                    "[0.5,-0.8,0]]\nplatform_anchors_m: [[0.5,0.2,0],[0,0.5,0],[-0.5,0.2,0],"
                    "[-0.4,-0.3,0],[0,-0.5,0],[0.4,-0.3,0]]\n")
    code = main(["platform", "stiffness", str(path)])
    err = capsys.readouterr().err
    assert code == 2 and "no leg stiffness (leg_stiffness_N_m)" in err and err.count("\n") == 1
