"""Numerical bounds checked before any work: the step against the beam and the drive, and the
resolution of the slider's position at its offset; and the range check of a run's squares.

HHT-α is unconditionally stable (numerics §4), so a step far too large for the beam or the
drive runs to the end with status ok and wrong numbers (ω 55, dt 0.05: tip amplitude 0.0197
against 0.1534 at dt 1e-5). Those steps are refused here, as are offsets at which float64
cannot follow the slider (x0 = 1e15: 329 impacts instead of 3), with what to change. These
bounds are accuracy bounds of the method, not costs: unlike ``sweep.spec.limits`` they cannot be
raised.
"""

from __future__ import annotations

import math

import numpy as np

from kernels import LAMBDA1_SQUARED
from sweep.spec.limits import SweepEstimate, format_number
from sweep.spec.numerics import SweepNumerics

# Largest ω·Δt for the beam's first mode and for the drive. HHT-α's (trapezoidal) frequency
# error is 1 − 2·atan(ωΔt/2)/(ωΔt) ≈ (ωΔt)²/12 (numerics §6: 8.6e-4 at ωΔt = 0.1): 2 % at 0.5,
# 12.6 steps a period (a reported dt = 0.05 at ω 55 put ω₁·Δt at 3.0, 2 steps a period of
# the drive). It refuses the far-too-large steps, it does not make a step accurate: 10 %
# below resonance (ω 55, d = 0, 2 time units) the tip amplitude is off by 15 % at the bound,
# 3.5 % at half of it, 0.05 % at ω₁·Δt = 0.06. The project's own steps stay well inside:
# dt = 1e-4 (ω₁·Δt = 0.006), and a sweep's Δt_p ≤ P/S keeps ω·Δt_p ≤ 2π/256 ≈ 0.025 at the
# default samples_per_period (numerics §8); tests run S = 16 (0.39), so the bound is not lower.
MAX_PHASE_PER_STEP = 0.5
# Largest drift of the slider's position by rounding, as a fraction of the smallest initial
# clearance between the tip and a stop. Each step's update x ← x + Δx rounds by up to half a
# spacing of float64 at |x|, and when Δx is small beside that spacing the roundings do not
# average out: over N steps x can drift by N·spacing(|x|)/2 (measured: at x0 = 1e3, 1e6, 1e9
# and 2e5 steps the offset run left its shifted twin by 1.4e-9, 2.4e-6, 9.1e-3, a fifth to
# three quarters of that bound). 1e-3 of the clearance is ten times the ~1e-4 accuracy of the
# default steps (numerics §8).
MAX_OFFSET_DRIFT = 1e-3


def first_frequency(a2: float) -> float:
    """ω₁ = λ₁²·√a² of the continuum cantilever (numerics §6: 60.899 at a² = 300); the
    semi-discrete beam's is a little lower (60.817 at M = 25, §2), so ω₁·Δt is not
    underestimated."""
    return LAMBDA1_SQUARED * math.sqrt(a2)


def check_run_step(omega: float, a2: float, dt: float, step: float) -> None:
    """Refuse a run whose step ``step`` (from ``dt``) takes more than MAX_PHASE_PER_STEP of
    the beam's first mode or of the drive in one step. For the staggered scheme the beam's
    step is the same implicit HHT-α (numerics §5: only the slider's step is explicit, refused
    beyond 2√(m/κ) by the kernel), so the same accuracy bound is the one that applies."""
    omega1 = first_frequency(a2)
    fastest = max(omega1, omega)
    if fastest * step <= MAX_PHASE_PER_STEP:
        return
    # run_grid may shorten dt to fit whole steps between samples: the step taken counts
    taken = f"dt = {dt!r}" + (f" (a step of {step:.6g})" if step != dt else "")
    raise ValueError(
        f"{taken} is too large for the motion it must follow: "
        + _phases(omega1, omega, step)
        + f" > {MAX_PHASE_PER_STEP:g} rad a step. {_why()}: use dt <= "
        f"{_below(MAX_PHASE_PER_STEP / fastest)} ({MAX_PHASE_PER_STEP:g}/max(ω₁, ω))"
    )


def check_sweep_step(
    estimate: SweepEstimate, a2_max: float, omega_max: float, numerics: SweepNumerics
) -> None:
    """Refuse a sweep whose largest point step (``SweepEstimate.largest_step``, at most dt)
    or fewest steps per drive period (``fewest_steps_per_period``) take more than
    MAX_PHASE_PER_STEP of the beam's first mode (at the grid's largest a²) or of the
    drive."""
    omega1 = first_frequency(a2_max)
    beam = omega1 * estimate.largest_step
    drive = 2.0 * math.pi / estimate.fewest_steps_per_period
    if max(beam, drive) <= MAX_PHASE_PER_STEP:
        return
    dt = numerics.dt
    advice = f"use dt <= {_below(MAX_PHASE_PER_STEP / max(omega1, omega_max))}"
    if drive > MAX_PHASE_PER_STEP:
        # Δt_p = P/(S·k) with k ≥ 1: more samples a period shorten it too
        least = 2 * math.ceil(math.pi / MAX_PHASE_PER_STEP)
        advice += f", or samples_per_period >= {least}"
    parts = []
    if beam > MAX_PHASE_PER_STEP:
        parts.append(
            f"ω₁·Δt_p = {format_number(beam)} (ω₁ = {omega1:.4g}, the beam's first mode "
            f"λ₁²·√a² at a2 = {a2_max:g}, numerics §6; Δt_p up to "
            f"{format_number(estimate.largest_step)})"
        )
    if drive > MAX_PHASE_PER_STEP:
        parts.append(
            f"ω·Δt_p = 2π/{estimate.fewest_steps_per_period:g} = {format_number(drive)} (at ω = "
            f"{estimate.fewest_steps_omega:g}: {estimate.fewest_steps_per_period:g} steps a "
            f"drive period, samples_per_period = {numerics.samples_per_period})"
        )
    raise ValueError(
        f"dt = {dt!r} is too large for the motion the points must follow: "
        + " and ".join(parts)
        + f" > {MAX_PHASE_PER_STEP:g} rad a step. {_why()}: {advice}"
    )


def check_offset(
    x0: float, u0: float, g1: float, g2: float, E: float, n_steps: float, where: str = ""
) -> None:
    """Refuse a slider offset at which float64 cannot follow the slider over ``n_steps``.

    The slider's position is stored absolutely, near |x0| (and the tip's near |u0|), plus
    its range: at least the smaller gap before the tip carries it (the drive's E is not
    counted: a tip of 1e300 fails as non-finite, not here). Its rounding can drift by
    N·spacing/2, which must stay below MAX_OFFSET_DRIFT of the smallest clearance between
    the tip and a stop at the start (x0 + g2 − u0, u0 − x0 + g1; for a stop the tip touches,
    clearance 0, the drive's amplitude E: the tip's motion past it)."""
    reach = max(abs(x0), abs(u0)) + min(g1, g2)
    clearances = (x0 + g2 - u0, u0 - x0 + g1)
    scales = [c if c > 0 else E for c in clearances]
    scales = [c for c in scales if c > 0]
    if not scales or not math.isfinite(reach):
        return  # nothing moves against a stop (E = 0 and no clearance)
    scale = min(scales)
    spacing = float(np.spacing(reach))
    drift = n_steps * spacing / 2.0
    if drift <= MAX_OFFSET_DRIFT * scale:
        return
    touching = min(clearances) <= 0 and scale == E
    what = (
        "E, the drive's amplitude (the tip starts on a stop)"
        if touching
        else "the smallest clearance between the tip and a stop"
    )
    # the largest |x| that passes: spacing(X) ≤ 2·tol·scale/N, spacing(X) ≈ X·2^-52
    largest = _below(2.0 * MAX_OFFSET_DRIFT * scale / n_steps / np.finfo(float).eps)
    name, value = ("x0", x0) if abs(x0) >= abs(u0) else ("u0", u0)
    head = (
        f"{where}{name} = {value!r} is too far from 0 for float64 to follow the slider: at "
        f"|x| ≈ {format_number(reach)} a position is rounded to {format_number(spacing)}, and "
        f"over the run's {format_number(n_steps)} steps the rounding can drift by "
        f"N·spacing/2 = {format_number(drift)}, more than {MAX_OFFSET_DRIFT:g} of {what} "
        f"({format_number(scale)}); need |x0|, |u0| <= about {largest} here"
    )
    if name == "x0":
        # x0 enters the motion only through the stops' places x0 − g1 and x0 + g2
        raise ValueError(
            f"{head}. The motion depends on x0 only through the stops' places x0 - g1 and "
            f"x0 + g2: give the same stops from a slider at 0, x0 = 0, g1 = {g1 - x0!r}, "
            f"g2 = {x0 + g2!r}, or make the run shorter"
        )
    raise ValueError(
        f"{head}. u0 is the beam's own initial tip deflection: lower it, or make the run shorter"
    )


def _phases(omega1: float, omega: float, step: float) -> str:
    """ω₁·Δt and ω·Δt, those beyond the bound."""
    beam = f"ω₁·Δt = {format_number(omega1 * step)} (ω₁ = {omega1:.4g}, the beam's first mode)"
    drive = f"ω·Δt = {format_number(omega * step)} (the drive, ω = {omega:g})"
    over = [text for text, w in ((beam, omega1), (drive, omega)) if w * step > MAX_PHASE_PER_STEP]
    return " and ".join(over)


def _why() -> str:
    return (
        f"HHT-α is stable at any step but its frequency error grows as (ω·Δt)²/12 (2 % at "
        f"{MAX_PHASE_PER_STEP:g}, numerics §6), so such a run ends with status ok and wrong numbers"
    )


def _below(x: float) -> str:
    """``x`` rounded down to 3 significant digits (a bound that passes)."""
    if not math.isfinite(x) or x <= 0:
        return f"{x:g}"
    scale = 10.0 ** (math.floor(math.log10(x)) - 2)
    return format_number(math.floor(x / scale) * scale)


# |tip| beyond which a square (summed over a window of N terms) overflows, below which it is
# subnormal or 0: float64's range is [2.2e-308, 1.8e308], its square root [1.5e-154, 1.3e154]
TINY_AMPLITUDE = math.sqrt(np.finfo(float).tiny)
HUGE_SQUARE = np.finfo(float).max


def squares_out_of_range(peak: np.ndarray, terms: np.ndarray | float) -> np.ndarray:
    """True where a signal of largest |value| ``peak`` has squares that float64 cannot sum
    over ``terms`` terms: beyond max/terms they overflow (a tip of 1e155: tip_rms inf), below
    √tiny they underflow (at ω 1e12 the tip is 3e-197 and tip_rms 0). A signal that is exactly
    0 is fine (its squares are 0, rightly)."""
    peak = np.asarray(peak, dtype=float)
    with np.errstate(over="ignore", invalid="ignore"):
        over = ~(peak * peak * np.asarray(terms, dtype=float) < HUGE_SQUARE)
    under = (peak > 0) & (peak < TINY_AMPLITUDE)
    return (over & (peak != 0)) | under
