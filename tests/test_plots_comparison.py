"""The robot comparison chart: bars as the rows say, clipped bars labelled, the nominal line."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.colors import to_rgba
from matplotlib.patches import Rectangle

from dynsim import plots
from dynsim.errors import DynsimError
from dynsim.evaluation.ranking import VERDICTS, verdict
from dynsim.plots.comparison import CAP, METRICS

NOMINAL = 5.0
UNREACHABLE = {"kind": "unreachable", "message": "out of reach", "time_s": 2.645,
               "joint": None, "value": 0.0132}
ROWS = [
    {"name": "ur5", "feasible": True, "reasons": [], "min_cycle_time_s": 1.9,
     "peak_torque_ratio": 0.55, "peak_speed_ratio": 0.7, "energy_J": 120.0},
    {"name": "puma560", "feasible": False, "reasons": [{"kind": "speed"}],
     "min_cycle_time_s": 12.0, "peak_torque_ratio": 0.8, "peak_speed_ratio": 2.4,
     "energy_J": 123456.0},
    {"name": "stanford", "feasible": False, "reasons": [{"kind": "static torque"}],
     "min_cycle_time_s": None, "peak_torque_ratio": 16.3, "peak_speed_ratio": float("nan"),
     "energy_J": 1343.0},
    {"name": "ur3", "feasible": False, "reasons": [UNREACHABLE], "min_cycle_time_s": None,
     "peak_torque_ratio": None, "peak_speed_ratio": None, "energy_J": None},
]
for _row in ROWS:
    _row["nominal_cycle_time_s"] = NOMINAL
    _row["verdict"] = verdict(_row)


def test_the_chart_styles_every_verdict_the_ranking_gives():
    from dynsim.plots.comparison import STYLES
    from dynsim.plots.comparison import UNREACHABLE as NO_NUMBERS

    assert set(STYLES) | {NO_NUMBERS} == set(VERDICTS)


def bars(ax) -> list[Rectangle]:
    return [p for p in ax.patches if isinstance(p, Rectangle)]


def texts(ax) -> list[str]:
    return [t.get_text().strip() for t in ax.texts]


def panel_end(key: str) -> float | None:
    """Where a panel's axis ends if a bar overflows it (None: it never clips)."""
    ratio = dict((k, r) for k, _, r in METRICS)[key]
    return CAP if ratio else CAP * NOMINAL if key == "min_cycle_time_s" else None


def test_bars_are_the_rows_values_clipped_at_the_panel_end():
    fig = plots.comparison_chart(ROWS, title="compare")
    assert len(fig.axes) == len(METRICS) == 4
    for ax, (key, _, _) in zip(fig.axes, METRICS, strict=True):
        end = panel_end(key) or np.inf
        expected = [(y, row[key]) for y, row in enumerate(ROWS)
                    if row[key] is not None and np.isfinite(row[key])]
        assert [round(b.get_y() + b.get_height() / 2) for b in bars(ax)] == [
            y for y, _ in expected]
        assert [b.get_width() for b in bars(ax)] == pytest.approx(
            [min(v, end) for _, v in expected])
        right = ax.get_xlim()[1]
        assert all(b.get_width() <= right * (1 + 1e-12) for b in bars(ax))
    fig.draw_without_rendering()
    for ax in fig.axes:  # every label stays on its panel
        for t in ax.texts:
            assert ax.bbox.x0 - 1 <= t.get_window_extent().x0 <= t.get_window_extent().x1 <= (
                ax.bbox.x1 + 1), t.get_text()
    assert [t.get_text() for t in fig.axes[0].get_yticklabels()] == [r["name"] for r in ROWS]
    bottom, top = fig.axes[0].get_ylim()
    assert bottom > top  # first robot on top


def test_clipped_bars_carry_their_value_and_the_axis_ends_at_the_cap():
    fig = plots.comparison_chart(ROWS)
    torque, speed = fig.axes[1], fig.axes[2]
    assert torque.get_xlim()[1] == pytest.approx(CAP)  # Stanford's 16.3 does not set the scale
    assert "16.3 ▸" in texts(torque) and "2.4 ▸" in texts(speed)
    assert "clipped" in torque.get_xlabel() and "clipped" in speed.get_xlabel()
    assert not any("▸" in t for t in texts(fig.axes[3]))  # energy is not clipped
    assert "clipped" not in fig.axes[3].get_xlabel()
    assert {"1343", "123456"} <= set(texts(fig.axes[3]))  # no exponent in a label
    unclipped = plots.comparison_chart(ROWS[:1])
    assert unclipped.axes[1].get_xlim()[1] < CAP and not any(
        "▸" in t for ax in unclipped.axes for t in texts(ax))


def test_cycle_time_panel_has_the_specified_cycle_time_line():
    ax = plots.comparison_chart(ROWS).axes[0]
    (line,) = [c for c in ax.collections if c.get_label().startswith("specified cycle time")]
    segments = line.get_segments()
    assert len(segments) == len(ROWS)
    for y, segment in enumerate(segments):  # x = the row's nominal time across its row band
        np.testing.assert_allclose(segment[:, 0], [NOMINAL, NOMINAL])
        np.testing.assert_allclose(sorted(segment[:, 1]), [y - 0.5, y + 0.5])
    assert f"({NOMINAL:.2f} s)" in line.get_label()
    assert ax.get_xlim()[1] >= NOMINAL


def test_verdicts_have_distinct_styles_and_unreachable_says_where():
    fig = plots.comparison_chart(ROWS)
    energy = bars(fig.axes[3])  # feasible, if slower, at no speed
    styles = [(to_rgba(b.get_facecolor()), b.get_hatch()) for b in energy]
    assert len(set(styles)) == 3
    assert styles[0] == (to_rgba("tab:blue"), None)
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[:3] == ["feasible", "feasible if retimed", "infeasible at any speed"]
    cycle = texts(fig.axes[0])
    assert "none at any speed" in cycle  # Stanford: no cycle time
    assert "unreachable at t = 2.645 s, 13.2 mm off" in cycle
    assert "n/a" in texts(fig.axes[2])  # Stanford's speed ratio is not finite
    assert len(texts(fig.axes[1])) == 3  # ur3 has no numbers: nothing but the first panel's


def test_an_orientation_miss_is_not_reported_as_a_distance():
    """z1 on the default task: its best attempt meets the position to 1e-12 m and misses
    the orientation by 0.37°; the chart says so instead of "8.9e-10 mm off"."""
    twisted = {**ROWS[3], "reasons": [{**UNREACHABLE, "value": 8.93e-13}]}
    fig = plots.comparison_chart([ROWS[0], {**twisted, "verdict": verdict(twisted)}])
    cycle = texts(fig.axes[0])
    assert "unreachable at t = 2.645 s, position met, orientation off" in cycle
    assert not any("mm off" in text for text in cycle)


def test_ratio_panels_have_a_line_at_one():
    fig = plots.comparison_chart(ROWS)
    for ax, (_, _, ratio) in zip(fig.axes, METRICS, strict=True):
        at_one = [line for line in ax.get_lines() if list(line.get_xdata()) == [1.0, 1.0]]
        assert len(at_one) == (1 if ratio else 0)


def test_bad_rows_raise():
    with pytest.raises(DynsimError, match="at least one"):
        plots.comparison_chart([])
    with pytest.raises(DynsimError, match="row 0 lacks energy_J"):
        plots.comparison_chart([{k: v for k, v in ROWS[0].items() if k != "energy_J"}])


def test_cycle_time_sweep_draws_the_curves_and_the_nominal_line():
    masses = [0.0, 1.0, 2.0]
    curves = {"ur5": [3.5, 3.6, 4.0], "puma560": [6.0, 7.5, None]}
    fig = plots.cycle_time_sweep(masses, curves, "payload [kg]", nominal=NOMINAL, title="t")
    (ax,) = fig.axes
    lines = ax.get_lines()
    assert [line.get_label() for line in lines[:2]] == ["ur5", "puma560"]
    np.testing.assert_allclose(lines[0].get_xydata(), np.c_[masses, curves["ur5"]])
    np.testing.assert_allclose(lines[1].get_ydata(), [6.0, 7.5, np.nan])
    assert list(lines[2].get_ydata()) == [NOMINAL, NOMINAL]
    assert ax.get_xlabel() == "payload [kg]"
    with pytest.raises(DynsimError, match="ur5 has 2 cycle times for 3 values"):
        plots.cycle_time_sweep(masses, {"ur5": [1.0, 2.0]}, "payload [kg]")
    with pytest.raises(DynsimError, match="at least one robot"):
        plots.cycle_time_sweep(masses, {}, "payload [kg]")
