"""The reductions of the maps beyond the kernels': arrays in, arrays out.

``spectral_reductions`` runs in each task, right after its chunk kernel, on the tip samples
of the recorded windows; ``resonance_maps`` at the end of a sweep, on the whole
``tip_amplitude`` map (the one map the engine keeps in memory for it) with the ``period``
and ``regime`` maps read back from the file, which tell the branches apart.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks, get_window

from sweep.variables import extra_size
from sweep.verdict import NEUTRAL, PERIODIC


def _amplitudes(row: np.ndarray, taper: np.ndarray | None = None) -> np.ndarray:
    """One-sided amplitude spectrum of a window: 2|FFT(w·u)|/Σw, w the taper (1 for none),
    the constant and Nyquist lines not doubled; a sine of amplitude A on a bin reads A."""
    n_samples = row.size
    if taper is None:
        amp = np.abs(np.fft.rfft(row)) / n_samples
    else:
        amp = np.abs(np.fft.rfft(row * taper)) / taper.sum()
    amp[1:] *= 2.0
    if n_samples % 2 == 0:
        amp[-1] /= 2.0
    return amp


def _window_ends(row: np.ndarray) -> tuple[float, float, float]:
    """(u_N, d_0, d_N) from a window's samples u_0 … u_{N−1}: the tip at the window's end
    t = T, one sample after the last, by cubic extrapolation, and the slopes d = Δ·u' at
    both ends (Δ the sample interval), by third-order one-sided differences."""
    u_end = 4.0 * row[-1] - 6.0 * row[-2] + 4.0 * row[-3] - row[-4]
    d_start = (-11.0 * row[0] + 18.0 * row[1] - 9.0 * row[2] + 2.0 * row[3]) / 6.0
    d_end = (11.0 * u_end - 18.0 * row[-1] + 9.0 * row[-2] - 2.0 * row[-3]) / 6.0
    return u_end, d_start, d_end


def _window_amplitudes(row: np.ndarray, n_keep: int) -> np.ndarray:
    """One-sided amplitudes 2|c_j| (|c_0| for the constant, the Nyquist line not doubled) of
    the window's Fourier coefficients c_j = (1/T)∫₀ᵀ u(t) e^{−iω_j t} dt, ω_j = 2πj/T, for
    the first ``n_keep`` bins.

    The plain DFT (``_amplitudes``) is the trapezoid rule of that integral with u(T)
    replaced by u(0): a window that does not close on itself (a chaotic or drifting tip)
    jumps there, and every bin is off by (u_N − u_0)/(2N), an error of order
    1/samples_per_period that swamps the broadband bins (the default grid's ω = 42.5,
    m = 1, κ = 1e4, d = 0.001: 67 % at 64 samples a period, 16 % at 256, 1.6 % at 2048
    against 8192, the largest over the bins of 1e-3 of the largest or more).
    Euler–Maclaurin to second order in Δ removes it (1.3 %, 4e-3 %, 1e-6 %):
    c_j = [DFT_j + (u_N − u_0)/2 − (d_N − d_0)/12 + iπj(u_N − u_0)/(6N)] / N
    (``_window_ends``). A window that closes (a periodic orbit over whole periods) has no
    jump, and the terms are the extrapolation's error, O((2π·order/samples_per_period)⁴)
    relative to the line over N. What remains is aliasing proper, the tip's content beyond
    samples_per_period/2 orders."""
    n_samples = row.size
    with np.errstate(over="ignore", invalid="ignore"):  # a tip of 1e200: NaN, no warning
        u_end, d_start, d_end = _window_ends(row)
        jump = u_end - row[0]
        j = np.arange(n_keep)
        c = np.fft.rfft(row)[:n_keep]
        c += 0.5 * jump - (d_end - d_start) / 12.0 + 1j * np.pi * j * jump / (6.0 * n_samples)
        amp = np.abs(c) / n_samples
    amp[1:] *= 2.0
    if n_samples % 2 == 0 and n_keep == n_samples // 2 + 1:
        amp[-1] /= 2.0
    return amp


def _noise(row: np.ndarray, record_periods: int, period: int) -> float:
    """Energy away from the multiples of ω/n (n the period, 2 when none) over total energy.
    Over the first n·floor(R/n) periods of the window, a whole number of the signal's own
    periods: the lines of ω/n then fall on bins (j divisible by that count / n), where over
    R periods with R not a multiple of n they would leak into their neighbours."""
    n = period if period >= 1 else 2
    periods = (record_periods // n) * n
    part = row[: row.size * periods // record_periods]
    with np.errstate(over="ignore", invalid="ignore"):  # a tip of 1e200: NaN, no warning
        energy = _amplitudes(part)[1:] ** 2
        total = energy.sum()
        j = np.arange(1, energy.size + 1)
        return float(energy[j % (periods // n) != 0].sum() / total) if total > 0 else 0.0


def spectral_reductions(
    tips: np.ndarray, numerics: dict, periods: np.ndarray | None = None
) -> dict:
    """Spectrum on frequency/ω, its dominant line and the broadband (noise) fraction.

    Bin j of the window's FFT is the harmonic order j/record_periods; the bins kept are the
    ``order`` dimension of the maps (``variables.EXTRA_DIM_SIZES``). A window that closes
    on itself, whole periods of the detected orbit (n dividing record_periods), keeps its
    plain FFT, the trapezoid rule of a periodic function, exact but for aliasing; so does
    one under the Hann taper, which closes any window. Any other (chaotic, unsettled, a
    period that does not divide the window) takes the window's Fourier coefficients with
    its end corrected (``_window_amplitudes``). The noise fraction is
    the energy away from the multiples of ω/n, n each point's detected period (``periods``;
    ω/2 where none, or when not given), so that a period-9 orbit is not called broadband.
    Each point's row is transformed alone, so results do not depend on how points are
    chunked.
    """
    record_periods = numerics["record_periods"]
    n_points, n_samples = tips.shape
    n_keep = extra_size(numerics, "order")
    # a Hann taper (scipy's periodic one) for the spectrum: lines off the bins (a period
    # that does not divide the window) no longer leak into a floor; the noise fraction
    # stays on the plain window, judged at the lines of the detected period
    window = numerics.get("window", "none")
    taper = get_window("hann", n_samples) if window == "hann" else None
    spectrum = np.full((n_points, n_keep), np.nan)
    dominant = np.full(n_points, np.nan)
    noise = np.full(n_points, np.nan)
    for p in range(n_points):
        row = tips[p]
        if not np.isfinite(row).all():
            continue
        amp = _amplitudes(row)
        period = int(periods[p]) if periods is not None else 0
        if taper is not None:
            spectrum[p] = _amplitudes(row, taper)[:n_keep]
        elif period >= 1 and record_periods % period == 0:
            spectrum[p] = amp[:n_keep]
        else:
            spectrum[p] = _window_amplitudes(row, n_keep)
        noise[p] = _noise(row, record_periods, period)
        with np.errstate(over="ignore", invalid="ignore"):
            energy = amp[1:] ** 2
            total = energy.sum()
        dominant[p] = (1 + int(np.argmax(energy))) / record_periods if total > 0 else 0.0
    return {"spectrum": spectrum, "dominant_order": dominant, "noise_fraction": noise}


# neighbours along ω whose amplitudes differ by more than this factor (either way) are on two
# branches, not on one branch's flank: the steepest flank of one branch in the default sweep
# (Δω = 2.5, m = 0.1, κ = 1e5, d = 0.001, period 1 throughout) changes by a factor 2.1 and
# 2.2 a step (1.9 → 4.03, 3.58 → 1.6), a jump off a branch by 4.4 (0.1745 → 0.0401, the
# README's hysteresis going up) and 5.3 (0.012 → 0.064 at ω = 110)
JUMP_RATIO = 3.0


def on_branch(
    amplitude: np.ndarray, period: np.ndarray | None = None, regime: np.ndarray | None = None
) -> np.ndarray:
    """True where a point lies on a branch of steady orbits: a finite amplitude, and where
    they are given a regime periodic or neutral and a settled period (``period`` >= 1);
    a neutral point needs none (a torus, or a heavy slider drifting slowly, as the
    README's hysteresis case does off resonance, keeps a steady tip amplitude). Chaotic,
    unsettled, unresolved and invalid points are scatter, on no branch."""
    on = np.isfinite(amplitude)
    settled = np.asarray(period) >= 1 if period is not None else np.ones(on.shape, dtype=bool)
    if regime is not None:
        on &= (settled & (np.asarray(regime) == PERIODIC)) | (np.asarray(regime) == NEUTRAL)
    else:
        on &= settled
    return on


def same_branch(
    amplitude: np.ndarray,
    period: np.ndarray | None = None,
    regime: np.ndarray | None = None,
    jump_ratio: float = JUMP_RATIO,
) -> np.ndarray:
    """For curves along ω (axis 0): True for each pair of neighbours k, k+1 on one branch
    (``on_branch`` both, the same period, amplitudes within a factor ``jump_ratio`` of each
    other); False where the curve jumps, changes period, breaks off or scatters."""
    a = np.asarray(amplitude, dtype=float)
    on = on_branch(a, period, regime)
    joined = on[1:] & on[:-1]
    if period is not None:
        joined &= np.asarray(period)[1:] == np.asarray(period)[:-1]
    with np.errstate(invalid="ignore"):
        low = np.minimum(np.abs(a[1:]), np.abs(a[:-1]))
        high = np.maximum(np.abs(a[1:]), np.abs(a[:-1]))
        joined &= ~(high > jump_ratio * low)
    return joined


# up and down continuation curves on one branch agree to 4e-6 (the README's hysteresis
# case), on two branches they differ by 42 % or more
DIRECTIONS_AGREE = 1e-3


def direction_jumps(up: np.ndarray, down: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For the up and down curves of a continuation along ω (axis 0): True for each pair of
    neighbours where that curve jumps. The directions agree (DIRECTIONS_AGREE) on a branch
    they share and part where one leaves it; of the two, the one that changes more there
    jumped (going down in the README's case, 0.1332 → 0.0823 between ω = 68 and 72, a
    factor 1.6 only), the other stayed on its branch."""
    with np.errstate(invalid="ignore", divide="ignore"):
        agree = np.abs(up - down) <= DIRECTIONS_AGREE * np.fmax(np.abs(up), np.abs(down))
        change_up = np.abs(np.diff(up, axis=0)) / np.fmax(np.abs(up[1:]), np.abs(up[:-1]))
        change_down = np.abs(np.diff(down, axis=0)) / np.fmax(np.abs(down[1:]), np.abs(down[:-1]))
    part = agree[1:] != agree[:-1]
    return part & (change_up > change_down), part & (change_down >= change_up)


def branch_runs(joined: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index ranges of the runs of points joined by ``same_branch`` (the
    pairs' flags, length n - 1): each run a piece of one branch, of 2 points or more."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], joined.astype(np.int8), [0]])))
    return [(int(a), int(b) + 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _robust_noise(second: np.ndarray) -> float:
    """The standard deviation of white noise whose second differences are ``second``:
    1.4826 × their median absolute deviation / √6 (0 for none)."""
    if second.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(second - np.median(second))) / np.sqrt(6.0))


def jitter(curve: np.ndarray) -> float:
    """A curve's point-to-point noise: 1.4826 × the median |second difference| / √6, the
    standard deviation of white noise on a smooth curve (0 for fewer than 3 points)."""
    return _robust_noise(np.diff(curve, 2)) if curve.size >= 3 else 0.0


def resonance_peak_count(n_omega: int) -> int:
    """Room for the peaks along ω: at most one per two ω values, capped at 8."""
    return max(1, min(8, n_omega // 2))


def resonance_maps(
    amplitude: np.ndarray,
    omega: np.ndarray,
    n_peaks: int,
    period: np.ndarray | None = None,
    regime: np.ndarray | None = None,
    paired_directions: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """For each curve along ω of ``amplitude`` (tip_amplitude on the grid's dims, ω first):
    the ω of its interior peaks, the ``n_peaks`` strongest first, on the other dims and
    ``peak``.

    A peak is a smooth maximum of one branch: it and its two neighbours are on one branch
    (``same_branch``, with the ``period`` and ``regime`` maps where given; with
    ``paired_directions``, the last axis the up and down directions of a continuation along
    ω, not where one leaves the other's branch, ``direction_jumps``), so neither a jump
    between branches (the higher side of it looks like a maximum) nor the scatter of
    chaotic or unsettled points is a peak. It must stand out of its branch's surroundings
    (scipy's prominence) by 10 % of the curve's range on its branches and by 5 × its noise:
    the scatter of its second differences along the branches (a robust MAD estimate), so a
    flat or monotone curve, or one that only jitters, has none. Unused slots are NaN.
    """
    rest = amplitude.shape[1:]
    curves = amplitude.reshape(amplitude.shape[0], -1)
    periods = None if period is None else np.asarray(period).reshape(curves.shape)
    regimes = None if regime is None else np.asarray(regime).reshape(curves.shape)
    jumps = np.zeros((curves.shape[0] - 1, curves.shape[1]), dtype=bool)
    if paired_directions:  # columns up, down, up, down, … (direction the last axis)
        pairs = curves.reshape(curves.shape[0], -1, 2)
        up, down = direction_jumps(pairs[..., 0], pairs[..., 1])
        jumps = np.stack([up, down], axis=-1).reshape(jumps.shape)
    res_omega = np.full((curves.shape[1], n_peaks), np.nan)
    res_amp = np.full((curves.shape[1], n_peaks), np.nan)
    for c in range(curves.shape[1]):
        curve = curves[:, c]
        per = None if periods is None else periods[:, c]
        reg = None if regimes is None else regimes[:, c]
        joined = same_branch(curve, per, reg) & ~jumps[:, c]
        runs = [(a, b) for a, b in branch_runs(joined) if b - a >= 3]
        if not runs:
            continue
        on = np.concatenate([curve[a:b] for a, b in runs])
        spread = float(on.max() - on.min())
        noise = _robust_noise(np.concatenate([np.diff(curve[a:b], 2) for a, b in runs]))
        prominence = max(0.1 * spread, 5.0 * noise, 1e-300)
        found = []
        for a, b in runs:
            peaks, _ = find_peaks(curve[a:b], prominence=prominence)
            found.extend(a + peaks)
        peaks = np.array(found, dtype=int)
        peaks = peaks[np.argsort(-curve[peaks], kind="stable")][:n_peaks]
        res_omega[c, : peaks.size] = omega[peaks]
        res_amp[c, : peaks.size] = curve[peaks]
    return res_omega.reshape(*rest, n_peaks), res_amp.reshape(*rest, n_peaks)
