"""Contracts of the DH table read from a chain: the odd chains, the documented conventions.

The oracle is the chain's own forward kinematics (the table must reproduce it) and the
conventions the module states: DH frame 0 sits where axis 1 passes nearest the base
origin; a row of parallel axes has α = 0, never π (``sign = −1`` where an axis points
back); coincident axes keep the previous x (no length, twist or turn between them);
a table whose forward kinematics does not match is refused.
"""

import numpy as np
import pytest

from dynsim.serial.chain import Chain
from dynsim.serial.dh import dh_from_spec, dh_table
from dynsim.serial.kinematics import forward_kinematics
from dynsim.spatial import rot_axis, transform


def _chain(origins, axes, flange=None) -> Chain:
    n = len(origins)
    zero = np.zeros(n)
    return Chain("test", tuple(f"j{i}" for i in range(n)), np.asarray(origins, float),
                 np.asarray(axes, float), np.zeros(n, bool), np.ones(n), np.zeros((n, 3)),
                 np.tile(np.eye(3), (n, 1, 1)),
                 transform(rot_axis([0.6, 0.0, 0.8], 0.4), [0.05, 0.02, 0.1])
                 if flange is None else flange, np.full(n, -np.pi), np.full(n, np.pi),
                 np.ones(n), np.ones(n), zero, zero, np.zeros((n, 2)))


def _reproduces(chain, table, count=30):
    assert table is not None
    q = np.random.default_rng(0).uniform(-np.pi, np.pi, (count, chain.dof))
    np.testing.assert_allclose(table.forward(q), forward_kinematics(chain, q), atol=1e-12)
    np.testing.assert_allclose(table.forward(q[0]), forward_kinematics(chain, q[0]), atol=1e-12)


def _rigid(pose):
    np.testing.assert_allclose(pose[:3, :3] @ pose[:3, :3].T, np.eye(3), atol=1e-12)
    assert np.linalg.det(pose[:3, :3]) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("axis", [[0.3, 0.5, 0.8], [1.0, 0.0, 0.0]])
def test_a_one_joint_chain_has_a_table(axis):
    # any x perpendicular to the axis will do: none is obvious, or x itself is the axis
    axis = np.array(axis) / np.linalg.norm(axis)
    chain = _chain([transform(np.eye(3), [0.1, 0.2, 0.3])], [axis])
    table = dh_table(chain)
    _reproduces(chain, table)
    _rigid(table.base)  # DH frame 0 is a frame
    _rigid(table.tool)


def test_coincident_axes_keep_the_previous_x():
    # joints 1, 2 on one line (no previous x yet), joints 3, 4 on another, 5 skew
    turn = transform(rot_axis([1.0, 0.0, 0.0], 0.7), [0.3, 0.0, 0.0])
    chain = _chain([transform(rot_axis([0.0, 1.0, 0.0], 0.2), [0.1, 0.0, 0.2]),
                    transform(np.eye(3), [0.0, 0.0, 0.15]), turn,
                    transform(np.eye(3), [0.0, 0.0, -0.25]),
                    transform(rot_axis([0.0, 1.0, 0.0], 1.0), [0.2, 0.1, 0.0])],
                   [[0, 0, 1]] * 5)
    table = dh_table(chain)
    _reproduces(chain, table)
    for link in (0, 2):  # between coincident axes: no length, no twist, no turn
        assert table.a[link] == pytest.approx(0.0, abs=1e-15)
        assert table.alpha[link] == pytest.approx(0.0, abs=1e-15)
        assert table.theta[link] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("directions", [[1, -1, 1, -1], [1, 1, -1, -1], [-1, 1, 1, 1]])
def test_parallel_axes_have_zero_twist_and_the_sign_says_which_way_they_point(directions):
    origins = [np.eye(4)] + [transform(np.eye(3), [0.3, 0.1 * k, 0.05]) for k in range(3)]
    chain = _chain(origins, [[0, 0, s] for s in directions])
    table = dh_table(chain)
    _reproduces(chain, table)
    np.testing.assert_allclose(table.alpha[:-1], 0.0, atol=1e-12)
    expected = np.cumprod(np.r_[1.0, np.asarray(directions[1:]) * directions[:-1]])
    np.testing.assert_array_equal(table.sign, expected)  # −1 where the axis turned back


@pytest.mark.parametrize("name", ["ur5", "puma560", "panda", "kinova_gen2"])
def test_dh_frame_0_is_where_axis_1_passes_nearest_the_base_origin(robot_by_name, name):
    table = dh_table(robot_by_name(name).chain)
    origin, z = table.base[:3, 3], table.base[:3, 2]
    assert abs(origin @ z) < 1e-12


def test_the_table_of_a_spec_with_a_slide_is_the_arm(robot_by_name):
    robot = robot_by_name("stanford_arm")
    table = dh_from_spec(robot.spec)
    np.testing.assert_array_equal(table.prismatic, robot.prismatic)
    q = robot.random_configurations(20, seed=1)
    np.testing.assert_allclose(table.forward(q), robot.forward_kinematics(q), atol=1e-12)


def test_a_table_that_does_not_reproduce_the_chain_is_refused():
    # axes 1e-10 rad apart count as parallel (PARALLEL = 1e-9), but a metre apart along
    # the common normal their true DH frames are far from the parallel ones
    chain = _chain([np.eye(4), transform(rot_axis([0.0, 1.0, 0.0], 1e-10), [1.0, 0.0, 0.0]),
                    transform(np.eye(3), [0.3, 0.0, 0.0])],
                   [[0, 0, 1]] * 3, flange=transform(np.eye(3), [5.0, 0.0, 0.0]))
    assert dh_table(chain) is None
