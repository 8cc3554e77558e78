from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _stewart_cases import HEXAPOD, VIBRATION

from dynsim import DynsimError, StewartPlatform
from dynsim.stewart import AXES
from dynsim.stewart.requirements import Requirements
from dynsim.stewart.spec_check import check_motion_ranges


def test_reconstructed_simulator_meets_table1_motion_ranges():
    rows = check_motion_ranges(VIBRATION)
    assert [r.axis for r in rows] == list(AXES)
    assert all(r.passed for r in rows)
    margins = {r.axis: r.display()["margin"] for r in rows}
    for axis in ("x", "y", "z"):
        assert margins[axis] == pytest.approx(35.0, abs=1e-5)  # mm
    assert min(margins, key=margins.get) == "pitch"  # the tightest axis


def _stroke_bound_tilt(arm, height, length):
    """Tilt θ [rad] at which a vertical leg ``height`` [m] long at home reaches ``length``
    [m], its platform joint ``arm`` [m] from the tilt axis (rising by arm·sin θ).

    The joint moves by (arm (cos θ - 1), arm sin θ), so
    l² = 2 arm² (1 - cos θ) + height² + 2 arm height sin θ, solved for θ in closed form.
    """
    k = (length**2 - height**2) / 2 - arm**2
    return np.arcsin(k / (arm * np.hypot(arm, height))) + np.arctan2(arm, height)


def test_pitch_and_roll_margins_are_set_by_the_vertical_legs_stroke():
    """±135 mm of stroke on the 1453 mm vertical legs bounds the tilts, on the worse side.

    Negative pitch lifts leg 0's platform joint (0.5 m ahead of the pitch axis) and
    lengthens the leg faster than positive pitch shortens it, so the reachable pitch is
    smaller on the negative side, and that side sets the margin. Roll lifts leg 1 or 2
    (0.433 m off the roll axis) and is symmetric.
    """
    rows = {r.axis: r for r in check_motion_ranges(VIBRATION)}
    height, stroke = 1.663 - 0.21, 0.135
    rising = _stroke_bound_tilt(0.5, height, height + stroke)  # leg 0 fully extended
    dipping = _stroke_bound_tilt(-0.5, height, height - stroke)  # leg 0 fully retracted
    assert np.radians(15.0) < rising < dipping
    pitch = rows["pitch"]
    assert pitch.lower == pytest.approx(-rising, abs=1e-8)
    assert pitch.upper == pytest.approx(dipping, abs=1e-8)
    assert pitch.margin == pytest.approx(rising - np.radians(15.0), abs=1e-8)
    assert pitch.display()["margin"] == pytest.approx(np.degrees(pitch.margin), abs=1e-9)
    roll = _stroke_bound_tilt(0.25 * np.sqrt(3.0), height, height + stroke)
    assert (rows["roll"].lower, rows["roll"].upper) == pytest.approx((-roll, roll), abs=1e-8)


def test_an_asymmetric_stroke_is_judged_by_its_shorter_side():
    """90 mm of extension but 135 mm of retraction: ±100 mm of heave is missed upwards."""
    neutral = VIBRATION.neutral_lengths
    asymmetric = dataclasses.replace(VIBRATION, stroke=np.stack([neutral - 0.135,
                                                                 neutral + 0.090]))
    rows = {r.axis: r for r in check_motion_ranges(asymmetric)}
    # z lengthens the vertical legs one for one; x and y shorten the horizontal legs
    # pointing along them (their side frames are at +x, +y)
    for axis, (lower, upper) in {"z": (-0.135, 0.090), "x": (-0.090, 0.135),
                                 "y": (-0.090, 0.135)}.items():
        row = rows[axis]
        assert (row.lower, row.upper) == pytest.approx((lower, upper), abs=1e-8)
        assert row.margin == pytest.approx(-0.010, abs=1e-8)
        assert not row.passed


def test_requirements_passed_in_replace_the_platform_sheet_and_an_exact_fit_passes():
    ranges = [(r.lower, r.upper) for r in check_motion_ranges(VIBRATION)]
    exact = np.array([min(-lo, hi) for lo, hi in ranges])
    rows = check_motion_ranges(VIBRATION, Requirements(motion_range=exact))
    np.testing.assert_array_equal([r.required for r in rows], exact)
    assert all(r.margin == 0.0 and r.passed for r in rows)  # meeting it exactly is a pass
    rows = check_motion_ranges(VIBRATION, Requirements(motion_range=exact + 1e-6))
    assert not any(r.passed for r in rows)


def test_a_shorter_stroke_fails_with_negative_margins():
    short = dataclasses.replace(
        VIBRATION, stroke=StewartPlatform.about_neutral(VIBRATION.neutral_lengths, 0.09))
    rows = {r.axis: r for r in check_motion_ranges(short)}
    for axis in AXES:
        assert not rows[axis].passed and rows[axis].margin < 0
    assert rows["x"].margin == pytest.approx(-0.01, abs=1e-8)


def test_display_units():
    """Rows for display (the CLI and workspace.json): mm for translations, deg for rotations."""
    rows = check_motion_ranges(VIBRATION)
    x, pitch = rows[0].display(), rows[4].display()
    assert x == pytest.approx({"axis": "x", "unit": "mm", "required": 100.0,
                               "lower": 1e3 * rows[0].lower, "upper": 1e3 * rows[0].upper,
                               "margin": 1e3 * rows[0].margin, "passed": True})
    assert pitch == pytest.approx({"axis": "pitch", "unit": "deg", "required": 15.0,
                                   "lower": np.degrees(rows[4].lower),
                                   "upper": np.degrees(rows[4].upper),
                                   "margin": np.degrees(rows[4].margin), "passed": True})
    assert x["lower"] == pytest.approx(-135.0, abs=1e-6)  # the x legs' stroke


def test_no_requirements_raises():
    with pytest.raises(DynsimError, match="no motion_range"):
        check_motion_ranges(HEXAPOD)
