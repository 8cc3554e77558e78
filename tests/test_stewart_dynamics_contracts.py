"""Platform inverse dynamics' contract: friction as the data give it, the defaults the
other modules rely on, a leg of one body, single samples, the evidence and the messages."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _platform_dynamics_cases import GRAVITY, random_states, sinusoids
from _stewart_cases import HEXAPOD, VIBRATION

import dynsim
from dynsim.stewart.dynamics import (
    actuator_forces,
    friction_power,
    mechanical_energy,
    solve_closed_form,
)
from dynsim.stewart.jacobian import jacobian

TIMES = np.linspace(0.0, 1.0, 21)


def _friction_force(platform):
    x, xd, xdd = sinusoids(TIMES)
    on = actuator_forces(platform, x, xd, xdd)
    off = actuator_forces(platform, x, xd, xdd, friction=False)
    return on - off, np.einsum("tij,tj->ti", jacobian(platform, x), xd), (x, xd)


def test_actuator_friction_is_the_viscous_coefficient_times_the_leg_rate():
    only_viscous = dataclasses.replace(VIBRATION, joint_friction=None)
    extra, ldot, _ = _friction_force(only_viscous)
    assert VIBRATION.viscous_friction > 0
    np.testing.assert_allclose(extra, VIBRATION.viscous_friction * ldot, rtol=1e-9, atol=1e-9)


def test_joint_friction_alone_dissipates_the_power_it_costs():
    only_joint = dataclasses.replace(VIBRATION, viscous_friction=None)
    extra, ldot, (x, xd) = _friction_force(only_joint)
    power = np.sum(extra * ldot, axis=1)
    assert VIBRATION.joint_friction > 0 and power.min() >= 0 and power.max() > 0
    np.testing.assert_allclose(power, friction_power(only_joint, x, xd), rtol=1e-9)


def test_a_platform_without_friction_data_has_none():
    bare = dataclasses.replace(VIBRATION, viscous_friction=None, joint_friction=None)
    extra, _, (x, xd) = _friction_force(bare)
    assert not extra.any()
    assert not friction_power(bare, x, xd).any()


def test_the_closed_form_includes_friction_by_default_as_actuator_forces_does():
    """The envelope, the simulation and the assessment call solve_closed_form directly."""
    x, xd, xdd = sinusoids(TIMES)
    direct = solve_closed_form(VIBRATION, x, xd, xdd, GRAVITY)
    np.testing.assert_array_equal(direct.forces, actuator_forces(VIBRATION, x, xd, xdd))
    assert not np.allclose(direct.forces, actuator_forces(VIBRATION, x, xd, xdd,
                                                          friction=False))
    np.testing.assert_allclose(direct.motion.length, VIBRATION.leg_lengths(x), atol=1e-12)


def test_a_leg_of_one_body_matches_pinocchio():
    """No lower body (a massless cylinder), only the piston: both paths agree, with and
    without friction."""
    piston_only = dataclasses.replace(VIBRATION, lower_leg=None)
    x, xd, xdd = random_states(4, seed=7)
    closed = actuator_forces(piston_only, x, xd, xdd)
    pin = actuator_forces(piston_only, x, xd, xdd, backend="pinocchio")
    np.testing.assert_allclose(closed, pin, rtol=1e-9, atol=1e-6)
    assert not np.allclose(closed, actuator_forces(VIBRATION, x, xd, xdd))
    no_friction = [actuator_forces(piston_only, x, xd, xdd, backend=b, friction=False)
                   for b in ("closed_form", "pinocchio")]
    np.testing.assert_allclose(*no_friction, rtol=1e-9, atol=1e-6)
    assert not np.allclose(no_friction[0], closed)


def test_the_energy_of_one_state_is_a_pair_of_numbers():
    x, xd, _ = random_states(3, seed=2)
    kinetic, potential = mechanical_energy(VIBRATION, x, xd)
    one = mechanical_energy(VIBRATION, x[1], xd[1])
    assert np.shape(one[0]) == np.shape(one[1]) == ()
    assert one[0] == pytest.approx(kinetic[1], rel=1e-12)
    assert one[1] == pytest.approx(potential[1], rel=1e-12)


def test_a_sample_outside_the_workspace_is_named_by_its_index_without_times():
    x = np.zeros((11, 6))
    x[:, 2] = 0.02 * np.arange(11)  # past the +135 mm stroke from sample 7
    with pytest.raises(dynsim.WorkspaceError) as err:
        actuator_forces(VIBRATION, x, np.zeros(6), np.zeros(6))
    assert err.value.sample == 7 and err.value.time is None
    assert "nan" not in str(err.value)


def test_unknown_backends_and_singular_trajectories_are_named():
    with pytest.raises(dynsim.DynsimError,
                       match=r"^backend must be one of closed_form, pinocchio, got 'x'$"):
        actuator_forces(VIBRATION, np.zeros(6), np.zeros(6), np.zeros(6), backend="x")
    flat = np.array([[0.0, 0.0, -HEXAPOD.home_height, 0.0, 0.0, 0.0]])
    heavy = dataclasses.replace(HEXAPOD, platform_mass=100.0)
    with pytest.raises(dynsim.DynsimError,
                       match="^actuator_forces: the Jacobian is singular on the trajectory$"):
        solve_closed_form(heavy, flat, np.zeros((1, 6)), np.zeros((1, 6)), GRAVITY)
