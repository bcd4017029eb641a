"""The small dense solves: the same answers as numpy.linalg, a singular or indefinite matrix
named as such."""
import numpy as np
import pytest

from panda_sim.model.linear_algebra import (inv_dense, is_positive_definite, solve_dense,
                                            solve_small, solve_spd)


def _spd(n, seed):
    a = np.random.default_rng(seed).standard_normal((n, n))
    return a @ a.T + n * np.eye(n)


@pytest.mark.parametrize("n", [6, 7])
def test_the_solves_equal_numpys(n):
    a, b = _spd(n, n), np.random.default_rng(1).standard_normal((n, 3))
    np.testing.assert_allclose(solve_dense(a, b), np.linalg.solve(a, b), atol=1e-12)
    np.testing.assert_allclose(inv_dense(a), np.linalg.inv(a), atol=1e-12)
    np.testing.assert_allclose(solve_spd(a, b), np.linalg.solve(a, b), atol=1e-12)
    np.testing.assert_allclose(solve_small(a, b), np.linalg.solve(a, b), atol=1e-12)


def test_solve_small_pivots_and_takes_a_vector():
    a = np.array([[0.0, 2.0], [3.0, 1.0]])   # a zero first pivot: needs the row swap
    x = solve_small(a, [4.0, 5.0])
    np.testing.assert_allclose(a @ x[:, 0], [4.0, 5.0])
    assert x.shape == (2, 1)


def test_a_singular_matrix_is_refused():
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    with pytest.raises(np.linalg.LinAlgError):
        solve_dense(singular, np.eye(2))
    with pytest.raises(np.linalg.LinAlgError):
        inv_dense(singular)
    with pytest.raises(ValueError, match="singular"):
        solve_small(np.zeros((3, 3)), np.eye(3))


def test_positive_definiteness_is_the_cholesky_test():
    assert is_positive_definite(_spd(7, 0))
    indefinite = np.diag([1.0, -1.0, 2.0])
    assert not is_positive_definite(indefinite)
    assert solve_spd(indefinite, np.eye(3)) is None
