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
    for _ in range(2):  # the buffers are reused from one block to the next
        a, b = rng.normal(size=5), rng.normal(size=5)
        program.inputs["x"][:] = a
        program.inputs["y"][:] = b
        out, negated = program.run()
        np.testing.assert_allclose(out, expression(a, b), rtol=0, atol=1e-15)
        np.testing.assert_array_equal(negated, -b)
