"""null_space_torques: the posture spring and damper, projected so that it moves no end effector.

Checked on the Panda's Jacobian at its neutral pose and on random 6x7 Jacobians: the torque's
task-space wrench ``J^{+T} tau`` is zero, self-motion (``J dq = 0``) is damped and sprung as a
joint PD would, and end-effector motion is left alone.
"""
import numpy as np
import pytest

from panda_sim.features.controller.null_space_posture import null_space_torques
from panda_sim.model.kinematics import geometric_jacobian
from panda_sim.model.operational_space import null_space_projector
from panda_sim.model.panda_model import NEUTRAL_Q_RAD

K_NMPRAD, D_NMSPRAD = 10.0, 2.0


def panda_jacobian(offset_rad=0.0):
    return geometric_jacobian(NEUTRAL_Q_RAD + offset_rad)


def self_motion(J):
    """A unit joint velocity the end effector does not see (``J dq = 0``)."""
    _, _, vt = np.linalg.svd(J)
    return vt[-1]


def test_null_space_torques_do_not_act_on_the_end_effector():
    from panda_sim.model.linear_algebra import solve_small
    rng = np.random.default_rng(3)
    A = rng.normal(size=(6, 6)) + 6 * np.eye(6)
    B = rng.normal(size=(6, 7))
    np.testing.assert_allclose(solve_small(A, B), np.linalg.solve(A, B), atol=1e-12)
    Jr = rng.normal(size=(6, 7))
    q, dq, q0 = rng.normal(size=7), rng.normal(size=7), rng.normal(size=7)
    tau = null_space_torques(Jr, q, dq, q0, 10.0, 2.0)
    # no task-space wrench: tau lies in the null space of J (J^+T tau = 0)
    np.testing.assert_allclose(np.linalg.pinv(Jr).T @ tau, np.zeros(6), atol=1e-6)
    assert np.linalg.norm(tau) > 0.1


def test_the_posture_term_is_zero_at_rest_on_the_posture():
    q = NEUTRAL_Q_RAD.copy()
    tau = null_space_torques(panda_jacobian(), q, np.zeros(7), q, K_NMPRAD, D_NMSPRAD)
    assert tau.shape == (7,)
    np.testing.assert_array_equal(tau, np.zeros(7))


@pytest.mark.parametrize("offset_rad", [0.0, 0.3, -0.5])
def test_the_panda_feels_no_wrench_from_the_posture_term(offset_rad):
    J = panda_jacobian(offset_rad)
    rng = np.random.default_rng(7)
    q = NEUTRAL_Q_RAD + offset_rad
    tau = null_space_torques(J, q, rng.normal(size=7), q + rng.normal(scale=0.3, size=7),
                             K_NMPRAD, D_NMSPRAD)
    assert np.linalg.norm(tau) > 0.1
    wrench = np.linalg.pinv(J).T @ tau              # F with tau = J^T F
    np.testing.assert_allclose(wrench, np.zeros(6), atol=1e-6 * np.linalg.norm(tau))
    # and the torque causes no end-effector velocity through the kinematic map
    np.testing.assert_allclose(J @ tau, np.zeros(6), atol=1e-6 * np.linalg.norm(tau))


def test_self_motion_is_damped_like_a_joint_damper():
    J = panda_jacobian()
    dq = 0.4 * self_motion(J)
    q = NEUTRAL_Q_RAD.copy()
    tau = null_space_torques(J, q, dq, q, 0.0, D_NMSPRAD)
    np.testing.assert_allclose(tau, -D_NMSPRAD * dq, atol=1e-8)
    assert tau @ dq < 0.0                           # it takes energy out of the elbow's motion


def test_a_posture_error_along_the_self_motion_is_sprung_back():
    J = panda_jacobian()
    e = 0.1 * self_motion(J)
    q_rest = NEUTRAL_Q_RAD.copy()
    tau = null_space_torques(J, q_rest - e, np.zeros(7), q_rest, K_NMPRAD, 0.0)
    np.testing.assert_allclose(tau, K_NMPRAD * e, atol=1e-8)


def test_end_effector_motion_is_left_to_the_task_law():
    J = panda_jacobian()
    twist = np.array([0.1, -0.05, 0.2, 0.3, 0.0, -0.1])
    dq = np.linalg.pinv(J) @ twist                  # in J's row space: no self-motion
    q = NEUTRAL_Q_RAD.copy()
    tau = null_space_torques(J, q, dq, q, K_NMPRAD, D_NMSPRAD)
    # against D |dq| ~ 1 Nm unprojected; the rest is the 1e-9 regularisation of J J^T
    assert D_NMSPRAD * np.linalg.norm(dq) > 0.5
    np.testing.assert_allclose(tau, np.zeros(7), atol=1e-6)


def test_a_given_projector_is_used_instead_of_a_new_one():
    J = panda_jacobian()
    rng = np.random.default_rng(11)
    q, dq, q_rest = (NEUTRAL_Q_RAD + rng.normal(scale=0.2, size=7) for _ in range(3))
    fresh = null_space_torques(J, q, dq, q_rest, K_NMPRAD, D_NMSPRAD)
    reused = null_space_torques(J, q, dq, q_rest, K_NMPRAD, D_NMSPRAD,
                                projector=null_space_projector(J))
    np.testing.assert_allclose(reused, fresh, atol=1e-12)
    plain = null_space_torques(J, q, dq, q_rest, K_NMPRAD, D_NMSPRAD, projector=np.eye(7))
    np.testing.assert_allclose(plain, K_NMPRAD * (q_rest - q) - D_NMSPRAD * dq)


@pytest.mark.parametrize("q, dq, q_rest, needle", [
    (np.zeros(6), np.zeros(7), np.zeros(7), "7 entries"),
    (np.zeros(7), np.zeros(8), np.zeros(7), "7 entries"),
    (np.zeros(7), np.zeros(7), np.zeros((7, 2)), "7 entries"),
    (np.full(7, np.nan), np.zeros(7), np.zeros(7), "finite"),
    (np.zeros(7), np.array([0, 0, np.inf, 0, 0, 0, 0]), np.zeros(7), "finite"),
])
def test_bad_joint_vectors_are_refused(q, dq, q_rest, needle):
    with pytest.raises(ValueError, match=needle):
        null_space_torques(panda_jacobian(), q, dq, q_rest, K_NMPRAD, D_NMSPRAD)
