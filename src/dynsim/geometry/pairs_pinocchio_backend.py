"""Which pairs of a robot's bodies to check: the allowed-collision matrix, by sampling.

The rule is MoveIt setup assistant's (``compute_default_collisions``): adjacent links are
never checked, nor pairs found in contact in none, or in nearly all, of many random
configurations (never: they cannot meet; always: an artefact of the model, such as two
shapes that overlap at a joint).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def allowed_body_pairs(model: pin.Model, gm: pin.GeometryModel, robot_objects: int,
                       payload: int | None, configurations: np.ndarray,
                       always_fraction: float) -> set[tuple[int, int]]:
    """Body pairs worth checking, as MoveIt's setup assistant computes its collision matrix.

    Bodies are joints (0: the fixed base). Dropped: adjacent bodies (parent and child,
    skipping joints without geometry between them), and pairs in contact in none or in at
    least ``always_fraction`` of ``configurations`` (MoveIt: 0.95). For the payload (returned as
    ``(joint, -1)``): every body but its carrier and those "always" in contact with it
    (a payload no configuration brings near a link is still checked: the payload is the
    task's, not part of the robot).

    Returns:
        Sorted (joint a, joint b) pairs, and (joint, -1) for payload pairs.
    """
    objects = list(range(robot_objects))
    joint = [gm.geometryObjects[i].parentJoint for i in objects]
    bodies = sorted(set(joint))

    def nearest_body(j: int) -> int:
        j = model.parents[j]
        while j > 0 and j not in bodies:
            j = model.parents[j]
        return j

    adjacent = {tuple(sorted((b, nearest_body(b)))) for b in bodies if b > 0}
    candidates = [(a, b) for i, a in enumerate(bodies) for b in bodies[i + 1:]
                  if (a, b) not in adjacent]
    test = pin.GeometryModel()
    for i in objects:
        test.addGeometryObject(gm.geometryObjects[i])
    carrier = None
    if payload is not None:
        carrier = gm.geometryObjects[payload].parentJoint
        test.addGeometryObject(gm.geometryObjects[payload])
    owners = []
    for a, b in candidates:
        for i in objects:
            for k in objects:
                if joint[i] == a and joint[k] == b:
                    test.addCollisionPair(pin.CollisionPair(i, k))
                    owners.append((a, b))
    if payload is not None:
        for i in objects:
            if joint[i] != carrier:
                test.addCollisionPair(pin.CollisionPair(i, robot_objects))
                owners.append((joint[i], -1))
    if not owners:
        return set()
    data, gdata = model.createData(), pin.GeometryData(test)
    hits = np.zeros(len(owners), dtype=bool)
    keys = sorted(set(owners))
    index = np.array([keys.index(o) for o in owners])
    count = np.zeros(len(keys))
    for q in configurations:
        pin.computeCollisions(model, data, test, gdata, q, False)
        hits[:] = [r.isCollision() for r in gdata.collisionResults]
        touched = np.zeros(len(keys), dtype=bool)
        np.logical_or.at(touched, index, hits)
        count += touched
    fraction = count / len(configurations)
    return {k for k, f in zip(keys, fraction, strict=True)
            if f < always_fraction and (f > 0 or k[1] == -1)}
