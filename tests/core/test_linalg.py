"""Stacked LAPACK inverses and solves (engine/core/linalg.py) against numpy."""
import numpy as np
import pytest

from engine.core.linalg import stacked_inv, stacked_solve


@pytest.mark.parametrize("shape", [(5, 7, 7), (2, 3, 4, 4), (70, 70)])
def test_stacked_inverse_and_solve_equal_numpy(shape):
    rng = np.random.default_rng(1)
    a = rng.normal(size=shape) + 3.0 * np.eye(shape[-1])
    np.testing.assert_allclose(stacked_inv(a), np.linalg.inv(a), rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(stacked_inv(a) @ a, np.broadcast_to(np.eye(shape[-1]), shape), atol=1e-12)
    if len(shape) >= 3:
        b = rng.normal(size=shape[:-1] + (3,))
        np.testing.assert_allclose(stacked_solve(a, b), np.linalg.solve(a, b), rtol=1e-10, atol=1e-13)


def test_singular_matrices_raise_like_numpy():
    a = np.zeros((2, 3, 3))
    a[0] = np.eye(3)
    with pytest.raises(np.linalg.LinAlgError):
        stacked_inv(a)
    with pytest.raises(np.linalg.LinAlgError):
        stacked_solve(a, np.ones((2, 3, 1)))


def test_complex_stacks_go_to_numpy():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(3, 4, 4)) + 1j * rng.normal(size=(3, 4, 4)) + 4 * np.eye(4)
    np.testing.assert_allclose(stacked_inv(a) @ a, np.broadcast_to(np.eye(4), a.shape), atol=1e-12)
