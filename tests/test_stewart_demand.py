"""stewart/demand.py and stewart/families.py: what a sheet demands, and the design families."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, VIBRATION

from dynsim import SpecError
from dynsim.specs.requirements import load_requirements
from dynsim.stewart.demand import (
    axis_samples,
    box_samples,
    box_vertices,
    demanded_sinusoids,
    required_amplitude,
)
from dynsim.stewart.families import family
from dynsim.stewart.geometry import convex_area

SHEET = load_requirements("vibration_table1")


def test_corners_lie_on_the_required_curve_and_bound_it():
    points = demanded_sinusoids(SHEET)
    for s in points:
        d = SHEET.motion_range[s.axis]
        a = (SHEET.acceleration if s.axis < 3 else SHEET.angular_acceleration)[s.axis % 3]
        assert s.amplitude <= d * (1 + 1e-12) and s.acceleration <= a * (1 + 1e-12)
        if s.axis < 3:  # Table 1's actuator velocity read per translation axis
            assert s.velocity <= np.sqrt(2) * SHEET.actuator_velocity_rms * (1 + 1e-12)
        assert s.amplitude == pytest.approx(required_amplitude(SHEET, s.axis,
                                                               [s.frequency])[0])
    x = [s for s in points if s.axis == 0]
    assert [s.label for s in x] == ["band bottom", "displacement–velocity corner",
                                    "velocity–acceleration corner", "band top"]
    v = np.sqrt(2.0)
    assert x[1].frequency == pytest.approx(v / (2 * np.pi * 0.1))  # A = d, A ω = v
    assert x[2].frequency == pytest.approx(49.0 / (2 * np.pi * v))  # A ω = v, A ω² = a
    assert x[2].velocity == pytest.approx(v) and x[2].acceleration == pytest.approx(49.0)
    # rotations: no velocity in Table 1, so the band edges only
    roll = [s for s in points if s.axis == 3]
    assert [s.label for s in roll] == ["band bottom", "band top"]
    assert roll[1].acceleration == pytest.approx(131.0)


def test_without_a_velocity_the_demands_are_the_band_ends():
    sheet = dataclasses.replace(SHEET, actuator_velocity_rms=None)
    assert {s.label for s in demanded_sinusoids(sheet)} == {"band bottom", "band top"}
    assert demanded_sinusoids(dataclasses.replace(SHEET, frequency_range=None)) == []


def test_box_samples_hold_vertices_edges_and_grid():
    box = np.array([0.02, 0.0, 0.01, 0.0, 0.05, 0.0])
    samples = box_samples(box, grid=3, edge_points=5)
    assert np.all(samples[:, [1, 3, 5]] == 0) and np.all(np.abs(samples) <= box + 1e-15)
    vertices = box_vertices(box)
    assert vertices.shape == (8, 6)
    assert {tuple(v) for v in vertices} <= {tuple(s) for s in samples}
    # 3³ grid ∪ 12 edges × 5 points: 27 + 12 × (5 − 3) distinct points
    assert samples.shape[0] == 27 + 12 * 2
    axis = axis_samples(SHEET, points=9)
    assert axis.shape == (6 * 8 + 1, 6) and np.count_nonzero(axis, axis=1).max() == 1


def test_families_rebuild_the_bundled_platforms():
    hexa = family("hexapod").build(
        {"base_radius_m": 3.0, "platform_radius_m": 1.0, "base_half_angle_deg": 2.5,
         "platform_half_angle_deg": 10.0, "home_height_m": 2.0, "stroke_m": 0.135,
         "cone_deg": 30.0}, HEXAPOD)
    np.testing.assert_allclose(hexa.base_anchors, HEXAPOD.base_anchors, atol=1e-12)
    np.testing.assert_allclose(hexa.platform_anchors, HEXAPOD.platform_anchors, atol=1e-12)
    table2 = {"a2_m": 0.3, "a3_m": 0.5, "a4_m": 0.21, "a5_m": 0.72, "a6_m": 0.67,
              "a7_m": 2.193, "a8_m": 1.663, "a9_m": 2.123, "stroke_m": 0.135, "cone_deg": 30}
    ortho = family("orthogonal").build(table2, VIBRATION)
    for name in ("base_anchors", "platform_anchors", "stroke", "neutral_lengths"):
        np.testing.assert_allclose(getattr(ortho, name), getattr(VIBRATION, name), atol=1e-12)
    assert ortho.base_joint_limit == pytest.approx(VIBRATION.base_joint_limit)
    assert ortho.platform_mass == VIBRATION.platform_mass
    np.testing.assert_array_equal(ortho.leg_stiffness, VIBRATION.leg_stiffness)


def test_family_errors():
    fam = family("hexapod")
    with pytest.raises(Exception, match="missing"):
        fam.build({"base_radius_m": 1.0}, HEXAPOD)
    values = {v.name: v.lower for v in fam.variables} | {"home_height_m": 0.05}
    with pytest.raises(SpecError, match="stroke"):  # legs shorter than the stroke
        fam.build(values | {"base_radius_m": 0.3, "platform_radius_m": 0.3,
                            "base_half_angle_deg": 20, "platform_half_angle_deg": 20,
                            "stroke_m": 0.135}, HEXAPOD)
    with pytest.raises(Exception, match="available: hexapod, orthogonal"):
        family("tripod")


def test_convex_area():
    square = [[0, 0], [2, 0], [2, 1], [0, 1], [1, 0.5], [0.5, 0.2]]
    assert convex_area(square) == pytest.approx(2.0)
    assert convex_area([[0, 0], [1, 0], [0, 1]]) == pytest.approx(0.5)
    assert convex_area([[0, 0], [1, 1], [2, 2]]) == 0.0
    r = VIBRATION.footprint  # the simulator's joints span x in [-0.25, 2.193], y to 2.123
    assert 2.0 < r < 2.45 * 2.56
