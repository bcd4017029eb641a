"""The robot's model (pinocchio): the skew symmetry of its terms, copies of its scratch data, the
gazebo arm's inertials and their scaling. (Against PyBullet: sim/test_pybullet_arm.py.)"""
import numpy as np
import pytest

from panda_sim.model.dynamics import PandaDynamics, scaled_inertials
from panda_sim.model.panda_model import GAZEBO_INERTIALS, IDENTIFIED_INERTIALS, NEUTRAL_Q_RAD


def _states(n=4, seed=0):
    rng = np.random.default_rng(seed)
    return [(NEUTRAL_Q_RAD + rng.uniform(-0.6, 0.6, 7), rng.uniform(-1.5, 1.5, 7))
            for _ in range(n)]


def test_coriolis_transpose_obeys_the_skew_symmetry_of_dm_dt():
    """dM/dt = C + C^T, so (dM/dt) dq = C dq + C^T dq (central difference along dq)."""
    model = PandaDynamics()
    for q, dq in _states(seed=3):
        t = model.evaluate(q, dq)
        h = 1e-6
        dM = (model.mass_matrix(q + h * dq) - model.mass_matrix(q - h * dq)) / (2 * h)
        np.testing.assert_allclose(dM @ dq, t.coriolis_nm + t.coriolis_transpose_nm, atol=1e-6)


def test_terms_are_copies_not_views_of_the_scratch_data():
    model = PandaDynamics()
    (q1, dq1), (q2, dq2) = _states(2)
    t1 = model.evaluate(q1, dq1)
    M1, g1, J1 = t1.mass_matrix.copy(), t1.gravity_nm.copy(), t1.jacobian_ee.copy()
    model.evaluate(q2, dq2)
    model.inverse_dynamics(q2, dq2, dq2)
    np.testing.assert_array_equal(t1.mass_matrix, M1)
    np.testing.assert_array_equal(t1.gravity_nm, g1)
    np.testing.assert_array_equal(t1.jacobian_ee, J1)


def test_the_gazebo_arm_is_as_light_wristed_as_the_identified_one():
    """Joint 7's inertia at the neutral pose: about 0.008 kg m^2 on both arms (the thesis's
    wrist gains are stable on panda_simulator's arm through its joint damping, not its inertia:
    test_thesis_gains)."""
    m_gz = PandaDynamics(GAZEBO_INERTIALS).mass_matrix(NEUTRAL_Q_RAD)
    m_id = PandaDynamics().mass_matrix(NEUTRAL_Q_RAD)
    assert 0.005 < m_gz[6, 6] < 0.012
    assert 0.005 < m_id[6, 6] < 0.012


def test_scaled_inertials_scale_mass_and_inertia_only():
    base = IDENTIFIED_INERTIALS
    out = scaled_inertials(base, {"panda_link3": 1.1})
    assert out["panda_link3"].mass_kg == pytest.approx(1.1 * base["panda_link3"].mass_kg)
    assert out["panda_link3"].com_m == base["panda_link3"].com_m
    np.testing.assert_allclose(out["panda_link3"].inertia,
                               1.1 * np.asarray(base["panda_link3"].inertia))
    assert out["panda_link4"] == base["panda_link4"]
