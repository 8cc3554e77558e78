"""Record a straight-line array computation once, then run it on many blocks in place.

The Newton–Euler recursion over a chain is the same sequence of elementwise products and
sums for every block of samples; only the numbers change. :class:`Tape` records that
sequence by running the computation once on :class:`Value` placeholders, gives each
intermediate result a buffer (reused as soon as the value is no longer needed, so a few
dozen cache-sized buffers serve hundreds of operations), and replays it block by block in
one compiled loop (numba): no Python and no new arrays per operation, so a call on a few
samples costs ~20 µs instead of ~0.3 ms of numpy calls.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from dynsim._jit import compiled_now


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
        """A program computing ``outputs`` in blocks of ``size`` samples.

        Negations are folded into the sums and products that use them (the rest become
        products with −1, the same bits), operations whose results the outputs do not need
        are dropped, every number gets a buffer of its own filled with it, and each result
        gets a buffer freed by a value used for the last time, its own operand's if that
        dies there (inputs and numbers keep theirs).
        """
        keep = {v.slot for v in outputs}
        self.ops = [(np.multiply, (operands[0], -1.0), result) if ufunc is np.negative
                    else (ufunc, operands, result)
                    for ufunc, operands, result in _fold_negations(self.ops, keep)]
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
        numbers = {}  # (number, its sign: −0.0 is not 0.0 here) -> its buffer
        for _, operands, _ in self.ops:
            for x in operands:
                if isinstance(x, float):
                    numbers.setdefault(_number(x), len(buffer_of) + len(numbers))
        fixed = len(buffer_of) + len(numbers)
        count, free = fixed, []
        for k, (_, operands, result) in enumerate(self.ops):
            for x in set(operands):  # an operand used for the last time lends its buffer
                if isinstance(x, int) and last[x] == k and x not in keep \
                        and buffer_of[x] >= fixed:
                    free.append(buffer_of[x])
            if free:  # elementwise, so the result may overwrite an operand in place
                buffer_of[result] = free.pop()
            else:
                buffer_of[result], count = count, count + 1
        buffers = np.empty((count, size))
        for (x, _), row in numbers.items():
            buffers[row] = x
        steps = np.array([(UFUNCS.index(ufunc), *(buffer_of[x] if isinstance(x, int)
                                                  else numbers[_number(x)] for x in operands),
                           buffer_of[result]) for ufunc, operands, result in self.ops],
                         dtype=np.int64).reshape(-1, 4)
        return Program(steps, buffers, [buffer_of[slot] for slot in self.inputs.values()],
                       [buffer_of[v.slot] for v in outputs])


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


def _number(x: float) -> tuple[float, float]:
    return x, math.copysign(1.0, x)


class Program:
    """A compiled :class:`Tape`: :meth:`run` it on inputs of any length, block by block.

    Attributes:
        steps: per operation, (ufunc of :data:`UFUNCS`, operand buffer, operand buffer,
            result buffer), (K, 4).
        buffers: one row per buffer, each a block long (numbers' rows hold them).
        inputs, outputs: the buffers of the inputs (in the order of :meth:`Tape.input`)
            and of the outputs.
    """

    def __init__(self, steps: np.ndarray, buffers: np.ndarray, inputs: list[int],
                 outputs: list[int]) -> None:
        self.steps, self.buffers = steps, buffers
        self.inputs = np.array(inputs, dtype=np.int64)
        self.outputs = np.array(outputs, dtype=np.int64)

    def run(self, inputs: np.ndarray) -> np.ndarray:
        """The outputs, (outputs, T), of the inputs (inputs, T), in the order recorded."""
        out = np.empty((len(self.outputs), inputs.shape[1]))
        _replay_compiled()(self.steps, self.buffers, self.inputs, self.outputs,
                           np.ascontiguousarray(inputs, dtype=float), out)
        return out


#: The operations a program runs, by their index in its steps (binary, elementwise).
UFUNCS = (np.multiply, np.add, np.subtract)


def _apply(op: int, x: np.ndarray, y: np.ndarray, out: np.ndarray) -> None:
    """The elementwise x · y, x + y or x − y (``op`` 0, 1, 2) into ``out`` (may be x or y)."""
    UFUNCS[op](x, y, out=out)


def _apply_loop(op, x, y, out):
    """:func:`_apply` as numba compiles it: one loop over the samples, no ufunc call."""
    def apply(op, x, y, out):
        if op == 0:
            for j in range(len(out)):
                out[j] = x[j] * y[j]
        elif op == 1:
            for j in range(len(out)):
                out[j] = x[j] + y[j]
        else:
            for j in range(len(out)):
                out[j] = x[j] - y[j]
    return apply


def _replay(steps, buffers, inputs, outputs, values, out):
    """Run ``steps`` over ``values`` (inputs, T) block by block into ``out`` (outputs, T)."""
    count, size = values.shape[1], buffers.shape[1]
    for start in range(0, count, size):
        m = min(size, count - start)
        for k in range(len(inputs)):
            buffers[inputs[k], :m] = values[k, start:start + m]
        for k in range(len(steps)):
            _apply(steps[k, 0], buffers[steps[k, 1]][:m], buffers[steps[k, 2]][:m],
                   buffers[steps[k, 3]][:m])
        for k in range(len(outputs)):
            out[k, start:start + m] = buffers[outputs[k], :m]


@functools.cache
def _replay_compiled():
    """:func:`_replay` compiled, numba imported on first use.

    Without numba's JIT (as in the mutation runs) it runs as Python, each step one ufunc
    call over the block.
    """
    from numba.extending import overload

    overload(_apply)(_apply_loop)
    return compiled_now(_replay)
