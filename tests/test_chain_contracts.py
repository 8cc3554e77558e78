"""The chain an arm spec builds: its name, joints and limits in SI units as the file gives
them, and the drive terms of the joints that have a motor (and of those alone).

The oracles are the spec file itself (read with ``yaml.safe_load``, converted by hand) and
the gearbox power balance of tests/test_drive_model.py: a joint without a motor takes no
drive torque, a joint with one exactly the power its motor needs.
"""

from __future__ import annotations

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
