"""Six-leg parallel platforms (Gough–Stewart type): geometry, kinematics, dynamics, checks.

The package sits above the bottom layer (``dynsim.errors``, ``spatial``, ``rigid``,
``fields``, ``_io``) and imports nothing else of dynsim but :mod:`dynsim.compile` (for its
Pinocchio backend); specs, plots and the CLI import it, never the reverse. Inside, each
module imports only the modules listed before it (``tests/test_stewart_layers.py`` checks):

1. ``requirements``  the requirement sheet (Table 1), :data:`AXES`.
2. ``geometry``      the core: :class:`LegBody`, :class:`StewartPlatform`, inverse
                     kinematics and the one workspace check (stroke and joint cones).
                     Imports ``requirements``.
3. ``jacobian``      Jacobian, statics, singularity measures. Imports ``geometry``.
4. ``forward``       forward kinematics (Newton–Raphson). Imports ``geometry``, ``jacobian``.
5. ``workspace``     constant-orientation workspace, reachable ranges. Imports
                     ``geometry``, ``requirements``.
6. ``leg_motion``    platform and leg-body motion, the trajectory check. Imports
                     ``geometry``.
7. ``payload``       the seated human, platform plus payload. Imports ``geometry``.
8. ``pinocchio_backend``  URDF tree plus loop closures; the only module that imports
                     Pinocchio. Imports ``geometry``, ``leg_motion``, ``payload``.
9. ``dynamics``      closed-form inverse dynamics, energy. Imports ``geometry``,
                     ``leg_motion``, ``payload``, and ``pinocchio_backend`` only inside
                     :func:`actuator_forces` when ``backend="pinocchio"`` is asked for.
10. ``simulate``     forward dynamics (RK4). Imports ``geometry``, ``jacobian``,
                     ``leg_motion``, ``dynamics``.
11. ``modes``        6 × 6 stiffness, mass matrix, natural frequencies. Imports
                     ``geometry``, ``jacobian``, ``requirements``, ``simulate``, and
                     ``pinocchio_backend`` only inside :func:`modes.cross_check`.
12. ``envelope``     vibration envelope. Imports ``geometry``, ``requirements``,
                     ``jacobian``, ``workspace``, ``dynamics``.
13. ``spec_check``   motion ranges vs requirements. Imports ``geometry``,
                     ``requirements``, ``workspace``.
14. ``spec_sheet``   the full Table 1 check. Imports ``geometry``, ``requirements``,
                     ``envelope``, ``spec_check``.
15. ``demand``       what a sheet demands: required poses and the corners of the required
                     vibration envelope. Imports ``requirements``.
16. ``assessment``   one platform against every line of a sheet, with margins. Imports
                     ``demand``, ``dynamics``, ``envelope``, ``geometry``, ``jacobian``,
                     ``modes``, ``requirements``, ``spec_sheet``, and ``pinocchio_backend``
                     only for its cross-check.
17. ``families``     design families (symmetric hexapod, the seed's orthogonal layout).
                     Imports ``geometry``.

The Jacobian, forward kinematics and dynamics are functions of a platform, not methods:
``jacobian(platform, pose)``, ``forward_kinematics(platform, lengths, guess)``,
``actuator_forces(platform, pose, pose_rate, pose_acc, …)``, ``stiffness(platform, pose)``.
"""

from __future__ import annotations

from dynsim.stewart.assessment import Assessment, Line, assess
from dynsim.stewart.demand import Sinusoid, demanded_sinusoids
from dynsim.stewart.dynamics import (
    InverseDynamics,
    actuator_forces,
    friction_power,
    mechanical_energy,
)
from dynsim.stewart.envelope import Envelope, vibration_envelope
from dynsim.stewart.families import FAMILIES, Family, family
from dynsim.stewart.forward import ForwardKinematicsResult, forward_kinematics
from dynsim.stewart.geometry import LegBody, StewartPlatform
from dynsim.stewart.jacobian import (
    Conditioning,
    jacobian,
    platform_load,
    pose_rate_to_twist,
    singularity_measures,
    static_forces,
    twist_to_pose_rate,
)
from dynsim.stewart.modes import Stiffness, natural_frequencies, stiffness, stiffness_matrix
from dynsim.stewart.payload import seated_human
from dynsim.stewart.requirements import AXES, Requirements
from dynsim.stewart.simulate import Simulation, simulate
from dynsim.stewart.spec_sheet import SpecRow, spec_sheet

__all__ = [
    "AXES",
    "FAMILIES",
    "Assessment",
    "Conditioning",
    "Envelope",
    "Family",
    "ForwardKinematicsResult",
    "InverseDynamics",
    "LegBody",
    "Line",
    "Requirements",
    "Simulation",
    "Sinusoid",
    "SpecRow",
    "StewartPlatform",
    "Stiffness",
    "actuator_forces",
    "assess",
    "demanded_sinusoids",
    "family",
    "forward_kinematics",
    "friction_power",
    "jacobian",
    "mechanical_energy",
    "natural_frequencies",
    "platform_load",
    "pose_rate_to_twist",
    "seated_human",
    "simulate",
    "singularity_measures",
    "spec_sheet",
    "static_forces",
    "stiffness",
    "stiffness_matrix",
    "twist_to_pose_rate",
    "vibration_envelope",
]
