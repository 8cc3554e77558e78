"""Closed-form platform dynamics: reductions to statics, energy balance, bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _platform_dynamics_cases import GRAVITY, PLATFORMS, random_states, sinusoids, with_mass
from _stewart_cases import VIBRATION

import dynsim
from dynsim.spatial import rpy_rate_matrix, rpy_rate_matrix_dot, rpy_to_matrix
from dynsim.stewart.dynamics import (
    actuator_forces,
    friction_power,
    mechanical_energy,
    solve_closed_form,
)
from dynsim.stewart.jacobian import jacobian, pose_rate_to_twist, static_forces
from dynsim.stewart.payload import platform_body, seated_human
from dynsim.stewart.simulate import mass_matrix_and_bias, simulate

IDS = [name for name, _ in PLATFORMS]
PLATS = [p for _, p in PLATFORMS]


def _massless(platform):
    return dataclasses.replace(platform, lower_leg=None, upper_leg=None)


def test_rate_matrix_derivative_matches_finite_difference():
    rng = np.random.default_rng(0)
    rpy, rate = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    h = 1e-6
    fd = (rpy_rate_matrix(rpy + h * rate) - rpy_rate_matrix(rpy - h * rate)) / (2 * h)
    np.testing.assert_allclose(rpy_rate_matrix_dot(rpy, rate), fd, atol=1e-8)


@pytest.mark.parametrize("platform", PLATS, ids=IDS)
@pytest.mark.parametrize("payload", [None, "human"])
def test_massless_legs_reduce_to_platform_newton_euler(platform, payload):
    x, xd, xdd = random_states(16)
    plat = _massless(platform)
    tau = actuator_forces(plat, x, xd, xdd, payload=payload, friction=False,
                          check_limits=False)
    # the platform's Newton–Euler wrench at its origin, computed here independently
    mass, com_b, inertia_b = platform_body(plat, payload)
    rot = rpy_to_matrix(x[:, 3:])
    w = pose_rate_to_twist(x, xd)[:, 3:]
    al = np.einsum("tij,tj->ti", rpy_rate_matrix(x[:, 3:]), xdd[:, 3:]) \
        + np.einsum("tij,tj->ti", rpy_rate_matrix_dot(x[:, 3:], xd[:, 3:]), xd[:, 3:])
    c = np.einsum("tij,j->ti", rot, com_b)
    acc_c = xdd[:, :3] + np.cross(al, c) + np.cross(w, np.cross(w, c))
    inertia = rot @ inertia_b @ np.swapaxes(rot, 1, 2)
    force = mass * (acc_c - GRAVITY)
    moment = np.cross(c, force) + np.einsum("tij,tj->ti", inertia, al) \
        + np.cross(w, np.einsum("tij,tj->ti", inertia, w))
    expected = static_forces(plat, x, np.concatenate([force, moment], axis=1))
    np.testing.assert_allclose(tau, expected, rtol=1e-10, atol=1e-8 * np.abs(expected).max())


@pytest.mark.parametrize("platform", PLATS, ids=IDS)
def test_static_pose_reduces_to_statics_by_virtual_work(platform):
    """At rest, Jᵀτ = ∂V/∂X (legs included): the forces hold the potential's gradient."""
    x = random_states(4, seed=5)[0]
    tau = actuator_forces(platform, x, np.zeros_like(x), np.zeros_like(x), payload="human")
    h = 1e-6
    grad = np.empty_like(x)
    for k in range(6):
        step = np.zeros(6)
        step[k] = h
        vp = mechanical_energy(platform, x + step, np.zeros_like(x), payload="human")[1]
        vm = mechanical_energy(platform, x - step, np.zeros_like(x), payload="human")[1]
        grad[:, k] = (vp - vm) / (2 * h)
    load = np.einsum("tij,ti->tj", jacobian(platform, x), tau)
    np.testing.assert_allclose(load, grad, atol=1e-6 * np.abs(grad).max())


@pytest.mark.parametrize("payload", [None, "human"])
def test_zero_motion_gravity_loads_sum_to_the_weight(payload):
    mass = platform_body(VIBRATION, payload)[0]
    zero = np.zeros(6)
    # massless legs: the actuator forces alone carry the platform and payload
    plat = _massless(VIBRATION)
    tau = actuator_forces(plat, zero, zero, zero, payload=payload)
    along = np.einsum("i,ij->j", tau, plat.leg_vectors(zero) / plat.leg_lengths(zero)[:, None])
    np.testing.assert_allclose(along, [0, 0, mass * 9.81], atol=1e-9 * mass)
    # with legs: the platform joints carry exactly the platform and payload weight
    sol = solve_closed_form(VIBRATION, zero[None], zero[None], zero[None], GRAVITY, payload)
    np.testing.assert_allclose(-sol.joint_forces[0].sum(axis=0), [0, 0, mass * 9.81],
                               atol=1e-9 * mass)
    # and the vertical actuators carry that, their pistons and the horizontal legs' share
    lo, up = VIBRATION.lower_leg, VIBRATION.upper_leg
    length = VIBRATION.neutral_lengths[3:]
    share = (lo.mass * lo.com_from_joint + up.mass * (length - up.com_from_joint)) / length
    np.testing.assert_allclose(sol.forces[0, :3].sum(),
                               9.81 * (mass + 3 * up.mass + share.sum()), rtol=1e-12)
    np.testing.assert_allclose(sol.forces[0, 3:], 0.0, atol=1e-9)


@pytest.mark.parametrize("platform", PLATS, ids=IDS)
def test_energy_balance_along_a_trajectory(platform):
    """Σ τ_i L̇_i = dE/dt + friction loss, with payload and both frictions."""
    times = np.linspace(0.0, 2.0, 41)
    x, xd, xdd = sinusoids(times)
    tau = actuator_forces(platform, x, xd, xdd, payload="human")
    power = np.einsum("ti,ti->t", tau, np.einsum("tij,tj->ti", jacobian(platform, x), xd))
    h = 1e-5

    def energy(t):
        a, b, _ = sinusoids(t)
        kin, pot = mechanical_energy(platform, a, b, payload="human")
        return kin + pot

    d_energy = (energy(times + h) - energy(times - h)) / (2 * h)
    loss = friction_power(platform, x, xd)
    assert np.all(loss >= 0) and loss.max() > 0
    residual = power - d_energy - loss
    assert np.abs(residual).max() < 1e-7 * np.abs(power).max()


def test_friction_is_the_difference_between_friction_on_and_off():
    times = np.linspace(0.0, 1.0, 21)
    x, xd, xdd = sinusoids(times)
    on = actuator_forces(VIBRATION, x, xd, xdd)
    off = actuator_forces(VIBRATION, x, xd, xdd, friction=False)
    ldot = np.einsum("tij,tj->ti", jacobian(VIBRATION, x), xd)
    np.testing.assert_allclose(np.sum((on - off) * ldot, axis=1), friction_power(VIBRATION, x, xd),
                               rtol=1e-9)


def test_single_sample_and_batch_shapes():
    x, xd, xdd = random_states(3)
    batch = actuator_forces(VIBRATION, x, xd, xdd)
    assert batch.shape == (3, 6)
    np.testing.assert_allclose(actuator_forces(VIBRATION, x[1], xd[1], xdd[1]), batch[1])
    assert actuator_forces(VIBRATION, x[0], np.zeros(6), np.zeros((3, 6))).shape == (3, 6)


def test_pose_space_inertia_is_symmetric_positive_definite():
    x, xd, _ = random_states(3)
    mass, bias = mass_matrix_and_bias(VIBRATION, x, xd, GRAVITY, "human")
    # τ = M Ẍ + b, so the generalised force conjugate to Ẋ is Jᵀτ and Jᵀ M the inertia
    inertia = np.einsum("tji,tjk->tik", jacobian(VIBRATION, x), mass)
    np.testing.assert_allclose(inertia, np.swapaxes(inertia, 1, 2), atol=1e-9)
    assert np.all(np.linalg.eigvalsh(inertia) > 0)
    assert bias.shape == (3, 6)


@pytest.mark.parametrize("platform", PLATS, ids=IDS)
def test_bias_is_the_force_at_zero_acceleration_and_forces_are_affine_in_it(platform):
    """b(X, Ẋ) = τ(X, Ẋ, 0) and M Ẍ + b = τ(X, Ẋ, Ẍ) for any Ẍ, payload and friction on."""
    x, xd, xdd = random_states(5, seed=7)
    mass, bias = mass_matrix_and_bias(platform, x, xd, GRAVITY, "human")
    at_rest = actuator_forces(platform, x, xd, np.zeros_like(xdd), payload="human")
    scale = np.abs(at_rest).max()
    np.testing.assert_allclose(bias, at_rest, rtol=0, atol=1e-12 * scale)
    full = actuator_forces(platform, x, xd, xdd, payload="human")
    np.testing.assert_allclose(np.einsum("tij,tj->ti", mass, xdd) + bias, full, rtol=0,
                               atol=1e-9 * np.abs(full).max())


def test_bias_velocity_terms_are_quadratic_and_the_inertia_does_not_see_velocity():
    """Without friction, b(Ẋ) − b(0) holds only velocity products: doubling Ẋ quadruples it."""
    x, xd, _ = random_states(4, seed=8)
    mass, bias = zip(*(mass_matrix_and_bias(VIBRATION, x, s * xd, GRAVITY, friction=False)
                       for s in (0.0, 1.0, 2.0)), strict=True)
    velocity = bias[1] - bias[0]
    assert np.abs(velocity).max() > 1.0  # [N]: Coriolis and centrifugal terms are there
    np.testing.assert_allclose(bias[2] - bias[0], 4.0 * velocity, rtol=0,
                               atol=1e-9 * np.abs(bias[0]).max())
    np.testing.assert_allclose(mass[1], mass[0], rtol=0, atol=1e-9 * np.abs(mass[0]).max())
    np.testing.assert_allclose(mass[2], mass[0], rtol=0, atol=1e-9 * np.abs(mass[0]).max())


def test_simulation_energy_balance_and_equilibrium():
    zero = np.zeros(6)
    hold = actuator_forces(VIBRATION, zero, zero, zero, payload="human")
    still = simulate(VIBRATION, hold, duration=0.05, dt=0.005, payload="human")
    assert np.abs(still.pose).max() < 1e-12

    def push(t, pose, rate):
        return hold + 800.0 * np.sin(2 * np.pi * 5 * t) * np.array([1, -1, 0.5, 1, -1, 1])

    sim = simulate(VIBRATION, push, duration=0.2, dt=0.002, payload="human")
    assert np.abs(sim.pose).max() > 1e-4
    assert np.abs(sim.energy_residual).max() < 1e-6 * max(np.abs(sim.work).max(), 1.0)
    assert sim.loss[-1] > 0


def test_seated_human_payload():
    human = seated_human()
    assert human.mass == 75.0
    np.testing.assert_allclose(np.diag(human.inertia), [4.39, 3.91, 3.14], atol=0.01)
    mass, com, _ = platform_body(VIBRATION, "human")
    assert mass == pytest.approx(325.0)
    assert com[2] == pytest.approx((250 * 0.075 + 75 * 0.55) / 325)
    heavy = actuator_forces(VIBRATION, np.zeros(6), np.zeros(6), np.zeros(6), payload="human")
    light = actuator_forces(VIBRATION, np.zeros(6), np.zeros(6), np.zeros(6))
    assert heavy[:3].sum() - light[:3].sum() == pytest.approx(75 * 9.81)


# -- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, field", [
    ({"mass": -1.0, "com_from_joint": 0.1, "inertia_transverse": 1, "inertia_axial": 0.1},
     "mass"),
    ({"mass": 1.0, "com_from_joint": -0.1, "inertia_transverse": 1, "inertia_axial": 0.1},
     "com_from_joint"),
    ({"mass": 1.0, "com_from_joint": 0.1, "inertia_transverse": 0.1, "inertia_axial": 1.0},
     "inertia_axial"),
    ({"mass": float("nan"), "com_from_joint": 0.1, "inertia_transverse": 1,
      "inertia_axial": 0.1}, "mass"),
])
def test_invalid_leg_mass_properties(kwargs, field):
    with pytest.raises(dynsim.SpecError, match=field):
        dynsim.LegBody(**kwargs)


@pytest.mark.parametrize("changes, field", [
    ({"platform_mass": 0.0}, "platform_mass"),
    ({"platform_inertia": np.diag([1.0, 1.0, 5.0])}, "platform_inertia"),
    ({"platform_inertia": [[1.0, 0.5, 0], [0, 1.0, 0], [0, 0, 1.0]]}, "platform_inertia"),
    ({"lower_leg": "heavy"}, "lower_leg"),
])
def test_invalid_platform_mass_properties(changes, field):
    with pytest.raises(dynsim.SpecError, match=field):
        with_mass(VIBRATION, **changes)


def test_invalid_leg_in_yaml_names_file_and_field(tmp_path):
    text = (dynsim.data.PLATFORMS_DIR / "vibration_simulator.yaml").read_text()
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("mass_kg: 40.0", "mass_kg: -40.0"))
    with pytest.raises(dynsim.SpecError, match=r"bad.yaml: lower_leg.mass_kg"):
        dynsim.load_platform(bad)


def test_trajectory_leaving_the_workspace_names_time_and_leg():
    times = np.linspace(0.0, 1.0, 11)
    x = np.zeros((11, 6))
    x[:, 2] = 0.2 * times  # z rises past the +135 mm stroke at t = 0.7 s
    with pytest.raises(dynsim.WorkspaceError, match=r"t = 0\.7 s .*leg 0 violates the stroke") \
            as err:
        actuator_forces(VIBRATION, x, np.zeros(6), np.zeros(6), times=times)
    assert err.value.sample == 7 and err.value.leg == 0 and err.value.time == pytest.approx(0.7)


@pytest.mark.parametrize("call, message", [
    (lambda: actuator_forces(VIBRATION, np.zeros(6), np.zeros(6), np.zeros(6), backend="x"),
     "backend"),
    (lambda: actuator_forces(VIBRATION, np.zeros(5), np.zeros(6), np.zeros(6)), "pose"),
    (lambda: actuator_forces(VIBRATION, np.zeros((2, 6)), np.zeros((3, 6)), np.zeros(6)),
     "sample counts"),
    (lambda: actuator_forces(VIBRATION, np.zeros(6), np.zeros(6), np.zeros(6), gravity=[0, 9]),
     "gravity"),
    (lambda: actuator_forces(VIBRATION, np.zeros(6), np.zeros(6), np.zeros(6), payload="cat"),
     "payload"),
    (lambda: actuator_forces(dataclasses.replace(VIBRATION, platform_mass=None), np.zeros(6),
                             np.zeros(6), np.zeros(6)), "mass"),
    (lambda: simulate(VIBRATION, np.zeros(5), 0.01, 0.001), "forces"),
    (lambda: simulate(VIBRATION, np.zeros(6), 0.01, 0.0), "dt"),
])
def test_bad_arguments(call, message):
    with pytest.raises(dynsim.DynsimError, match=message):
        call()
