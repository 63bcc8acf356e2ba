"""Tangent vectors of the HHT step: their start, their renormalisation (numerics §9).

The monolithic step is a map Φ of z = (u, v, a, x, ẋ, ẍ, fc); everything in it is linear in
z but the contact force, whose derivative on the branch the step took is 1/(q + 1/κ) in
contact and 0 when free. ``single_run.advance`` carries k tangent vectors through DΦ (the same step
with the drive removed and ``hht.tangent_contact``); here they are started and, every
drive period, orthonormalised by modified Gram–Schmidt in the norm
|δz|² = Σ δu_i² + (δv_i/ω_ref)² + δx² + (δẋ/ω_ref)², the logs of the norms summed. The k
largest Lyapunov exponents are those sums over the window divided by its length in time.
"""

import math

import numpy as np

from kernels.containers import LAMBDA1_SQUARED, Tangents
from kernels.jit import njit

N_SLIDER = 4  # δx, δẋ, δẍ, δfc


@njit(nogil=True, cache=True)
def reference_frequency(a2):
    """ω_ref = λ₁²√a², the continuum beam's first frequency: the norm's velocity scale."""
    return LAMBDA1_SQUARED * math.sqrt(a2)


@njit(nogil=True, cache=True)
def new_tangents(k, M, every, rows, a2):
    """k tangent vectors for an M-node beam, renormalised every ``every`` steps, with room
    for ``rows`` history rows; started on fixed, generic directions, orthonormal."""
    beam = np.empty((k, 3, M))
    slider = np.empty((k, N_SLIDER))
    for j in range(k):
        # generic (not aligned with any mode), the same on every run
        for c in range(3):
            for i in range(M):
                beam[j, c, i] = math.sin(1.0 + 0.7 * i + 1.3 * c + 2.9 * j)
        for c in range(N_SLIDER):
            slider[j, c] = math.cos(0.5 + 1.1 * c + 2.3 * j)
    t = Tangents(
        beam, slider, every, np.full(1, every, dtype=np.int64), np.zeros(k),
        np.zeros(1, dtype=np.int64), np.zeros((rows, k)), np.zeros(1, dtype=np.int64),
        1.0 / reference_frequency(a2),
    )  # fmt: skip
    gram_schmidt(t, np.empty(k))
    return t


@njit(nogil=True, cache=True)
def no_tangents(M):
    """No tangent vectors (single_run.advance carries none)."""
    return new_tangents(0, M, 1, 0, 1.0)


@njit(nogil=True, cache=True)
def _dot(t, a, b):
    """⟨δz_a, δz_b⟩ in the norm of the module docstring."""
    w = t.v_scale * t.v_scale
    u, s = t.beam, t.slider
    total = 0.0
    for i in range(u.shape[2]):
        total += u[a, 0, i] * u[b, 0, i] + w * u[a, 1, i] * u[b, 1, i]
    return total + s[a, 0] * s[b, 0] + w * s[a, 1] * s[b, 1]


@njit(nogil=True, cache=True)
def _axpy(t, factor, a, b):
    """δz_b ← δz_b − factor·δz_a, every component."""
    u, s = t.beam, t.slider
    for c in range(3):
        for i in range(u.shape[2]):
            u[b, c, i] -= factor * u[a, c, i]
    for c in range(N_SLIDER):
        s[b, c] -= factor * s[a, c]


@njit(nogil=True, cache=True)
def _scale(t, factor, a):
    u, s = t.beam, t.slider
    for c in range(3):
        for i in range(u.shape[2]):
            u[a, c, i] *= factor
    for c in range(N_SLIDER):
        s[a, c] *= factor


@njit(nogil=True, cache=True)
def gram_schmidt(t, norms):
    """Orthonormalise the vectors in place (modified Gram–Schmidt, in order); ``norms[j]``
    gets vector j's norm after its projections were removed (the R of a QR)."""
    k = t.beam.shape[0]
    for j in range(k):
        for i in range(j):
            _axpy(t, _dot(t, i, j), i, j)
        norm = math.sqrt(_dot(t, j, j))
        norms[j] = norm
        if norm > 0.0:
            _scale(t, 1.0 / norm, j)


@njit(nogil=True, cache=True)
def renormalise(t, norms):
    """One renormalisation: Gram–Schmidt, and while counting, the logs of the norms added to
    the sums (and the sums kept as a history row)."""
    gram_schmidt(t, norms)
    if t.counting[0]:
        for j in range(norms.shape[0]):
            t.sums[j] += math.log(norms[j]) if norms[j] > 0.0 else -np.inf
        row = t.written[0]
        if row < t.history.shape[0]:
            t.history[row, :] = t.sums
            t.written[0] = row + 1


@njit(nogil=True, cache=True)
def identity_tangents(M, n_steps):
    """The 3M + 4 columns of the identity as tangent vectors, not renormalised for
    ``n_steps`` steps: advanced over n periods they are the Jacobian of the n-period
    stroboscopic map (numerics §9, Floquet multipliers)."""
    D = 3 * M + N_SLIDER
    beam = np.zeros((D, 3, M))
    slider = np.zeros((D, N_SLIDER))
    for j in range(D):
        if j < 3 * M:
            beam[j, j // M, j % M] = 1.0
        else:
            slider[j, j - 3 * M] = 1.0
    return Tangents(
        beam, slider, n_steps + 1, np.full(1, n_steps + 1, dtype=np.int64), np.zeros(D),
        np.zeros(1, dtype=np.int64), np.zeros((0, D)), np.zeros(1, dtype=np.int64), 1.0,
    )  # fmt: skip


@njit(nogil=True, cache=True)
def jacobian(t):
    """The tangent vectors as the columns of a (3M + 4)-square matrix: u, v, a, then
    x, ẋ, ẍ, fc."""
    D, _, M = t.beam.shape
    J = np.empty((3 * M + N_SLIDER, D))
    for j in range(D):
        for c in range(3):
            for i in range(M):
                J[c * M + i, j] = t.beam[j, c, i]
        for c in range(N_SLIDER):
            J[3 * M + c, j] = t.slider[j, c]
    return J
