from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, TABLE1, VIBRATION, general_platform, random_poses

from dynsim import LegBody, ShapeError, SpecError, StewartPlatform, WorkspaceError
from dynsim.stewart.leg_motion import check_trajectory


def test_vibration_simulator_reproduces_table1_neutral_lengths():
    expected = np.array([1.453, 1.453, 1.453, 1.473, 1.473, 1.453])
    np.testing.assert_allclose(VIBRATION.neutral_lengths, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(VIBRATION.leg_lengths(np.zeros(6)), expected, atol=1e-12)


def test_leg_vectors_match_eq1_for_a_batch():
    poses = random_poses(20, TABLE1)
    legs = VIBRATION.leg_vectors(poses)
    assert legs.shape == (20, 6, 3)
    for pose, leg in zip(poses, legs, strict=True):
        c, s = np.cos(pose[3:]), np.sin(pose[3:])
        rx = np.array([[1, 0, 0], [0, c[0], -s[0]], [0, s[0], c[0]]])
        ry = np.array([[c[1], 0, s[1]], [0, 1, 0], [-s[1], 0, c[1]]])
        rz = np.array([[c[2], -s[2], 0], [s[2], c[2], 0], [0, 0, 1]])
        origin = pose[:3] + [0, 0, VIBRATION.home_height]
        direct = origin + VIBRATION.platform_anchors @ (rz @ ry @ rx).T - VIBRATION.base_anchors
        np.testing.assert_allclose(leg, direct, atol=1e-14)
        np.testing.assert_allclose(VIBRATION.leg_lengths(pose), np.linalg.norm(direct, axis=1))


def test_pure_vertical_motion_changes_vertical_legs_one_to_one():
    lengths = VIBRATION.leg_lengths([0, 0, 0.05, 0, 0, 0])
    np.testing.assert_allclose(lengths[:3], 1.503, atol=1e-12)


def test_joint_angles_zero_at_home_and_follow_a_roll():
    base, plat = HEXAPOD.joint_angles(np.zeros(6))
    np.testing.assert_allclose(base, 0, atol=1e-7)
    np.testing.assert_allclose(plat, 0, atol=1e-7)
    # leg 0 of the simulator sits on the roll axis: its leg stays vertical, the platform
    # joint turns by exactly the roll angle
    roll = np.radians(12.0)
    base, plat = VIBRATION.joint_angles([0, 0, 0, roll, 0, 0])
    assert base[0] == pytest.approx(0.0, abs=1e-12)
    assert plat[0] == pytest.approx(roll, abs=1e-12)
    b_batch, p_batch = VIBRATION.joint_angles(np.zeros((3, 6)))
    assert b_batch.shape == p_batch.shape == (3, 6)


def test_feasible_respects_stroke_and_joint_limits():
    assert VIBRATION.feasible(np.zeros(6)) is True
    assert VIBRATION.feasible([0, 0, 0.13, 0, 0, 0]) is True
    assert VIBRATION.feasible([0, 0, 0.14, 0, 0, 0]) is False
    no_limits = dataclasses.replace(VIBRATION, stroke=None, base_joint_limit=None,
                                    platform_joint_limit=None)
    assert no_limits.feasible([0, 0, 0.14, 0, 0, 0]) is True
    tilted = [0, 0, 0, np.radians(31), 0, 0]  # leg 0's platform joint turns by 31° > 30°
    only_joints = dataclasses.replace(VIBRATION, stroke=None)
    assert only_joints.feasible(tilted) is False
    mask = VIBRATION.feasible(np.array([[0, 0, 0, 0, 0, 0], [0, 0, 0.2, 0, 0, 0]]))
    assert mask.tolist() == [True, False]


def test_feasible_and_the_trajectory_check_agree_pose_by_pose():
    poses = random_poses(300, 1.2 * TABLE1, seed=11)  # about 1 in 4 inside
    inside = VIBRATION.feasible(poses)
    assert 0 < inside.sum() < inside.size
    for pose, ok in zip(poses, inside, strict=True):
        legs, _, rot = VIBRATION.legs(pose)
        try:
            check_trajectory(VIBRATION, legs, rot)
            passed = True
        except WorkspaceError:
            passed = False
        assert passed == ok


@pytest.mark.parametrize("kind", ["stroke", "base joint limit", "platform joint limit"])
def test_a_pose_exactly_at_a_limit_is_inside_and_just_beyond_it_outside(kind):
    pose = np.array([0.005, -0.005, 0.08, 0.02, -0.01, 0.015])
    lengths = HEXAPOD.leg_lengths(pose)
    base, plat = HEXAPOD.joint_angles(pose)
    assert np.all(lengths > HEXAPOD.neutral_lengths + 1e-3)  # every leg extended
    free = dataclasses.replace(HEXAPOD, stroke=None, base_joint_limit=None,
                               platform_joint_limit=None)

    def limited(slack):
        if kind == "stroke":
            return dataclasses.replace(free, stroke=(HEXAPOD.neutral_lengths - 0.1,
                                                     lengths - slack))
        if kind == "base joint limit":
            return dataclasses.replace(free, base_joint_limit=base.max() - slack)
        return dataclasses.replace(free, platform_joint_limit=plat.max() - slack)

    legs, _, rot = HEXAPOD.legs(pose)
    at_limit, beyond = limited(0.0), limited(1e-9)  # 1e-9 m or rad, well past LIMIT_TOL
    assert at_limit.feasible(pose) is True
    check_trajectory(at_limit, legs, rot)
    assert beyond.feasible(pose) is False
    with pytest.raises(WorkspaceError, match=f"violates the {kind}"):
        check_trajectory(beyond, legs, rot)


def test_platform_is_frozen_and_read_only():
    with pytest.raises(dataclasses.FrozenInstanceError):
        VIBRATION.home_height = 2.0
    with pytest.raises(ValueError):
        VIBRATION.base_anchors[0, 0] = 1.0


def test_characteristic_length_is_mean_anchor_radius():
    assert HEXAPOD.characteristic_length == pytest.approx(1.0)


def _good() -> dict:
    p = general_platform()
    return {"base_anchors": p.base_anchors, "platform_anchors": p.platform_anchors,
            "home_height": 1.0}


def _adjacent_anchors_coincide():
    base = np.array(_good()["base_anchors"])
    base[3] = base[2]
    return base


def _zero_leg_at_home():
    good = _good()
    base = np.array(good["base_anchors"])
    base[2] = good["platform_anchors"][2] + [0, 0, 1.0]
    return base


_INERTIA = np.diag([9.0, 11.0, 17.0])


@pytest.mark.parametrize(("change", "field", "problem"), [
    ({"base_anchors": np.zeros((5, 3))}, "base_anchors", "expected shape (6, 3), got (5, 3)"),
    ({"platform_anchors": np.zeros((6, 2))}, "platform_anchors",
     "expected shape (6, 3), got (6, 2)"),
    ({"base_anchors": np.full((6, 3), np.nan)}, "base_anchors", "expected finite numbers"),
    ({"base_anchors": "abc"}, "base_anchors", "expected numbers of shape (6, 3)"),
    ({"base_anchors": _adjacent_anchors_coincide()}, "base_anchors",
     "anchors 2 and 3 coincide"),
    ({"home_height": 0.0}, "home_height", "must be > 0, got 0"),
    ({"home_height": np.inf}, "home_height", "expected finite numbers"),
    ({"base_anchors": _zero_leg_at_home()}, "home_height", "leg 2 has zero length at home"),
    ({"stroke": (1.5, 1.0)}, "stroke", "need 0 < min_length < max_length per leg"),
    ({"stroke": (0.0, 2.0)}, "stroke", "need 0 < min_length < max_length per leg"),
    ({"stroke": (1.2, 1.2)}, "stroke", "need 0 < min_length < max_length per leg"),
    ({"stroke": (0.1, 0.2)}, "stroke", "leg 0 length at home 1.12314 m is outside [0.1, 0.2] m"),
    ({"stroke": (1.0,)}, "stroke", "expected (min_length, max_length) [m]"),
    ({"stroke": (np.ones(5), 2.0)}, "stroke",
     "each bound must be a number or 6 numbers, got shape (5,)"),
    ({"stroke": ("a", 2.0)}, "stroke", "expected numbers of shape ()"),
    ({"base_joint_limit": -0.1}, "base_joint_limit", "must be > 0, got -0.1"),
    ({"platform_joint_limit": 4.0}, "platform_joint_limit", "must be <= π rad, got 4"),
    ({"platform_mass": 0.0}, "platform_mass", "must be > 0, got 0"),
    ({"platform_com": [0, 0]}, "platform_com", "expected shape (3,), got (2,)"),
    ({"platform_inertia": np.eye(2)}, "platform_inertia", "expected shape (3, 3), got (2, 2)"),
    ({"platform_inertia": np.diag([1.0, 1.0, 3.0])}, "platform_inertia",
     "inertia violates the triangle inequality: principal moments 1, 1, 3 (largest must be "
     "<= sum of the others)"),
    # products of inertia 1e-9 kg·m² apart: far more than rounding (a relative 1e-12 is
    # allowed), though within the 1e-9 relative that realisability checks
    ({"platform_inertia": _INERTIA + [[0, 0.4, 0], [0.4 + 1e-9, 0, 0], [0, 0, 0]]},
     "platform_inertia", "inertia must be symmetric"),
    ({"lower_leg": {"mass": 1}}, "lower_leg", "expected a LegBody, got dict"),
    ({"upper_leg": "heavy"}, "upper_leg", "expected a LegBody, got str"),
    ({"viscous_friction": -1.0}, "viscous_friction", "must be >= 0, got -1"),
    ({"joint_friction": -1.0}, "joint_friction", "must be >= 0, got -1"),
    ({"leg_stiffness": np.ones(5)}, "leg_stiffness",
     "expected one number or 6 [N/m], got shape (5,)"),
    ({"leg_stiffness": 0.0}, "leg_stiffness", "must be > 0 [N/m]"),
    ({"leg_stiffness": [1e6] * 5 + [-1.0]}, "leg_stiffness", "must be > 0 [N/m]"),
    ({"leg_stiffness": [np.nan] * 6}, "leg_stiffness", "expected finite numbers"),
    ({"name": "", "home_height": -1.0}, "home_height", "must be > 0, got -1"),
])
def test_bad_platform_raises_one_line_spec_error_naming_it_and_the_field(change, field,
                                                                         problem):
    kwargs = _good() | {"name": "rig"} | change
    with pytest.raises(SpecError) as info:
        StewartPlatform(**kwargs)
    owner = kwargs["name"] or "StewartPlatform"
    assert (info.value.source, info.value.field) == (owner, field)
    assert str(info.value) == f"{owner}: {field}: {problem}"


def test_limits_on_their_boundary_and_data_within_rounding_are_accepted():
    """A joint cone of π, a stiffness under 1 N/m, an inertia symmetric to a relative
    1e-13 (as written out and read back) are valid."""
    tilt = _INERTIA + np.diag([1e-13 * 17.0, 0.0], 1)
    p = StewartPlatform(**_good(), base_joint_limit=np.pi, platform_inertia=tilt,
                        leg_stiffness=0.5)
    assert p.base_joint_limit == np.pi and np.all(p.leg_stiffness == 0.5)


def test_the_platform_keeps_its_validated_read_only_values():
    good = _good()
    p = StewartPlatform(good["base_anchors"].tolist(), good["platform_anchors"].tolist(), 1,
                        stroke=(0.5, 3.0), platform_mass=250, platform_com=[0, 0, 0.1],
                        platform_inertia=_INERTIA.tolist(), leg_stiffness=4e6,
                        sources=["a paper"], assumptions=["a guess"])
    for value in (p.base_anchors, p.platform_anchors, p.stroke, p.platform_com,
                  p.platform_inertia, p.leg_stiffness, p.neutral_lengths, p.home_axes):
        assert isinstance(value, np.ndarray) and value.dtype == float
        assert not value.flags.writeable
    assert type(p.home_height) is float and type(p.platform_mass) is float
    assert p.leg_stiffness.shape == (6,) and p.stroke.shape == (2, 6)
    assert (p.sources, p.assumptions) == (("a paper",), ("a guess",))


@pytest.mark.parametrize(("args", "problem"), [
    ((-1.0, 0.3, 0.5, 0.02), "mass: must be > 0, got -1"),
    ((1.0, -0.3, 0.5, 0.02), "com_from_joint: must be >= 0, got -0.3"),
    ((1.0, 0.3, -0.5, 0.02), "inertia_transverse: must be >= 0, got -0.5"),
    ((1.0, 0.3, 0.5, -0.02), "inertia_axial: must be >= 0, got -0.02"),
    ((1.0, 0.3, 0.1, 0.5), "inertia_axial: inertia violates the triangle inequality: "
     "principal moments 0.1, 0.1, 0.5 (largest must be <= sum of the others)"),
    ((1.0, np.nan, 0.1, 0.05), "com_from_joint: expected finite numbers"),
])
def test_a_bad_leg_body_is_named(args, problem):
    with pytest.raises(SpecError) as info:
        LegBody(*args)
    assert str(info.value) == f"LegBody: {problem}"


def test_a_leg_body_may_be_a_point_or_a_thin_rod_and_keeps_floats():
    point = LegBody(2, 0, 0, 0)  # a point mass at its joint
    assert all(type(v) is float and v == w for v, w in zip(
        (point.mass, point.com_from_joint, point.inertia_transverse, point.inertia_axial),
        (2.0, 0.0, 0.0, 0.0), strict=True))
    rod = LegBody(1.0, 0.5, 0.02, 0.0)  # no inertia about its own axis
    np.testing.assert_array_equal(np.diag(rod.inertia), [0.0, 0.02, 0.02])


def test_first_violation_is_the_earliest_sample_then_the_first_reason():
    def hits(*where):
        mask = np.zeros((6, 6), dtype=bool)
        for t, leg in where:
            mask[t, leg] = True
        return mask

    from dynsim.stewart.geometry import first_violation

    assert first_violation({"stroke": hits(), "base joint limit": hits()}) is None
    assert first_violation({"stroke": hits((3, 1)), "base joint limit": hits((4, 0))}) == \
        (3, 1, "stroke")
    assert first_violation({"stroke": hits((3, 5)), "base joint limit": hits((2, 4))}) == \
        (2, 4, "base joint limit")
    assert first_violation({"stroke": hits((3, 5)), "base joint limit": hits((4, 0))}) == \
        (3, 5, "stroke")
    # at one sample the first reason in the mapping wins, whatever the legs
    assert first_violation({"stroke": hits((2, 3)), "base joint limit": hits((2, 1))}) == \
        (2, 3, "stroke")


def test_convex_area_is_that_of_the_convex_hull():
    from scipy.spatial import ConvexHull

    from dynsim.stewart.geometry import convex_area

    rng = np.random.default_rng(11)
    for n in (3, 7, 40):
        points = rng.normal(size=(n, 2))
        assert convex_area(points) == pytest.approx(ConvexHull(points).volume, rel=1e-12)
    assert convex_area([[0.0, 0.0], [1.0, 1.0]]) == 0.0


def test_the_lower_stroke_end_is_inside_and_just_below_it_is_not():
    lo = VIBRATION.stroke[0]
    assert not VIBRATION.outside_stroke(lo).any()
    assert VIBRATION.outside_stroke(lo - 1e-9).all()


def test_coincident_anchors_are_rejected():
    kwargs = _good()
    base = np.array(kwargs["base_anchors"])
    base[4] = base[1]
    with pytest.raises(SpecError, match="anchors 1 and 4 coincide"):
        StewartPlatform(**(kwargs | {"base_anchors": base}))


def test_zero_length_leg_at_home_is_rejected():
    kwargs = _good()
    base = np.array(kwargs["base_anchors"])
    base[2] = kwargs["platform_anchors"][2] + [0, 0, 1.0]
    with pytest.raises(SpecError, match="leg 2 has zero length"):
        StewartPlatform(**(kwargs | {"base_anchors": base}))


def test_stroke_forms_and_about_neutral():
    p = StewartPlatform(**_good(), stroke=StewartPlatform.about_neutral(
        general_platform().neutral_lengths, 0.1))
    np.testing.assert_allclose(p.stroke[1] - p.stroke[0], 0.2)
    q = StewartPlatform(**_good(), stroke=(0.5, 3.0))
    assert q.stroke.shape == (2, 6)


def test_leg_body_validates_itself():
    body = LegBody(10.0, 0.3, 0.5, 0.02)
    np.testing.assert_allclose(np.diag(body.inertia), [0.02, 0.5, 0.5])
    with pytest.raises(SpecError, match="mass"):
        LegBody(-1.0, 0.3, 0.5, 0.02)
    with pytest.raises(SpecError, match="triangle"):
        LegBody(1.0, 0.3, 0.1, 0.5)  # axial > 2 × transverse is not a rigid body
    with pytest.raises(SpecError, match="finite"):
        LegBody(1.0, np.nan, 0.1, 0.05)


@pytest.mark.parametrize("pose", [np.zeros(5), np.zeros((2, 7)), np.zeros((2, 2, 6)),
                                  [0, 0, np.nan, 0, 0, 0]])
def test_bad_pose_raises_shape_error(pose):
    with pytest.raises(ShapeError, match="^pose: expected"):
        VIBRATION.leg_lengths(pose)
