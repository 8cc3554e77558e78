"""Contracts of the closed-form IK: any DH table of a family, the edges of the workspace, the
wrist singularity, and a family test that claims a closed form only where it holds.

The tables here are built directly (a :class:`~dynsim.serial.dh.DHTable` is public input to
:class:`~dynsim.serial.closed_form.ClosedForm`), with either sign of every right twist, a
last link of its own and joints that run backwards, which tables read from chains never
have; the oracle is the table's own forward kinematics.
"""

import warnings
from dataclasses import replace

import numpy as np
import pytest
from _arm_families import family_rows

from dynsim.serial.closed_form import ClosedForm, arm_family, closed_form
from dynsim.serial.dh import DHTable
from dynsim.spatial import rot_axis, rotx, transform, wrap_angle


def _random_pose(rng) -> np.ndarray:
    axis = rng.normal(size=3)
    return transform(rot_axis(axis / np.linalg.norm(axis), rng.uniform(-np.pi, np.pi)),
                     rng.uniform(-0.3, 0.3, 3))


def _table(family: str, rng, **rows) -> DHTable:
    """A random DH table of ``family``; ``rows`` overrides entries, e.g. ``a={3: 0.1}``."""
    a, d, alpha = family_rows(family, rng)
    values = {"a": a, "d": d, "alpha": alpha}
    for key, changes in rows.items():
        for k, v in changes.items():
            values[key][k] = v
    return DHTable(base=_random_pose(rng), tool=_random_pose(rng), theta=rng.uniform(-3, 3, 6),
                   sign=rng.choice([-1.0, 1.0], 6), prismatic=np.zeros(6, dtype=bool),
                   **values)


def _assert_solves(table: DHTable, family: str, q: np.ndarray, original: float | None = 1e-6
                   ) -> None:
    """Every branch reproduces its pose by the table's FK; the configuration is among them
    (to ``original`` [rad], unless None)."""
    targets = table.forward(q)
    branches = ClosedForm(table, family).solve(targets)
    assert branches.shape == (len(q), 8, 6)
    found = ~np.isnan(branches).any(axis=2)
    assert found.any(axis=1).all()  # every pose has a branch
    poses = table.forward(np.where(found[..., None], branches, 0.0))
    error = np.abs(poses - targets[:, None]).max(axis=(2, 3))
    assert error[found].max() < 1e-11
    if original is not None:
        gap = np.abs(wrap_angle(branches - q[:, None])).max(axis=2)
        assert np.all(np.nanmin(gap, axis=1) < original)


@pytest.mark.parametrize("family", ["puma", "ur"])
def test_closed_form_solves_any_dh_table_of_its_family(family):
    rng = np.random.default_rng({"puma": 11, "ur": 12}[family])
    for _ in range(10):
        table = _table(family, rng)
        assert arm_family(table) == family
        _assert_solves(table, family, rng.uniform(-np.pi, np.pi, (40, 6)))


def _dh_angles(table: DHTable, q: np.ndarray, joint: int, theta: float) -> np.ndarray:
    """``q`` with joint ``joint`` set so that its DH angle is ``theta``."""
    q = q.copy()
    q[:, joint] = (theta - table.theta[joint]) / table.sign[joint]
    return q


@pytest.mark.parametrize("family", ["puma", "ur"])
def test_a_stretched_elbow_keeps_its_branch(family):
    """On the edge of the workspace round-off puts cos θ a hair beyond ±1: still a solution."""
    rng = np.random.default_rng({"puma": 13, "ur": 14}[family])
    for _ in range(6):
        table = _table(family, rng)
        q = rng.uniform(-np.pi, np.pi, (40, 6))
        if family == "puma":  # the elbow angle β = θ3 + atan2(−s3 d4, a3) is 0 or π
            phi = np.arctan2(-np.sign(table.alpha[2]) * table.d[3], table.a[2])
            stretched = np.r_[_dh_angles(table, q[:20], 2, -phi),
                              _dh_angles(table, q[20:], 2, np.pi - phi)]
        else:  # links 2 and 3 in line, or folded back
            stretched = np.r_[_dh_angles(table, q[:20], 2, 0.0),
                              _dh_angles(table, q[20:], 2, np.pi)]
        # (a stretched elbow is a singularity: the pose pins the joint angles only to ~√ε)
        _assert_solves(table, family, stretched, original=None)


@pytest.mark.parametrize("family", ["puma", "ur"])
def test_at_the_wrist_singularity_the_free_roll_goes_into_one_joint(family):
    """sin θ5 = 0: the two wrist rolls turn about one line; PUMA puts their sum or difference
    into θ6 (θ4 = 0), UR into θ4 (θ6 = 0), DH angles. (A UR-type wrist is a pure roll there
    only if a4 = d5 = 0; see the next test for the others.)"""
    rng = np.random.default_rng({"puma": 15, "ur": 16}[family])
    for _ in range(6):
        table = _table(family, rng) if family == "puma" else _table(family, rng, a={3: 0.0},
                                                                    d={4: 0.0})
        q = rng.uniform(-np.pi, np.pi, (40, 6))
        singular = np.r_[_dh_angles(table, q[:20], 4, 0.0), _dh_angles(table, q[20:], 4, np.pi)]
        _assert_solves(table, family, singular, original=None)
        branches = ClosedForm(table, family).solve(table.forward(singular))
        fixed = 3 if family == "puma" else 5
        theta = table.sign[fixed] * branches[..., fixed] + table.theta[fixed]
        flat = np.abs(np.sin(table.sign[4] * branches[..., 4] + table.theta[4])) < 1e-9
        assert flat.any()
        assert np.abs(wrap_angle(theta[flat])).max() < 1e-9


@pytest.mark.parametrize("q5", [1e-9, 1e-7, np.pi - 1e-8])
def test_a_ur5_near_its_wrist_singularity_keeps_every_digit(robot_by_name, q5):
    """θ5 from its sine and cosine: arccos of the axes' dot product alone lost half the digits
    there (1e-9 pose errors, and reachable poses refused by inverse_kinematics)."""
    robot = robot_by_name("ur5")
    q = robot.random_configurations(30, seed=22) * 0.9
    q[:, 4] = q5
    poses = robot.forward_kinematics(q)
    branches = robot.ik_branches(poses)
    found = ~np.isnan(branches).any(axis=2)
    assert found.any(axis=1).all()
    error = np.abs(robot.forward_kinematics(branches[found]) - poses[np.nonzero(found)[0]])
    assert error.max() < 1e-14
    for pose, seed in zip(poses, q, strict=True):
        np.testing.assert_allclose(robot.forward_kinematics(robot.inverse_kinematics(pose, seed)),
                                   pose, atol=1e-12)


@pytest.mark.parametrize("name", ["ur5", "ur10"])
def test_a_ur_exactly_at_its_wrist_singularity_has_branches_that_reach(robot_by_name, name):
    """At θ5 = 0 or π the axes 2, 3, 4 and 6 are parallel and θ6 is free; θ6 = 0 can leave
    the planar part out of reach (d5 ≠ 0) although another θ6 reaches the pose. Every
    pose made at an exact singularity has branches, and each branch reaches it."""
    robot = robot_by_name(name)
    rng = np.random.default_rng(3)
    q = np.clip(rng.uniform(-np.pi, np.pi, (40, 6)), robot.lower_limits, robot.upper_limits)
    q[:20, 4], q[20:, 4] = 0.0, np.pi
    q[0] = [3.4495, 3.4827, 0.0867, -2.4225, 0.0, -1.3191]  # θ6 = 0 misses here (UR5)
    poses = robot.forward_kinematics(q)
    branches = robot.ik_branches(poses)
    for pose, found in zip(poses, branches, strict=True):
        found = found[~np.isnan(found).any(axis=1)]
        assert len(found), pose
        np.testing.assert_allclose(robot.forward_kinematics(found),
                                   np.broadcast_to(pose, (len(found), 4, 4)), atol=1e-9)


def test_an_unreachable_pose_has_no_branch_and_no_warning():
    rng = np.random.default_rng(17)
    for family in ("puma", "ur"):
        table = _table(family, rng)
        poses = [table.base @ transform(np.eye(3), [5.0, 0.0, 0.0])]  # far beyond reach
        if family == "puma":  # the wrist centre on axis 1, inside the shoulder offset
            assert abs(table.d[1] + table.d[2]) > 0.01
            last = transform(rotx(table.alpha[5]), [table.a[5], 0.0, 0.0])  # Tx a6 · Rx α6
            wrist = transform(np.eye(3), [0.0, 0.0, 0.3 + table.d[5]])
            poses.append(table.base @ wrist @ last @ table.tool)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            branches = ClosedForm(table, family).solve(np.array(poses))
        assert np.isnan(branches).all()


# families: sound (a claimed closed form solves the table) and complete


_BREAKS = {  # one structural condition broken at a time
    "puma": [{"a": {0: 0.1}}, {"alpha": {0: 1.2}}, {"alpha": {1: 0.3}}, {"a": {1: 0.0}},
             {"alpha": {4: 1.0}}, {"a": {4: 0.1}}, {"alpha": {2: 0.0}}, {"alpha": {2: 1.0}},
             {"a": {3: 0.1}}, {"alpha": {3: 1.1}}, {"d": {4: 0.1}}, {"a": {2: 0.0}, "d": {3: 0.0}}],
    "ur": [{"a": {0: 0.1}}, {"alpha": {0: 1.2}}, {"alpha": {1: 0.3}}, {"a": {1: 0.0}},
           {"alpha": {4: 1.0}}, {"a": {4: 0.1}}, {"alpha": {2: 0.4}}, {"alpha": {3: 1.1}},
           {"alpha": {3: 0.0}}, {"a": {2: 0.0}}],
}


@pytest.mark.parametrize("family", ["puma", "ur"])
def test_arm_family_claims_a_closed_form_only_where_it_holds(family):
    rng = np.random.default_rng({"puma": 18, "ur": 19}[family])
    for change in _BREAKS[family]:
        table = _table(family, rng, **change)
        claimed = arm_family(table)
        if claimed is not None:  # then its solver must be exact on this table
            _assert_solves(table, claimed, rng.uniform(-np.pi, np.pi, (20, 6)))


def test_a_puma_forearm_along_its_link_length_is_still_a_puma():
    rng = np.random.default_rng(20)
    table = _table("puma", rng, d={3: 0.0}, a={2: 0.3})  # the forearm is a3, no d4
    assert arm_family(table) == "puma"
    _assert_solves(table, "puma", rng.uniform(-np.pi, np.pi, (40, 6)))


def _rows(table: DHTable, keep) -> DHTable:
    return replace(table, **{k: getattr(table, k)[keep] for k in
                             ("d", "a", "alpha", "theta", "sign", "prismatic")})


@pytest.mark.parametrize("family", ["puma", "ur"])
def test_only_six_revolute_tables_have_a_family(family):
    rng = np.random.default_rng(21)
    table = _table(family, rng)
    assert arm_family(table) == family
    assert arm_family(_rows(table, [0, 1, 2, 3, 4])) is None  # five joints
    assert arm_family(_rows(table, [0, 1, 2, 3, 4, 5, 5])) is None  # seven
    assert arm_family(replace(table, prismatic=np.eye(6, dtype=bool)[5])) is None  # a slide


def test_a_chain_of_neither_family_has_no_closed_form(robot_by_name):
    chain = robot_by_name("ur5").chain
    assert closed_form(chain).family == "ur"
    origins = chain.origins.copy()
    origins[2] = origins[2] @ transform(rotx(0.1))  # the third axis no longer parallel
    assert closed_form(replace(chain, origins=origins)) is None


def test_a_table_a_hair_off_its_family_is_solved_to_that_hair():
    """a1 = a5 = 5e-11 m (inside STRUCTURE): still UR type, and each branch misses its pose
    by no more than such a length, also where the shoulder turns a quarter (cos θ1 = 0)."""
    rng = np.random.default_rng(30)
    table = _table("ur", rng, a={0: 5e-11, 4: 5e-11})
    assert arm_family(table) == "ur"
    q = rng.uniform(-np.pi, np.pi, (40, 6))
    q = np.r_[_dh_angles(table, q[:20], 0, np.pi / 2), _dh_angles(table, q[20:], 0, -np.pi / 2)]
    targets = table.forward(q)
    branches = ClosedForm(table, "ur").solve(targets)
    found = ~np.isnan(branches).any(axis=2)
    assert found.any(axis=1).all()
    error = np.abs(table.forward(np.where(found[..., None], branches, 0.0)) - targets[:, None])
    assert error.max(axis=(2, 3))[found].max() < 1e-9
