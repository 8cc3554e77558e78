"""Property tests over random DH tables: 1–7 joints, both conventions, R and P mixed.

Each random table is written as an arm spec, compiled by the xacro macro, loaded by
Pinocchio and compared with the hand path; the hand path's own identities are checked too.
"""

from __future__ import annotations

import numpy as np
import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from dynsim.serial.robot import load_robot

SUPPRESS = [HealthCheck.function_scoped_fixture]
finite = st.floats(-1.0, 1.0, allow_nan=False)
angle = st.floats(-180.0, 180.0, allow_nan=False)


@st.composite
def inertials(draw):
    # principal moments satisfying the triangle inequality, then a random rotation
    a, b = draw(st.floats(0.001, 0.5)), draw(st.floats(0.001, 0.5))
    c = draw(st.floats(abs(a - b) + 1e-4, a + b))
    rpy = np.radians([draw(angle), draw(angle), draw(angle)])
    from dynsim.spatial import rpy_to_matrix

    r = rpy_to_matrix(rpy)
    i = r @ np.diag([a, b, c]) @ r.T
    keys = dict(ixx=i[0, 0], ixy=i[0, 1], ixz=i[0, 2], iyy=i[1, 1], iyz=i[1, 2], izz=i[2, 2])
    return {"mass_kg": draw(st.floats(0.0, 10.0)),
            "com_m": [draw(finite) * 0.3 for _ in range(3)],
            "inertia_kg_m2": {k: float(v) for k, v in keys.items()}}


@st.composite
def joints(draw):
    kind = draw(st.sampled_from(["revolute", "revolute", "prismatic"]))
    if kind == "revolute":
        limits = {"lower_deg": -170, "upper_deg": 170, "velocity_deg_s": 180, "effort_N_m": 100}
    else:
        limits = {"lower_m": -0.5, "upper_m": 0.5, "velocity_m_s": 1.0, "effort_N": 500}
    return {"type": kind, "a_m": draw(finite), "alpha_deg": draw(angle), "d_m": draw(finite),
            "theta_deg": draw(angle), "limits": limits, "link": draw(inertials())}


@st.composite
def arm_specs(draw):
    spec = {
        "name": "random_arm",
        "convention": draw(st.sampled_from(["standard", "modified"])),
        "base": {"position_m": [draw(finite), draw(finite), draw(finite)],
                 "rpy_deg": [draw(angle), draw(angle), draw(angle)]},
        "tool": {"position_m": [draw(finite), draw(finite), draw(finite)],
                 "rpy_deg": [draw(angle), draw(angle), draw(angle)]},
        "joints": draw(st.lists(joints(), min_size=1, max_size=7)),
    }
    # an arm of no length (every a, d and the tool offset 0, all revolute) is refused
    assume(any(j["type"] == "prismatic" or j["a_m"] or j["d_m"] for j in spec["joints"])
           or any(spec["tool"]["position_m"]))
    return spec


def _load(tmp_path_factory, spec):
    path = tmp_path_factory.mktemp("arm") / "random_arm.yaml"
    path.write_text(yaml.safe_dump(spec))
    return load_robot(path)


def _state(robot, seed):
    rng = np.random.default_rng(seed)
    q = robot.random_configurations(6, seed=seed)
    return q, rng.normal(size=q.shape), rng.normal(size=q.shape)


@settings(max_examples=40, deadline=None, suppress_health_check=SUPPRESS)
@given(spec=arm_specs(), seed=st.integers(0, 1000))
def test_compiled_urdf_agrees_with_hand_path(tmp_path_factory, spec, seed):
    robot = _load(tmp_path_factory, spec)
    q, qd, qdd = _state(robot, seed)
    np.testing.assert_allclose(robot.forward_kinematics(q),
                               robot.forward_kinematics(q, "pinocchio"), atol=1e-12)
    np.testing.assert_allclose(robot.jacobian(q), robot.jacobian(q, "pinocchio"), atol=1e-12)
    for gravity in [(0, 0, -9.81), (0, 0, 0)]:
        hand = robot.inverse_dynamics(q, qd, qdd, gravity=gravity)
        pino = robot.inverse_dynamics(q, qd, qdd, backend="pinocchio", gravity=gravity)
        scale = np.abs(pino).max(axis=1, keepdims=True) + 1e-12
        assert (np.abs(hand - pino) / scale).max() < 1e-9
    np.testing.assert_allclose(robot.mass_matrix(q), robot.mass_matrix(q, "pinocchio"),
                               rtol=1e-9, atol=1e-12)


@settings(max_examples=25, deadline=None, suppress_health_check=SUPPRESS)
@given(spec=arm_specs(), seed=st.integers(0, 1000))
def test_rnea_identities_and_jacobian(tmp_path_factory, spec, seed):
    robot = _load(tmp_path_factory, spec)
    q, qd, qdd = _state(robot, seed)
    m = robot.mass_matrix(q)
    h = robot.inverse_dynamics(q, qd, np.zeros_like(q))
    tau = robot.inverse_dynamics(q, qd, qdd)
    np.testing.assert_allclose(tau, np.einsum("tij,tj->ti", m, qdd) + h, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(m, np.swapaxes(m, 1, 2), atol=1e-12)
    assert np.all(np.linalg.eigvalsh(m + 1e-12 * np.eye(robot.dof)) > -1e-12)
    # Jacobian against central differences of FK: linear part and rotation vector
    from dynsim.spatial import log3

    eps = 1e-6
    jac = robot.jacobian(q[0])
    for k in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[k] = eps
        tp, tm = robot.forward_kinematics(q[0] + dq), robot.forward_kinematics(q[0] - dq)
        v = (tp[:3, 3] - tm[:3, 3]) / (2 * eps)
        w = log3(tp[:3, :3] @ tm[:3, :3].T) / (2 * eps)
        np.testing.assert_allclose(jac[:3, k], v, atol=1e-7)
        np.testing.assert_allclose(jac[3:, k], w, atol=1e-7)


def test_mass_matrix_positive_definite_for_massive_links(robot_by_name):
    robot = robot_by_name("puma560")
    m = robot.mass_matrix(robot.random_configurations(20, seed=1))
    assert np.all(np.linalg.eigvalsh(m) > 0)
