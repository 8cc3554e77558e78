"""Stiffness and natural frequencies of a six-leg platform (numpy only).

Coordinates (one convention for the stiffness, the mass matrix and the mode shapes): a small
displacement of the platform ``δξ = [δp; δθ]`` — ``δp`` [m] of the platform frame's origin
and ``δθ`` [rad] a small rotation vector (``R → exp(δθ×) R``), both in base-frame axes, in
the order x y z roll pitch yaw. At home ``δθ`` equals the roll, pitch, yaw increments.

* **Stiffness**, axial leg stiffness only: each actuator is a spring ``k_i`` [N/m] along its
  axis ``s_i``, so the restoring wrench at the platform origin is ``-K δξ`` with
  ``K = J_tᵀ diag(k) J_t`` and ``J_t`` the twist Jacobian, rows ``[s_iᵀ, (r_i × s_i)ᵀ]``
  (:func:`dynsim.stewart.jacobian.jacobian`). Blocks: [N/m] translation, [N·m/rad] rotation,
  [N/rad] (= N·m/m) coupling. The geometric stiffness of preloaded legs, the joints' and the
  frame's compliance are not modelled.
* **Mass matrix** of platform, payload and leg bodies at rest in the same coordinates,
  ``M = J_tᵀ M_τ T⁻¹`` from the closed-form inverse dynamics ``τ = M_τ Ẍ + b``
  (:func:`dynsim.stewart.simulate.mass_matrix_and_bias`, ``T = diag(I, E(rpy))``): the
  kinetic energy ``½ ξᵀ M ξ`` of the whole mechanism, legs included.
* **Natural frequencies**: ``K φ = ω² M φ`` (generalised symmetric eigenproblem, solved by a
  Cholesky factor of M), ``f = ω / 2π`` ascending, mode shapes ``φ`` mass-normalised
  (``φᵀ M φ = 1``), each signed so that its largest entry is positive.

:func:`cross_check` holds K against Pinocchio's leg lengths (central differences on the
URDF model) and M against Pinocchio's closed-loop mass matrix.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from dynsim.errors import DynsimError
from dynsim.fields import batch
from dynsim.rigid import Payload
from dynsim.spatial import Array, rpy_rate_matrix
from dynsim.stewart.geometry import StewartPlatform
from dynsim.stewart.jacobian import lengths_and_jacobian
from dynsim.stewart.requirements import AXES
from dynsim.stewart.simulate import mass_matrix_and_bias


def _leg_stiffness(platform: StewartPlatform) -> Array:
    if platform.leg_stiffness is None:
        raise DynsimError(f"{platform.name}: no leg stiffness (leg_stiffness_N_m)")
    return platform.leg_stiffness


def stiffness_matrix(platform: StewartPlatform, pose: ArrayLike) -> Array:
    """The 6 × 6 stiffness ``K = J_tᵀ diag(k) J_t`` at a pose or a batch of poses.

    Args:
        platform: the platform; needs ``leg_stiffness``.
        pose: (6,) or (T, 6) ``[x, y, z [m], roll, pitch, yaw [rad]]``.

    Returns:
        (6, 6) or (T, 6, 6) [N/m, N/rad, N·m/rad] about the platform origin, base axes.
    """
    x, single = batch(pose, 6, "pose")
    jac = lengths_and_jacobian(platform, x, "twist")[1]
    k = _leg_stiffness(platform)
    out = np.einsum("tij,i,tik->tjk", jac, k, jac)
    return out[0] if single else out


def mass_matrix(platform: StewartPlatform, pose: ArrayLike,
                payload: None | str | Payload = "human") -> Array:
    """Mass matrix of the mechanism at rest in small-displacement coordinates.

    Args:
        platform: the platform; needs mass properties (legs may be massless).
        pose: (6,) or (T, 6).
        payload: ``None``, ``"human"`` or a :class:`dynsim.Payload` in {B}.

    Returns:
        (6, 6) or (T, 6, 6) [kg, kg·m, kg·m²], symmetric positive definite.
    """
    x, single = batch(pose, 6, "pose")
    m_tau, _ = mass_matrix_and_bias(platform, x, np.zeros_like(x), np.zeros(3), payload,
                                    friction=False)
    jac = lengths_and_jacobian(platform, x, "twist")[1]
    t_inv = np.broadcast_to(np.eye(6), x.shape[:1] + (6, 6)).copy()
    t_inv[:, 3:, 3:] = np.linalg.inv(rpy_rate_matrix(x[:, 3:]))
    mass = np.swapaxes(jac, -1, -2) @ m_tau @ t_inv
    mass = 0.5 * (mass + np.swapaxes(mass, -1, -2))  # exact up to round-off; see tests
    return mass[0] if single else mass


def modes(stiffness: Array, mass: Array) -> tuple[Array, Array]:
    """Natural frequencies [Hz] (…, 6) ascending and mass-normalised shapes (…, 6, 6).

    Args:
        stiffness: K (…, 6, 6), symmetric positive semi-definite.
        mass: M (…, 6, 6), symmetric positive definite.

    Returns:
        ``(f, φ)``: column ``φ[..., :, j]`` is the shape of frequency ``f[..., j]``.
    """
    try:
        chol = np.linalg.cholesky(mass)
    except np.linalg.LinAlgError as err:
        raise DynsimError("natural frequencies: the mass matrix is not positive definite") \
            from err
    inv = np.linalg.inv(chol)
    lam, vec = np.linalg.eigh(inv @ stiffness @ np.swapaxes(inv, -1, -2))
    shapes = np.swapaxes(inv, -1, -2) @ vec
    idx = np.argmax(np.abs(shapes), axis=-2)[..., None, :]
    shapes = shapes * np.sign(np.take_along_axis(shapes, idx, axis=-2))
    return np.sqrt(np.clip(lam, 0.0, None)) / (2 * np.pi), shapes


def natural_frequencies(platform: StewartPlatform, pose: ArrayLike,
                        payload: None | str | Payload = "human") -> Array:
    """Natural frequencies [Hz], ascending: (6,) for a pose, (T, 6) for a batch."""
    return modes(stiffness_matrix(platform, pose), mass_matrix(platform, pose, payload))[0]


@dataclass(frozen=True, eq=False)
class Stiffness:
    """The stiffness of a platform at a pose and, with mass properties, its natural modes.

    Attributes:
        pose: (6,) [m, rad].
        stiffness_matrix: K (6, 6) [N/m, N/rad, N·m/rad] (see the module docstring).
        mass_matrix: M (6, 6) [kg, kg·m, kg·m²], or None without mass properties.
        natural_frequencies: (6,) [Hz] ascending, or None.
        mode_shapes: (6, 6) mass-normalised columns, or None.
        payload: the payload M includes.
    """

    pose: Array
    stiffness_matrix: Array
    mass_matrix: Array | None
    natural_frequencies: Array | None
    mode_shapes: Array | None
    payload: object

    def dominant_axes(self) -> list[str]:
        """Per mode the axis holding most of its kinetic energy (``φ_j (Mφ)_j`` largest)."""
        if self.mode_shapes is None or self.mass_matrix is None:
            return []
        share = self.mode_shapes * (self.mass_matrix @ self.mode_shapes)
        return [AXES[int(j)] for j in np.argmax(share, axis=0)]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: matrices as nested lists, modes with their shapes and axes."""
        out: dict[str, object] = {"pose": self.pose.tolist(),
                                  "stiffness_matrix": self.stiffness_matrix.tolist(),
                                  "units": "N/m (translation), N/rad (coupling), N·m/rad "
                                           "(rotation); order x y z roll pitch yaw, base axes"}
        if self.natural_frequencies is not None:
            out["mass_matrix"] = self.mass_matrix.tolist()
            out["natural_frequencies_Hz"] = self.natural_frequencies.tolist()
            out["modes"] = [{"frequency_Hz": float(f), "dominant_axis": a,
                             "shape": self.mode_shapes[:, j].tolist()}
                            for j, (f, a) in enumerate(zip(self.natural_frequencies,
                                                           self.dominant_axes(), strict=True))]
        return out


def stiffness(platform: StewartPlatform, pose: ArrayLike | None = None,
              payload: None | str | Payload = "human") -> Stiffness:
    """The 6 × 6 stiffness at ``pose`` and the natural modes of the moving parts.

    Args:
        platform: the platform; needs ``leg_stiffness`` (and mass properties for the modes).
        pose: (6,) ``[x, y, z [m], roll, pitch, yaw [rad]]``; default home.
        payload: ``None``, ``"human"`` (default) or a :class:`dynsim.Payload` in {B}.

    Raises:
        DynsimError: no leg stiffness.
    """
    x = np.zeros(6) if pose is None else batch(pose, 6, "pose")[0][0]
    k = stiffness_matrix(platform, x)
    if platform.platform_mass is None:
        return Stiffness(x, k, None, None, None, payload)
    m = mass_matrix(platform, x, payload)
    freq, shapes = modes(k, m)
    return Stiffness(x, k, m, freq, shapes, payload)


def cross_check(platform: StewartPlatform, pose: ArrayLike | None = None,
                payload: None | str | Payload = "human") -> dict[str, float]:
    """Relative differences of K and M from Pinocchio's (URDF model, loop closures).

    K: ``J_pᵀ diag(k) J_p`` with ``J_p`` central differences of the leg lengths Pinocchio
    computes from its joint placements; M: Pinocchio's tree mass matrix reduced to the
    platform's motion through the loop-closure constraints. Each residual is
    ``max |A − A_pin| / max |A_pin|``.

    Returns:
        ``{"stiffness": …, "mass": …}`` (mass only with mass properties).
    """
    from dynsim.stewart.pinocchio_backend import pinocchio_model

    x = np.zeros(6) if pose is None else batch(pose, 6, "pose")[0][0]
    model = pinocchio_model(platform)
    jac = model.length_jacobian(x)
    k_pin = jac.T @ np.diag(_leg_stiffness(platform)) @ jac
    out = {"stiffness": _relative(stiffness_matrix(platform, x), k_pin)}
    if platform.platform_mass is not None:
        out["mass"] = _relative(mass_matrix(platform, x, payload),
                                model.reduced_mass_matrix(x, payload))
    return out


def _relative(a: Array, b: Array) -> float:
    return float(np.abs(a - b).max() / np.abs(b).max())
