"""The task-space dynamics at one state: Lambda is the inverse Cartesian mobility (capped by the
regularisation), the null-space projectors let no torque reach the end effector."""
import numpy as np
import pytest

from panda_sim.model.operational_space import (INERTIA_REGULARISATION, cartesian_inertia,
                                               dynamically_consistent_null_space,
                                               null_space_projector)


def _state(seed=0):
    rng = np.random.default_rng(seed)
    J = rng.standard_normal((6, 7))
    a = rng.standard_normal((7, 7))
    return J, a @ a.T + 7 * np.eye(7)


def test_lambda_is_the_inverse_mobility_and_symmetric():
    J, M = _state()
    Lambda, Minv_Jt = cartesian_inertia(J, M, regularisation=0.0)
    np.testing.assert_allclose(Minv_Jt, np.linalg.solve(M, J.T), atol=1e-12)
    np.testing.assert_allclose(Lambda @ (J @ np.linalg.solve(M, J.T)), np.eye(6), atol=1e-9)
    np.testing.assert_array_equal(Lambda, Lambda.T)


def test_the_regularisation_caps_every_principal_mass():
    J, M = _state(1)
    J[5] = 0.0   # a lost rotation axis: J M^-1 J^T singular
    Lambda, _ = cartesian_inertia(J, M)
    assert np.all(np.isfinite(Lambda))
    assert np.linalg.eigvalsh(Lambda).max() <= 1.0 / INERTIA_REGULARISATION * (1 + 1e-9)
    with pytest.raises(ValueError, match="not positive definite"):
        cartesian_inertia(J, M, regularisation=0.0)


def test_the_dynamically_consistent_null_space_causes_no_end_effector_acceleration():
    J, M = _state(2)
    Lambda, Minv_Jt = cartesian_inertia(J, M, regularisation=0.0)
    Nt = dynamically_consistent_null_space(J, Lambda, Minv_Jt)
    tau = np.random.default_rng(3).standard_normal(7)
    np.testing.assert_allclose(J @ np.linalg.solve(M, Nt @ tau), np.zeros(6), atol=1e-9)


def test_the_kinematic_projector_is_the_identity_mass_case():
    J, _ = _state(4)
    N = null_space_projector(J)
    np.testing.assert_allclose(np.linalg.pinv(J).T @ N, np.zeros((6, 7)), atol=1e-7)
    np.testing.assert_allclose(N @ N, N, atol=1e-7)


@pytest.mark.parametrize("J, M", [(np.zeros((3, 7)), np.eye(7)), (np.zeros((6, 7)), np.eye(6)),
                                  (np.full((6, 7), np.nan), np.eye(7))])
def test_mis_shaped_or_non_finite_inputs_are_refused(J, M):
    with pytest.raises(ValueError):
        cartesian_inertia(J, M)
