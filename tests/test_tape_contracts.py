"""The recorded array computation: what is replayed is what was recorded, on every block.

The oracle is numpy evaluating the same expressions directly. The Newton–Euler recursion
uses only some of what a tape records (it never subtracts a negation, never subtracts a
value from a number); these expressions cover the rest of the recorder's contract.
"""

import numpy as np
import pytest

from dynsim.serial._tape import Tape

EXPRESSIONS = {  # evaluated on placeholders to record them, on arrays as the oracle
    "x + y": lambda x, y: x + y,
    "x - y": lambda x, y: x - y,
    "2 - x": lambda x, y: 2.0 - x,
    "x * 3": lambda x, y: x * 3.0,
    "3 * x + y": lambda x, y: 3.0 * x + y,
    "-x": lambda x, y: -x,
    "x + (-y)": lambda x, y: x + (-y),
    "(-y) + x": lambda x, y: (-y) + x,
    "x - (-y)": lambda x, y: x - (-y),
    "(-y) * 3": lambda x, y: (-y) * 3.0,
    "3 * (-y)": lambda x, y: 3.0 * (-y),
    "(-y) * x": lambda x, y: (-y) * x,
    "(-y) - 3": lambda x, y: (-y) - 3.0,
    "(-y) + 3": lambda x, y: (-y) + 3.0,
    "(x - y) * (x + y) - (-x) * 2": lambda x, y: (x - y) * (x + y) - (-x) * 2.0,
}


@pytest.mark.parametrize("name", sorted(EXPRESSIONS))
def test_a_compiled_tape_computes_what_was_recorded_on_every_block(name):
    expression = EXPRESSIONS[name]
    tape = Tape()
    x, y = tape.input("x"), tape.input("y")
    neg = -y  # an output that is itself a negation stays one
    program = tape.compile([expression(x, y), neg], size=5)
    rng = np.random.default_rng(0)
    for count in (12, 3):  # blocks of 5, 5 and 2, then one short block: buffers reused
        a, b = rng.normal(size=count), rng.normal(size=count)
        out, negated = program.run(np.array([a, b]))
        np.testing.assert_array_equal(out, expression(a, b))  # the same operations: same bits
        np.testing.assert_array_equal(np.signbit(negated), np.signbit(-b))
        np.testing.assert_array_equal(negated, -b)


def test_a_number_is_never_taken_for_the_negation_in_the_slot_of_that_number():
    tape = Tape()
    x, y = tape.input("x"), tape.input("y")
    n = -y  # slot 2, used but not an output
    assert n.slot == 2
    product = n * x
    shifted = x + 2.0  # the number 2.0, not slot 2
    scaled = tape.record(np.multiply, 3.0, n)  # a number times a negation, that order
    program = tape.compile([shifted, product, scaled], size=3)
    out = program.run(np.array([[1.0, 2.0, 3.0], [10.0, 20.0, 30.0]]))
    np.testing.assert_array_equal(out[0], [3.0, 4.0, 5.0])
    np.testing.assert_array_equal(out[1], [-10.0, -40.0, -90.0])
    np.testing.assert_array_equal(out[2], [-30.0, -60.0, -90.0])


def test_a_number_and_its_negative_zero_are_two_numbers():
    tape = Tape()
    x = tape.input("x")
    program = tape.compile([x * 0.0, x * -0.0, x - 0.0], size=4)
    out = program.run(np.array([[1.0, 2.0, -3.0]]))
    np.testing.assert_array_equal(np.signbit(out), [[False, False, True], [True, True, False],
                                                    [False, False, True]])
