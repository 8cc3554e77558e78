from __future__ import annotations

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, TABLE1, VIBRATION, general_platform, random_poses

from dynsim import DynsimError
from dynsim.spatial import rpy_rate_matrix, rpy_to_matrix, skew
from dynsim.stewart import (
    jacobian,
    platform_load,
    pose_rate_to_twist,
    singularity_measures,
    static_forces,
    twist_to_pose_rate,
)

PLATFORMS = [VIBRATION, HEXAPOD, general_platform()]
IDS = [p.name for p in PLATFORMS]


def _fd_jacobian(platform, pose, h=1e-6):
    cols = []
    for k in range(6):
        d = np.zeros(6)
        d[k] = h
        cols.append((platform.leg_lengths(pose + d) - platform.leg_lengths(pose - d)) / (2 * h))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("platform", PLATFORMS, ids=IDS)
def test_pose_rate_jacobian_matches_finite_differences_of_ik(platform):
    poses = random_poses(10, TABLE1 * 2, seed=3)
    jac = jacobian(platform, poses)
    assert jac.shape == (10, 6, 6)
    for pose, j in zip(poses, jac, strict=True):
        assert np.abs(j - _fd_jacobian(platform, pose)).max() < 1e-8


@pytest.mark.parametrize("platform", PLATFORMS, ids=IDS)
def test_twist_jacobian_matches_a_small_rigid_motion(platform):
    """l(exp([ω]t) R, p + v t) differentiated at t = 0 equals J_t [v; ω]."""
    rng = np.random.default_rng(5)
    pose = random_poses(1, TABLE1, seed=4)[0]
    twist = rng.normal(size=6)
    h = 1e-6
    rot = rpy_to_matrix(pose[3:])
    from dynsim.spatial import matrix_to_rpy, rot_axis

    def moved(t):
        w = twist[3:]
        r = rot_axis(w / np.linalg.norm(w), np.linalg.norm(w) * t) @ rot
        return np.concatenate([pose[:3] + twist[:3] * t, matrix_to_rpy(r)])

    rate = (platform.leg_lengths(moved(h)) - platform.leg_lengths(moved(-h))) / (2 * h)
    np.testing.assert_allclose(jacobian(platform, pose, "twist") @ twist, rate, atol=1e-8)


def test_rpy_rate_matrix_gives_the_angular_velocity():
    rng = np.random.default_rng(7)
    rpy, rate = rng.uniform(-1, 1, 3), rng.normal(size=3)
    h = 1e-6
    rdot = (rpy_to_matrix(rpy + h * rate) - rpy_to_matrix(rpy - h * rate)) / (2 * h)
    omega_skew = rdot @ rpy_to_matrix(rpy).T
    np.testing.assert_allclose(omega_skew, skew(rpy_rate_matrix(rpy) @ rate), atol=1e-8)
    assert np.linalg.det(rpy_rate_matrix([0.3, 0.4, 0.5])) == pytest.approx(np.cos(0.4))


def test_pose_rate_and_twist_maps_are_inverse():
    poses = random_poses(5, TABLE1, seed=8)
    rates = random_poses(5, np.ones(6), seed=9)
    twists = pose_rate_to_twist(poses, rates)
    np.testing.assert_allclose(twist_to_pose_rate(poses, twists), rates, atol=1e-12)
    lhs = np.einsum("tij,tj->ti", jacobian(VIBRATION, poses), rates)
    rhs = np.einsum("tij,tj->ti", jacobian(VIBRATION, poses, "twist"), twists)
    np.testing.assert_allclose(lhs, rhs, atol=1e-12)


@pytest.mark.parametrize("form", ["pose_rate", "twist"])
@pytest.mark.parametrize("platform", PLATFORMS, ids=IDS)
def test_virtual_work_and_statics(platform, form):
    poses = random_poses(8, TABLE1, seed=11)
    forces = random_poses(8, np.full(6, 2e4), seed=12)
    rates = random_poses(8, np.ones(6), seed=13)
    velocity = rates if form == "pose_rate" else pose_rate_to_twist(poses, rates)
    load = platform_load(platform, poses, forces, form)
    leg_rates = np.einsum("tij,tj->ti", jacobian(platform, poses, form), velocity)
    np.testing.assert_allclose(np.sum(forces * leg_rates, axis=1),
                               np.sum(load * velocity, axis=1), rtol=1e-12, atol=1e-8)
    np.testing.assert_allclose(static_forces(platform, poses, load, form), forces, atol=1e-6)


def test_static_forces_of_a_vertical_load_at_home():
    """A weight W on the simulator's platform centre is carried by the vertical legs only."""
    weight = 1000.0 * 9.8
    tau = static_forces(VIBRATION, np.zeros(6), [0, 0, -weight, 0, 0, 0])
    np.testing.assert_allclose(tau[:3], -weight / 3, rtol=1e-12)
    np.testing.assert_allclose(tau[3:], 0, atol=1e-9)


def test_simulator_is_well_conditioned_at_home():
    cond = singularity_measures(VIBRATION, np.zeros(6))
    assert cond.length_scale == pytest.approx(VIBRATION.characteristic_length)
    assert 1.0 <= float(cond.condition) < 5.0
    assert abs(float(cond.det)) > 0.5


def test_singular_configuration_is_detected():
    """With the platform in the base plane every leg lies in that plane: J loses rank 3."""
    flat = [0, 0, -HEXAPOD.home_height, 0, 0, 0]
    cond = singularity_measures(HEXAPOD, flat)
    assert float(cond.inverse_condition) < 1e-12
    assert float(cond.condition) > 1e12
    assert np.linalg.matrix_rank(jacobian(HEXAPOD, flat, "twist"), tol=1e-9) == 3
    with pytest.raises(DynsimError, match="singular"):
        static_forces(HEXAPOD, flat, [0, 0, -1.0, 0, 0, 0])


def test_nearest_singularity_along_a_motion():
    z = np.linspace(0.0, -HEXAPOD.home_height * 0.999, 200)
    motion = np.zeros((200, 6))
    motion[:, 2] = z
    cond = singularity_measures(HEXAPOD, motion)
    index, value = cond.nearest()
    assert index == 199
    assert value == pytest.approx(cond.inverse_condition.min())
    assert np.all(np.diff(cond.inverse_condition[100:]) < 0)  # worsens monotonically


def test_unknown_form_raises():
    with pytest.raises(DynsimError, match="form"):
        jacobian(VIBRATION, np.zeros(6), "spatial")


def test_one_ik_evaluation_gives_the_lengths_and_the_pose_rate_jacobian():
    from dynsim.stewart.jacobian import lengths_and_jacobian

    poses = random_poses(4, TABLE1, seed=3)
    lengths, jac = lengths_and_jacobian(VIBRATION, poses)  # the default form
    np.testing.assert_allclose(lengths, VIBRATION.leg_lengths(poses), rtol=0, atol=1e-15)
    np.testing.assert_allclose(jac, jacobian(VIBRATION, poses, "pose_rate"), rtol=0, atol=1e-15)


def test_the_default_platform_load_is_the_wrench_of_the_leg_forces():
    """Leg i pushes the platform with τ_i along its axis at its anchor: the load is the sum
    of those forces and of their moments about the platform origin (base axes)."""
    pose = np.array([0.03, -0.02, 0.05, 0.1, -0.05, 0.2])
    tau = np.array([100.0, -50.0, 30.0, 80.0, -20.0, 60.0])
    legs, arms, _ = VIBRATION.legs(pose[None])
    force = tau[:, None] * legs[0] / np.linalg.norm(legs[0], axis=1)[:, None]
    wrench = np.concatenate([force.sum(axis=0), np.cross(arms[0], force).sum(axis=0)])
    np.testing.assert_allclose(platform_load(VIBRATION, pose, tau), wrench, rtol=1e-12)


def test_rate_conversions_keep_any_leading_batch_shape():
    poses = random_poses(6, TABLE1, seed=4).reshape(2, 3, 6)
    rates = random_poses(6, TABLE1, seed=5).reshape(2, 3, 6)
    twist = pose_rate_to_twist(poses, rates)
    assert twist.shape == (2, 3, 6)
    for i, j in np.ndindex(2, 3):
        np.testing.assert_allclose(twist[i, j], pose_rate_to_twist(poses[i, j], rates[i, j]))
    np.testing.assert_allclose(twist_to_pose_rate(poses, twist), rates, rtol=1e-12, atol=1e-15)


def test_a_pitch_of_90_degrees_is_a_singularity_of_the_angles_not_of_the_platform():
    """At pitch = π/2 the pose-rate Jacobian loses rank (the angle rates degenerate); the
    measures are those of the twist Jacobian, which does not."""
    lock = np.array([0.05, -0.02, 0.1, 0.2, np.pi / 2, -0.3])
    assert np.linalg.matrix_rank(jacobian(HEXAPOD, lock, "pose_rate"), tol=1e-9) == 5
    assert float(singularity_measures(HEXAPOD, lock).condition) < 100.0


def test_the_measures_are_those_of_the_normalised_jacobian():
    """cond = ‖J_n‖ ‖J_n⁻¹‖ for J_n = [J_v, J_ω / L]; with L scaled as the platform is, a
    platform twice the size has the same measures."""
    pose = np.array([0.1, -0.1, 0.2, 0.1, 0.0, -0.1])
    for scale in (0.5, 2.0):
        jn = jacobian(HEXAPOD, pose, "twist") / np.r_[np.ones(3), np.full(3, scale)]
        cond = singularity_measures(HEXAPOD, pose, length_scale=scale)
        assert cond.length_scale == scale
        assert float(cond.condition) == pytest.approx(
            np.linalg.norm(jn, 2) * np.linalg.norm(np.linalg.inv(jn), 2), rel=1e-10)
        assert float(cond.inverse_condition) == pytest.approx(1 / float(cond.condition),
                                                              rel=1e-12)
    import dynsim

    double = dynsim.StewartPlatform(2 * HEXAPOD.base_anchors, 2 * HEXAPOD.platform_anchors,
                                    2 * HEXAPOD.home_height)
    big = singularity_measures(double, np.r_[2 * pose[:3], pose[3:]], length_scale=2.0)
    small = singularity_measures(HEXAPOD, pose, length_scale=1.0)
    assert float(big.condition) == pytest.approx(float(small.condition), rel=1e-10)
    assert float(big.det) == pytest.approx(float(small.det), rel=1e-10)


def test_an_exact_singularity_has_infinite_condition_without_a_warning():
    import warnings

    flat = [0, 0, -HEXAPOD.home_height, 0, 0, 0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cond = singularity_measures(HEXAPOD, flat)
    assert float(cond.inverse_condition) == 0.0 and float(cond.condition) == np.inf


def test_bad_input_is_named():
    with pytest.raises(DynsimError, match=r"^pose: expected shape \(6,\) or \(T, 6\)"):
        jacobian(VIBRATION, np.zeros(5))
    with pytest.raises(DynsimError, match=r"one of pose_rate, twist, got 'spatial'$"):
        jacobian(VIBRATION, np.zeros(6), "spatial")
    flat = [0, 0, -HEXAPOD.home_height, 0, 0, 0]
    with pytest.raises(DynsimError, match=r"^static_forces: the Jacobian is singular at the "
                       r"pose$"):
        static_forces(HEXAPOD, flat, [0, 0, -1.0, 0, 0, 0])
