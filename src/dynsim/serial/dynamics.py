"""Recursive Newton–Euler inverse dynamics (Luh, Walker & Paul 1980), hand path, numpy only.

One recursion over a generic :class:`~dynsim.serial.chain.Chain`, batched over samples:
q, q̇, q̈ of shape (n,) or (T, n) give τ of the same shape. Vectors are kept in each joint
frame; the base is fixed and gravity enters as an upward acceleration of the base.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import replace

import numpy as np

from dynsim.fields import gravity as check_gravity
from dynsim.rigid import GRAVITY, Payload, combine_inertials, move_inertial
from dynsim.serial._tape import Program, Tape, Value
from dynsim.serial.chain import Chain, z_aligned
from dynsim.serial.kinematics import as_joint_array


def with_payload(chain: Chain, payload: Payload | None) -> Chain:
    """A copy of ``chain`` whose last body also carries ``payload`` (exact rigid merge)."""
    if payload is None or payload.mass == 0.0 and not np.any(payload.inertia_matrix):
        return chain
    com, inertia = move_inertial(chain.flange, np.asarray(payload.com, float),
                                 payload.inertia_matrix)
    m, c, i = combine_inertials(chain.masses[-1], chain.coms[-1], chain.inertias[-1],
                                payload.mass, com, inertia)
    masses, coms, inertias = chain.masses.copy(), chain.coms.copy(), chain.inertias.copy()
    masses[-1], coms[-1], inertias[-1] = m, c, i
    return replace(chain, masses=masses, coms=coms, inertias=inertias)


#: Joint speed [rad/s | m/s] at or below which a joint counts as at rest for Coulomb friction
#: (round-off rates of a joint that does not move must not switch friction on and off).
REST_SPEED = 1e-9


def coulomb_friction(chain: Chain, qd: np.ndarray) -> np.ndarray:
    """Joint-side Coulomb friction |G|Tc for the sign of q̇ (0 at rest), same shape as q̇.

    Convention of Corke's Robotics Toolbox: Tc⁺ for positive joint speed, Tc⁻ for negative,
    scaled by |G| (with a negative gear ratio the motor turns the other way; the data are
    taken as given for the joint's direction).
    """
    return np.where(qd > REST_SPEED, chain.coulomb[:, 0],
                    np.where(qd < -REST_SPEED, chain.coulomb[:, 1], 0.0))


def motor_torques(chain: Chain, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
    """Drive-train terms at the joints: G²Jm·q̈ + G²B·q̇ + |G|Tc(sign q̇), same shape as q̇."""
    return chain.armature * qdd + chain.viscous * qd + coulomb_friction(chain, qd)


#: Samples per block of the recursion: each block's buffers stay in the CPU cache, so a long
#: batch runs at the speed of a short one.
CHUNK = 1024

#: Samples whose inputs (cos, sin, rates and accelerations of every joint: 4n rows) are
#: prepared at once, under 1 MB for six joints, so a long batch runs at the per-sample speed
#: of a short one.
SLAB = 4 * CHUNK

#: Compiled recursions kept per thread (a few chains × motion patterns) [-].
PROGRAMS_KEPT = 16

_Vec = tuple  # three components, each a (T,) array, a float, or None (structurally zero)


def _mul(x, y):
    """x·y, None when either is structurally zero."""
    return None if x is None or y is None else x * y


def _add(x, y):
    return y if x is None else x if y is None else x + y


def _sub(x, y):
    return x if y is None else -y if x is None else x - y


def _vadd(a: _Vec, b: _Vec) -> _Vec:
    return (_add(a[0], b[0]), _add(a[1], b[1]), _add(a[2], b[2]))


def _scale(c, v: _Vec) -> _Vec:
    return (_mul(c, v[0]), _mul(c, v[1]), _mul(c, v[2]))


def _matvec(m: list[list[float]], v: _Vec) -> _Vec:
    """M v for a constant 3×3 M (nested lists), leaving out its zero entries (±1: no product)."""
    out = []
    for row in m:
        acc = None
        for c, x in zip(row, v, strict=True):
            if c == 0.0 or x is None:
                continue
            if acc is None:
                acc = x if c == 1.0 else -x if c == -1.0 else c * x
            else:
                acc = acc + x if c == 1.0 else acc - x if c == -1.0 else acc + c * x
        out.append(acc)
    return tuple(out)


def _cross(a: _Vec, b: _Vec) -> _Vec:
    """The cross product a × b, either of them constant (floats) or per sample (arrays)."""
    return (_sub(_mul(a[1], b[2]), _mul(a[2], b[1])),
            _sub(_mul(a[2], b[0]), _mul(a[0], b[2])),
            _sub(_mul(a[0], b[1]), _mul(a[1], b[0])))


def _rotz(c, s, v: _Vec) -> _Vec:
    """Rot(z, θ) v with c = cos θ, s = sin θ per sample."""
    return (_sub(_mul(c, v[0]), _mul(s, v[1])), _add(_mul(s, v[0]), _mul(c, v[1])), v[2])


def _rotz_t(c, s, v: _Vec) -> _Vec:
    """Rot(z, θ)ᵀ v."""
    return (_add(_mul(c, v[0]), _mul(s, v[1])), _sub(_mul(c, v[1]), _mul(s, v[0])), v[2])


#: Entries smaller than this fraction of the largest one in a constant vector or matrix are
#: round-off (cos 90° = 6e-17) and count as zero: their products lie below the last bit of
#: the result, so leaving them out changes nothing but the number of operations.
ROUND_OFF = 1e-15


def _snap(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    return np.where(np.abs(x) <= ROUND_OFF * np.abs(x).max(initial=0.0), 0.0, x)


def _constant(v: np.ndarray) -> _Vec:
    return tuple(float(x) if x != 0.0 else None for x in _snap(v))


def rnea(
    chain: Chain,
    q,
    qd,
    qdd,
    gravity=GRAVITY,
    payload: Payload | None = None,
    motor: bool = False,
) -> np.ndarray:
    """Joint torques/forces τ = M(q)q̈ + C(q, q̇)q̇ + g(q) [N·m | N] by recursive Newton–Euler.

    The recursion runs over joints in frames whose z axis is the joint axis
    (:func:`~dynsim.serial.chain.z_aligned`). Vectors are held component by component, each
    component one array over the samples, and every product with the chain's constant
    rotations, offsets and inertias is written out term by term with its zero terms left
    out, so a step is a handful of elementwise operations over all samples: recorded once
    per chain and pattern of moving joints (:mod:`dynsim.serial._tape`) and replayed by a
    compiled loop over blocks of :data:`CHUNK` samples.

    Args:
        chain: the serial chain.
        q: joint positions [rad | m], (n,) or (T, n).
        qd: joint velocities [rad/s | m/s], shape of q (or broadcastable).
        qdd: joint accelerations [rad/s² | m/s²], shape of q (or broadcastable).
        gravity: gravity acceleration in the robot base frame [m/s²], (3,).
        payload: optional rigid body at the flange.
        motor: add reflected rotor inertia and friction (see :func:`motor_torques`).

    Returns:
        τ with the shape of q.
    """
    q = as_joint_array(chain, q)
    qd = as_joint_array(chain, np.broadcast_to(qd, q.shape), "qd")
    qdd = as_joint_array(chain, np.broadcast_to(qdd, q.shape), "qdd")
    g = check_gravity(gravity)
    bodies, bodies_key = _prepared(chain, payload)
    qt, qdt, qddt = (np.atleast_2d(x).T for x in (q, qd, qdd))  # (n, T)
    tau = _replayed(bodies, bodies_key, chain.prismatic, qt, qdt, qddt, g)
    tau = tau.T.reshape(q.shape)
    if motor:
        tau = tau + motor_torques(chain, qd, qdd)
    return tau


def _replayed(bodies: list[tuple], bodies_key: str, prismatic: np.ndarray, qt: np.ndarray,
              qdt: np.ndarray, qddt: np.ndarray, g: np.ndarray) -> np.ndarray:
    """τ (n, T) by the recursion recorded once (:mod:`dynsim.serial._tape`) and replayed."""
    moving, accelerating = qdt.any(axis=1), qddt.any(axis=1)
    program, present, constant = _program(bodies, bodies_key, tuple(prismatic.tolist()),
                                          tuple(moving.tolist()), tuple(accelerating.tolist()),
                                          tuple(g.tolist()))
    tau = np.zeros(qt.shape)
    for i, value in constant.items():  # a τ that no joint variable enters (a sliding joint)
        tau[i] = value
    for start in range(0, qt.shape[1], SLAB):  # the inputs of a slab stay in the cache
        part = slice(start, start + SLAB)
        angles = qt[~prismatic, part]
        inputs = np.concatenate([qt[prismatic, part], np.cos(angles), np.sin(angles),
                                 qdt[moving, part], qddt[accelerating, part]])  # as recorded
        tau[present, part] = program.run(inputs)
    return tau


#: Compiled recursions of this thread (each owns its buffers), most recently used last.
_PROGRAMS = threading.local()


def _program(bodies: list[tuple], bodies_key: str, prismatic: tuple, moving: tuple,
             accelerating: tuple, g: tuple) -> tuple[Program, list[int], dict[int, float]]:
    """The recursion recorded and compiled for blocks of :data:`CHUNK` samples.

    Kept per thread for the same chain constants, pattern of moving joints and gravity, so
    repeated calls (the parts of a torque split, a batch cut into calls) record it once.

    Returns:
        (the program, the joints whose τ it computes, the joints whose τ is a constant).
    """
    key = (bodies_key, prismatic, moving, accelerating, g)
    cache = _PROGRAMS.__dict__.setdefault("programs", OrderedDict())
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    tape = Tape()
    n = len(bodies)
    slide = [tape.input(f"q{i}") if prismatic[i] else None for i in range(n)]
    cos = [None if prismatic[i] else tape.input(f"c{i}") for i in range(n)]
    sin = [None if prismatic[i] else tape.input(f"s{i}") for i in range(n)]
    rates = [tape.input(f"v{i}") if moving[i] else None for i in range(n)]
    accelerations = [tape.input(f"a{i}") if accelerating[i] else None for i in range(n)]
    taus = _recursion(bodies, np.array(prismatic), slide, cos, sin, rates, accelerations,
                      np.array(g))
    present = [i for i, x in enumerate(taus) if isinstance(x, Value)]
    constant = {i: x for i, x in enumerate(taus) if x is not None and not isinstance(x, Value)}
    cache[key] = (tape.compile([taus[i] for i in present], CHUNK), present, constant)
    if len(cache) > PROGRAMS_KEPT:
        cache.popitem(last=False)
    return cache[key]


#: Chains' constants already prepared, as (chain, payload key, (bodies, their text)), newest
#: last (the chain kept alive, so that its identity stays a valid key).
_PREPARED: list[tuple] = []
_PREPARED_SIZE = 16


def _prepared(chain: Chain, payload: Payload | None) -> tuple[list[tuple], str]:
    """:func:`_bodies` of ``chain`` carrying ``payload``, and their text (the programs' key).

    Prepared once per chain and payload: re-expressing the chain and writing its
    constants out costs ~0.4 ms, more than the recursion over a few hundred samples.
    """
    key = None if payload is None else (float(payload.mass), tuple(np.ravel(payload.com)),
                                        payload.inertia_matrix.tobytes())
    for seen, seen_key, value in _PREPARED:
        if seen is chain and seen_key == key:
            return value
    bodies = _bodies(z_aligned(with_payload(chain, payload)))
    value = (bodies, repr(bodies))
    _PREPARED.append((chain, key, value))
    del _PREPARED[:-_PREPARED_SIZE]
    return value


def _bodies(zc) -> list[tuple]:
    """The chain's constants per joint, as plain numbers with round-off zeros left out.

    Rotation R0 and its transpose, offset p0, mass m, first moment h = m c, inertia about
    the joint origin I_o (parallel-axis theorem) and the axis R0 z of a sliding offset.
    """
    out = []
    for rot, pos, mass, com, inertia in zip(zc.rotations, zc.positions, zc.masses, zc.coms,
                                            zc.inertias, strict=True):
        origin_inertia = inertia + mass * (com @ com * np.eye(3) - np.outer(com, com))
        rot = _snap(rot)
        out.append((rot.tolist(), rot.T.tolist(), _constant(pos), float(mass),
                    _constant(mass * com), _snap(origin_inertia).tolist(), _constant(rot[:, 2])))
    return out


def _recursion(bodies: list[tuple], prismatic: np.ndarray, slide: list, cos: list, sin: list,
               rates: list, accelerations: list, g: np.ndarray) -> list:
    """τ of each joint (None where it is zero): the outward and the inward recursion.

    Per joint i: ``slide[i]`` its position (a sliding joint's), ``cos[i]``, ``sin[i]`` of a
    revolute one's angle, ``rates[i]``, ``accelerations[i]`` (None where all zero), each a
    (T,) array or a :class:`~dynsim.serial._tape.Value` being recorded.
    """
    omega = omega_d = (None, None, None)
    acc = _constant(-g)  # gravity as an upward acceleration of the base
    wrenches, offsets = [], []
    for i, (_, rot_t, pos, mass, h, inertia, axis) in enumerate(bodies):
        rate, rate_d = rates[i], accelerations[i]
        if prismatic[i]:  # the offset slides with q: p = p0 + q R0 z
            pos = _vadd(pos, _scale(slide[i], axis))
        acc = _vadd(acc, _vadd(_cross(omega_d, pos), _cross(omega, _cross(omega, pos))))
        acc, omega, omega_d = (_matvec(rot_t, v) for v in (acc, omega, omega_d))
        if prismatic[i]:
            acc = _vadd(acc, (_mul(2.0, _mul(rate, omega[1])), _mul(-2.0, _mul(rate, omega[0])),
                              rate_d))
        else:  # into the joint frame, then the joint's own rate about z
            c, s = cos[i], sin[i]
            acc, omega, omega_d = (_rotz_t(c, s, v) for v in (acc, omega, omega_d))
            omega_d = (_add(omega_d[0], _mul(rate, omega[1])),
                       _sub(omega_d[1], _mul(rate, omega[0])), _add(omega_d[2], rate_d))
            omega = (omega[0], omega[1], _add(omega[2], rate))
        # the body's wrench about the joint origin, with h = m c and I_o about the origin:
        # f = m a + ω̇ × h + ω × (ω × h),  n = I_o ω̇ + ω × (I_o ω) + h × a
        force = _vadd(_scale(mass, acc), _vadd(_cross(omega_d, h), _cross(omega, _cross(omega, h))))
        moment = _vadd(_vadd(_matvec(inertia, omega_d), _cross(omega, _matvec(inertia, omega))),
                       _cross(h, acc))
        wrenches.append((force, moment))
        offsets.append(pos)

    tau = [None] * len(bodies)
    child = None  # (force, moment) of body i+1 about its origin, in its frame
    for i in range(len(bodies) - 1, -1, -1):
        force, moment = wrenches[i]
        if child is not None:  # into this frame: R_{i+1} = R0 Rot(z, q)
            k = i + 1
            f_child, n_child = child
            if not prismatic[k]:
                f_child, n_child = (_rotz(cos[k], sin[k], v) for v in child)
            rot = bodies[k][0]
            f_child, n_child = _matvec(rot, f_child), _matvec(rot, n_child)
            force = _vadd(force, f_child)
            moment = _vadd(moment, _vadd(n_child, _cross(offsets[k], f_child)))
        tau[i] = force[2] if prismatic[i] else moment[2]
        child = (force, moment)
    return tau


def mass_matrix(chain: Chain, q, payload: Payload | None = None, motor: bool = False):
    """Joint-space inertia matrix M(q) [kg·m² | kg], (n, n) or (T, n, n), by n RNEA passes."""
    q = as_joint_array(chain, q)
    n = chain.dof
    eye = np.eye(n)
    qs = np.repeat(q[..., None, :], n, axis=-2)  # (..., n, n): row k is q
    zero = np.zeros_like(qs)
    cols = rnea(chain, qs.reshape(-1, n), zero.reshape(-1, n),
                np.broadcast_to(eye, qs.shape).reshape(-1, n), gravity=(0.0, 0.0, 0.0),
                payload=payload)
    m = np.swapaxes(cols.reshape(qs.shape), -1, -2)
    if motor:
        m = m + np.diag(chain.armature)
    return m
