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


def run_figure(ds: xr.Dataset, path: str | Path | None = None) -> plt.Figure:
    """The four panels of the paper's Figures 2–8 for one run of ``sweep.simulate``."""
    time = ds["time"].values
    tip = ds["tip"].values
    lower = ds["slider"].values - ds.attrs["g1"]
    upper = ds["slider"].values + ds.attrs["g2"]
    omega = float(ds.attrs["omega"])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), constrained_layout=True)

    ax = axes[0, 0]
    ax.plot(time, tip, lw=0.8, label="tip u(0,t)")
    ax.plot(time, lower, lw=0.8, color="0.45", label="stops x - g1, x + g2")
    ax.plot(time, upper, lw=0.8, color="0.45")
    ax.set(xlabel="time t [1]", ylabel="displacement [1]", title="tip and stops")
    ax.legend(loc="upper left", fontsize=8)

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
    steady = steady_window(time, omega)
    centre = steady.start + int(np.argmax(np.abs(fc[steady])))
    half = max(int(0.25 * (2.0 * math.pi / omega) / (time[1] - time[0])), 5)
    detail = slice(max(centre - half, 0), min(centre + half, time.size))
    ax.plot(time[detail], tip[detail], lw=1.0, label="tip")
    ax.plot(time[detail], lower[detail], color="0.45", lw=1.0, label="stops")
    ax.plot(time[detail], upper[detail], color="0.45", lw=1.0)
    ax.set(xlabel="time t [1]", ylabel="displacement [1]", title="detail")
    ax.legend(loc="upper left", fontsize=8)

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
