"""The reductions of the maps beyond the kernels': arrays in, arrays out.

``spectral_reductions`` runs in each task, right after its chunk kernel, on the tip samples
of the recorded windows; ``resonance_maps`` at the end of a sweep, on the whole
``tip_amplitude`` map (the one map the engine keeps in memory for it).
"""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks, get_window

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
    ``order`` dimension of the maps (``variables.EXTRA_DIM_SIZES``). The noise fraction is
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
        spectrum[p] = (amp if taper is None else _amplitudes(row, taper))[:n_keep]
        period = int(periods[p]) if periods is not None else 0
        noise[p] = _noise(row, record_periods, period)
        with np.errstate(over="ignore", invalid="ignore"):
            energy = amp[1:] ** 2
            total = energy.sum()
        dominant[p] = (1 + int(np.argmax(energy))) / record_periods if total > 0 else 0.0
    return {"spectrum": spectrum, "dominant_order": dominant, "noise_fraction": noise}


def jitter(curve: np.ndarray) -> float:
    """A curve's point-to-point noise: 1.4826 × the median |second difference| / √6, the
    standard deviation of white noise on a smooth curve (0 for fewer than 3 points)."""
    if curve.size < 3:
        return 0.0
    second = np.diff(curve, 2)
    return float(1.4826 * np.median(np.abs(second - np.median(second))) / np.sqrt(6.0))


def resonance_peak_count(n_omega: int) -> int:
    """Room for the peaks along ω: at most one per two ω values, capped at 8."""
    return max(1, min(8, n_omega // 2))


def resonance_maps(
    amplitude: np.ndarray, omega: np.ndarray, n_peaks: int
) -> tuple[np.ndarray, np.ndarray]:
    """For each curve along ω of ``amplitude`` (tip_amplitude on the grid's dims, ω first):
    the ω of its interior peaks, the ``n_peaks`` strongest first, on the other dims and
    ``peak``.

    A peak must stand out of its surroundings (scipy's prominence) by 10 % of the curve's
    range and by 5 × its noise: the scatter of its second differences (a robust MAD
    estimate), so a flat or monotone curve, or one that only jitters, has none. Unused
    slots are NaN.
    """
    rest = amplitude.shape[1:]
    curves = amplitude.reshape(amplitude.shape[0], -1)
    res_omega = np.full((curves.shape[1], n_peaks), np.nan)
    res_amp = np.full((curves.shape[1], n_peaks), np.nan)
    for c in range(curves.shape[1]):
        curve = curves[:, c]
        finite = np.isfinite(curve)
        if finite.sum() < 3:
            continue
        filled = np.where(finite, curve, np.nanmin(curve))
        spread = float(np.nanmax(curve) - np.nanmin(curve))
        peaks, _ = find_peaks(filled, prominence=max(0.1 * spread, 5.0 * jitter(filled), 1e-300))
        peaks = peaks[np.argsort(-filled[peaks], kind="stable")][:n_peaks]
        res_omega[c, : peaks.size] = omega[peaks]
        res_amp[c, : peaks.size] = filled[peaks]
    return res_omega.reshape(*rest, n_peaks), res_amp.reshape(*rest, n_peaks)
