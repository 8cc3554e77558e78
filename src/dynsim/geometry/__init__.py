"""Collision models and 3-D views: robots, payloads and work cells as coal geometry.

Modules, lowest first: ``bodies`` (the payload as a box, numpy), ``files`` (where a URDF's
meshes are), ``pages`` (self-contained HTML: the viewer page, the report) →
``pairs_pinocchio_backend`` (which link pairs to check, by sampling) and
``collision_pinocchio_backend`` (Pinocchio's GeometryModel and coal; these two are the
only modules here that import them) → ``collisions`` (checks along a motion: contacts,
clearance, reasons; imports the backend only when it checks) → ``animation``
(``write_animation``: the robot doing the job in 3-D, meshcat's viewer; import it from its
module, it loads Pinocchio).
"""

from __future__ import annotations

from dynsim.geometry.bodies import payload_box
from dynsim.geometry.collisions import (
    Contact,
    PathClearance,
    check_motion,
    collision_reasons,
    min_clearance_m,
)

__all__ = ["Contact", "PathClearance", "check_motion", "collision_reasons", "min_clearance_m",
           "payload_box"]
