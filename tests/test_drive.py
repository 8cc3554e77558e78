"""Paul's drive transform: end poses, straight line, rotations, special cases, derivatives."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

import dynsim
from dynsim.errors import ShapeError
from dynsim.motion.drive import Drive, drive_transform
from dynsim.spatial import log3, pose_to_matrix, rot_axis, rotx, rotz, skew, transform

RNG = np.random.default_rng(20240607)
R_GRID = np.linspace(0.0, 1.0, 41)


def random_pose(rng: np.random.Generator) -> np.ndarray:
    return pose_to_matrix(rng.uniform(-1, 1, 3), rng.uniform(-np.pi, np.pi, 3))


PAIRS = [(random_pose(RNG), random_pose(RNG)) for _ in range(50)]


@pytest.mark.parametrize("pair", PAIRS[:50])
def test_hits_both_ends_and_stays_on_the_segment(pair):
    p1, p2 = pair
    poses = drive_transform(p1, p2, R_GRID)
    assert poses.shape == (41, 4, 4)
    assert np.abs(poses[0] - p1).max() < 1e-12
    assert np.abs(poses[-1] - p2).max() < 1e-12
    line = p1[:3, 3] + R_GRID[:, None] * (p2[:3, 3] - p1[:3, 3])
    assert np.abs(poses[:, :3, 3] - line).max() < 1e-12
    rot = poses[:, :3, :3]
    assert np.abs(np.swapaxes(rot, 1, 2) @ rot - np.eye(3)).max() < 1e-12


@pytest.mark.parametrize("pair", PAIRS[:20])
def test_parameters_satisfy_paul_equations(pair):
    """Eqs. 16-18 (third column of D) and eqs. 21-23 (Ra(1)⁻¹ D is a pure rotation about z)."""
    p1, p2 = pair
    d = Drive(p1, p2)
    n1, o1, a1 = p1[:3, :3].T
    n2, o2, a2 = p2[:3, :3].T
    sp, cp, st, ct = np.sin(d.psi), np.cos(d.psi), np.sin(d.theta), np.cos(d.theta)
    assert np.isclose(cp * st, n1 @ a2, atol=1e-12)
    assert np.isclose(sp * st, o1 @ a2, atol=1e-12)
    assert np.isclose(ct, a1 @ a2, atol=1e-12)
    assert 0.0 <= d.theta <= np.pi and -np.pi < d.phi <= np.pi and -np.pi < d.psi <= np.pi
    ro = rot_axis(d.axis, d.theta).T @ (p1[:3, :3].T @ p2[:3, :3])
    assert np.abs(ro - rotz(d.phi)).max() < 1e-12
    assert np.allclose([d.x, d.y, d.z], p1[:3, :3].T @ (p2[:3, 3] - p1[:3, 3]), atol=1e-14)


@pytest.mark.parametrize("pair", PAIRS[:20])
def test_orientation_is_start_rotated_by_swing_then_twist(pair):
    """Independent construction with matrix exponentials of the two rotations."""
    p1, p2 = pair
    d = Drive(p1, p2)
    k = np.array([-np.sin(d.psi), np.cos(d.psi), 0.0])
    for r in (0.0, 0.25, 0.6, 1.0):
        expected = p1[:3, :3] @ expm(r * d.theta * skew(k)) @ expm(r * d.phi * skew([0, 0, 1]))
        assert np.abs(d.pose(r)[:3, :3] - expected).max() < 1e-12


@pytest.mark.parametrize("pair", PAIRS[:20])
def test_approach_vector_moves_on_the_great_circle(pair):
    p1, p2 = pair
    d = Drive(p1, p2)
    a1, a2 = p1[:3, 2], p2[:3, 2]
    a = d.pose(R_GRID)[:, :3, 2]
    assert np.allclose(a @ a1, np.cos(R_GRID * d.theta), atol=1e-12)
    normal = np.cross(a1, a2)
    assert np.abs(a @ normal).max() < 1e-12


def test_identical_orientations_give_pure_translation():
    p1 = pose_to_matrix([0.1, 0.2, 0.3], np.radians([180, 10, 30]))
    p2 = pose_to_matrix([0.5, -0.2, 0.1], np.radians([180, 10, 30]))
    d = Drive(p1, p2)
    assert (d.psi, d.theta) == (0.0, 0.0) and abs(d.phi) < 1e-12
    poses = d.pose(R_GRID)
    assert np.abs(poses[:, :3, :3] - p1[:3, :3]).max() < 1e-12
    assert np.abs(poses[-1] - p2).max() < 1e-12
    assert np.allclose(d.velocity(0.3), np.r_[p2[:3, 3] - p1[:3, 3], 0, 0, 0], atol=1e-12)


def test_pure_rotation_about_approach():
    p1 = pose_to_matrix([0.4, 0.0, 0.2], np.radians([180, 0, 0]))
    p2 = p1 @ transform(rotz(2.5))
    d = Drive(p1, p2)
    assert (d.psi, d.theta) == (0.0, 0.0) and np.isclose(d.phi, 2.5, atol=1e-12)
    assert d.length == 0.0 and np.isclose(d.angle, 2.5)
    for r in R_GRID:
        assert np.abs(d.pose(r) - p1 @ transform(rotz(2.5 * r))).max() < 1e-12


@pytest.mark.parametrize("twist", [0.0, 0.7, -2.0, np.pi])
def test_approach_reversed_is_one_half_turn(twist):
    """θ = π: ψ chosen so that k is D's own half-turn axis; then φ = 0."""
    p1 = pose_to_matrix([0.3, 0.1, 0.2], np.radians([20, -30, 50]))
    p2 = p1 @ transform(rotx(np.pi) @ rotz(twist), [0.1, 0.0, -0.2])
    d = Drive(p1, p2)
    assert d.theta == np.pi and abs(d.phi) < 1e-12
    assert -np.pi < d.psi <= np.pi  # the documented range, also where ψ = β/2 − π/2 = −π
    # D = Rx(π) Rz(t) is the half turn about (cos t/2, −sin t/2, 0): k is that axis itself
    np.testing.assert_allclose(d.axis, [np.cos(twist / 2), -np.sin(twist / 2), 0.0],
                               atol=1e-12)
    assert np.abs(d.pose(1.0) - p2).max() < 1e-12
    rel = np.swapaxes(p1[:3, :3], 0, 1) @ d.pose(R_GRID)[:, :3, :3]
    assert np.abs(rel - rot_axis(d.axis, np.pi * R_GRID)).max() < 1e-12
    assert np.allclose(d.pose(R_GRID)[:, :3, 2] @ p1[:3, 2], np.cos(np.pi * R_GRID), atol=1e-12)


def test_nearly_degenerate_still_exact():
    p1 = pose_to_matrix([0, 0, 0], [0, 0, 0])
    for eps in (1e-14, 1e-11, 1e-8):
        for base in (0.0, np.pi):
            p2 = pose_to_matrix([0.1, 0, 0], [base + eps, 0, 0.3])
            assert np.abs(drive_transform(p1, p2, 1.0) - p2).max() < 1e-12


@pytest.mark.parametrize("pair", PAIRS[:20])
def test_r_derivatives_match_finite_differences(pair):
    d = Drive(*pair)
    r = np.linspace(0.05, 0.95, 10)
    h = 1e-6
    rot = lambda x: d.pose(x)[:, :3, :3]  # noqa: E731
    w_fd = log3(rot(r + h) @ np.swapaxes(rot(r - h), 1, 2)) / (2 * h)
    v_fd = (d.pose(r + h)[:, :3, 3] - d.pose(r - h)[:, :3, 3]) / (2 * h)
    vel = d.velocity(r)
    assert np.abs(vel[:, :3] - v_fd).max() < 1e-8
    assert np.abs(vel[:, 3:] - w_fd).max() < 1e-7
    acc_fd = (d.velocity(r + h) - d.velocity(r - h)) / (2 * h)
    assert np.abs(d.acceleration(r) - acc_fd).max() < 1e-7
    # |ω_r| is the constant angular length sqrt(θ² + φ²)
    assert np.allclose(np.linalg.norm(vel[:, 3:], axis=1), d.angle, atol=1e-12)


def test_shapes_and_top_level_export():
    p1, p2 = PAIRS[0]
    assert dynsim.drive_transform(p1, p2, 0.5).shape == (4, 4)
    d = dynsim.Drive(p1, p2)
    assert d.velocity(0.5).shape == (6,) and d.acceleration(R_GRID).shape == (41, 6)
    assert d.acceleration(0.5).shape == (6,)
    listed = dynsim.Drive(p1.tolist(), p2.tolist())  # stored as the validated arrays
    for pose, given in ((listed.start, p1), (listed.end, p2)):
        assert isinstance(pose, np.ndarray) and not pose.flags.writeable
        np.testing.assert_array_equal(pose, given)
    assert d.relative(R_GRID).shape == (41, 4, 4)
    assert np.abs(p1 @ d.relative(1.0) - p2).max() < 1e-12


@pytest.mark.parametrize("bad", [np.eye(3), np.full((4, 4), np.nan), np.diag([2.0, 1, 1, 1]),
                                 np.diag([-1.0, 1, 1, 1])])
def test_rejects_non_rigid_poses(bad):
    with pytest.raises(ShapeError, match="^start_pose: expected a finite rigid"):
        Drive(bad, np.eye(4))
    with pytest.raises(ShapeError, match="^end_pose: expected a finite rigid"):
        Drive(np.eye(4), bad)


def test_is_rigid_is_batched():
    from dynsim.spatial import is_rigid

    good = np.stack([p for p, _ in PAIRS[:3]])
    bad = good.copy()
    bad[1, 0, 0] += 1e-6
    bad[2, 3, 3] = np.nan
    assert is_rigid(good).tolist() == [True, True, True]
    assert is_rigid(bad).tolist() == [True, False, False]
    assert not is_rigid(np.diag([-1.0, 1, 1, 1])) and not is_rigid(np.eye(3))
