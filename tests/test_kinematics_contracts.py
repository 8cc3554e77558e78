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
from dynsim.serial.kinematics import arm_state, forward_kinematics, manipulability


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
def test_manipulability_is_the_product_of_the_scaled_singular_values(n):
    """sqrt(det(J Jᵀ)) for n >= 6 and sqrt(det(Jᵀ J)) for fewer joints are both the product
    of J's singular values, with the linear rows divided by the length; the caller's J is
    left as it was."""
    jac = np.random.default_rng(n).normal(size=(4, 6, n))
    before = jac.copy()
    scaled = jac.copy()
    scaled[:, :3, :] /= 0.8
    expected = np.prod(np.linalg.svd(scaled, compute_uv=False), axis=-1)
    np.testing.assert_allclose(manipulability(jac, 0.8), expected, rtol=1e-12)
    np.testing.assert_array_equal(jac, before)
    assert manipulability(jac[0], 0.8) == pytest.approx(expected[0], rel=1e-12)
    unscaled = np.prod(np.linalg.svd(jac, compute_uv=False), axis=-1)
    np.testing.assert_allclose(manipulability(jac), unscaled, rtol=1e-12)
    # a Jacobian written out by hand, in integers
    assert manipulability(2 * np.eye(6, dtype=int), 2.0) == pytest.approx(8.0, rel=1e-15)


def test_a_singular_jacobian_measures_zero_not_nan():
    """Rank 5 (two equal columns): det(J Jᵀ) is zero up to round-off, of either sign."""
    jac = np.random.default_rng(1).normal(size=(20, 6, 6))
    jac[:, :, 5] = jac[:, :, 4]
    measure = manipulability(jac)
    assert np.all(np.isfinite(measure)) and measure.max() < 1e-5


@pytest.mark.parametrize(("q", "message"), [
    (np.zeros(5), r"^q must have shape \(6,\) or \(T, 6\), got \(5,\)$"),
    (np.zeros((2, 2, 6)), r"^q must have shape \(6,\) or \(T, 6\), got \(2, 2, 6\)$"),
    (np.r_[np.zeros(5), np.nan], r"^q holds non-finite values$"),
])
def test_a_bad_joint_vector_is_refused_in_one_line(robot_by_name, q, message):
    with pytest.raises(ShapeError, match=message):
        forward_kinematics(robot_by_name("ur5").chain, q)
