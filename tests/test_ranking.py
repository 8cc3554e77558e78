"""Ranking: the order contract (classes, criterion, tie-breaks) and weighted scores."""

from __future__ import annotations

import numpy as np
import pytest

from dynsim.errors import DynsimError, SpecError
from dynsim.evaluation.metrics import Evaluation, Reason
from dynsim.evaluation.ranking import CRITERIA, criterion_function, load_weights, rank


def ev(name, feasible=True, cycle=1.0, torque=0.5, speed=0.5, energy=100.0, rms=0.3):
    """An evaluation with the given scalars (cycle None: unable at any speed)."""
    reasons = () if feasible else (Reason("torque" if cycle is not None else "static torque",
                                          "over the limit"),)
    return Evaluation(name, "task", feasible, reasons, nominal_cycle_time_s=2.0,
                      min_cycle_time_s=cycle, speed_scale=None if cycle is None else 2.0 / cycle,
                      joint_names=("j0", "j1"), peak_torque_ratio=np.array([torque, torque / 2]),
                      rms_torque_ratio=np.array([rms, rms / 2]),
                      peak_speed_ratio=np.array([speed, speed / 2]), energy_J=energy)


CANDIDATES = [
    ev("slow_unable", feasible=False, cycle=None, torque=1.4),
    ev("fast_too_weak", feasible=False, cycle=0.9, torque=1.2),
    ev("b_tie", cycle=1.5, torque=0.6),
    ev("a_tie", cycle=1.5, torque=0.6),
    ev("strong_tie", cycle=1.5, torque=0.4),
    ev("quick", cycle=1.2, torque=0.9),
    ev("weak_unable", feasible=False, cycle=None, torque=1.1),
    ev("slow_too_weak", feasible=False, cycle=3.0, torque=1.3),
]


def test_feasible_first_then_able_then_unable_each_by_criterion_torque_and_name():
    label, rows, order = rank(CANDIDATES)
    assert label == "cycle_time"
    assert [r["name"] for r in rows] == [
        "quick",                                   # feasible, shortest cycle
        "strong_tie", "a_tie", "b_tie",            # equal cycles: lower peak torque, then name
        "fast_too_weak", "slow_too_weak",          # could do it slower: by cycle, even if faster
        "weak_unable", "slow_unable",              # unable: by peak torque ratio
    ]
    assert [r["rank"] for r in rows] == list(range(1, 9))
    assert [CANDIDATES[i].robot for i in order] == [r["name"] for r in rows]
    for row in rows:  # the score is the criterion for robots that have a cycle time
        expected = row["min_cycle_time_s"]
        assert row["score"] == expected


@pytest.mark.parametrize("criterion", list(CRITERIA))
def test_each_builtin_criterion_orders_by_its_metric(criterion):
    key = CRITERIA[criterion]
    able = [ev(f"r{k}", cycle=1.0 + k % 3, torque=0.2 + 0.1 * ((5 * k) % 7),
               speed=0.1 + 0.1 * ((3 * k) % 5), energy=50.0 + 10 * ((4 * k) % 6))
            for k in range(6)]
    label, rows, _ = rank(able, criterion)
    assert label == criterion
    values = [r[key] for r in rows]
    assert values == sorted(values)
    assert [r["score"] for r in rows] == values
    assert len({r[key] for r in rows}) > 2  # the case does order something


def test_a_missing_metric_ranks_last_in_its_class():
    rows = rank([ev("no_energy", energy=None), ev("some_energy", energy=500.0)], "energy")[1]
    assert [r["name"] for r in rows] == ["some_energy", "no_energy"]
    assert rows[1]["score"] == np.inf


def test_weighted_score_is_normalised_by_the_best_able_robot(tmp_path):
    weights = tmp_path / "w.yaml"
    weights.write_text("weights: {min_cycle_time_s: 2.0, energy_J: 1.0, rms_torque_ratio: 0}\n"
                       "description: time twice as dear as energy\n")
    candidates = [ev("fast", cycle=1.0, energy=300.0), ev("frugal", cycle=2.0, energy=100.0),
                  ev("middle", cycle=1.25, energy=150.0),
                  # unable robots do not move the normalisation, however good their numbers
                  ev("unable", feasible=False, cycle=None, energy=1.0)]
    label, rows, _ = rank(candidates, str(weights))
    assert label == "weighted (w.yaml)"
    score = {r["name"]: r["score"] for r in rows}
    # best cycle 1.0 s, best energy 100 J (among the able): Σ w · metric / best
    assert score["fast"] == pytest.approx(2.0 * 1.0 + 300.0 / 100.0)
    assert score["frugal"] == pytest.approx(2.0 * 2.0 + 1.0)
    assert score["middle"] == pytest.approx(2.0 * 1.25 + 1.5)
    assert score["unable"] is None
    # fast and frugal tie at 5 (same peak torque ratio): the name decides
    assert [r["name"] for r in rows] == ["middle", "fast", "frugal", "unable"]


def test_weighted_best_skips_missing_values_and_a_zero_best(tmp_path):
    weights = tmp_path / "w.yml"
    weights.write_text("weights: {energy_J: 1.0, peak_speed_ratio: 1.0}\n")
    rows = [ev("a", energy=None, speed=0.0).to_dict(), ev("b", energy=200.0, speed=0.5).to_dict(),
            ev("c", energy=400.0, speed=1.0).to_dict()]
    _, score = criterion_function(str(weights), rows)
    # best energy 200 J (the missing one is skipped); best speed ratio 0: normalised by 1
    assert score(rows[1]) == pytest.approx(200.0 / 200.0 + 0.5)
    assert score(rows[2]) == pytest.approx(400.0 / 200.0 + 1.0)
    assert score(rows[0]) == np.inf


@pytest.mark.parametrize(("text", "field", "problem"), [
    ("weights: {speed: 1.0}\n", "weights.speed", "unknown field; allowed: energy_J, "),
    ("weights: {energy_J: -1.0}\n", "weights.energy_J", ">= 0"),
    ("weights: {energy_J: 0.0, min_cycle_time_s: 0}\n", "weights", "at least one weight"),
    ("weighting: {energy_J: 1.0}\n", "weighting", "allowed: description, weights"),
    ("weights: [1, 2]\n", "weights", "mapping"),
])
def test_bad_weights_files_name_the_file_and_field(tmp_path, text, field, problem):
    path = tmp_path / "w.yaml"
    path.write_text(text)
    with pytest.raises(SpecError) as err:
        load_weights(path)
    assert err.value.source == str(path) and err.value.field == field
    assert problem in str(err.value)


def test_unknown_criterion_lists_the_choices():
    with pytest.raises(DynsimError, match="unknown criterion 'fastest'; expected one of "
                       "cycle_time, energy, peak_torque, peak_speed or a weights .yaml file"):
        rank(CANDIDATES, "fastest")


def test_robots_unable_at_any_speed_are_not_ranked_by_the_criterion():
    """They have no score: whatever the criterion, the peak torque ratio orders them."""
    unable = [ev("frugal_but_weaker", feasible=False, cycle=None, torque=1.5, energy=10.0),
              ev("wasteful_but_stronger", feasible=False, cycle=None, torque=1.1, energy=900.0)]
    for criterion in CRITERIA:
        rows = rank(unable, criterion)[1]
        assert [r["name"] for r in rows] == ["wasteful_but_stronger", "frugal_but_weaker"]
        assert [r["score"] for r in rows] == [None, None]
