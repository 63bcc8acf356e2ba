"""The banded operator ℍ of NOTES §2 and a pivot-free banded LU for the HHT matrix of NOTES §4.

Band storage follows LAPACK / ``scipy.linalg.solve_banded`` with two sub- and two
super-diagonals: ``ab[2 + i - j, j] = A[i, j]``. Everything here is setup work except
:func:`h_matvec` and :func:`lu_solve`, which run at every time step.
"""

import numpy as np
from numba import njit

BANDWIDTH = 2  # ℍ is pentadiagonal: two sub- and two super-diagonals


@njit(nogil=True, cache=True)
def h_band(M: int) -> np.ndarray:
    """ℍ·h⁴ in band storage, shape (5, M), for M unknowns u_0 … u_{M-1} (NOTES §2).

    Row 0 (free end, zero moment and shear eliminated by two ghost points): (−2, 4, −2);
    row 1: (2, −5, 4, −1); interior: (−1, 4, −6, 4, −1); row M−2 has its u_M = clamp
    column moved to the forcing; last row (…, −1, 4, −7) from the ghost u_{M+1} = u_{M−1}.
    """
    ab = np.zeros((5, M))
    for i in range(M):
        for off, val in ((-2, -1.0), (-1, 4.0), (0, -6.0), (1, 4.0), (2, -1.0)):
            j = i + off
            if 0 <= j < M:
                ab[2 + i - j, j] = val
    # free end, rows 0 and 1 (seed (3.3)-(3.4))
    ab[2, 0] = -2.0
    ab[1, 1] = 4.0
    ab[0, 2] = -2.0
    ab[3, 0] = 2.0
    ab[2, 1] = -5.0
    # clamp, last row: ghost u_{M+1} = u_{M-1} adds −1 to the diagonal
    ab[2, M - 1] = -7.0
    return ab


@njit(nogil=True, cache=True, inline="always")
def h_matvec(z: np.ndarray, scale: float, out: np.ndarray) -> None:
    """out = scale·h⁴·ℍ z with the stencil rows of :func:`h_band` written out (hot path)."""
    M = z.shape[0]
    out[0] = scale * (-2.0 * z[0] + 4.0 * z[1] - 2.0 * z[2])
    out[1] = scale * (2.0 * z[0] - 5.0 * z[1] + 4.0 * z[2] - z[3])
    for i in range(2, M - 2):
        out[i] = scale * (-z[i - 2] + 4.0 * z[i - 1] - 6.0 * z[i] + 4.0 * z[i + 1] - z[i + 2])
    # row M−2: its u_M (clamp) column is carried by the support forcing (NOTES §3)
    out[M - 2] = scale * (-z[M - 4] + 4.0 * z[M - 3] - 6.0 * z[M - 2] + 4.0 * z[M - 1])
    out[M - 1] = scale * (-z[M - 3] + 4.0 * z[M - 2] - 7.0 * z[M - 1])


@njit(nogil=True, cache=True)
def band_matvec(ab: np.ndarray, x: np.ndarray) -> np.ndarray:
    """y = A x for A in (5, n) band storage (setup and tests; the hot path uses h_matvec)."""
    n = x.shape[0]
    y = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for j in range(max(0, i - BANDWIDTH), min(n, i + BANDWIDTH + 1)):
            acc += ab[2 + i - j, j] * x[j]
        y[i] = acc
    return y


@njit(nogil=True, cache=True)
def lu_factor(ab: np.ndarray) -> np.ndarray:
    """Doolittle LU of a (5, n) band matrix without pivoting.

    Safe for S = I − c·ℍ with c > 0 because W·S is symmetric positive definite
    (NOTES §4). Returns ``lu`` of shape (5, n), laid out for :func:`lu_solve`:
    ``lu[0, i]``, ``lu[1, i]``: the multipliers of y_{i−2}, y_{i−1} in the forward sweep;
    ``lu[2, i]`` = 1/U_ii; ``lu[3, i]``, ``lu[4, i]`` = U_{i,i+1}/U_ii, U_{i,i+2}/U_ii, so
    the back sweep needs no division.
    """
    n = ab.shape[1]
    a = ab.copy()
    lu = np.zeros((5, n))
    for k in range(n):
        piv = a[2, k]
        for i in range(k + 1, min(n, k + BANDWIDTH + 1)):
            mult = a[2 + i - k, k] / piv
            lu[2 - (i - k), i] = mult  # row 1 for i = k+1, row 0 for i = k+2
            for j in range(k, min(n, k + BANDWIDTH + 1)):
                a[2 + i - j, j] -= mult * a[2 + k - j, j]
    for i in range(n):
        inv = 1.0 / a[2, i]
        lu[2, i] = inv
        lu[3, i] = a[1, i + 1] * inv if i + 1 < n else 0.0
        lu[4, i] = a[0, i + 2] * inv if i + 2 < n else 0.0
    return lu


@njit(nogil=True, cache=True, inline="always")
def lu_solve(lu: np.ndarray, r: np.ndarray, x: np.ndarray) -> None:
    """Solve A x = r with the factors of :func:`lu_factor`; r is overwritten (hot path)."""
    n = r.shape[0]
    # forward: L y = r, L unit lower with two sub-diagonals
    # Each row subtracts its far neighbour first: the chain from the nearest row is then one
    # multiply and one subtract long (the solve is latency-bound, NOTES §4's hot path).
    r[1] -= lu[1, 1] * r[0]
    for i in range(2, n):
        r[i] = (r[i] - lu[0, i] * r[i - 2]) - lu[1, i] * r[i - 1]
    # back: U x = y, rows pre-scaled by 1/U_ii
    x[n - 1] = r[n - 1] * lu[2, n - 1]
    x[n - 2] = r[n - 2] * lu[2, n - 2] - lu[3, n - 2] * x[n - 1]
    for i in range(n - 3, -1, -1):
        x[i] = (r[i] * lu[2, i] - lu[4, i] * x[i + 2]) - lu[3, i] * x[i + 1]


@njit(nogil=True, cache=True)
def hht_matrix_band(M: int, c: float) -> np.ndarray:
    """S = I − c·(h⁴ℍ) in band storage.

    ``c`` multiplies the integer stencil of :func:`h_band`, so the HHT matrix of NOTES §4,
    S = I − (1+α)(βΔt²a² + γΔt·d̄)ℍ, needs c = (1+α)(βΔt²a² + γΔt·d̄)/h⁴.
    """
    ab = -c * h_band(M)
    ab[2, :] += 1.0
    return ab
