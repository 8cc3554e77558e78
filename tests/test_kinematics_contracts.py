"""Contracts of the hand kinematics the planner's rates read: J̇ is the time derivative of
the Jacobian along the motion, the Yoshikawa measure is the product of the singular values
of the reach-scaled Jacobian, and bad joint vectors are refused in one line.

Oracles: fourth-order finite differences of J(q(t)) on smooth trajectories (revolute and
prismatic joints, six and seven joints), the singular value decomposition.
"""

from __future__ import annotations

import numpy as np
import pytest
from _mechanics import derivative, sine_trajectory

from dynsim.errors import ShapeError
from dynsim.serial.kinematics import arm_state, dexterity, forward_kinematics


@pytest.mark.parametrize("name", ["puma560", "stanford_arm", "ur5", "panda"])
def test_jacobian_dot_is_the_time_derivative_of_the_jacobian(robot_by_name, name):
    robot = robot_by_name(name)
    trajectory = sine_trajectory(robot, seed=31)
    t = np.linspace(0.0, 2.0, 6)
    q, qd, _ = trajectory(t)
    expected = derivative(lambda s: robot.jacobian(trajectory(t + s)[0]), 1e-4)
    got = robot.state(q).jacobian_dot(qd)
    scale = np.abs(expected).max()
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-8 * scale)
    assert scale > 0.1
    # one state: the same columns, shape (6, n)
    np.testing.assert_allclose(robot.state(q[2]).jacobian_dot(qd[2]), got[2], rtol=0,
                               atol=1e-12 * scale)


def test_the_arm_state_is_the_forward_kinematics_and_jacobian_at_q(robot_by_name):
    robot = robot_by_name("stanford_arm")
    q = robot.random_configurations(3, seed=5)
    state = arm_state(robot.chain, q)
    np.testing.assert_array_equal(state.flange, robot.forward_kinematics(q))
    np.testing.assert_array_equal(state.jacobian, robot.jacobian(q))
    assert state.frames.shape == (3, robot.dof, 4, 4)


@pytest.mark.parametrize("n", [3, 6, 7])
def test_dexterity_is_read_from_the_scaled_singular_values(n):
    """Manipulability: sqrt(det(J Jᵀ)) for n >= 6 and sqrt(det(Jᵀ J)) for fewer joints, both
    the product of J's singular values; inverse condition number σ_min / σ_max; with the
    linear rows divided by the length; the caller's J is left as it was."""
    jac = np.random.default_rng(n).normal(size=(4, 6, n))
    before = jac.copy()
    scaled = jac.copy()
    scaled[:, :3, :] /= 0.8
    sv = np.linalg.svd(scaled, compute_uv=False)
    conditioning, manipulability = dexterity(jac, 0.8)
    np.testing.assert_allclose(manipulability, np.prod(sv, axis=-1), rtol=1e-12)
    np.testing.assert_allclose(conditioning, sv[:, -1] / sv[:, 0], rtol=1e-12)
    np.testing.assert_array_equal(jac, before)
    one = dexterity(jac[0], 0.8)
    assert one[0] == pytest.approx(conditioning[0], rel=1e-12)
    assert one[1] == pytest.approx(manipulability[0], rel=1e-12)
    unscaled = np.prod(np.linalg.svd(jac, compute_uv=False), axis=-1)
    np.testing.assert_allclose(dexterity(jac)[1], unscaled, rtol=1e-12)
    # a Jacobian written out by hand, in integers: 2 I with the linear rows halved
    assert dexterity(2 * np.eye(6, dtype=int), 2.0) == pytest.approx((0.5, 8.0), rel=1e-15)
    assert dexterity(np.diag([1.0, 1, 1, 4, 4, 4]), 0.5) == pytest.approx((0.5, 512.0),
                                                                          rel=1e-15)


@pytest.mark.parametrize("smallest", [0.05, 0.012, 0.008, 1e-3, 1e-6, 1e-9, 1e-13])
def test_the_inverse_condition_number_is_exact_close_to_a_singularity(smallest):
    """J = U diag(1, ..., smallest) Vᵀ (random orthogonal U, V): σ_min / σ_max and Π σ are
    those of J's SVD to 1e-12 relative however small σ_min, on either side of the Gram
    floor."""
    rng = np.random.default_rng(7)
    u, _ = np.linalg.qr(rng.normal(size=(3, 6, 6)))
    v, _ = np.linalg.qr(rng.normal(size=(3, 6, 6)))
    sv = np.array([1.0, 0.8, 0.6, 0.5, 0.3, smallest])
    jac = u @ (sv[:, None] * np.swapaxes(v, 1, 2))
    conditioning, manipulability = dexterity(jac)
    exact = np.linalg.svd(jac, compute_uv=False)
    np.testing.assert_allclose(conditioning, exact[:, -1] / exact[:, 0], rtol=1e-12)
    np.testing.assert_allclose(manipulability, np.prod(exact, axis=1), rtol=1e-12)
    assert abs(conditioning - smallest).max() < 1e-14  # J rounded: ~n eps off


def test_a_singular_jacobian_measures_zero_not_nan():
    """Rank 5 (two equal columns): det(J Jᵀ) is zero up to round-off, of either sign."""
    jac = np.random.default_rng(1).normal(size=(20, 6, 6))
    jac[:, :, 5] = jac[:, :, 4]
    conditioning, manipulability = dexterity(jac)
    assert np.all(np.isfinite(manipulability)) and manipulability.max() < 1e-5
    assert np.all(np.isfinite(conditioning)) and conditioning.max() < 1e-14


@pytest.mark.parametrize(("q", "message"), [
    (np.zeros(5), r"^q must have shape \(6,\) or \(T, 6\), got \(5,\)$"),
    (np.zeros((2, 2, 6)), r"^q must have shape \(6,\) or \(T, 6\), got \(2, 2, 6\)$"),
    (np.r_[np.zeros(5), np.nan], r"^q holds non-finite values$"),
])
def test_a_bad_joint_vector_is_refused_in_one_line(robot_by_name, q, message):
    with pytest.raises(ShapeError, match=message):
        forward_kinematics(robot_by_name("ur5").chain, q)
