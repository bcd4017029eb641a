"""Small dense solves for the 1 kHz paths (6x6, 7x7): LAPACK called directly.

``numpy.linalg.solve`` on a 7x7 system spends most of its ~7 us in Python-level checks; the
Cholesky routines of LAPACK, reached through scipy, do the same work in ~1-3 us. Only for
symmetric positive definite matrices (inertias, J J^T).
"""
from scipy.linalg import lapack


def solve_spd(a, b):
    """``a^-1 b`` for a symmetric positive definite ``a``; None if ``a`` is not."""
    _, x, info = lapack.dposv(a, b)
    return x if info == 0 else None


def is_positive_definite(a):
    """Whether the symmetric matrix ``a`` is positive definite (a Cholesky factorisation)."""
    return lapack.dpotrf(a)[1] == 0
