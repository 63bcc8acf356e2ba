"""The reductions of the maps beyond the kernels': arrays in, arrays out.

``spectral_reductions`` runs in each task, right after its chunk kernel, on the tip samples
of the recorded windows; ``resonance_maps`` at the end of a sweep, on the whole
``tip_amplitude`` map (the one map the engine keeps in memory for it) with the ``period``
and ``regime`` maps read back from the file, which tell the branches apart.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import get_window

from sweep.variables import extra_size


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
    ``order`` dimension of the maps (``maps.EXTRA_DIM_SIZES``). A window that closes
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
    record_periods = numerics.record_periods
    n_points, n_samples = tips.shape
    n_keep = extra_size(numerics, "order")
    # a Hann taper (scipy's periodic one) for the spectrum: lines off the bins (a period
    # that does not divide the window) no longer leak into a floor; the noise fraction
    # stays on the plain window, judged at the lines of the detected period
    window = numerics.window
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
