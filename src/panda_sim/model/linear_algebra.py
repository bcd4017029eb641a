"""Small dense solves for the 1 kHz paths (6x6, 7x7): LAPACK called directly.

``numpy.linalg.solve`` on a 7x7 system spends most of its ~7 us in Python-level checks; the
Cholesky routines of LAPACK, reached through scipy, do the same work in ~1-3 us. Only for
symmetric positive definite matrices (inertias, J J^T). :func:`solve_small` avoids LAPACK
altogether, for the loops where its worker threads cost more than the solve.
"""
import numpy as np
from scipy.linalg import lapack

try:  # numpy.linalg's own LAPACK gufuncs and error handling (numpy 1.x)
    from numpy.linalg import _umath_linalg
    from numpy.linalg.linalg import _raise_linalgerror_singular, get_linalg_error_extobj
    _SINGULAR = get_linalg_error_extobj(_raise_linalgerror_singular)
except ImportError:  # another numpy: numpy.linalg itself
    _umath_linalg = None


def solve_dense(a, b):
    """``numpy.linalg.solve(a, b)`` for a float64 ``a`` (n x n) and ``b`` (n x k): the same
    LAPACK call (so the same result, ``LinAlgError`` when singular) without numpy.linalg's
    Python-level checks and conversions, which cost more than a 7x7 solve."""
    if _umath_linalg is None:
        return np.linalg.solve(a, b)
    return _umath_linalg.solve(a, b, signature="dd->d", extobj=_SINGULAR)


def inv_dense(a):
    """``numpy.linalg.inv(a)`` for a float64 ``a`` (n x n), as :func:`solve_dense`."""
    if _umath_linalg is None:
        return np.linalg.inv(a)
    return _umath_linalg.inv(a, signature="d->d", extobj=_SINGULAR)


def solve_spd(a, b):
    """``a^-1 b`` for a symmetric positive definite ``a``; None if ``a`` is not."""
    _, x, info = lapack.dposv(a, b)
    return x if info == 0 else None


def is_positive_definite(a):
    """Whether the symmetric matrix ``a`` is positive definite (a Cholesky factorisation)."""
    return lapack.dpotrf(a)[1] == 0

def solve_small(A, B):
    """``A X = B`` for a small square ``A`` by Gauss-Jordan elimination with partial pivoting.

    Plain numpy element-wise operations, no LAPACK: Debian's OpenBLAS (pthreads) keeps a worker
    thread spinning after each LAPACK call, which at 100 Hz costs about half a CPU core.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    M = np.hstack([A, np.asarray(B, dtype=float).reshape(n, -1)])
    for k in range(n):
        p = k + int(np.argmax(np.abs(M[k:, k])))
        if M[p, k] == 0.0:
            raise ValueError("singular matrix")
        if p != k:
            M[[k, p]] = M[[p, k]]
        M[k] = M[k] / M[k, k]
        col = M[:, k].copy()
        col[k] = 0.0
        M -= col[:, None] * M[k][None, :]
    return M[:, n:]
