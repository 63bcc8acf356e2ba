"""The n-period stroboscopic map Φⁿ of one point and what an orbit's verdict reads from it
(numerics §9–11, §13): the map and its tangent, the multipliers with the free slider's
neutral pair set apart, and the test functions of the bifurcations a branch can cross.

Φⁿ(z) is the map over n drive periods from drive phase 0 (numerics §10), z = (u, v, a,
x, ẋ, ẍ, fc), of the trapezoidal member of HHT (``ORBIT_ALPHA``) with every contact event
located inside its step, each part on its own branch (numerics §11, §13): continuous where
a crossing moves across a step's end and smooth between such moves. DΦⁿ is the 3M + 4
columns of the identity carried by that map's own derivative (``kernels.step.split``,
SPLIT_MAP), the crossing fraction's dependence on the state included; runs of whole steps on
one side go onto the vectors at once, as powers of that step's constant derivative
(``kernels.step.tangent``). A branch keeps its steps per period fixed (its Δt then follows
2π/ω smoothly): a step count that jumped with ω would make the map jump too.
"""

from __future__ import annotations

import contextlib
import logging
import math
import threading
from typing import NamedTuple

import numpy as np

from kernels import (
    COLUMN,
    PARAM,
    SPLIT_MAP,
    Numerics,
    Record,
    advance,
    identity_tangents,
    jacobian,
    new_stats,
    no_events,
    no_tangents,
    point_model,
    prepare,
    restart,
    status,
    step_powers,
)

# a multiplier whose imaginary part is below this (relative to its modulus) is real
REAL_TOL = 1e-7
# the orbit's map takes the trapezoidal member of the HHT family (numerics §13): with it a
# split step's part of length 0 is the identity and one of length Δt the whole step, so the
# map is continuous where a crossing moves across a step's end; with α < 0 the lag of the
# α-weighted forces makes it jump there and its derivative is off by O(α) at every event
ORBIT_ALPHA = 0.0
# the trapezoidal member (ORBIT_ALPHA) does not
# damp a stiff viscous mode as the ODE does: the fastest, rate ≈ d·ω_max², gets the multiplier
# exp(−4T/(d·ω_max²·Δt²)) over a period T instead of ≈ 0 (numerics §13); Δt is kept small
# enough that it stays below this, under any physical multiplier a verdict reads
STIFF_MULTIPLIER = 1e-3
# the cold compile of the orbit's kernel (the single-run loop with its tangents) on an idle
# 2-core machine (docs/performance.md): after a sweep's kernel, whose split step it shares,
# and into an empty cache
ORBIT_COMPILE = "about 40 s"
ORBIT_COMPILE_EMPTY = "about a minute and a half"

log = logging.getLogger("sweep")
_ANNOUNCE = threading.Lock()  # find_orbits' threads ask at once: one of them says it
_ANNOUNCED = False


class Evaluation(NamedTuple):
    """One run of Φⁿ from a state."""

    end: np.ndarray  # Φⁿ(z)
    jacobian: np.ndarray | None  # DΦⁿ(z), (3M + 4)-square, or None
    code: int  # the kernel's status
    impacts: float  # contact onsets over the n periods
    coupled: bool  # some step in contact: the slider moves with the beam (``multipliers``)
    samples: np.ndarray | None  # (rows, len(COLUMN)) every ``every`` steps, or None


class OrbitMap:
    """Φⁿ and DΦⁿ of one parameter row at a fixed step: ``steps`` steps a drive period of
    length ``numerics.dt`` each, over ``period`` periods."""

    def __init__(self, row: np.ndarray, numerics: Numerics, steps: int, period: int):
        numerics = numerics._replace(alpha=ORBIT_ALPHA)
        self.row, self.model, self.numerics = row, point_model(row), numerics
        self.steps, self.period = steps, period
        self.n_steps = period * steps
        # a, ẍ, fc follow from u, v, x, ẋ after a step (``_reduced``): elastic stops and no
        # rail friction (a damped stop's force jumps at onset, a sticking slider has a mode
        # of its own, numerics §14)
        self.consistent = self.model.c_s == 0.0 and self.model.F_r == 0.0
        self._powers = None  # A's binary powers (``_runs``), built on the first DΦⁿ

    def _runs(self, k, factors, tangents):
        """``tangents`` that take the whole steps of a run at once (numerics §13,
        ``kernels.step.tangent``): the binary powers of the free and the contact step's
        derivative, the same for every call of this map, built once; unchanged where a
        step's derivative depends on more than its side (a damped stop, the rail's friction)."""
        if not self.consistent:
            return tangents
        if self._powers is None:
            self._powers = step_powers(k, factors, self.numerics.M, self.n_steps.bit_length())
        return tangents._replace(powers=self._powers, run=np.zeros(2, dtype=np.int64))

    def __call__(self, z: np.ndarray, jacobian_too: bool = True, every: int = 0) -> Evaluation:
        announce_compile()
        M = self.numerics.M
        k, factors, state = prepare(self.model, self.numerics)
        if k.split:  # events inside the step, with the map's own tangent (numerics §13)
            k = k._replace(split=SPLIT_MAP)
        beam = (z[:M].copy(), z[M : 2 * M].copy(), z[2 * M : 3 * M].copy())
        state = restart(k, state, beam, (z[3 * M], z[3 * M + 1], z[3 * M + 2], z[3 * M + 3]))
        rows = self.n_steps // every if every else 0
        out = np.empty((rows, len(COLUMN)))
        record = Record(
            every if every else self.steps, out, np.empty((0, M + 1)), False, *no_events()
        )
        reduced = jacobian_too and self.consistent and self.n_steps > 1 and every in (0, 1)
        if not reduced:
            tangents = identity_tangents(M, self.n_steps) if jacobian_too else no_tangents(M)
            if jacobian_too:
                tangents = self._runs(k, factors, tangents)
            state, stats, code = advance(
                k, factors, state, self.n_steps, record, new_stats(), tangents
            )
            J = jacobian(tangents) if jacobian_too else None
        else:
            state, stats, code, J = self._reduced(k, factors, state, record)
        end = np.concatenate((state.u, state.v, state.a, [state.x, state.xd, state.xa, state.fc]))
        # a rail spring holds the slider to x = 0: no family of rest positions (numerics §14)
        coupled = bool(stats.contact_steps > 0) or self.model.k_r > 0.0
        return Evaluation(
            end, J, int(code), float(stats.impacts), coupled, record.samples if every else None
        )

    def _reduced(self, k, factors, state, record) -> tuple:
        """The run with DΦⁿ from 2M + 2 tangent vectors instead of 3M + 4 (numerics §13):
        after one step every tangent vector is consistent, its δa, δẍ, δfc fixed by its δu,
        δv, δx, δẋ (the trapezoidal step solves the equation of motion at its end), so the
        images Y of the 3M + 4 unit vectors after the first step are combinations of the
        2M + 2 images Y_s of the u, v, x, ẋ ones: Y = Y_s (P Y_s)⁻¹ P Y, P those
        components. Only Y_s is carried over the other n·steps − 1 steps, T = DΦ' Y_s, and
        DΦⁿ = T (P Y_s)⁻¹ P Y."""
        M = self.numerics.M
        first = identity_tangents(M, 1)
        once = record._replace(samples=record.samples[: min(record.samples.shape[0], 1)])
        state, stats, code = advance(k, factors, state, 1, once, new_stats(), first)
        keep = consistent_indices(M)
        Y = jacobian(first)
        if code in status.FATAL:  # no DΦⁿ, as below
            return state, stats, code, np.full(Y.shape, np.nan)
        rest = self.n_steps - 1
        carried = first._replace(
            beam=first.beam[keep].copy(),
            slider=first.slider[keep].copy(),
            every=rest + 1,
            countdown=np.full(1, rest + 1, dtype=np.int64),
            sums=np.zeros(keep.size),
            history=np.zeros((0, keep.size)),
        )
        carried = self._runs(k, factors, carried)
        later = record._replace(samples=record.samples[once.samples.shape[0] :])
        state, stats, code = advance(k, factors, state, rest, later, stats, carried)
        T = jacobian(carried)
        J = np.full(Y.shape, np.nan)  # a run that left float64: no DΦⁿ (``newton._finish``)
        if np.all(np.isfinite(Y)) and np.all(np.isfinite(T)):
            with contextlib.suppress(np.linalg.LinAlgError):
                J = T @ np.linalg.solve(Y[np.ix_(keep, keep)], Y[keep])
        return state, stats, code, J


def consistent_indices(M: int) -> np.ndarray:
    """The components of a state that fix the others after a step: u, v, x, ẋ."""
    return np.concatenate((np.arange(2 * M), [3 * M, 3 * M + 1]))


def announce_compile() -> None:
    """Say so, once, before the orbit's kernel compiles: where ``advance`` is neither loaded
    in this process nor in Numba's on-disk cache (``kernels.cached_signatures``; unsure,
    nothing is said)."""
    from kernels import advance, cached_signatures, split_step

    global _ANNOUNCED
    with _ANNOUNCE:
        if advance.signatures or _ANNOUNCED:
            return
        if cached_signatures(advance) == []:
            _ANNOUNCED = True
            shared = split_step.signatures or cached_signatures(split_step)
            log.warning(
                "compiling the orbit kernel (the single-run loop with its tangents) for this "
                "machine: once, %s on a 2-core machine; later runs load it from the disk "
                "cache",
                ORBIT_COMPILE if shared else ORBIT_COMPILE_EMPTY,
            )


def stiff_steps(row: np.ndarray, M: int, multiple: int) -> int:
    """The steps a drive period (a multiple of ``multiple``) that hold the trapezoidal map's
    multiplier of the fastest viscous mode, exp(−4T/(d·ω_max²·Δt²)), at STIFF_MULTIPLIER
    or below: ω_max² = 16a²M⁴, the stencil's largest (numerics §2); none without viscosity."""
    d, a2, omega = row[PARAM.d], row[PARAM.a2], row[PARAM.omega]
    if d <= 0.0:
        return 0
    period = 2.0 * math.pi / omega
    fastest = 16.0 * a2 * float(M) ** 4
    need = math.sqrt(-math.log(STIFF_MULTIPLIER) * d * fastest * period / 4.0)
    return int(math.ceil(need / multiple)) * multiple


def slider_indices(M: int) -> np.ndarray:
    """The slider's components of a state: x, ẋ, ẍ, fc."""
    return np.arange(3 * M, 3 * M + 4)


def multipliers(J: np.ndarray, M: int, coupled: bool) -> tuple[np.ndarray, int]:
    """(μ by decreasing modulus, neutral): the eigenvalues of DΦⁿ. Without an impact over
    the orbit the slider is free and uncoupled (its rows and columns of DΦⁿ are those of a
    free mass: δx' = δx + nT δẋ, δẋ' = δẋ, the force terms 0): the orbit is one of a family
    (any rest position of the slider) with a multiplier 1 in a Jordan block (``coupled``:
    some step of the orbit in contact; two stops at g1 = g2 = 0 keep it in contact with no
    onset at all). That pair is
    exactly 1, 1, ``neutral`` = 2, and listed first; the beam's multipliers come from its
    own block (the Jordan pair's eigenvalues in floating point are 1 ± 1e-8, not 1). With
    the rail's damper or friction the pair is one multiplier 1, ``neutral`` = 1; with its
    spring the slider is coupled to its rest position (no neutral one)."""
    if coupled:
        mu = np.linalg.eigvals(J)
        return mu[np.argsort(-np.abs(mu), kind="stable")], 0
    x, xd = 3 * M, 3 * M + 1
    if J[xd, xd] != 1.0:
        # the rail's damper or friction (numerics §14): δẋ decays or is held at 0, and δx
        # is carried unchanged and moves nothing else (any rest position is as good): one
        # multiplier exactly 1, the others those of the map without δx
        rest = np.delete(np.arange(J.shape[0]), x)
        mu = np.linalg.eigvals(J[np.ix_(rest, rest)])
        return np.concatenate(([1.0 + 0j], mu[np.argsort(-np.abs(mu), kind="stable")])), 1
    beam = np.arange(3 * M)
    mu = np.linalg.eigvals(J[np.ix_(beam, beam)])
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    # the slider's ẍ and fc, 0 after one free step, are the two multipliers 0
    return np.concatenate(([1.0 + 0j, 1.0 + 0j], mu, [0j, 0j])), 2


def leading(mu: np.ndarray, neutral: int) -> float:
    """|μ| of the leading multiplier but the neutral ones (NaN where the μ are)."""
    return float(np.abs(mu[neutral:]).max())


def is_real(mu: np.ndarray) -> np.ndarray:
    return np.abs(mu.imag) <= REAL_TOL * np.maximum(np.abs(mu), 1e-300)


def test_values(mu: np.ndarray, neutral: int) -> tuple[float, float, float]:
    """(fold, period doubling, Neimark–Sacker) test functions of an orbit's multipliers
    without its neutral pair, each changing sign where its bifurcation is crossed:
    ∏(μ − 1) (a real μ through +1: a fold or a branch point), ∏(μ + 1) (a real μ through
    −1; complex pairs add |μ ± 1|² > 0), each factor scaled to |μ ∓ 1|^½ to stay within
    floating point; and |μ| − 1 of the largest complex pair of modulus above ½ (−½ if none):
    a pair through the unit circle while no other complex pair is outside it. A sign of the
    last is only trusted beyond ``continuation.NOISE``: a heavy slider's slow pair
    sits within 4e-6 of the circle (numerics §13)."""
    mu = mu[neutral:]
    fold = np.prod((mu - 1.0) / np.maximum(np.abs(mu - 1.0), 1e-300) ** 0.5).real
    flip = np.prod((mu + 1.0) / np.maximum(np.abs(mu + 1.0), 1e-300) ** 0.5).real
    pairs = np.abs(mu[(~is_real(mu)) & (mu.imag > 0) & (np.abs(mu) > 0.5)])
    torus = float(pairs.max() - 1.0) if pairs.size else -0.5
    return float(fold), float(flip), torus


def excursion(samples: np.ndarray, start: np.ndarray, M: int, g1: float, g2: float) -> float:
    """How far the gap s = u₀ − x goes beyond its nearer stop over the orbit: max(s − g2,
    −g1 − s), positive while the orbit impacts (its deepest penetration), negative while it
    does not (its clearance at the free-flight turning point), 0 at grazing. From the
    step's samples with a parabola through the extreme one and its neighbours (the turning
    point to O(Δt³), not the nearest step's O(Δt²))."""
    s = np.concatenate(
        ([start[0] - start[3 * M]], samples[:, COLUMN.tip] - samples[:, COLUMN.slider])
    )
    return max(_peak(s - g2), _peak(-g1 - s))


def turning_beyond(samples: np.ndarray, start: np.ndarray, M: int, g1: float, g2: float) -> int:
    """How many turning points of the gap lie beyond a stop over the orbit: the local maxima
    of s − g2 and of −g1 − s above 0 (each refined by its parabola). It changes where an
    inner turning point grazes a stop (a new shallow impact), which the deepest
    excursion (:func:`excursion`) does not see."""
    s = np.concatenate(
        ([start[0] - start[3 * M]], samples[:, COLUMN.tip] - samples[:, COLUMN.slider])
    )
    return sum(int((_maxima(y) > 0.0).sum()) for y in (s - g2, -g1 - s))


def _maxima(y: np.ndarray) -> np.ndarray:
    """The local maxima of the periodic samples ``y`` (y[-1] is y[0]), parabola-refined."""
    n = y.size - 1
    a, b, c = np.roll(y[:n], 1), y[:n], np.roll(y[:n], -1)
    top = (b > a) & (b >= c)
    curvature = a[top] - 2.0 * b[top] + c[top]
    shift = np.where(
        curvature < 0.0, 0.125 * (c[top] - a[top]) ** 2 / np.minimum(curvature, -1e-300), 0.0
    )
    return b[top] - shift


def _peak(y: np.ndarray) -> float:
    """The largest value of the periodic samples ``y`` (y[-1] is y[0] a period later),
    refined by the parabola through it and its neighbours."""
    n = y.size - 1
    i = int(np.argmax(y[:n]))
    a, b, c = y[(i - 1) % n], y[i], y[i + 1]
    curvature = a - 2.0 * b + c
    if curvature >= 0.0:
        return float(b)
    return float(b - 0.125 * (c - a) ** 2 / curvature)
