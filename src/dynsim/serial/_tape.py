"""Record a straight-line array computation once, then run it on many blocks in place.

The Newton–Euler recursion over a chain is the same sequence of elementwise products and
sums for every block of samples; only the numbers change. :class:`Tape` records that
sequence by running the computation once on :class:`Value` placeholders, gives each
intermediate result a buffer (reused as soon as the value is no longer needed, so a few
dozen cache-sized buffers serve hundreds of operations), and replays it with numpy's
``out=`` on each block: no Python logic and no new arrays per operation.
"""

from __future__ import annotations

import numpy as np


class Value:
    """A placeholder for an array in a recorded computation (supports +, −, ×, unary −)."""

    __slots__ = ("slot", "tape")

    def __init__(self, tape: Tape, slot: int) -> None:
        self.tape, self.slot = tape, slot

    def __mul__(self, other):
        return self.tape.record(np.multiply, self, other)

    __rmul__ = __mul__

    def __add__(self, other):
        return self.tape.record(np.add, self, other)

    __radd__ = __add__

    def __sub__(self, other):
        return self.tape.record(np.subtract, self, other)

    def __rsub__(self, other):
        return self.tape.record(np.subtract, other, self)

    def __neg__(self):
        return self.tape.record(np.negative, self)


class Tape:
    """The recorded operations of a computation with named array inputs."""

    def __init__(self) -> None:
        self.ops: list[tuple] = []  # (ufunc, operands (slot | number), result slot)
        self.inputs: dict[str, int] = {}
        self.slots = 0

    def input(self, name: str) -> Value:
        """A placeholder for the input array ``name``."""
        self.inputs[name] = self.slots
        return self._new()

    def record(self, ufunc: np.ufunc, *operands) -> Value:
        """Record ``ufunc(*operands)``; operands are Values or plain numbers."""
        result = self._new()
        self.ops.append((ufunc, tuple(x.slot if isinstance(x, Value) else float(x)
                                      for x in operands), result.slot))
        return result

    def _new(self) -> Value:
        self.slots += 1
        return Value(self, self.slots - 1)

    def compile(self, outputs: list[Value], size: int) -> Program:
        """A program computing ``outputs`` for blocks of at most ``size`` samples.

        Negations are folded into the sums and products that use them, operations whose
        results the outputs do not need are dropped, and each result gets a buffer freed
        by a value used for the last time, its own operand's if that dies there (inputs
        keep theirs).
        """
        keep = {v.slot for v in outputs}
        self.ops = _fold_negations(self.ops, keep)
        needed, ops = set(keep), []
        for ufunc, operands, result in reversed(self.ops):
            if result in needed:
                ops.append((ufunc, operands, result))
                needed.update(x for x in operands if isinstance(x, int))
        self.ops = ops[::-1]
        last = {}
        for k, (_, operands, _) in enumerate(self.ops):
            for x in operands:
                if isinstance(x, int):
                    last[x] = k
        buffer_of = {slot: k for k, slot in enumerate(self.inputs.values())}
        count, free = len(buffer_of), []
        for k, (_, operands, result) in enumerate(self.ops):
            for x in set(operands):  # an operand used for the last time lends its buffer
                if isinstance(x, int) and last[x] == k and x not in keep \
                        and buffer_of[x] >= len(self.inputs):
                    free.append(buffer_of[x])
            if free:  # elementwise, so the result may overwrite an operand in place
                buffer_of[result] = free.pop()
            else:
                buffer_of[result], count = count, count + 1
        return Program(self, buffer_of, np.empty((count, size)), [v.slot for v in outputs])


def _fold_negations(ops: list[tuple], keep: set[int]) -> list[tuple]:
    """``ops`` with ``x + (−y)`` as ``x − y``, ``x − (−y)`` as ``x + y``, ``(−y) c`` as ``y (−c)``.

    Exact in floating point (negation only flips a sign bit). A negation whose every use
    is rewritten is no longer needed (and is dropped with the other dead operations).
    """
    negated = {result: operands[0] for ufunc, operands, result in ops
               if ufunc is np.negative and result not in keep}

    def neg(x) -> bool:  # a slot (int) holding a negation; a number (float) never is one
        return isinstance(x, int) and x in negated

    out = []
    for ufunc, operands, result in ops:
        a, b = (operands + (None,))[:2]
        if ufunc is np.add and neg(b):
            ufunc, operands = np.subtract, (a, negated[b])
        elif ufunc is np.add and neg(a):
            ufunc, operands = np.subtract, (b, negated[a])
        elif ufunc is np.subtract and neg(b):
            ufunc, operands = np.add, (a, negated[b])
        elif ufunc is np.multiply and neg(a) and isinstance(b, float):
            operands = (negated[a], -b)
        elif ufunc is np.multiply and neg(b) and isinstance(a, float):
            operands = (-a, negated[b])
        out.append((ufunc, operands, result))
    return out


class Program:
    """A compiled :class:`Tape`: fill its inputs, then :meth:`run` it on one block of samples.

    The operations are bound to their buffers once; every block has the buffers' length
    (a shorter last block leaves stale numbers in the tail, computed and ignored).
    """

    def __init__(self, tape: Tape, buffer_of: dict[int, int], buffers: np.ndarray,
                 outputs: list[int]) -> None:
        rows = list(buffers)
        self.inputs = {name: rows[buffer_of[slot]] for name, slot in tape.inputs.items()}
        self.outputs = [rows[buffer_of[slot]] for slot in outputs]
        self.steps = [(ufunc, tuple(rows[buffer_of[x]] if isinstance(x, int) else x
                                    for x in operands), rows[buffer_of[result]])
                      for ufunc, operands, result in tape.ops]

    def run(self) -> list[np.ndarray]:
        """Evaluate on the filled inputs (:attr:`inputs`, name -> buffer).

        Returns:
            The outputs, the internal buffers themselves (valid until the next run).
        """
        for ufunc, operands, out in self.steps:
            ufunc(*operands, out=out)
        return self.outputs
