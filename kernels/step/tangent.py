"""Tangent vectors of the HHT step: their start, their renormalisation (numerics §9).

The monolithic step is a map Φ of z = (u, v, a, x, ẋ, ẍ, fc); everything in it is linear in
z but the contact force, whose derivative on the branch the step took is 1/(q + 1/κ) in
contact and 0 when free. ``single_run.advance`` carries k tangent vectors through DΦ (the same step
with the drive removed and ``hht.tangent_contact``); here they are started and, every
drive period, orthonormalised by modified Gram–Schmidt in the norm
|δz|² = Σ δu_i² + (δv_i/ω_ref)² + δx² + (δẋ/ω_ref)², the logs of the norms summed. The k
largest Lyapunov exponents are those sums over the window divided by its length in time.

Runs of whole steps (numerics §13): with elastic stops and no rail friction a whole step's
derivative is one constant matrix A on each side, free or in contact (``hht.tangent_contact``
reads p's side alone, the drive is not in it), so a run of L such steps is A^L. Given A's
binary powers (:func:`step_powers`, once per map), ``single_run.advance`` counts the steps of
a run (:func:`defer_step`) and applies them at its end as at most log₂L products
(:func:`apply_run`) instead of L steps of every vector: the Jacobian of a period costs a few
matrix products and the split steps' tangents, not 3M + 4 times the period's steps.
"""

import math

import numpy as np

from kernels.containers import LAMBDA1_SQUARED, Tangents
from kernels.jit import njit
from kernels.step.hht import beyond_a_stop, tangent_step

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
        1.0 / reference_frequency(a2), no_powers(), np.zeros(2, dtype=np.int64),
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
        no_powers(), np.zeros(2, dtype=np.int64),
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


@njit(nogil=True, cache=True)
def no_powers():
    """No step powers: every step goes through hht.tangent_step (``Tangents.powers``)."""
    return np.zeros((0, 0, 0, 0))


@njit(nogil=True, cache=True)
def step_powers(k, factors, M, bits):
    """(2, bits, D, D): A, A², …, A^(2^(bits−1)) of one whole step's derivative, free (0) and
    in contact (1), for the run's constants ``k``, ``factors`` (module docstring): the
    identity's columns through :func:`hht.tangent_step` on a gap p on that side, then
    squared. Elastic stops and no rail friction only (``advance`` takes them only then)."""
    D = 3 * M + N_SLIDER
    powers = np.empty((2, max(bits, 1), D, D))
    zt, rt = np.empty(M), np.empty(M)
    inside = k.g2 + abs(k.g2) + 1.0  # beyond the stop at g2, even a huge one
    if not beyond_a_stop(inside, k.g1, k.g2):  # no stop at g2: beyond the one at −g1
        inside = -k.g1 - abs(k.g1) - 1.0
    for side in range(2):
        t = identity_tangents(M, 1)
        p = inside if side else 0.5 * (k.g2 - k.g1)
        for j in range(D):
            tangent_step(k, factors, t, j, (p, 0.0, 0.0, 0.0), zt, rt)
        powers[side, 0] = jacobian(t)
        for b in range(1, powers.shape[1]):
            powers[side, b] = np.dot(powers[side, b - 1], powers[side, b - 1])
    return powers


@njit(nogil=True, cache=True, inline="always")
def defer_step(t, contact):
    """Count one whole step, free or in ``contact``, onto the run of ``t`` (module
    docstring), applying the run before it where this step's side differs."""
    side = 1 if contact else 0
    if t.run[0] > 0 and t.run[1] != side:
        apply_run(t)
    t.run[1] = side
    t.run[0] += 1


@njit(nogil=True, cache=True)
def apply_run(t):
    """The deferred run of L steps onto the vectors: A^L as the product of A's binary
    powers (:func:`step_powers`) that make up L, the top power repeated past its range."""
    L = t.run[0]
    if L == 0:
        return
    t.run[0] = 0
    P = t.powers[t.run[1]]
    V = jacobian(t)
    W = np.empty_like(V)
    top = P.shape[0] - 1
    while L >= 2 << top:  # longer than the powers reach (not with bits of the run's steps)
        np.dot(P[top], V, W)
        V, W = W, V
        L -= 1 << top
    b = 0
    while L > 0:
        if L & 1:
            np.dot(P[b], V, W)
            V, W = W, V
        L >>= 1
        b += 1
    set_vectors(t, V)


@njit(nogil=True, cache=True)
def set_vectors(t, V):
    """The vectors of ``t`` from the columns of V (the inverse of :func:`jacobian`)."""
    D, _, M = t.beam.shape
    for j in range(D):
        for c in range(3):
            for i in range(M):
                t.beam[j, c, i] = V[c * M + i, j]
        for c in range(N_SLIDER):
            t.slider[j, c] = V[3 * M + c, j]
