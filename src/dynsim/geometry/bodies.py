"""The payload as a body: the uniform box with the payload's mass and inertia (numpy only)."""

from __future__ import annotations

import numpy as np

from dynsim.rigid import Payload


def payload_box(payload: Payload | None) -> tuple[np.ndarray, np.ndarray] | None:
    """The uniform box with the payload's mass, centre of mass and inertia.

    A uniform box of mass m and edges (a, b, c) along its principal axes has the
    principal moments I₁ = m(b² + c²)/12 and its cyclic permutations, so
    a² = 6(I₂ + I₃ − I₁)/m and so on: the box is the payload's shape when it is a solid
    block (a carton, a part), and a body of the right size and place otherwise.

    Args:
        payload: the payload held at the flange, or None.

    Returns:
        (edge lengths along the box axes [m] (3,), box pose in the flange frame (4, 4)),
        or None for no payload or a point mass (zero inertia: no extent to check).
    """
    if payload is None or payload.mass <= 0:
        return None
    inertia = payload.inertia_matrix
    if not np.any(inertia):
        return None
    moments, axes = np.linalg.eigh(inertia)
    if np.linalg.det(axes) < 0:
        axes[:, 0] = -axes[:, 0]
    edges_sq = 6.0 * (moments.sum() - 2 * moments) / payload.mass
    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = axes, np.asarray(payload.com, dtype=float)
    return np.sqrt(np.maximum(edges_sq, 0.0)), pose
