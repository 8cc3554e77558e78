"""Closed-form IK and the DH table of a chain: round trips on random arms of both families.

The arms are random DH tables of each family turned into chains whose joint frames are
rotated at random and whose axes point either way (as URDF files have them), so the DH
table has to be found from the joint axes alone; the oracle is forward kinematics.
"""

import numpy as np
import pytest
from _arm_families import family_rows

from dynsim.catalog import catalog
from dynsim.serial.chain import Chain
from dynsim.serial.closed_form import arm_family, closed_form
from dynsim.serial.dh import dh_table
from dynsim.serial.kinematics import forward_kinematics
from dynsim.spatial import rot_axis, rotx, rotz, transform

FAMILIES = {"puma560": "puma", "kinova_gen2": "puma", "ur3": "ur", "ur5": "ur", "ur10": "ur",
            "z1": "ur"}


def _random_rotation(rng) -> np.ndarray:
    axis = rng.normal(size=3)
    return rot_axis(axis / np.linalg.norm(axis), rng.uniform(-np.pi, np.pi))


def _disguised_chain(a, d, alpha, theta, rng) -> Chain:
    """A revolute chain with standard-DH kinematics, joint frames rotated at random.

    Joint i's frame is the DH frame i−1 turned by a random rotation B_i, so its axis is
    ±B_iᵀ z (the sign at random: a URDF axis may point either way).
    """
    n = len(a)
    turns = [_random_rotation(rng) for _ in range(n)]
    flips = rng.choice([-1.0, 1.0], n)
    base = transform(_random_rotation(rng), rng.uniform(-0.3, 0.3, 3))
    links = [transform(rotz(t) @ rotx(al), [x * np.cos(t), x * np.sin(t), z])
             for t, z, x, al in zip(theta, d, a, alpha, strict=True)]
    origins, axes, before = np.zeros((n, 4, 4)), np.zeros((n, 3)), base
    for i in range(n):
        frame = transform(turns[i])  # joint frame i = DH frame i−1 · B_i
        origins[i] = before @ frame
        axes[i] = flips[i] * turns[i].T @ [0.0, 0.0, 1.0]
        before = np.linalg.inv(frame) @ links[i]
    tool = transform(_random_rotation(rng), rng.uniform(-0.1, 0.1, 3))
    zero = np.zeros(n)
    return Chain("random", tuple(f"j{i}" for i in range(n)), origins, axes,
                 np.zeros(n, dtype=bool), np.ones(n), np.zeros((n, 3)),
                 np.tile(np.eye(3), (n, 1, 1)), before @ tool, np.full(n, -np.inf),
                 np.full(n, np.inf), np.ones(n), np.ones(n), zero, zero, np.zeros((n, 2)))


def _random_arm(family: str, rng) -> Chain:
    theta = rng.uniform(-np.pi, np.pi, 6)
    return _disguised_chain(*family_rows(family, rng), theta, rng)


def _wrapped(x: np.ndarray) -> np.ndarray:
    return (x + np.pi) % (2 * np.pi) - np.pi


@pytest.mark.parametrize("name", sorted(catalog()))
def test_dh_table_reproduces_every_catalog_chain(robot_by_name, name):
    chain = robot_by_name(name).chain
    table = dh_table(chain)
    assert table is not None
    q = robot_by_name(name).random_configurations(50, seed=11)
    np.testing.assert_allclose(table.forward(q), forward_kinematics(chain, q), atol=1e-12)
    solver = closed_form(chain)
    assert (solver and solver.family) == FAMILIES.get(name)


def test_dh_table_of_a_chain_whose_joint_frames_are_turned():
    rng = np.random.default_rng(3)
    n = 7
    chain = _disguised_chain(rng.uniform(-0.4, 0.4, n), rng.uniform(-0.4, 0.4, n),
                             rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n), rng)
    table = dh_table(chain)
    q = rng.uniform(-np.pi, np.pi, (40, n))
    np.testing.assert_allclose(table.forward(q), forward_kinematics(chain, q), atol=1e-12)
    assert arm_family(table) is None  # seven joints: neither family


@pytest.mark.parametrize("family", ["puma", "ur"])
def test_closed_form_round_trip_on_random_arms(family):
    rng = np.random.default_rng({"puma": 1, "ur": 2}[family])
    for _ in range(12):
        chain = _random_arm(family, rng)
        solver = closed_form(chain)
        assert solver is not None and solver.family == family
        q = rng.uniform(-np.pi, np.pi, (60, 6))
        targets = forward_kinematics(chain, q)
        branches = solver.solve(targets)  # (60, 8, 6)
        found = ~np.isnan(branches).any(axis=2)
        poses = forward_kinematics(chain, np.where(found[..., None], branches, 0.0).reshape(-1, 6))
        error = np.abs(poses.reshape(60, 8, 4, 4) - targets[:, None]).max(axis=(2, 3))
        assert error[found].max() < 1e-12 * max(1.0, np.abs(targets[..., :3, 3]).max())
        # the configuration the pose came from is one of the branches (none is lost)
        assert np.all(np.nanmin(np.abs(_wrapped(branches - q[:, None])).max(axis=2), axis=1)
                      < 1e-6)
        # branches are distinct solutions, not copies of one
        distinct = [len({tuple(np.round(b, 6)) for b in sol[ok]}) == ok.sum()
                    for sol, ok in zip(branches, found, strict=True)]
        assert all(distinct)


def test_unreachable_pose_has_no_branch(robot_by_name):
    for name in ("ur5", "puma560"):
        robot = robot_by_name(name)
        far = transform(np.eye(3), [3.0, 0.0, 0.5])
        assert np.isnan(robot.ik_branches(far[None])).all()
