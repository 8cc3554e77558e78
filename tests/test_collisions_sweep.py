"""The sweep's bookkeeping on made-up distances: what it computes, certifies and reports.

A fake scene gives every pair's distance at every sample from a table, so the samples the
exact-minimum pass computes can be named in advance from the bound alone: a sample s
between computed samples a and b of a pair is at least max(d_a − (B_s − B_a),
d_b − (B_b − B_s)) apart, and is computed exactly when that is below the least distance
known.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from dynsim.geometry import collisions
from dynsim.geometry.collisions import Contact


class TableScene:
    """Distances ``table[p, k]`` at sample k; records the (pair, sample) asked for."""

    def __init__(self, table: np.ndarray) -> None:
        self.table, self.at, self.asked = table, None, []

    def place(self, q) -> None:
        self.at = int(q[0])

    def distance(self, p: int) -> float:
        self.asked.append((p, self.at))
        return float(self.table[p, self.at])


def exact_minimum(table, known, slope):
    """Run the pass on pairs whose bound grows by ``slope[p]`` per sample."""
    samples = table.shape[1]
    bound = np.outer(slope, np.arange(samples, dtype=float))
    scene = TableScene(table)
    known = [dict(k) for k in known]
    collisions._exact_minimum(scene, np.arange(samples)[:, None], bound, known)
    return sorted(scene.asked), known


def test_only_samples_the_bound_allows_below_the_least_known_are_computed():
    """Pair 0: known 1.0 at samples 0 and 10, bound 0.1 a sample: at least 0.5 (at 5),
    0.6 at 4 and 6. Pair 1 knows 0.55 at 0 and 1: the least known. Only sample 5 of pair
    0 can be closer; it is 0.7 apart, so nothing more is asked."""
    table = np.full((2, 11), 0.7)
    table[1, :2] = 0.55
    asked, known = exact_minimum(table, [{0: 1.0, 10: 1.0}, {0: 0.55, 1: 0.55}], [0.1, 0.1])
    assert asked == [(0, 5)]
    assert known[0] == {0: 1.0, 10: 1.0, 5: 0.7}
    # the same gap further along the path (the bound is measured from its start)
    table = np.full((2, 21), 0.7)
    table[1, :2] = 0.55
    asked, _ = exact_minimum(table, [{0: 1.0, 10: 1.0, 20: 1.0}, {0: 0.55, 1: 0.55}],
                             [0.1, 0.1])
    assert asked == [(0, 5), (0, 15)]


def test_a_single_sample_between_two_known_ones_is_computed_when_it_could_be_closer():
    """Known 0.1 at 4 and 6, bound 0.1 a sample: sample 5 may touch, the least known is
    0.1, so it is computed (0.02). From 0.9 at 0 and 0.1 at 4, sample 3 is at least
    max(0.9 − 0.3, 0.1 − 0.1) = 0.6 and sample 1 at least 0.8: not computed."""
    table = np.full((1, 11), 0.5)
    table[0, 5] = 0.02
    asked, known = exact_minimum(table, [{0: 0.9, 4: 0.1, 6: 0.1, 10: 0.9}], [0.1])
    assert asked == [(0, 5)] and known[0][5] == 0.02


def test_samples_of_another_pair_never_bound_this_one():
    """Pair 0's last known sample (2) and pair 1's first (0) are side by side in the
    pass's arrays, not a gap: with a bound that does not grow, nothing is computed."""
    table = np.full((2, 5), 1.0)
    asked, _ = exact_minimum(table, [{0: 1.0, 2: 1.0}, {0: 1.0, 4: 1.0}], [0.0, 0.0])
    assert asked == []


@pytest.mark.parametrize("seed", range(20))
def test_after_the_pass_every_sample_left_out_is_certified_no_closer(seed):
    """Random distances that keep the bound (slope per sample), random known samples:
    the least distance found is the least of the table, every sample left out has a lower
    bound from its computed neighbours at least that, and nothing is asked twice."""
    rng = np.random.default_rng(seed)
    pairs, samples = 3, 40
    slope = rng.uniform(0.01, 0.1, pairs)
    steps = rng.uniform(-1.0, 1.0, (pairs, samples - 1)) * slope[:, None]
    table = 0.3 + np.c_[np.zeros(pairs), np.cumsum(steps, axis=1)]
    known = []
    for p in range(pairs):
        ks = {0, samples - 1} | set(rng.choice(samples, 5).tolist())
        known.append({k: float(table[p, k]) for k in sorted(ks)})
    asked, after = exact_minimum(table, known, slope)
    best = min(min(v.values()) for v in after)
    assert best == table.min()
    assert len(asked) == len(set(asked)) and not any(k in known[p] for p, k in asked)
    for p, values in enumerate(after):
        ks, b = sorted(values), slope[p] * np.arange(samples)
        for a, c in zip(ks[:-1], ks[1:], strict=True):
            for s in range(a + 1, c):
                assert max(values[a] - (b[s] - b[a]), values[c] - (b[c] - b[s])) >= best


def test_a_contact_names_its_other_stretches():
    contact = Contact(("link_a", "link_b"), "self", 1.25, 1.0, 1.5, 0.004, 3, (0.0, 0.0, 0.0))
    assert contact.message() == ("self-collision: link_a and link_b touch at t = 1.250 s, "
                                 "4.0 mm deep (in contact from t = 1.000 to 1.500 s; 2 more "
                                 "stretch(es) in contact)")
    one = Contact(("wrist", "table"), "obstacle", 2.0, 2.0, 2.0, 0.0, 1, (0.0, 0.0, 0.0))
    assert one.message() == "wrist hits the obstacle 'table' at t = 2.000 s, 0.0 mm deep " \
                            "(at one instant)"


@pytest.mark.parametrize("kind", ["payload"])
def test_a_payload_contact_names_the_link(kind):
    contact = Contact(("tool0", "payload"), kind, 0.5, 0.5, 0.5, 0.001, 1, (0.0, 0.0, 0.0))
    assert contact.message().startswith("the payload touches tool0 at t = 0.500 s, 1.0 mm")


class BumpScene:
    """One pair whose distance at joint position q is 0.05 m less a dip to 0 at q = ``dip``
    (slope 0.2 m per unit of q: the speed coefficient 0.2 bounds it)."""

    dip = 0.5

    pairs = [SimpleNamespace(names=("link_a", "link_b"), kind="self")]
    description = "a made-up pair"
    speed_coefficients = np.array([[0.2]])

    def place(self, q) -> None:
        self.q = float(q[0])

    def distance(self, p: int) -> float:
        return 0.05 - 0.2 * max(0.0, 0.25 - abs(self.q - self.dip))

    def witness(self, p: int) -> np.ndarray:
        return np.zeros((2, 3))


def bump_sweep(q, dip=0.5, coefficient=0.2):
    robot = SimpleNamespace(name="arm", pinocchio=SimpleNamespace(to_pin_q=lambda x: x))
    q = np.asarray(q, float)[:, None]
    motion = SimpleNamespace(t=np.arange(len(q), dtype=float), q=q, qd=np.zeros_like(q),
                             task="made-up")
    scene = BumpScene()
    scene.dip, scene.speed_coefficients = dip, np.array([[coefficient]])
    return collisions._sweep(robot, motion, scene)


def test_a_contact_between_two_clear_samples_is_found_by_bisection():
    """Samples at q = 0, 1, 1.05, 1.1 are all 0.05 m apart; the first interval moves q by
    1 (the bound allows 0.2 m of change, more than 0.05 + 0.05), so it is bisected and the
    dip at q = 0.5 (t = 0.5 s) found; the later intervals (0.01 m each) are certified."""
    result = bump_sweep([0.0, 1.0, 1.05, 1.1])
    assert (result.robot, result.task) == ("arm", "made-up")
    (contact,) = result.contacts
    assert not result.collision_free and contact.time_s == 0.5
    assert contact.bodies == ("link_a", "link_b") and contact.penetration_m == 0.0
    assert result.min_clearance_m == 0.0 and result.geometry == "a made-up pair"
    clear = bump_sweep([1.0, 1.05, 1.1, 1.15])  # far from the dip: certified, no contact
    assert clear.collision_free and clear.min_clearance_m == pytest.approx(0.05)


def test_a_touch_the_bisection_cannot_resolve_counts_as_a_contact():
    """A dip to exactly 0 at q = 1/3, which no bisection point hits, under a bound a little
    above its slope (0.25 for 0.2): no interval around it is ever certified; at the deepest
    level the midpoint is reported as touching (0 m)."""
    result = bump_sweep([0.0, 1.0, 1.05, 1.1], dip=1 / 3, coefficient=0.25)
    (contact,) = result.contacts
    assert result.min_clearance_m == 0.0 and contact.penetration_m == 0.0
    assert abs(contact.time_s - 1 / 3) < 2.0 ** -collisions.MAX_REFINEMENT


def test_a_contact_is_its_deepest_stretch_and_counts_the_others():
    """In contact at samples 1–2 and again at 5: two stretches; the deeper one (5) is the
    contact, at one instant."""
    known = [{0: 0.1, 1: -0.01, 2: -0.02, 3: 0.1, 5: -0.03, 6: 0.1}]
    robot = SimpleNamespace(name="arm", pinocchio=SimpleNamespace(to_pin_q=lambda x: x))
    motion = SimpleNamespace(t=0.5 * np.arange(7), q=np.arange(7.0)[:, None], task="made-up")
    result = collisions._result(robot, motion, BumpScene(), known, [])
    (contact,) = result.contacts
    assert (contact.start_s, contact.end_s, contact.time_s) == (2.5, 2.5, 2.5)
    assert contact.stretches == 2 and contact.penetration_m == 0.03
    assert result.min_clearance_m == -0.03 and result.closest == (("link_a", "link_b"), 2.5)
    known[0][5] = 0.1  # the first stretch alone: from 0.5 to 1.0 s, deepest at 1.0
    (contact,) = collisions._result(robot, motion, BumpScene(), known, []).contacts
    assert (contact.start_s, contact.end_s, contact.time_s, contact.stretches) == \
        (0.5, 1.0, 1.0, 1)


def test_a_scene_without_pairs_checks_nothing():
    robot = SimpleNamespace(name="arm")
    motion = SimpleNamespace(t=np.zeros(5), task="made-up")
    scene = SimpleNamespace(pairs=[], description="no bodies")
    result = collisions._sweep(robot, motion, scene)
    assert (result.pairs, result.evaluations, result.samples) == (0, 0, 5)
    assert result.collision_free and result.min_clearance_m is None and result.closest is None
    assert result.geometry == "no bodies"


def test_equally_deep_samples_report_the_first_whichever_rounding_made_deeper():
    """coal's distance at a configuration varies in its last digits with what it computed
    before: of two samples equally deep but for an ulp (a path that repeats itself), the
    contact, its stretch and the closest pair are the first; 1 nm deeper wins."""
    robot = SimpleNamespace(name="arm", pinocchio=SimpleNamespace(to_pin_q=lambda x: x))
    motion = SimpleNamespace(t=0.5 * np.arange(7), q=np.arange(7.0)[:, None], task="made-up")
    for later in (np.nextafter(-0.05, -1.0), -0.05, np.nextafter(-0.05, 0.0)):
        known = [{0: 0.1, 1: -0.05, 2: 0.1, 4: 0.1, 5: later, 6: 0.1}]
        result = collisions._result(robot, motion, BumpScene(), known, [])
        (contact,) = result.contacts
        assert (contact.time_s, contact.start_s, contact.stretches) == (0.5, 0.5, 2)
        assert result.closest == (("link_a", "link_b"), 0.5)
    known = [{0: 0.1, 1: -0.05, 2: 0.1, 4: 0.1, 5: -0.05 - 1e-9, 6: 0.1}]
    (contact,) = collisions._result(robot, motion, BumpScene(), known, []).contacts
    assert contact.time_s == 2.5
