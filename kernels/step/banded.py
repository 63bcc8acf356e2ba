"""The banded operator ℍ (numerics §2) and a pivot-free banded UL for the HHT matrix (§4).

Band storage follows LAPACK / ``scipy.linalg.solve_banded`` with two sub- and two
super-diagonals: ``ab[2 + i - j, j] = A[i, j]``. Everything here is setup work except
:func:`h_matvec` and :func:`ul_solve`, which run at every time step. Their rows are the
small scalar functions ``row_*`` and ``sweep_row``/``back_row``, which the batched kernel
maps over its lanes (``kernels.lanes.vector.lanewise``): both kernels then do the same arithmetic
by construction."""

import numpy as np

from kernels.jit import njit

BANDWIDTH = 2  # ℍ is pentadiagonal: two sub- and two super-diagonals


@njit(nogil=True, cache=True)
def h_band(M: int) -> np.ndarray:
    """ℍ·h⁴ in band storage, shape (5, M), for M unknowns u_0 … u_{M-1} (numerics §2)
    (:func:`fill_h_band`)."""
    ab = np.empty((5, M))
    fill_h_band(ab)
    return ab


@njit(nogil=True, cache=True)
def fill_h_band(ab: np.ndarray) -> None:
    """ab (5, M) ← ℍ·h⁴ in band storage.

    Row 0 (free end, zero moment and shear eliminated by two ghost points): (−2, 4, −2);
    row 1: (2, −5, 4, −1); interior: (−1, 4, −6, 4, −1); row M−2 has its u_M = clamp
    column moved to the forcing; last row (…, −1, 4, −7) from the ghost u_{M+1} = u_{M−1}.
    """
    M = ab.shape[1]
    ab[:, :] = 0.0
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


# --- the rows of h⁴ℍz (h_band): free end, interior, clamp ---------------------------------
@njit(nogil=True, cache=True, inline="always")
def row_free0(z0, z1, z2):
    """Row 0: zero moment and shear at the free end (seed (3.3)-(3.4))."""
    return -2.0 * z0 + 4.0 * z1 - 2.0 * z2


@njit(nogil=True, cache=True, inline="always")
def row_free1(z0, z1, z2, z3):
    """Row 1 (ghost point of the free end eliminated)."""
    return 2.0 * z0 - 5.0 * z1 + 4.0 * z2 - z3


@njit(nogil=True, cache=True, inline="always")
def row_interior(z0, z1, z2, z3, z4):
    """Rows 2 … M−3: the fourth difference of z_{i−2} … z_{i+2}."""
    return -z0 + 4.0 * z1 - 6.0 * z2 + 4.0 * z3 - z4


@njit(nogil=True, cache=True, inline="always")
def row_clamp(z0, z1, z2, z3):
    """Row M−2 of z_{M−4} … z_{M−1}: its u_M = φ column is in the forcing (numerics §3)."""
    return -z0 + 4.0 * z1 - 6.0 * z2 + 4.0 * z3


@njit(nogil=True, cache=True, inline="always")
def row_last(z0, z1, z2):
    """Row M−1 of z_{M−3} … z_{M−1}: the ghost u_{M+1} = u_{M−1} adds −1 to the diagonal."""
    return -z0 + 4.0 * z1 - 7.0 * z2


@njit(nogil=True, cache=True, inline="always")
def h_matvec(z: np.ndarray, scale: float, out: np.ndarray) -> None:
    """out = scale·h⁴·ℍ z with the stencil rows of :func:`h_band` written out (hot path)."""
    M = z.shape[0]
    out[0] = scale * row_free0(z[0], z[1], z[2])
    out[1] = scale * row_free1(z[0], z[1], z[2], z[3])
    for i in range(2, M - 2):
        out[i] = scale * row_interior(z[i - 2], z[i - 1], z[i], z[i + 1], z[i + 2])
    out[M - 2] = scale * row_clamp(z[M - 4], z[M - 3], z[M - 2], z[M - 1])
    out[M - 1] = scale * row_last(z[M - 3], z[M - 2], z[M - 1])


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
    """Doolittle LU of a (5, n) band matrix without pivoting (:func:`lu_factor_into`)."""
    lu = np.empty_like(ab)
    lu_factor_into(ab.copy(), lu)
    return lu


@njit(nogil=True, cache=True)
def lu_factor_into(a: np.ndarray, lu: np.ndarray) -> None:
    """Doolittle LU of the (5, n) band matrix ``a`` without pivoting, into ``lu``; ``a`` is
    overwritten (no allocation: the split step of ``kernels.step.events`` factors here).

    Safe for S = I − c·ℍ with c > 0 because W·S is symmetric positive definite
    (numerics §4). ``lu[0, i]``, ``lu[1, i]``: the multipliers of y_{i−2}, y_{i−1} in the
    forward sweep; ``lu[2, i]`` = 1/U_ii; ``lu[3, i]``, ``lu[4, i]`` = U_{i,i+1}/U_ii,
    U_{i,i+2}/U_ii, so the back sweep needs no division. The kernels use it through
    :func:`ul_factor`.
    """
    n = a.shape[1]
    lu[:, :] = 0.0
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


@njit(nogil=True, cache=True)
def ul_factor(ab: np.ndarray) -> np.ndarray:
    """S = U·L (U unit upper, L lower, both with two off-diagonals), without pivoting
    (:func:`ul_factor_into`)."""
    f = np.empty_like(ab)
    ul_factor_into(ab, f, np.empty_like(ab), np.empty_like(ab))
    return f


@njit(nogil=True, cache=True)
def ul_factor_into(ab: np.ndarray, f: np.ndarray, a: np.ndarray, lu: np.ndarray) -> None:
    """The UL factors of the band matrix ``ab`` into ``f``; ``a`` and ``lu``: scratch (5, n).

    The LU of :func:`lu_factor` taken from the last row up: the Doolittle LU of the
    reversed matrix, its columns put back in node order. Safe for the same reason (W·S is
    symmetric positive definite, numerics §4, and so is its reversal). The point of the order
    is the solve: its second sweep runs from the tip (node 0) to the clamp, so the tip's
    acceleration, which the contact needs, comes first and the rest of the step can follow
    the sweep row by row. ``f`` is for :func:`ul_solve`: ``f[0, i]``, ``f[1, i]``:
    multipliers of y_{i+2}, y_{i+1} in the first sweep; ``f[2, i]`` = 1/L_ii;
    ``f[3, i]``, ``f[4, i]`` = L_{i,i−1}/L_ii, L_{i,i−2}/L_ii.
    """
    rows, n = ab.shape
    for r in range(rows):
        for j in range(n):
            a[r, j] = ab[rows - 1 - r, n - 1 - j]
    lu_factor_into(a, lu)
    for r in range(rows):
        for j in range(n):
            f[r, j] = lu[r, n - 1 - j]


@njit(nogil=True, cache=True, inline="always")
def sweep_row(r, f_far, y_far, f_near, y_near):
    """One row of the first sweep: the far neighbour first, so the chain from the near one
    is one multiply and one subtract long (the solve is latency-bound)."""
    return (r - f_far * y_far) - f_near * y_near


@njit(nogil=True, cache=True, inline="always")
def sweep_row_end(r, f_near, y_near):
    """Row n−2 of the first sweep (row n−1 is y = r)."""
    return r - f_near * y_near


@njit(nogil=True, cache=True, inline="always")
def back_row(y, inv, f_far, x_far, f_near, x_near):
    """One row of the second sweep, with the row pre-scaled by 1/L_ii (no division)."""
    return (y * inv - f_far * x_far) - f_near * x_near


@njit(nogil=True, cache=True, inline="always")
def back_row_tip(y, inv):
    """Row 0 of the second sweep."""
    return y * inv


@njit(nogil=True, cache=True, inline="always")
def back_row_next(y, inv, f_near, x_near):
    """Row 1 of the second sweep."""
    return y * inv - f_near * x_near


@njit(nogil=True, cache=True, inline="always")
def ul_solve(f: np.ndarray, r: np.ndarray, x: np.ndarray) -> None:
    """Solve A x = r with the factors of :func:`ul_factor`; r is overwritten (hot path)."""
    n = r.shape[0]
    # first sweep, clamp to tip: U y = r
    r[n - 2] = sweep_row_end(r[n - 2], f[1, n - 2], r[n - 1])
    for i in range(n - 3, -1, -1):
        r[i] = sweep_row(r[i], f[0, i], r[i + 2], f[1, i], r[i + 1])
    # second sweep, tip to clamp: L x = y
    x[0] = back_row_tip(r[0], f[2, 0])
    x[1] = back_row_next(r[1], f[2, 1], f[3, 1], x[0])
    for i in range(2, n):
        x[i] = back_row(r[i], f[2, i], f[4, i], x[i - 2], f[3, i], x[i - 1])


@njit(nogil=True, cache=True, inline="always")
def _eliminate_row(k, c, H, f, d, l1, d1, u1, l11):
    """Row k (≥ 2) of :func:`factor_hht_pair`'s elimination of S = I − c·H (H = h⁴ℍ in band
    storage, ab[2 + i − j, j] = H[i, j]). Row k is final: its pivot ``d`` and its entry
    S[k, k−1] ``l1`` (S[k, k−2] is untouched by the rows below); ``d1``, ``u1``, ``l11``:
    row k−1's S[k−1, k−1], S[k−1, k], S[k−1, k−2] so far. Writes row k's factors and the
    multipliers of rows k−1, k−2 into ``f``; returns the same five for row k−1."""
    inv = 1.0 / d
    f[2, k] = inv
    f[3, k] = l1 * inv
    l2 = -c * H[4, k - 2]  # S[k, k−2]
    f[4, k] = l2 * inv
    mult = u1 * inv
    f[1, k - 1] = mult
    d1 -= mult * l1
    l11 -= mult * l2
    mult = (-c * H[0, k]) * inv  # S[k−2, k] / pivot
    f[0, k - 2] = mult
    u2 = (-c * H[1, k - 1]) - mult * l1  # S[k−2, k−1]
    d2 = (-c * H[2, k - 2] + 1.0) - mult * l2
    l21 = -c * H[3, k - 3] if k >= 3 else 0.0  # S[k−2, k−3]
    return d1, l11, d2, u2, l21


@njit(nogil=True, cache=True, inline="always")
def _first_rows(c, H, f, n):
    """:func:`_eliminate_row`'s carry at the last row, k = n − 1: S's own entries."""
    f[0, n - 1] = f[0, n - 2] = f[1, n - 1] = 0.0
    f[3, 0] = f[4, 0] = f[4, 1] = 0.0
    d = -c * H[2, n - 1] + 1.0
    l1 = -c * H[3, n - 2]
    d1 = -c * H[2, n - 2] + 1.0
    u1 = -c * H[1, n - 1]
    l11 = -c * H[3, n - 3]
    return d, l1, d1, u1, l11


@njit(nogil=True, cache=True, inline="always")
def _last_rows(f, d, l1, d1, u1):
    """Rows 1 and 0 of :func:`factor_hht_pair`'s elimination."""
    inv = 1.0 / d
    f[2, 1] = inv
    f[3, 1] = l1 * inv
    mult = u1 * inv
    f[1, 0] = mult
    f[2, 0] = 1.0 / (d1 - mult * l1)


@njit(nogil=True, cache=True)
def factor_hht_pair(c1, c2, H, f1, f2):
    """The UL factors of S = I − c·(h⁴ℍ) (:func:`fill_hht_band`) for c = ``c1`` into
    ``f1`` and c = ``c2`` into ``f2``, as :func:`ul_factor_into` gives them (to rounding);
    ``H``: h⁴ℍ in band storage (:func:`h_band`), n ≥ 4.

    The same pivot-free elimination, written for the pentadiagonal band in node order,
    from the clamp up, with S's entries made on the fly from H and the two rows in play
    carried in registers: one reciprocal per pivot, no copies. The split step of
    ``kernels.step.events`` needs both parts' factors at every contact event; each elimination
    is one chain of dependent divisions, and the two chains side by side take about the
    time of one. Safe without pivoting for the reason given there (W·S symmetric positive
    definite)."""
    n = H.shape[1]
    a = _first_rows(c1, H, f1, n)
    b = _first_rows(c2, H, f2, n)
    for k in range(n - 1, 1, -1):
        a = _eliminate_row(k, c1, H, f1, a[0], a[1], a[2], a[3], a[4])
        b = _eliminate_row(k, c2, H, f2, b[0], b[1], b[2], b[3], b[4])
    _last_rows(f1, a[0], a[1], a[2], a[3])
    _last_rows(f2, b[0], b[1], b[2], b[3])


@njit(nogil=True, cache=True)
def tip_response_pair(f1, f2, w1, w2):
    """w = S⁻¹e₀ for both factors of :func:`factor_hht_pair` (``f1`` into ``w1``, ``f2``
    into ``w2``): :func:`ul_solve` of e₀, whose first sweep leaves e₀ as it is, so only the
    second remains, the two side by side."""
    n = f1.shape[1]
    w1[0] = back_row_tip(1.0, f1[2, 0])
    w2[0] = back_row_tip(1.0, f2[2, 0])
    w1[1] = back_row_next(0.0, f1[2, 1], f1[3, 1], w1[0])
    w2[1] = back_row_next(0.0, f2[2, 1], f2[3, 1], w2[0])
    for i in range(2, n):
        w1[i] = back_row(0.0, f1[2, i], f1[4, i], w1[i - 2], f1[3, i], w1[i - 1])
        w2[i] = back_row(0.0, f2[2, i], f2[4, i], w2[i - 2], f2[3, i], w2[i - 1])


@njit(nogil=True, cache=True)
def hht_matrix_band(M: int, c: float) -> np.ndarray:
    """S = I − c·(h⁴ℍ) in band storage (:func:`fill_hht_band`)."""
    ab = np.empty((5, M))
    fill_hht_band(c, ab)
    return ab


@njit(nogil=True, cache=True)
def fill_hht_band(c: float, ab: np.ndarray) -> None:
    """ab (5, M) ← S = I − c·(h⁴ℍ) in band storage.

    ``c`` multiplies the integer stencil of :func:`h_band`, so the HHT matrix of numerics §4,
    S = I − (1+α)(βΔt²a² + γΔt·d̄)ℍ, needs c = (1+α)(βΔt²a² + γΔt·d̄)/h⁴.
    """
    fill_h_band(ab)
    for r in range(ab.shape[0]):
        for j in range(ab.shape[1]):
            ab[r, j] = -c * ab[r, j]
    for j in range(ab.shape[1]):
        ab[2, j] += 1.0
