"""ℍ, its stencil matvec and the banded LU against dense NumPy and scipy (style §7)."""

import numpy as np
import pytest
import scipy.linalg

from kernels.step import banded
from tests.conftest import dense_H


@pytest.mark.parametrize("M", [5, 6, 7, 25, 60])
def test_band_storage_is_the_notes_matrix(M):
    h4 = (1.0 / M) ** 4
    ab = banded.h_band(M)
    dense = np.zeros((M, M))
    for i in range(M):
        for j in range(max(0, i - 2), min(M, i + 3)):
            dense[i, j] = ab[2 + i - j, j]
    np.testing.assert_array_equal(dense, dense_H(M) * h4)


@pytest.mark.parametrize("M", [5, 6, 25, 60])
def test_stencil_matvec_matches_dense(M):
    rng = np.random.default_rng(M)
    z = rng.standard_normal(M)
    out = np.empty(M)
    banded.h_matvec(z, 2.5, out)
    h4 = (1.0 / M) ** 4
    np.testing.assert_allclose(out, 2.5 * h4 * dense_H(M) @ z, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(
        banded.band_matvec(banded.h_band(M), z), h4 * dense_H(M) @ z, rtol=1e-12, atol=1e-12
    )


@pytest.mark.parametrize("M,c", [(5, 0.3), (25, 1e-3), (25, 12.0), (100, 0.05)])
def test_ul_solve_matches_solve_banded(M, c):
    ab = banded.hht_matrix_band(M, c)
    rng = np.random.default_rng(7)
    rhs = rng.standard_normal(M)
    f = banded.ul_factor(ab)
    x = np.empty(M)
    banded.ul_solve(f, rhs.copy(), x)
    expected = scipy.linalg.solve_banded((2, 2), ab, rhs)
    np.testing.assert_allclose(x, expected, rtol=1e-11, atol=1e-13)
    S = np.eye(M) - c * dense_H(M) * (1.0 / M) ** 4
    np.testing.assert_allclose(S @ x, rhs, rtol=1e-10, atol=1e-10)


@pytest.mark.parametrize("M", [5, 25])
def test_ul_factors_are_a_lower_times_an_upper_triangle(M):
    """S = U·L: U unit upper from the first sweep's multipliers, L lower from the second's."""
    ab = banded.hht_matrix_band(M, 0.8)
    f = banded.ul_factor(ab)
    U = np.eye(M)
    L = np.zeros((M, M))
    for i in range(M):
        if i + 1 < M:
            U[i, i + 1] = f[1, i]
        if i + 2 < M:
            U[i, i + 2] = f[0, i]
        d = 1.0 / f[2, i]
        L[i, i] = d
        if i >= 1:
            L[i, i - 1] = f[3, i] * d
        if i >= 2:
            L[i, i - 2] = f[4, i] * d
    S = np.eye(M) - 0.8 * dense_H(M) * (1.0 / M) ** 4
    np.testing.assert_allclose(U @ L, S, rtol=0, atol=1e-12)


def test_weighted_H_is_symmetric_negative_definite():
    M = 25
    h = 1.0 / M
    W = np.diag(np.r_[0.5 * h, np.full(M - 1, h)])
    WH = W @ dense_H(M)
    np.testing.assert_allclose(WH, WH.T, rtol=0, atol=1e-9 * abs(WH).max())
    assert np.linalg.eigvalsh(0.5 * (WH + WH.T)).max() < 0


def test_python_bodies_agree_with_compiled():
    """The kernels' pure-Python bodies (style §8) give the compiled results."""
    M = 9
    ab = banded.hht_matrix_band(M, 0.7)
    f = banded.ul_factor(ab)
    np.testing.assert_allclose(banded.lu_factor.py_func(ab), banded.lu_factor(ab), rtol=1e-14)
    np.testing.assert_allclose(banded.ul_factor.py_func(ab), f, rtol=1e-14)
    rhs = np.linspace(-1.0, 2.0, M)
    x_jit, x_py = np.empty(M), np.empty(M)
    banded.ul_solve(f, rhs.copy(), x_jit)
    banded.ul_solve.py_func(f, rhs.copy(), x_py)
    np.testing.assert_allclose(x_py, x_jit, rtol=1e-14)
    out_jit, out_py = np.empty(M), np.empty(M)
    banded.h_matvec(rhs, 1.0, out_jit)
    banded.h_matvec.py_func(rhs, 1.0, out_py)
    np.testing.assert_array_equal(out_py, out_jit)
    np.testing.assert_array_equal(banded.h_band.py_func(M), banded.h_band(M))


@pytest.mark.parametrize("M", [4, 5, 6, 25, 60])
def test_split_steps_pair_of_factors_solves_both_matrices(M):
    """banded.factor_hht_pair (the split step's two parts, numerics §11) against
    scipy.linalg.solve_banded for both matrices, and its tip responses w = S⁻¹e₀."""
    c1, c2 = 3e-4 * M**4 / 25**4, 0.9
    f1, f2 = np.full((5, M), np.nan), np.full((5, M), np.nan)
    banded.factor_hht_pair(c1, c2, banded.h_band(M), f1, f2)
    w1, w2 = np.empty(M), np.empty(M)
    banded.tip_response_pair(f1, f2, w1, w2)
    rhs = np.random.default_rng(M).standard_normal(M)
    e0 = np.eye(M)[0]
    for c, f, w in ((c1, f1, w1), (c2, f2, w2)):
        assert np.all(np.isfinite(f))
        ab = banded.hht_matrix_band(M, c)
        x = np.empty(M)
        banded.ul_solve(f, rhs.copy(), x)
        np.testing.assert_allclose(x, scipy.linalg.solve_banded((2, 2), ab, rhs), rtol=1e-12)
        np.testing.assert_allclose(w, scipy.linalg.solve_banded((2, 2), ab, e0), rtol=1e-12)
        np.testing.assert_allclose(f, banded.ul_factor(ab), rtol=1e-13, atol=1e-300)
