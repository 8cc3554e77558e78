"""TOPP-RA's two passes over a segment's stage rows, compiled with numba.

The problem is TOPP-RA's (Pham & Pham, "A new approach to time-optimal path
parameterization based on reachability analysis", IEEE T-RO 34(3), 2018), in the form
toppra's ``TOPPRA`` solves it with its ``seidel`` solver: stages i = 0 … S at gridpoints
r_i, spans Δ_i = r_{i+1} − r_i; u_i = r̈ on [r_i, r_{i+1}], x_i = ṙ² at r_i and
x_{i+1} = x_i + 2Δ_i u_i; every stage holds its rows a·u + b·x + c <= 1 and its bounds
on x, and |u| <= :data:`U_BOUND`.

- Backward pass: the controllable sets K_i = [lo_i, hi_i], the x_i from which an
  admissible u_i reaches K_{i+1}; K_S = {0} (at rest at the end).
- Forward pass: from x_0 = 0 (at rest; no traversal if K_0 does not hold it), the largest
  admissible u_i that stays in K_{i+1}.

Each stage's LP has two variables. For a fixed x the admissible u form an interval
[L(x), U(x)]: L the largest of the lower lines (rows with a < 0, and x + 2Δu >= lo_{i+1}),
U the smallest of the upper lines (a > 0, and x + 2Δu <= hi_{i+1}); rows with |a| at most
:data:`A_TINY` bound x alone. The gap g = L − U is convex and piecewise linear in x, and
the stage's x range is where g <= 0; its ends are found by Newton's method on g from the
x bounds inwards: on a convex piecewise-linear function Newton's iterates move
monotonically towards the end and land on it exactly (each step takes a new pair of active
lines, usually one to three steps). The optimum of each LP is therefore the exact vertex,
like toppra's Seidel solver's, and the two agree to rounding.

Unlike toppra, the forward pass does not take each x_{i+1} 1e-8 lower as a guard against
rounding (that costs up to 1e-8 per stage and makes the next stage's u lower than the one
solved for), nor retry a stage with x_i reduced: an x_i in K_i is admissible by
construction (see :func:`_forward`), so every row holds to rounding.

Why not toppra itself: its passes are a Python loop over the stages around a Cython LP,
~18 µs a stage (20 ms of a UR5 evaluation's ~95 ms); these take under 1 µs a stage. toppra stays
the oracle in the tests (the same rows, the same answer to 1e-9).
"""

from __future__ import annotations

import numpy as np

from dynsim._jit import compiled_now

#: Bound on |u| = |r̈| of every stage [1/s²] (toppra's seidel wrapper's variable bound).
U_BOUND = 1e8

#: A row whose |a| is at most this bounds x alone [-] (toppra's Seidel tolerance).
A_TINY = 1e-10

#: Newton steps allowed for one end of a controllable set (a few are used).
MAX_STEPS = 60


def _u_range(a, b, c, x, two_delta, lo_next, hi_next):
    """The admissible u at x: (L, dL/dx, U, dU/dx), from a stage's rows and the next set.

    ``two_delta`` = 2Δ_i > 0; the next set [lo_next, hi_next] bounds x + 2Δ_i u.
    """
    low, low_slope, high, high_slope = -U_BOUND, 0.0, U_BOUND, 0.0
    for j in range(a.shape[0]):
        aj = a[j]
        if aj > A_TINY or aj < -A_TINY:
            value = (1.0 - c[j] - b[j] * x) / aj
            slope = -b[j] / aj
            if aj > 0.0:
                if value < high:
                    high, high_slope = value, slope
            elif value > low:
                low, low_slope = value, slope
    value = (hi_next - x) / two_delta
    if value < high:
        high, high_slope = value, -1.0 / two_delta
    value = (lo_next - x) / two_delta
    if value > low:
        low, low_slope = value, -1.0 / two_delta
    return low, low_slope, high, high_slope


def _x_bounds(a, b, c, x_low, x_high):
    """A stage's bounds on x: its own and those of its rows without u (|a| <= A_TINY).

    (low, high); low > high where no x holds them (a row 0·x + c <= 1 with c > 1 too).
    """
    low, high = max(x_low, 0.0), x_high
    for j in range(a.shape[0]):
        if -A_TINY <= a[j] <= A_TINY:
            if b[j] > 0.0:
                high = min(high, (1.0 - c[j]) / b[j])
            elif b[j] < 0.0:
                low = max(low, (1.0 - c[j]) / b[j])
            elif c[j] > 1.0:
                return 1.0, 0.0
    return low, high


def _x_end(a, b, c, start, stop, two_delta, lo_next, hi_next):
    """The end of a stage's x range reached from ``start`` towards ``stop``, or NaN.

    Newton's method on the convex gap g(x) = L(x) − U(x): from the upper bound it moves
    down (needs dg/dx > 0), from the lower bound up (needs dg/dx < 0); a slope of the
    wrong sign, or a step past ``stop``, means no x of the range is admissible.
    """
    x = start
    upward = stop > start
    for _ in range(MAX_STEPS):
        low, low_slope, high, high_slope = _u_range(a, b, c, x, two_delta, lo_next, hi_next)
        gap = low - high
        if gap <= 0.0:
            return x
        slope = low_slope - high_slope
        if (slope >= 0.0) if upward else (slope <= 0.0):
            return np.nan
        moved = x - gap / slope
        if moved == x:  # the step is below x's last digit: at the vertex to rounding
            return x
        if (moved > stop) if upward else (moved < stop):
            return np.nan
        x = moved
    return np.nan


def _controllable_sets(a, b, c, x_bound, r):
    """K_i = [lo_i, hi_i] of every stage, (S+1, 2); NaN from the first empty one back."""
    last = len(r) - 1
    sets = np.full((last + 1, 2), np.nan)
    sets[last] = 0.0
    for i in range(last - 1, -1, -1):
        low, high = _x_bounds(a[i], b[i], c[i], x_bound[i, 0], x_bound[i, 1])
        if low > high:
            return sets
        two_delta = 2.0 * (r[i + 1] - r[i])
        lo_next, hi_next = sets[i + 1, 0], sets[i + 1, 1]
        top = _x_end(a[i], b[i], c[i], high, low, two_delta, lo_next, hi_next)
        if np.isnan(top):
            return sets
        bottom = _x_end(a[i], b[i], c[i], low, top, two_delta, lo_next, hi_next)
        if np.isnan(bottom):
            return sets
        sets[i, 0], sets[i, 1] = bottom, top
    return sets


def _forward(a, b, c, sets, r):
    """The x at every gridpoint, (S+1,): the largest admissible u at each stage from x_0 = 0.

    Each x_i lies in K_i (clipped into it), where the backward pass found the u range of
    stage i non-empty at both ends; the gap L − U being convex, it is non-empty between
    them too (to rounding), so the upper end U(x_i) is admissible.
    """
    last = len(r) - 1
    xs = np.zeros(last + 1)  # x_S = 0: at rest at the end, which K_{S−1} can reach
    for i in range(last - 1):
        two_delta = 2.0 * (r[i + 1] - r[i])
        high = _u_range(a[i], b[i], c[i], xs[i], two_delta, sets[i + 1, 0], sets[i + 1, 1])[2]
        xs[i + 1] = min(sets[i + 1, 1], max(sets[i + 1, 0], xs[i] + two_delta * high))
    return xs


_u_range = compiled_now(_u_range)
_x_bounds = compiled_now(_x_bounds)
_x_end = compiled_now(_x_end)
_controllable_sets = compiled_now(_controllable_sets)
_forward = compiled_now(_forward)


def parameterize(a: np.ndarray, b: np.ndarray, c: np.ndarray, x_bound: np.ndarray,
                 r: np.ndarray) -> np.ndarray | None:
    """The time-optimal x = ṙ² at the gridpoints from rest to rest, or None.

    Args:
        a: each stage's rows' coefficients of u, (S+1, m) (the last stage's rows are not
            read: x is 0 there).
        b: their coefficients of x, (S+1, m).
        c: their constant terms, (S+1, m): a row is ``a u + b x + c <= 1``.
        x_bound: each stage's bounds on x [1/s²], (S+1, 2).
        r: the gridpoints, strictly increasing, (S+1,).

    Returns:
        x [1/s²], (S+1,), with x_0 = x_S = 0; None if some stage is not controllable.

    Raises:
        ValueError: the arrays' shapes do not match, or a row, bound or gridpoint is NaN
            (a NaN row would hold at any u and x: every comparison with it is false).
    """
    a, b, c, x_bound, r = (np.ascontiguousarray(v, dtype=float) for v in (a, b, c, x_bound, r))
    if not (a.ndim == 2 and a.shape == b.shape == c.shape
            and len(a) == len(x_bound) == len(r) and x_bound.shape[1:] == (2,)):
        raise ValueError(f"stage rows {a.shape}, {b.shape}, {c.shape}, x bounds "
                         f"{x_bound.shape} and gridpoints {r.shape} do not match")
    if any(np.isnan(v).any() for v in (a, b, c, x_bound, r)):
        raise ValueError("a stage row, bound or gridpoint is NaN")
    sets = _controllable_sets(a, b, c, x_bound, r)
    if np.isnan(sets).any() or sets[0, 0] > 0.0:  # rest at the start is not controllable
        return None
    return _forward(a, b, c, sets, r)


def toppra_parameterize(a: np.ndarray, b: np.ndarray, c: np.ndarray, x_bound: np.ndarray,
                        r: np.ndarray) -> np.ndarray | None:
    """The same problem as :func:`parameterize`, solved by toppra (its ``seidel`` solver).

    The oracle of the tests and of ``benchmarks/bench_time_optimal.py``; toppra is in the
    test extra, not a dependency of dynsim.

    Returns:
        x [1/s²], (S+1,), or None where toppra finds no traversal.
    """
    import toppra
    from toppra.constraint import DiscretizationType, LinearConstraint

    class Rows(LinearConstraint):
        """``a u + b x + c <= 1`` at every stage, and the bounds on x."""

        def __init__(self) -> None:
            super().__init__()
            self.set_discretization_type(DiscretizationType.Collocation)
            self.identical = True

        def compute_constraint_params(self, path, gridpoints):  # noqa: D102
            return a, b, c, np.eye(a.shape[1]), np.ones(a.shape[1]), None, x_bound

    class Interval(toppra.interpolator.AbstractGeometricPath):
        """The path parameter's range; the path itself enters through the rows."""

        path_interval = np.array([0.0, 1.0])
        dof = 1

    algo = toppra.algorithm.TOPPRA([Rows()], Interval(), gridpoints=r, solver_wrapper="seidel")
    _, sd, _ = algo.compute_parameterization(0.0, 0.0)
    return None if sd is None else sd**2
