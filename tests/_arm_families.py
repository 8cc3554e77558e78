"""Shared test helper: random standard DH rows of the two closed-form families."""

from __future__ import annotations

import numpy as np


def family_rows(family: str, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """(a [m], d [m], α [rad]) of a random six-joint arm of ``family`` (``"puma"``, ``"ur"``).

    Right twists take either sign, lengths lie in [0.1, 0.5] m, offsets in [−0.2, 0.2] m,
    the last twist anywhere.
    """
    right = rng.choice([-1.0, 1.0], 6) * np.pi / 2
    length = lambda: rng.uniform(0.1, 0.5)  # noqa: E731
    offset = lambda: rng.uniform(-0.2, 0.2)  # noqa: E731
    if family == "puma":  # a1 = 0, α2 = 0, a4 = a5 = d5 = 0: parallel shoulder, spherical wrist
        a = [0.0, length(), offset(), 0.0, 0.0, offset()]
        d = [offset(), offset(), offset(), length(), 0.0, offset()]
        alpha = [right[0], 0.0, right[2], right[3], right[4], rng.uniform(-np.pi, np.pi)]
    else:  # a1 = 0, α2 = α3 = 0, a5 = 0: three parallel axes, no spherical wrist
        a = [0.0, length(), length(), offset(), 0.0, offset()]
        d = [offset(), offset(), offset(), offset(), offset(), offset()]
        alpha = [right[0], 0.0, 0.0, right[3], right[4], rng.uniform(-np.pi, np.pi)]
    return np.array(a), np.array(d), np.array(alpha)
