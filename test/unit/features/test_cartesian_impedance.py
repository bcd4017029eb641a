"""franka's cartesian impedance example law (panda_sim.features.cartesian_impedance): D = 2 sqrt(K),
the error, the torque-rate saturation of 1 Nm per tick, the target and gain filters of 0.005
per tick, the null-space term, franka's gain ranges."""
import numpy as np
import pytest
import quaternion  # noqa: F401

from panda_sim.features import cartesian_impedance as ci
from panda_sim.model.dynamics import PandaDynamics
from panda_sim.model.panda_model import NEUTRAL_Q_RAD
from panda_sim.model.pose_math import quaternion_from_rotation_matrix

MODEL = PandaDynamics(ee_tcp=True)


def _state(q=NEUTRAL_Q_RAD):
    t = MODEL.evaluate(q, np.zeros(7))
    return t.T_base_ee, t.jacobian_ee


def test_defaults_and_ranges_are_frankas():
    assert ci.default_compliance() == {"translational_stiffness": 200.0,
                                       "rotational_stiffness": 10.0, "nullspace_stiffness": 0.0}
    assert ci.COMPLIANCE_PARAMETERS["translational_stiffness"][1:3] == (0.0, 400.0)
    assert ci.COMPLIANCE_PARAMETERS["rotational_stiffness"][1:3] == (0.0, 30.0)
    assert ci.COMPLIANCE_PARAMETERS["nullspace_stiffness"][1:3] == (0.0, 100.0)
    with pytest.raises(ValueError, match="translational_stiffness"):
        ci.compliance_values(dict(ci.default_compliance(), translational_stiffness=500.0))
    with pytest.raises(ValueError, match="rotational_stiffness"):
        ci.compliance_values(dict(ci.default_compliance(), rotational_stiffness=float("nan")))


def test_damping_is_twice_the_root_of_the_stiffness():
    K, D, k_null = ci.gain_matrices(ci.default_compliance())
    assert np.allclose(np.diag(K), [200, 200, 200, 10, 10, 10])
    assert np.allclose(D, 2.0 * np.sqrt(K))
    assert k_null == 0.0


def test_pose_error_is_position_and_rotated_quaternion_part():
    T, _ = _state()
    q_d = quaternion_from_rotation_matrix(T[:3, :3])
    assert np.allclose(ci.pose_error(T, T[:3, 3], q_d), 0.0)
    assert np.allclose(ci.pose_error(T, T[:3, 3], -q_d), 0.0)   # either sign
    e = ci.pose_error(T, T[:3, 3] - [0.01, 0, 0], q_d)
    assert np.allclose(e, [0.01, 0, 0, 0, 0, 0])
    # a small rotation of the goal about O's z by a: error about -z of a/2 (franka's sin(a/2))
    a = 0.02
    rot = np.quaternion(np.cos(a / 2), 0, 0, np.sin(a / 2))
    e = ci.pose_error(T, T[:3, 3], rot * q_d)
    assert np.allclose(e[3:], [0, 0, -np.sin(a / 2)], atol=1e-9)


def test_torque_rate_is_saturated_to_one_nm_per_tick():
    T, J = _state()
    law = ci.CartesianImpedanceLaw(T, NEUTRAL_Q_RAD)
    law.K, law.D = law.K_target, law.D_target          # gains already filtered in
    law.position_d_m = law.position_d_m + [0.3, 0, 0]  # a large error
    tau = law.step(T, J, NEUTRAL_Q_RAD, np.zeros(7), np.zeros(7))
    assert np.max(np.abs(tau)) == pytest.approx(1.0)
    tau2 = law.step(T, J, NEUTRAL_Q_RAD, np.zeros(7), np.zeros(7))
    assert np.max(np.abs(tau2 - tau)) <= 1.0 + 1e-12


def test_target_and_gains_are_filtered_at_0005_per_tick():
    T, J = _state()
    law = ci.CartesianImpedanceLaw(T, NEUTRAL_Q_RAD)
    assert np.all(law.K == 0.0)                         # gains start from zero, as franka's
    start = law.position_d_m.copy()
    law.set_target(start + [0.1, 0, 0], law.orientation_target)
    law.step(T, J, NEUTRAL_Q_RAD, np.zeros(7), np.zeros(7))
    assert law.position_d_m[0] - start[0] == pytest.approx(0.0005)
    assert law.K[0, 0] == pytest.approx(0.005 * 200.0)


def test_converged_torque_is_the_spring_through_J_transpose_plus_coriolis():
    T, J = _state()
    law = ci.CartesianImpedanceLaw(T, NEUTRAL_Q_RAD)
    goal = T[:3, 3] + [0.0, 0.0, 0.01]
    law.set_target(goal, law.orientation_target)
    c = np.full(7, 0.1)
    for _ in range(4000):
        tau = law.step(T, J, NEUTRAL_Q_RAD, np.zeros(7), c)
    expected = J.T @ np.r_[0, 0, 200.0 * 0.01, 0, 0, 0] + c
    assert np.allclose(tau, expected, atol=1e-6)


def test_null_space_term_pulls_the_joints_back_without_moving_the_ee_much():
    T, J = _state()
    law = ci.CartesianImpedanceLaw(T, NEUTRAL_Q_RAD, dict(ci.default_compliance(),
                                                          nullspace_stiffness=50.0))
    q = NEUTRAL_Q_RAD + np.r_[0.1, 0, 0, 0, 0, 0, 0]
    for _ in range(4000):
        tau = law.step(T, J, q, np.zeros(7), np.zeros(7))
    assert np.linalg.norm(tau) > 0.5
    # mostly in the null space of J^T: little wrench at the EE (franka's projector is damped)
    assert np.linalg.norm(ci.damped_pinv(J.T, 0.0) @ tau) < 0.2 * np.linalg.norm(tau)


def test_set_target_refuses_a_non_finite_or_non_unit_pose_and_keeps_the_last():
    T, _ = _state()
    law = ci.CartesianImpedanceLaw(T, NEUTRAL_Q_RAD)
    before = law.position_target_m.copy()
    with pytest.raises(ValueError):
        law.set_target([np.nan, 0, 0], law.orientation_target)
    with pytest.raises(ValueError):
        law.set_target([0, 0, 0.5], np.quaternion(2, 0, 0, 0))
    assert np.all(law.position_target_m == before)


def test_start_moves_the_equilibrium_to_the_pose_and_keeps_the_gains():
    T, J = _state()
    law = ci.CartesianImpedanceLaw(T, NEUTRAL_Q_RAD)
    for _ in range(100):
        law.step(T, J, NEUTRAL_Q_RAD, np.zeros(7), np.zeros(7))
    K = law.K.copy()
    law.set_target(T[:3, 3] + [0.1, 0, 0], law.orientation_target)
    T2, _ = _state(NEUTRAL_Q_RAD + 0.1)
    law.start(T2, NEUTRAL_Q_RAD + 0.1)
    assert np.allclose(law.position_d_m, T2[:3, 3]) and np.allclose(law.position_target_m,
                                                                    T2[:3, 3])
    assert np.allclose(law.K, K)
