"""The arm's task-space dynamics at one state: the Cartesian inertia and the null-space projectors.

``Lambda = (J M^-1 J^T + epsilon I)^-1`` (6x6) is the one Cartesian inertia every room uses: the
tuned law inverts it with ``epsilon`` = :data:`INERTIA_REGULARISATION` (every principal mass
capped at ``1 / epsilon`` near a singularity), the path analysis asks for the exact inverse
(``epsilon = 0``). :func:`dynamically_consistent_null_space` projects joint torques so that
they cause no end-effector acceleration; :func:`null_space_projector` is its kinematic case
(``M = I``): no end-effector force, ``I - J^T (J J^T)^-1 J``, with a 1e-9 regularisation and
solved without LAPACK (the PD loop calls it).

Jacobians are 6xn, linear rows first; no ROS.
"""
import numpy as np

from panda_sim.model.linear_algebra import inv_dense, solve_dense, solve_small
from panda_sim.model.validation import all_finite, fail

#: ``epsilon`` added to ``J M^-1 J^T`` before inverting it (1/kg, 1/(kg m^2)).
INERTIA_REGULARISATION = 1e-3
#: ``epsilon`` added to ``J J^T`` by :func:`null_space_projector` (singularities)
KINEMATIC_REGULARISATION = 1e-9
_EYE_7 = np.eye(7)
_EYE_7.setflags(write=False)


def _checked(jacobian, mass_matrix):
    J = np.asarray(jacobian, dtype=float)
    M = np.asarray(mass_matrix, dtype=float)
    if J.ndim != 2 or J.shape[0] != 6 or M.shape != (J.shape[1], J.shape[1]):
        raise ValueError(f"need a 6xn Jacobian and an nxn mass matrix, got {J.shape} and "
                         f"{M.shape}")
    for name, a in (("jacobian", J), ("mass matrix", M)):
        if not all_finite(a):
            fail(name, "finite", a)
    return J, M


def cartesian_inertia(jacobian_6xn, mass_matrix_nxn, regularisation=INERTIA_REGULARISATION):
    """``(Lambda, M^-1 J^T)``: the 6x6 Cartesian inertia ``(J M^-1 J^T + eps I)^-1`` and the
    nx6 product reused by :func:`dynamically_consistent_null_space`.

    :raises ValueError: mis-shaped or non-finite inputs, a mass matrix that is not positive
        definite, a singular ``J M^-1 J^T`` with ``regularisation`` 0.
    """
    J, M = _checked(jacobian_6xn, mass_matrix_nxn)
    try:
        Minv_Jt = solve_dense(M, J.T)
        inverse = J.dot(Minv_Jt)
        # J M^-1 J^T of a positive definite M has a positive diagonal (unless J has a zero
        # row, where the regularisation keeps the inverse finite)
        # (min: NaN fails these comparisons as it fails the entry-wise ones)
        if not inverse.diagonal().min() >= 0.0 or not M.diagonal().min() > 0.0:
            raise np.linalg.LinAlgError("negative Cartesian mobility")
        inverse.reshape(-1)[::7] += float(regularisation)   # the diagonal (a fresh 6x6)
        Lambda = inv_dense(inverse)
    except np.linalg.LinAlgError as exc:
        raise ValueError(f"mass matrix not positive definite ({exc})") from None
    return 0.5 * (Lambda + Lambda.T), Minv_Jt


def dynamically_consistent_null_space(jacobian_6xn, Lambda, Minv_Jt):
    """``N^T = I - J^T Jbar^T`` with ``Jbar = M^-1 J^T Lambda`` (nxn): a torque through it
    causes no end-effector acceleration (``J M^-1 N^T = 0``)."""
    J = np.asarray(jacobian_6xn, dtype=float)
    Jbar = Minv_Jt.dot(Lambda)
    n = J.shape[1]
    return (_EYE_7 if n == 7 else np.eye(n)) - J.T.dot(Jbar.T)


def null_space_projector(jacobian_6xn):
    """``I - J^T (J J^T)^-1 J`` (nxn): joint torques through it do not act on the end effector
    (``(J^+)^T tau = 0``); :func:`dynamically_consistent_null_space` with ``M = I``, so
    ``Lambda = (J J^T)^-1`` and ``M^-1 J^T = J^T``."""
    J = np.asarray(jacobian_6xn, dtype=float)
    JJt = J.dot(J.T) + KINEMATIC_REGULARISATION * np.eye(6)
    return dynamically_consistent_null_space(J, solve_small(JJt, np.eye(6)), J.T)
