"""The chain an arm spec or a URDF builds: its name, joints and limits in SI units as the
file gives them, the drive terms of the joints that have a motor (and of those alone), joint
axes a DH table never gives, and read-only arrays.

The oracles are the spec file itself (read with ``yaml.safe_load``, converted by hand), the
gearbox power balance of tests/test_drive_model.py (a joint without a motor takes no drive
torque, a joint with one exactly the power its motor needs) and Pinocchio.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml
from _mechanics import motor_power, raw_motor_data

import dynsim

_LINK = {"mass_kg": 1.5, "com_m": [-0.1, 0.0, 0.02],
         "inertia_kg_m2": {"ixx": 2e-3, "ixy": 0, "ixz": 0, "iyy": 6e-3, "iyz": 0, "izz": 6e-3}}
#: Two joints: a geared revolute one, and a prismatic one without a motor.
SPEC = {"name": "geared_slider", "convention": "standard", "joints": [
    {"name": "swing", "type": "revolute", "a_m": 0.25, "alpha_deg": 90, "d_m": 0.1,
     "limits": {"lower_deg": -120, "upper_deg": 150, "velocity_deg_s": 180,
                "effort_N_m": 40},
     "link": _LINK,
     "motor": {"gear_ratio": -30.0, "rotor_inertia_kg_m2": 4e-5, "viscous_N_m_s_rad": 3e-4,
               "coulomb_N_m": [0.02, -0.015]}},
    {"name": "slide", "type": "prismatic", "a_m": 0.0, "alpha_deg": 0, "d_m": 0.05,
     "limits": {"lower_m": 0.0, "upper_m": 0.4, "velocity_m_s": 0.5, "effort_N": 200},
     "link": _LINK}]}


@pytest.fixture(scope="module")
def geared(tmp_path_factory):
    path = tmp_path_factory.mktemp("arm") / "geared_slider.yaml"
    path.write_text(yaml.safe_dump(SPEC), encoding="utf-8")
    return dynsim.load_robot(path)


def test_the_chain_carries_the_spec_s_name_joints_and_limits_in_si_units(geared):
    chain = geared.chain
    assert (chain.name, chain.joint_names, chain.dof) == ("geared_slider", ("swing", "slide"), 2)
    np.testing.assert_array_equal(chain.prismatic, [False, True])
    np.testing.assert_allclose(chain.lower, [np.radians(-120), 0.0], rtol=1e-15)
    np.testing.assert_allclose(chain.upper, [np.radians(150), 0.4], rtol=1e-15)
    np.testing.assert_allclose(chain.velocity_limits, [np.pi, 0.5], rtol=1e-15)
    np.testing.assert_array_equal(chain.effort_limits, [40.0, 200.0])
    np.testing.assert_array_equal(geared.effort_limits, [40.0, 200.0])


@pytest.mark.parametrize("backend", ["hand", "pinocchio"])
def test_only_the_geared_joint_takes_drive_torque_and_exactly_its_motor_s_power(geared,
                                                                                backend):
    assert geared.has_drive_model
    rng = np.random.default_rng(3)
    q = geared.random_configurations(8, seed=4)
    qd, qdd = rng.uniform(-1.0, 1.0, q.shape), rng.uniform(-2.0, 2.0, q.shape)
    kw = dict(backend=backend, gravity=(0.0, 0.0, -9.81))
    drive = (geared.inverse_dynamics(q, qd, qdd, motor=True, **kw)
             - geared.inverse_dynamics(q, qd, qdd, motor=False, **kw))
    np.testing.assert_allclose(drive[:, 1], 0.0, atol=1e-12)  # the slide has no motor
    power = motor_power(raw_motor_data(geared), qd, qdd)
    np.testing.assert_allclose(drive * qd, power, rtol=1e-9, atol=1e-12)
    assert np.abs(drive[:, 0]).min() > 0


def _body(mass, com):
    return (f'<inertial><origin xyz="{com}"/><mass value="{mass}"/><inertia ixx="0.02" '
            'iyy="0.03" izz="0.025" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial>')


#: Joint axes a DH table never gives: −z, an oblique revolute axis, an oblique slide.
URDF = f"""<robot name="oblique"><link name="base"/>
<joint name="down" type="revolute"><parent link="base"/><child link="l1"/>
  <origin xyz="0 0 0.1"/><axis xyz="0 0 -1"/>
  <limit lower="-3" upper="3" effort="50" velocity="3"/></joint>
<link name="l1">{_body(2.0, "0.05 0.01 0.1")}</link>
<joint name="tilted" type="revolute"><parent link="l1"/><child link="l2"/>
  <origin xyz="0 0.05 0.2" rpy="0.3 0 0"/><axis xyz="0 0.6 0.8"/>
  <limit lower="-3" upper="3" effort="50" velocity="3"/></joint>
<link name="l2">{_body(1.5, "0.1 0 0.02")}</link>
<joint name="slide" type="prismatic"><parent link="l2"/><child link="l3"/>
  <origin xyz="0.2 0 0"/><axis xyz="0.6 0 -0.8"/>
  <limit lower="-0.2" upper="0.2" effort="100" velocity="0.5"/></joint>
<link name="l3">{_body(0.8, "0 0.02 0.05")}</link></robot>"""


def test_oblique_and_reversed_axes_agree_with_pinocchio(tmp_path):
    """The hand Newton–Euler re-expresses each joint about its own z axis
    (:func:`~dynsim.serial.chain.z_aligned`); for −z and oblique axes too its torques are
    Pinocchio's."""
    path = tmp_path / "oblique.urdf"
    path.write_text(URDF, encoding="utf-8")
    robot = dynsim.load_robot(path)
    rng = np.random.default_rng(5)
    q = robot.random_configurations(6, seed=6)
    qd, qdd = rng.uniform(-2.0, 2.0, q.shape), rng.uniform(-4.0, 4.0, q.shape)
    np.testing.assert_allclose(robot.forward_kinematics(q),
                               robot.forward_kinematics(q, backend="pinocchio"), atol=1e-12)
    hand, pin = (robot.inverse_dynamics(q, qd, qdd, backend=b) for b in ("hand", "pinocchio"))
    np.testing.assert_allclose(hand, pin, rtol=1e-9, atol=1e-9)
    assert np.abs(pin).min() > 1e-3


def test_a_chain_is_read_only_and_leaves_the_caller_s_arrays_alone(geared):
    chain = geared.chain
    for name in ("origins", "axes", "masses", "effort_limits", "armature", "coulomb"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(chain, name)[0] = 0.0
    masses = np.array([1.0, 2.0])
    copy = dataclasses.replace(chain, masses=masses)
    masses[0] = 5.0  # the caller's array: still writable, and not the chain's
    assert copy.masses.tolist() == [1.0, 2.0]
