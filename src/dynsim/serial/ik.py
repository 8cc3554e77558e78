"""Inverse kinematics (hand path, numpy only): closed forms and damped least squares.

* :func:`closed_form` — every branch of many poses at once for the six-revolute arms that
  have a closed form (PUMA type and UR type, :mod:`dynsim.serial.closed_form`), read from
  any chain through its DH table; :func:`closed_form_branches` for a PUMA-type arm spec.
* :func:`solve` — Levenberg–Marquardt on the pose error for any chain, batched over
  targets, with joint limits, and redundancy resolved toward the seed for n > 6.
* :func:`reach_sphere` — a strict bound of where the flange can be, to refuse a path that
  leaves it before solving anything.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dynsim.serial.chain import Chain
from dynsim.serial.closed_form import ClosedForm, arm_family, closed_form
from dynsim.serial.dh import dh_from_spec
from dynsim.serial.kinematics import flange_pose, jacobian_from_frames, joint_frames
from dynsim.spatial import inverse, log3

__all__ = ["TOLERANCE", "ClosedForm", "IKResult", "closed_form", "closed_form_branches",
           "converged", "pose_error", "pseudo_inverse", "puma_type", "reach_sphere", "solve",
           "within", "wrap_into_limits"]

#: Convergence threshold on the pose error: position [m] and rotation [rad].
TOLERANCE = 1e-12


def pose_error(actual: np.ndarray, target: np.ndarray) -> np.ndarray:
    """[Δp; Δθ] (..., 6) taking ``actual`` to ``target``, base-frame axes [m, rad].

    Δθ is the rotation vector of ``R_target R_actualᵀ``, so a small error e is corrected by a
    twist J q̇ = e.
    """
    dp = target[..., :3, 3] - actual[..., :3, 3]
    dr = log3(target[..., :3, :3] @ np.swapaxes(actual[..., :3, :3], -1, -2))
    return np.concatenate([dp, dr], axis=-1)


def pseudo_inverse(jac: np.ndarray) -> np.ndarray:
    """Moore–Penrose pseudo-inverse J⁺ (..., n, m) of Jacobians (..., m, n).

    J⁻¹ for a square J and Jᵀ(JJᵀ)⁻¹ for a wide one (full row rank: the same matrix as
    the SVD's, at a fraction of its cost); the SVD where those fail (rank lost) and for a
    tall J.
    """
    m, n = jac.shape[-2:]
    if m <= n:
        try:
            jt = np.swapaxes(jac, -1, -2)
            out = np.linalg.inv(jac) if m == n else jt @ np.linalg.inv(jac @ jt)
            if np.all(np.isfinite(out)):
                return out
        except np.linalg.LinAlgError:  # exactly singular somewhere
            pass
    return np.linalg.pinv(jac)


def converged(error: np.ndarray, tol: float) -> np.ndarray:
    """The one definition of an IK solution: |Δp| < tol [m] and |Δθ| < tol [rad].

    Args:
        error: pose errors [Δp; Δθ] from :func:`pose_error`, (..., 6).
        tol: threshold [m] and [rad].
    """
    return within(np.linalg.norm(error[..., :3], axis=-1),
                  np.linalg.norm(error[..., 3:], axis=-1), tol)


def within(position_error: np.ndarray, orientation_error: np.ndarray, tol: float) -> np.ndarray:
    """True where both error norms are below ``tol`` (see :func:`converged`)."""
    return (position_error < tol) & (orientation_error < tol)


@dataclass(frozen=True)
class IKResult:
    """Outcome of a batched numerical solve.

    Attributes:
        q: joint vectors, (T, n).
        position_error: remaining position error [m], (T,).
        orientation_error: remaining rotation error [rad], (T,).
        iterations: iterations used.
    """

    q: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    iterations: int

    def converged(self, tol: float = 1e-9) -> np.ndarray:
        """True where both errors are below ``tol``, (T,) (see :func:`converged`)."""
        return within(self.position_error, self.orientation_error, tol)

    @classmethod
    def of(cls, q: np.ndarray, errors: np.ndarray, iterations: int) -> IKResult:
        """The result of joint vectors q (T, n) whose flanges miss by ``errors`` (T, 6).

        Args:
            q: joint vectors, (T, n).
            errors: their pose errors [Δp; Δθ] (:func:`pose_error`), (T, 6).
            iterations: iterations used.
        """
        return cls(q, np.linalg.norm(errors[:, :3], axis=1), np.linalg.norm(errors[:, 3:], axis=1),
                   iterations)


def solve(chain: Chain, targets: np.ndarray, guesses: np.ndarray, *, rest: np.ndarray | None = None,
          max_iter: int = 60, tol: float = TOLERANCE, max_step: float = 0.5) -> IKResult:
    """Levenberg–Marquardt IK for many targets at once.

    Each iteration takes the damped least-squares step ``Δq = Jᵀ(JJᵀ + λ²I)⁻¹e`` (for n < 6,
    ``(JᵀJ + λ²I)Δq = Jᵀe``) with λ proportional to the error, so the last steps are
    Gauss–Newton and converge quadratically; it limits the step to
    ``max_step`` [rad | m], and clamps q to the joint limits. For n > 6 the null-space of J
    pulls q toward ``rest`` (default: the guesses), which resolves the redundancy.

    Args:
        chain: the chain.
        targets: flange poses in the base frame, (T, 4, 4).
        guesses: starting joint vectors, (T, n).
        rest: preferred joint vectors for redundant arms, (T, n).
        max_iter: iteration cap.
        tol: a target is done when its position [m] and rotation [rad] errors are below it
            (:func:`converged`); the solve stops when every target is.
        max_step: largest joint change per iteration.
    """
    q = np.array(guesses, dtype=float)
    rest = q.copy() if rest is None else np.asarray(rest, float)
    lower, upper = chain.lower, chain.upper
    n = chain.dof
    eye = np.eye(n)
    active = np.ones(len(q), dtype=bool)
    used = 0
    for _ in range(max_iter):
        used += 1
        frames = joint_frames(chain, q[active])
        err_a = pose_error(flange_pose(chain, frames), targets[active])
        norms = np.linalg.norm(err_a, axis=1)
        done = converged(err_a, tol)
        idx = np.flatnonzero(active)
        active[idx[done]] = False
        if not active.any():
            break
        keep = ~done
        jac = jacobian_from_frames(chain, frames[keep])
        e = err_a[keep]
        jt = np.swapaxes(jac, 1, 2)
        lam2 = (1e-3 * np.minimum(norms[keep], 1.0))[:, None, None] ** 2 + 1e-18
        if n >= 6:  # Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e: a 6×6 system, regular for redundant arms too
            step = (jt @ _solve_damped(jac @ jt + lam2 * np.eye(6), e[..., None]))[..., 0]
        else:  # fewer joints than task dimensions: least squares (Jᵀ J + λ² I) Δq = Jᵀ e
            step = _solve_damped(jt @ jac + lam2 * eye, jt @ e[..., None])[..., 0]
        if n > 6:  # pull toward rest in the null space; fade out as the error vanishes
            null = eye - pseudo_inverse(jac) @ jac
            gain = 0.1 * np.minimum(1.0, norms[keep] / 1e-3)[:, None]
            pull = gain * (rest[idx[keep]] - q[idx[keep]])
            step = step + (null @ pull[..., None])[..., 0]
        size = np.abs(step).max(axis=1, keepdims=True)
        step = step * np.minimum(1.0, max_step / np.maximum(size, 1e-300))
        q[idx[keep]] = np.clip(q[idx[keep]] + step, lower, upper)
    return IKResult.of(q, pose_error(flange_pose(chain, joint_frames(chain, q)), targets), used)


def _solve_damped(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The solution of a x = b for damped normal matrices a (..., k, k), b (..., k, 1).

    Near a converged solution at a singularity the damping λ² is below the last bit of a's
    diagonal, so a can be singular to round-off: those systems take the minimum-norm
    least-squares solution (the undamped limit, no step along the lost direction).
    """
    try:
        return np.linalg.solve(a, b)
    except np.linalg.LinAlgError:  # exactly singular somewhere
        return np.linalg.pinv(a) @ b


# ---------------------------------------------------------------------------------------------
# Closed forms (dynsim.serial.closed_form) and the reach of a chain


def puma_type(spec) -> bool:
    """True if ``spec`` (an ArmSpec) is a PUMA-type arm (:mod:`dynsim.serial.closed_form`)."""
    table = dh_from_spec(spec)
    return table is not None and arm_family(table) == "puma"


def closed_form_branches(spec, target: np.ndarray) -> np.ndarray:
    """All joint vectors placing the flange of a PUMA-type arm at ``target`` (base frame).

    Paul's decomposition (:mod:`dynsim.serial.closed_form`) on the spec's own DH table:
    shoulder (left/right) × elbow (up/down) × wrist (flip/no flip). Angles are the joint
    variables (DH θ offsets removed) wrapped to [−π, π]; branches that do not reach the
    target are dropped, joint limits are not applied.

    Returns:
        (k, 6) array, k <= 8 (empty if unreachable).
    """
    q = ClosedForm(dh_from_spec(spec), "puma").solve(np.asarray(target)[None])[0]
    return q[~np.isnan(q).any(axis=1)]


def reach_sphere(chain: Chain) -> tuple[np.ndarray, float, np.ndarray]:
    """A sphere that holds every position of a point fixed to the flange, at any joint values.

    The point is on the last joint's axis (where the common normal with the previous axis
    meets it: the wrist centre of a spherical wrist), so the last joints hardly widen the
    bound. From the tip to the base each revolute joint sweeps the sphere found so far
    about its axis (the centre drops onto the axis, the radius grows by the centre's
    distance from it) and each sliding joint along its travel (the centre moves to
    mid-travel, the radius grows by half the travel); the sphere then moves with the
    joint's origin. The result is a strict bound: no joint vector, whatever its limits,
    puts the point outside.

    Returns:
        (centre [m] in the base frame, on the first joint's axis; radius [m]; the point [m]
        in the flange frame). Radius ∞ if a sliding joint has no finite travel.
    """
    n = chain.dof
    frames = joint_frames(chain, np.zeros(n))
    points, axes = frames[:, :3, 3], (frames[:, :3, :3] @ chain.axes[:, :, None])[..., 0]
    point = points[-1]
    if n > 1:  # the foot of the common normal with the previous axis, on the last axis
        w, b = points[-2] - points[-1], axes[-2] @ axes[-1]
        if 1.0 - b * b > 1e-18:
            point = point + ((axes[-1] @ w) - b * (axes[-2] @ w)) / (1.0 - b * b) * axes[-1]
    centre = (inverse(frames[-1]) @ np.r_[point, 1.0])[:3]
    in_flange = (inverse(chain.flange) @ np.r_[centre, 1.0])[:3]
    radius = 0.0
    for i in range(n - 1, -1, -1):
        axis = chain.axes[i]
        if chain.prismatic[i]:
            lo, hi = chain.lower[i], chain.upper[i]
            if not (np.isfinite(lo) and np.isfinite(hi)):
                return np.zeros(3), np.inf, in_flange
            centre, radius = centre + 0.5 * (lo + hi) * axis, radius + 0.5 * (hi - lo)
        else:
            along = (centre @ axis) * axis
            centre, radius = along, radius + float(np.linalg.norm(centre - along))
        centre = chain.origins[i][:3, :3] @ centre + chain.origins[i][:3, 3]
    return centre, radius, in_flange


def wrap_into_limits(q: np.ndarray, reference: np.ndarray, lower: np.ndarray,
                     upper: np.ndarray) -> np.ndarray:
    """Shift revolute angles by 2πk to lie nearest ``reference`` within [lower, upper].

    The copy nearest the reference; if that is outside the limits, the in-range copy next
    to it (the nearest within the limits), however many turns away. An angle with no copy
    in its range stays outside it.
    """
    turn = 2 * np.pi
    shifted = q + turn * np.round((reference - q) / turn)
    shifted = np.where(shifted > upper, shifted - turn * np.ceil((shifted - upper) / turn),
                       shifted)
    return np.where(shifted < lower, shifted + turn * np.ceil((lower - shifted) / turn), shifted)
