"""Contact onsets and releases located inside the step (numerics §11): the pieces of the split step.

The monolithic step decides "free" or "in contact" once per step. Its trajectory is accurate
(the contact force is continuous), but its derivative is that of one branch for the whole
step, wrong by about ω_c·Δt at every onset and release (ω_c = √(κ(2/h + 1/m))): λ and μ of
impacting orbits then come out tens of per cent off. So a step in which the gap u₀ − x
crosses a stop is split at the crossing θΔt and integrated in two parts, each with the HHT
factors of its own length (``split.split_step``; both kernels call it, so they stay bitwise
equal). Here:

- :func:`crossed_stop`: whether a step crosses a stop, and which;
- :func:`crossing_fraction`: θ from the gap and its rate at the step's start and the gap at
  its end, the root of the quadratic through them (exact for a constant relative
  acceleration; a graze, where the rate vanishes, stays bracketed);
- :func:`substep_factors`: the constants (``coefficients.with_step``) and the banded UL of
  S(θΔt) and S((1−θ)Δt) and their w = S⁻¹e₀, into preallocated work arrays
  (:class:`SplitWork`): O(M);
- :func:`switch_branch`: the tangent's force components at the crossing, moved to the new
  branch (below).

The tangent. The flow's tangent (δu, δv, δx, δẋ) is continuous across a crossing (the
penalty force is continuous: no saltation), but the force's own derivative jumps: free
δfc = 0, in contact δfc = κ δs (numerics §5: the monolithic solve gives fc = κ(s − g) exactly).
The HHT state carries the force in fc, in ẍ = ((1+α)fc − α fc_n)/m and in the tip row of
a = (1+α)F − αF_n. So the first part is taken on the branch the step started on, and at the
crossing, with u, v, x, ẋ held, δfc is set to the new branch's value and δa₀, δẍ move with
it: δa₀ −= (1+α)(2/h)·Δδfc, δẍ += (1+α)Δδfc/m. This is the derivative of the split map
with the dependence of θ on the state included: that dependence contributes exactly the
jump of the state's time derivative at the crossing, which is zero in u, v, x, ẋ and this in
the force terms (the rate of the gap cancels). Taking the first part on the new branch
instead would apply the stiffness over half of it (HHT weights the end force by γ): an error
of order ω_c·θΔt again.
"""

from typing import NamedTuple

import numpy as np

from kernels.containers import Factors
from kernels.jit import njit
from kernels.step.banded import factor_hht_pair, fill_h_band, tip_response_pair
from kernels.step.coefficients import contact_resolution, matrix_coefficient, with_step
from kernels.step.select import choose

# Steps are split only where the contact is resolved well enough for the parts to mean
# something: beyond Δt·ω_c = 1 a contact lasts about three steps or fewer, and such points
# are flagged contact_under_resolved anyway (window.RESOLVED_CONTACT); κ = ∞ has no finite
# contact derivative κ·δs to switch to.
SPLIT_MAX_RESOLUTION = 1.0
# The two parts of a split step are trapezoidal (HHT with α = 0: a = F at the part's end).
# HHT-α's second order rests on consecutive steps of one length: its α-weighted forces
# (1+α)F_{n+1} − αF_n lag by about αΔt, and where the length jumps (Δt → θΔt → (1−θ)Δt)
# the lags no longer cancel. Measured at ω 75, κ 1e5 (numerics §11): with α = −0.01 in the
# parts, |μ| converges at first order in Δt to a value 0.08 % off the ODE's; with α = 0 it
# reads 0.48716, 0.48723, 0.48725 at Δt, Δt/2, Δt/4 against the ODE's 0.48726. One
# undamped step an event costs nothing.
PART_ALPHA = 0.0


@njit(nogil=True, cache=True)
def splits_events(kappa, m, M, dt):
    """True if a run at this Δt has its contact events located inside the step."""
    return kappa < np.inf and contact_resolution(kappa, m, M, dt) <= SPLIT_MAX_RESOLUTION


@njit(nogil=True, cache=True, inline="always")
def stop_crossing(s0, p, fc, fc_new, g1, g2):
    """(level, crosses): the stop (g2 or −g1) a step from the gap ``s0`` with force ``fc``
    to the free-flight gap ``p`` at its end with force ``fc_new`` would cross, and whether
    it does. Written with selects, not branches, so that ``kernels.lanes.block``'s eight lanes
    run it side by side (:func:`event_candidate`); :func:`crossed_stop` for one run.

    An onset (fc = 0, fc_new ≠ 0) crosses the stop fc_new pushes on, a release (fc ≠ 0,
    fc_new = 0) the one fc pushed on (the end gap is then p itself); only where s0 and p lie
    strictly on either side of it (a state that starts beyond a stop is not an event)."""
    pushing = choose(fc == 0.0, fc_new, fc)
    level = choose(pushing > 0.0, g2, -g1)
    changed = (fc == 0.0) != (fc_new == 0.0)
    return level, changed & ((s0 - level) * (p - level) < 0.0)


@njit(nogil=True, cache=True, inline="always")
def crossed_stop(s0, p, fc, fc_new, g1, g2):
    """The stop the gap crosses in the step (:func:`stop_crossing`); NaN if none."""
    level, crosses = stop_crossing(s0, p, fc, fc_new, g1, g2)
    return level if crosses else np.nan


@njit(nogil=True, cache=True, inline="always")
def event_candidate(split, tangent, s0, p, fc, fc_new, g1, g2):
    """1.0 on a lane of ``kernels.lanes.block`` whose step crosses a stop (a point's own lane,
    events located, and :func:`stop_crossing` true), else 0.0: :func:`crossed_stop`'s own
    test, so the fix-up pass redoes exactly the steps the single-run kernel splits."""
    _, crosses = stop_crossing(s0, p, fc, fc_new, g1, g2)
    return choose((split != 0.0) & (tangent == 0.0) & crosses, 1.0, 0.0)


@njit(nogil=True, cache=True, inline="always")
def kept(keep, old, new):
    """``old`` on a lane that keeps its start state for the fix-up pass, else ``new``."""
    return choose(keep != 0.0, old, new)


@njit(nogil=True, cache=True, inline="always")
def crossing_fraction(s0, slope, s1, level):
    """θ ∈ [0, 1] where s(θ) = ``level``, s the quadratic with s(0) = s0, s'(0) = ``slope``
    (the gap's rate times Δt) and s(1) = s1, for s0 and s1 on either side of ``level``
    (:func:`crossing_root`)."""
    return crossing_root(s0, slope, s1, level)[0]


@njit(nogil=True, cache=True, inline="always")
def crossing_root(s0, slope, s1, level):
    """(θ, quadratic): :func:`crossing_fraction`'s θ, and whether it is the quadratic's root
    (else the linear interpolation's), for :func:`crossing_gradient`.

    There is exactly one root in (0, 1) then; the stable form of the quadratic formula
    finds it, and the linear interpolation stands in where the curvature vanishes or
    rounding puts both or neither root in [0, 1]."""
    c = s0 - level
    e = s1 - level
    linear = c / (c - e)
    A = e - c - slope
    if abs(A) <= 1e-12 * (abs(slope) + abs(c) + abs(e)):
        return linear, False
    disc = slope * slope - 4.0 * A * c
    if disc < 0.0:
        return linear, False
    root = -0.5 * (slope + np.copysign(np.sqrt(disc), slope))
    r1 = root / A
    r2 = c / root if root != 0.0 else -1.0
    ok1 = 0.0 <= r1 <= 1.0
    ok2 = 0.0 <= r2 <= 1.0
    if ok1 and not ok2:
        return r1, True
    if ok2 and not ok1:
        return r2, True
    return linear, False


@njit(nogil=True, cache=True, inline="always")
def crossing_gradient(s0, slope, s1, level, theta, quadratic):
    """(∂θ/∂s0, ∂θ/∂slope, ∂θ/∂s1) of :func:`crossing_root`'s θ (numerics §13): for the
    quadratic's root, by implicit differentiation of Q(θ) = c(1 − θ²) + slope·θ(1 − θ) +
    e·θ² = 0 (c = s0 − level, e = s1 − level); for the linear one, of c/(c − e)."""
    c = s0 - level
    e = s1 - level
    if not quadratic:
        d = (c - e) * (c - e)
        return -e / d, 0.0, c / d
    dq = slope + 2.0 * (e - c - slope) * theta
    return (
        -(1.0 - theta * theta) / dq,
        -(theta * (1.0 - theta)) / dq,
        -(theta * theta) / dq,
    )


class SplitWork(NamedTuple):
    """Preallocated arrays of the split step (no allocation inside a kernel's loop)."""

    ul: np.ndarray  # (5, M) the UL factors of S for the first part
    w: np.ndarray  # (M,) its S⁻¹e₀
    H: np.ndarray  # (5, M) h⁴ℍ in band storage (banded.h_band), set once
    ul2: np.ndarray  # (5, M), (M,): the same for the second part
    w2: np.ndarray
    z: np.ndarray  # (M,) the step's ẑ and r
    r: np.ndarray
    zt: np.ndarray  # (M,) the tangent step's
    rt: np.ndarray
    u_old: np.ndarray  # (M,) the beam at a part's start, for the energy account
    v_old: np.ndarray
    mid: np.ndarray  # (M,) record.work_increments' scratch
    hmid: np.ndarray
    u_start: np.ndarray  # (M,) the step's start state, and the derivative of its end state
    v_start: np.ndarray  # in θ (the map's own tangent, ``split.split_step``)
    a_start: np.ndarray
    u_theta: np.ndarray
    v_theta: np.ndarray
    a_theta: np.ndarray
    dtheta: np.ndarray  # (3M + 4,) each tangent vector's δθ


@njit(nogil=True, cache=True)
def new_split_work(M):
    def vector():
        return np.empty(M)

    def band():
        return np.empty((5, M))

    H = band()
    fill_h_band(H)
    return SplitWork(
        band(), vector(), H, band(), vector(), vector(), vector(), vector(), vector(),
        vector(), vector(), vector(), vector(), vector(), vector(), vector(), vector(),
        vector(), vector(), np.empty(3 * M + 4),
    )  # fmt: skip


@njit(nogil=True, cache=True)
def substep_factors(k, first, fa, fb, work):
    """(Constants, Factors) of both parts of a split step, of lengths ``first`` and
    Δt − ``first`` (trapezoidal: PART_ALPHA), for the run whose constants are ``k`` and
    forcing shapes ``fa``, ``fb``: S factored into ``work.ul`` and ``work.ul2``, w = S⁻¹e₀
    into ``work.w`` and ``work.w2`` (numerics §4), the contact equation's q from its w₀
    (numerics §5). Both at once: each factorisation is one chain of dependent divisions,
    and the two chains side by side take the time of one (``banded.factor_hht_pair``)."""
    second = k.dt - first
    c1 = matrix_coefficient(PART_ALPHA, k.a2, k.dbar, k.h, first)
    c2 = matrix_coefficient(PART_ALPHA, k.a2, k.dbar, k.h, second)
    factor_hht_pair(c1, c2, work.H, work.ul, work.ul2)
    tip_response_pair(work.ul, work.ul2, work.w, work.w2)
    k1 = with_step(k, first, work.w[0], PART_ALPHA)
    k2 = with_step(k, second, work.w2[0], PART_ALPHA)
    return k1, Factors(work.ul, work.w, fa, fb), k2, Factors(work.ul2, work.w2, fa, fb)


@njit(nogil=True, cache=True, inline="always")
def switch_branch(k, tangents, j, onset):
    """Tangent vector j at the crossing, its force terms moved to the new branch with u, v,
    x, ẋ held (module docstring): δfc = κ(δu₀ − δx) + c_s(δu₀' − δẋ) after an onset (the
    stops' damping, numerics §14), 0 after a release."""
    beam, sl = tangents.beam, tangents.slider[j]
    new = k.kappa * (beam[j, 0, 0] - sl[0]) + k.c_s * (beam[j, 1, 0] - sl[1]) if onset else 0.0
    change = new - sl[3]
    beam[j, 2, 0] -= k.cf * change  # a = (1+α)F − αF_n, F's tip row −(2/h)fc
    sl[2] += k.opa * change * k.inv_m  # ẍ = ((1+α)fc − α fc_n)/m (α of the part, ``k``)
    sl[3] = new
