"""Hand Newton–Euler in long batches: recorded once, replayed block by block, against Pinocchio."""

import numpy as np
import pytest

from dynsim.rigid import Payload
from dynsim.serial import dynamics


@pytest.mark.parametrize("name", ["ur5", "stanford_arm", "panda"])
def test_long_batches_agree_with_pinocchio(robot_by_name, name):
    robot = robot_by_name(name)
    count = dynamics.SLAB + 2 * dynamics.CHUNK + 7  # two slabs; blocks, the last one padded
    rng = np.random.default_rng(5)
    q = robot.random_configurations(count, seed=4)
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    payload = Payload(1.5, [0.0, 0.01, 0.05], np.diag([0.002, 0.003, 0.004]))
    gravity = (0.3, -0.2, -9.81)
    hand = robot.inverse_dynamics(q, qd, qdd, gravity=gravity, payload=payload)
    ref = robot.inverse_dynamics(q, qd, qdd, backend="pinocchio", gravity=gravity,
                                 payload=payload)
    assert np.abs(hand - ref).max() < 1e-9 * np.abs(ref).max()
    # the same numbers sample by sample (the direct recursion) as in the batch
    for edge in (dynamics.CHUNK, dynamics.SLAB):  # across a block and a slab boundary
        few = slice(edge - 3, edge + 3)
        alone = robot.inverse_dynamics(q[few], qd[few], qdd[few], gravity=gravity,
                                       payload=payload)
        np.testing.assert_allclose(hand[few], alone, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_joints_at_rest_and_patterns_of_motion(robot_by_name):
    # the recorded recursion depends on which joints move: every pattern gives the right τ
    robot = robot_by_name("stanford_arm")
    q = robot.random_configurations(600, seed=8)
    rng = np.random.default_rng(9)
    for moving in ([], [1], [2, 4], list(range(6))):
        qd = np.zeros_like(q)
        qd[:, moving] = rng.normal(size=(len(q), len(moving)))
        qdd = np.roll(qd, 1, axis=1)
        hand = robot.inverse_dynamics(q, qd, qdd)
        ref = robot.inverse_dynamics(q, qd, qdd, backend="pinocchio")
        assert np.abs(hand - ref).max() < 1e-9 * np.abs(ref).max()


def test_a_chain_cannot_change_in_place_and_each_payload_gets_its_own_torques(robot_by_name):
    """The recursion's constants are prepared once per chain and payload: alternating payloads
    give each its own torques (the static torque grows with the payload's weight), and a
    chain's arrays cannot be changed under the prepared constants."""
    from dataclasses import replace

    chain = robot_by_name("ur5").chain
    q = robot_by_name("ur5").random_configurations(300, seed=2)
    zero = np.zeros_like(q)
    light, heavy = Payload(1.0, (0.0, 0.0, 0.1)), Payload(3.0, (0.0, 0.0, 0.1))
    bare = dynamics.rnea(chain, q, zero, zero)
    per_kg = dynamics.rnea(chain, q, zero, zero, payload=light) - bare
    for _ in range(2):
        for payload in (heavy, light, None):
            tau = dynamics.rnea(chain, q, zero, zero, payload=payload)
            mass = 0.0 if payload is None else payload.mass
            np.testing.assert_allclose(tau - bare, mass * per_kg, atol=1e-9)  # linear in mass
    with pytest.raises(ValueError, match="read-only"):
        chain.masses[1] = 10.0
    twice = replace(chain, masses=2.0 * chain.masses, coms=chain.coms, inertias=2 * chain.inertias)
    np.testing.assert_allclose(dynamics.rnea(twice, q, zero, zero), 2.0 * bare, rtol=1e-12,
                               atol=1e-12)  # a new chain, not the old one's constants


def test_one_state_gives_one_torque_vector_and_one_mass_matrix(robot_by_name):
    """q of shape (n,): τ of shape (n,) and M of shape (n, n), those of the batch of one and
    Pinocchio's."""
    robot = robot_by_name("ur5")
    q = robot.random_configurations(1, seed=3)[0]
    qd, qdd = np.linspace(-1.0, 1.0, 6), np.linspace(2.0, -1.0, 6)
    tau = dynamics.rnea(robot.chain, q, qd, qdd)
    assert tau.shape == (6,)
    np.testing.assert_array_equal(tau, dynamics.rnea(robot.chain, q[None], qd[None], qdd[None])[0])
    ref = robot.inverse_dynamics(q, qd, qdd, backend="pinocchio")
    assert np.abs(tau - ref).max() < 1e-9 * np.abs(ref).max()
    m = dynamics.mass_matrix(robot.chain, q)
    assert m.shape == (6, 6)
    np.testing.assert_allclose(m, robot.mass_matrix(q, backend="pinocchio"), rtol=0,
                               atol=1e-9 * np.abs(m).max())
