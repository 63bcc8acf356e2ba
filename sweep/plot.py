"""Figures. ``run_figure`` draws the paper's four panels for one run (seed §4):
tip and both stops against time, the FFT of the tip over a steady window, a zoomed
detail, and the contact force."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402


def steady_window(time: np.ndarray, omega: float) -> slice:
    """Indices of the last half of a run, cut to a whole number of drive periods.

    A whole number of periods keeps the drive harmonics on FFT bins (NOTES §8).
    """
    n = time.size
    start = n // 2
    dt = time[1] - time[0]
    period = 2.0 * math.pi / omega
    span = time[-1] - time[start]
    periods = math.floor(span / period + 1e-9)
    if periods >= 1:
        count = int(round(periods * period / dt))
        return slice(n - count, n)
    return slice(start, n)


def tip_spectrum(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """(angular frequency, amplitude) of the tip over :func:`steady_window`."""
    time = ds["time"].values
    window = steady_window(time, float(ds.attrs["omega"]))
    tip = ds["tip"].values[window]
    dt = time[1] - time[0]
    amp = np.abs(np.fft.rfft(tip - tip.mean())) * 2.0 / tip.size
    freq = 2.0 * math.pi * np.fft.rfftfreq(tip.size, dt)
    return freq, amp


# a run of more drive periods than this is "long": its trace is a band at figure width, so the
# detail panel shows its last DETAIL_PERIODS periods instead of a quarter period at an impact
LONG_RUN_PERIODS = 40
DETAIL_PERIODS = 3


def run_figure(ds: xr.Dataset, path: str | Path | None = None) -> plt.Figure:
    """The four panels of the paper's Figures 2–8 for one run of ``sweep.simulate``.

    The tip is drawn over the stops (they are thin grey lines beneath it), so a long run's
    tip band is not hidden under them; a long run's detail panel is its last
    ``DETAIL_PERIODS`` drive periods."""
    time = ds["time"].values
    tip = ds["tip"].values
    lower = ds["slider"].values - ds.attrs["g1"]
    upper = ds["slider"].values + ds.attrs["g2"]
    omega = float(ds.attrs["omega"])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), constrained_layout=True)

    period = 2.0 * math.pi / omega
    periods = (time[-1] - time[0]) / period
    ax = axes[0, 0]
    _tip_and_stops(ax, time, tip, lower, upper, slice(None))
    ax.set(
        xlabel="time t [1]",
        ylabel="displacement [1]",
        title=f"tip and stops ({periods:.3g} drive periods)",
    )

    ax = axes[0, 1]
    freq, amp = tip_spectrum(ds)
    order = freq / omega
    top = min(max(12.0, 400.0 / omega), order[-1])
    keep = (order > 0) & (order <= top)
    ax.semilogy(order[keep], np.maximum(amp[keep], 1e-12), lw=0.8)
    for k in range(1, int(top) + 1):  # odd harmonics solid, even dashed
        ax.axvline(k, color="C3" if k % 2 else "0.5", lw=0.6, alpha=0.45, ls="-" if k % 2 else "--")
    ax.set(
        xlim=(0, top),
        xlabel="frequency / ω [1]",
        ylabel="|FFT(tip)| [1]",
        title="tip spectrum, steady window (red: odd orders)",
    )

    ax = axes[1, 0]
    fc = ds["contact_force"].values
    if periods > LONG_RUN_PERIODS:
        # from the last sample at or before T − 3 periods: the whole three are shown
        start = time[-1] - DETAIL_PERIODS * period
        first = max(int(np.searchsorted(time, start, side="right")) - 1, 0)
        detail = slice(first, time.size)
        title = f"last {DETAIL_PERIODS} drive periods"
    else:  # a quarter period either side of the largest contact force of the steady half
        steady = steady_window(time, omega)
        centre = steady.start + int(np.argmax(np.abs(fc[steady])))
        half = max(int(0.25 * period / (time[1] - time[0])), 5)
        detail = slice(max(centre - half, 0), min(centre + half, time.size))
        title = "detail at the largest contact force"
    _tip_and_stops(ax, time, tip, lower, upper, detail)
    ax.set(xlabel="time t [1]", ylabel="displacement [1]", title=title)

    ax = axes[1, 1]
    ax.plot(time, fc, lw=0.6, color="C2")
    ax.set(xlabel="time t [1]", ylabel="contact force [1]", title="contact force (tip on slider)")

    a = ds.attrs
    fig.suptitle(
        f"ω = {a['omega']:g}, E = {a['E']:g}, m = {a['m']:g}, κ = {a['kappa']:g}, d = {a['d']:g}, "
        f"g1 = {a['g1']:g}, g2 = {a['g2']:g}, x'(0) = {a['xdot0']:g}  "
        f"(M = {a['M']}, Δt = {a['dt']:g}, α = {a['alpha']:g}, {a['scheme']}, {a['forcing']})",
        fontsize=9,
    )
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def _tip_and_stops(ax, time, tip, lower, upper, part: slice) -> None:
    """The stops as thin grey lines under the tip (zorder), and a legend."""
    ax.plot(time[part], lower[part], lw=0.6, color="0.55", zorder=2, label="stops x - g1, x + g2")
    ax.plot(time[part], upper[part], lw=0.6, color="0.55", zorder=2)
    ax.plot(time[part], tip[part], lw=0.7, color="C0", zorder=3, label="tip u(0,t)")
    ax.legend(loc="upper left", fontsize=8)
