"""TOPP-RA's compiled passes (evaluation._reachability) against answers found without them.

- A double integrator (|u| <= A, x <= x_max) has the bang-bang profile in closed form.
- TOPP-RA's profile is the pointwise largest of all admissible ones (Pham & Pham 2018,
  Thm. 1), so at every gridpoint it equals the LP "largest x_k over every admissible
  (x_0 … x_S, u_0 … u_{S−1})", solved here by HiGHS on the whole problem at once.
- toppra (its seidel solver) on the same rows gives the same profile.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from dynsim.evaluation import _reachability
from dynsim.evaluation._reachability import parameterize

#: What toppra's forward pass gives up against the optimum: its guard against rounding takes
#: each x_{i+1} 1e-8 lower (or 1e-4 of it where x < 1e-4) [1/s²], stage after stage.
TOPPRA_GUARD = 1e-8


def _double_integrator(r: np.ndarray, accel: float, x_max: float):
    """Rows |u| <= accel, bound x <= x_max, at every gridpoint."""
    count = len(r)
    a = np.tile([1.0 / accel, -1.0 / accel], (count, 1))
    zero = np.zeros_like(a)
    bound = np.column_stack([np.zeros(count), np.full(count, x_max)])
    return a, zero, zero.copy(), bound


@pytest.mark.parametrize("x_max", [1e3, 3.0])  # bang-bang, and with a speed limit reached
def test_a_double_integrator_gets_its_bang_bang_profile(x_max):
    rng = np.random.default_rng(1)
    r = np.r_[0.0, np.sort(rng.uniform(0.0, 1.0, 60)), 1.0]
    accel = 4.0
    a, b, c, bound = _double_integrator(r, accel, x_max)
    x = parameterize(a, b, c, bound, r)
    exact = np.minimum.reduce([2 * accel * r, 2 * accel * (1 - r), np.full_like(r, x_max)])
    assert x[0] == 0.0 and x[-1] == 0.0
    np.testing.assert_allclose(x, exact, rtol=1e-12, atol=1e-12)


def _random_problem(rng, stages: int, rows: int, least: float = 0.0):
    """Rows a u + b x + c <= 1 that rest (u = 0, x = 0) satisfies, with speed bounds.

    ``least`` > 0: the middle third of the stages must move, x >= least, by their bounds on
    x in one half and by a row without u (−x/least + 2 <= 1) in the other.
    """
    a = rng.normal(size=(stages + 1, rows))
    b = rng.normal(scale=0.3, size=(stages + 1, rows))
    c = rng.uniform(-0.5, 0.8, size=(stages + 1, rows))
    a[:, 0], b[:, 0], c[:, 0] = 0.0, rng.uniform(0.01, 0.1, stages + 1), 0.0  # x <= 1/b
    bound = np.column_stack([np.zeros(stages + 1), rng.uniform(5.0, 50.0, stages + 1)])
    if least:
        third = stages // 3
        bound[third:stages // 2, 0] = least
        a[stages // 2:2 * third, 1], b[stages // 2:2 * third, 1] = 0.0, -1.0 / least
        c[stages // 2:2 * third, 1] = 2.0
    r = np.r_[0.0, np.cumsum(rng.uniform(0.5, 1.5, stages))]
    return a, b, c, bound, r / r[-1]


def _largest_x(a, b, c, bound, r, k: int, sign: float = 1.0, from_rest: bool = True) -> float:
    """max x_k (``sign`` −1: min) over every admissible profile from rest (or, with
    ``from_rest`` False, from any x_0 within its bounds) to rest (HiGHS, variables x then u)."""
    count = len(r) - 1
    spans = np.diff(r)
    rows, rhs = [], []
    for i in range(count):  # stage i's rows in (x_i, u_i)
        for j in range(a.shape[1]):
            row = np.zeros(2 * count + 1)
            row[i], row[count + 1 + i] = b[i, j], a[i, j]
            rows.append(row)
            rhs.append(1.0 - c[i, j])
    equal = np.zeros((count, 2 * count + 1))  # x_{i+1} − x_i − 2Δ_i u_i = 0
    for i in range(count):
        equal[i, i], equal[i, i + 1], equal[i, count + 1 + i] = -1.0, 1.0, -2 * spans[i]
    x_bounds = list(zip(bound[:, 0], bound[:, 1], strict=True))
    x_bounds[-1] = (0.0, 0.0)
    if from_rest:
        x_bounds[0] = (0.0, 0.0)
    cost = np.zeros(2 * count + 1)
    cost[k] = -sign
    result = linprog(cost, A_ub=np.array(rows), b_ub=rhs, A_eq=equal, b_eq=np.zeros(count),
                     bounds=x_bounds + [(-_reachability.U_BOUND, _reachability.U_BOUND)] * count,
                     method="highs")
    assert result.status == 0
    return -sign * result.fun


@pytest.mark.parametrize(("seed", "least"), [(0, 0.0), (1, 0.0), (2, 0.0), (3, 0.02), (3, 0.5)])
def test_the_profile_is_the_largest_admissible_at_every_gridpoint(seed, least):
    rng = np.random.default_rng(seed)
    a, b, c, bound, r = _random_problem(rng, stages=24, rows=8, least=least)
    x = parameterize(a, b, c, bound, r)
    largest = np.array([_largest_x(a, b, c, bound, r, k) for k in range(len(r))])
    assert largest.max() > 0.3  # the rows leave room to move
    np.testing.assert_allclose(x, largest, rtol=1e-9, atol=1e-12)
    # and it is admissible: every stage's rows hold at its (u, x)
    u = np.diff(x) / (2 * np.diff(r))
    values = a[:-1] * u[:, None] + b[:-1] * x[:-1, None] + c[:-1]
    assert values.max() <= 1.0 + 1e-12
    assert np.all(x <= bound[:, 1] + 1e-12)
    if least:  # the stages that must move do, at x no lower than needed
        smallest = np.array([_largest_x(a, b, c, bound, r, k, sign=-1.0) for k in range(len(r))])
        assert smallest[8:16].min() >= least * (1 - 1e-9)
        assert np.all(x >= smallest - 1e-12)


@pytest.mark.parametrize(("seed", "least"), [(0, 0.0), (3, 0.5)])
def test_the_controllable_sets_are_the_x_from_which_rest_can_be_reached(seed, least):
    """K_i = [min, max] of x_i over the profiles from stage i that end at rest (HiGHS)."""
    rng = np.random.default_rng(seed)
    a, b, c, bound, r = _random_problem(rng, stages=24, rows=8, least=least)
    sets = _reachability._controllable_sets(a, b, c, bound, r)
    for i in range(len(r) - 1):
        tail = (a[i:], b[i:], c[i:], bound[i:], r[i:])
        low, high = (_largest_x(*tail, 0, sign, from_rest=False) for sign in (-1.0, 1.0))
        np.testing.assert_allclose(sets[i], [low, high], rtol=1e-9, atol=1e-12)
    if least:
        assert sets[:8, 0].max() > 0  # the stages before the moving ones must be left moving


def test_a_must_move_stage_out_of_reach_from_rest_makes_it_fail():
    r = np.linspace(0.0, 1.0, 21)
    a, b, c, bound = _double_integrator(r, 4.0, 1e3)
    bound[10, 0] = 3.0  # x >= 3 at r = 1/2: reachable from rest (x <= 8 r = 4 there) ...
    exact = np.minimum(8 * r, 8 * (1 - r))
    np.testing.assert_allclose(parameterize(a, b, c, bound, r), exact, rtol=1e-12, atol=1e-12)
    bound[10, 0] = 0.0
    bound[2, 0] = 3.0  # x >= 3 at r = 1/10 is not (x <= 0.8 there: K_0 starts at 2.2)
    assert parameterize(a, b, c, bound, r) is None
    bound[2, 0], bound[0, 0] = 0.0, 0.1  # moving at the start itself
    assert parameterize(a, b, c, bound, r) is None


def test_the_last_stages_rows_are_not_read():
    rng = np.random.default_rng(3)
    a, b, c, bound, r = _random_problem(rng, stages=10, rows=5)
    x = parameterize(a, b, c, bound, r)
    c[-1] = 5.0  # unholdable at rest, but x_S = 0 is fixed, not solved for
    np.testing.assert_array_equal(parameterize(a, b, c, bound, r), x)


def test_a_stage_that_cannot_be_held_or_left_towards_rest_makes_it_fail():
    r = np.linspace(0.0, 1.0, 11)
    a, b, c, bound = _double_integrator(r, 4.0, 1e3)
    assert parameterize(a, b, c, bound, r) is not None
    held = [np.column_stack([v, np.zeros(len(r))]) for v in (a, b, c)]
    held[2][4, -1] = 1.0  # 0 u + 0 x + 1 <= 1 holds, with equality
    np.testing.assert_array_equal(parameterize(*held, bound, r), parameterize(a, b, c, bound, r))
    held[2][4, -1] = 1.5  # 0 u + 0 x + 1.5 <= 1 at stage 4: no (u, x) holds it
    assert parameterize(*held, bound, r) is None
    # a stage where u >= 1 at any x cannot be left towards rest at the next gridpoint
    a[-2], b[-2], c[-2] = -1.0, 0.0, 2.0  # −u + 2 <= 1
    assert parameterize(a, b, c, bound, r) is None


def test_an_arm_that_must_stop_on_the_way_stops_there():
    r = np.linspace(0.0, 1.0, 41)
    a, b, c, bound = _double_integrator(r, 4.0, 1e3)
    bound[13, 1] = 0.0  # x <= 0 at r = 0.325
    exact = np.minimum.reduce([8 * r, 8 * np.abs(r - r[13]), 8 * (1 - r)])
    np.testing.assert_allclose(parameterize(a, b, c, bound, r), exact, rtol=1e-12, atol=1e-12)


def test_any_float_input_is_solved_in_double_precision():
    rng = np.random.default_rng(8)
    a, b, c, bound, r = (v.astype(np.float32) for v in _random_problem(rng, stages=30, rows=6))
    doubles = [v.astype(float) for v in (a, b, c, bound, r)]
    np.testing.assert_array_equal(parameterize(a, b, c, bound, r), parameterize(*doubles))


def test_rows_without_u_bound_x():
    r = np.linspace(0.0, 1.0, 21)
    a, b, c, bound = _double_integrator(r, 4.0, 1e3)
    a = np.column_stack([a, np.zeros(len(r))])
    b = np.column_stack([b, np.full(len(r), 0.5)])  # 0.5 x + 0.2 <= 1: x <= 1.6
    c = np.column_stack([c, np.full(len(r), 0.2)])
    x = parameterize(a, b, c, bound, r)
    exact = np.minimum.reduce([8 * r, 8 * (1 - r), np.full_like(r, 1.6)])
    np.testing.assert_allclose(x, exact, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", [5, 6])
def test_toppra_gives_the_same_profile_on_the_same_rows(seed):
    pytest.importorskip("toppra")
    rng = np.random.default_rng(seed)
    a, b, c, bound, r = _random_problem(rng, stages=200, rows=12)
    theirs = _reachability.toppra_parameterize(a, b, c, bound, r)
    x = parameterize(a, b, c, bound, r)
    assert np.all(x >= theirs - 1e-12)  # toppra stays below by its guard, and only by it
    np.testing.assert_allclose(x, theirs, rtol=1e-9, atol=TOPPRA_GUARD * len(r))
    a[-2, 1], b[-2, 1], c[-2, 1] = -1.0, 0.0, 2.0  # u >= 1 before the end: no way to rest
    assert parameterize(a, b, c, bound, r) is None
    assert _reachability.toppra_parameterize(a, b, c, bound, r) is None


def test_rows_that_do_not_match_or_are_nan_are_refused():
    r = np.linspace(0.0, 1.0, 11)
    a, b, c, bound = _double_integrator(r, 4.0, 1e3)
    with pytest.raises(ValueError, match="do not match"):
        parameterize(np.vstack([a, a[:1]]), np.vstack([b, b[:1]]), np.vstack([c, c[:1]]),
                     bound, r)
    with pytest.raises(ValueError, match="do not match"):
        parameterize(a, b[:, :1], c, bound, r)
    for k in range(4):
        bad = [v.copy() for v in (a, b, c, bound)]
        bad[k][5, 0] = np.nan
        with pytest.raises(ValueError, match=r"^a stage row, bound or gridpoint is NaN$"):
            parameterize(*bad, r)
