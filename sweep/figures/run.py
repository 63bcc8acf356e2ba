"""Figures. ``run_figure`` draws the paper's four panels for one run (seed §4):
tip and both stops against time, the FFT of the tip over the run's last half, a zoomed
detail, and the contact force with every impact. ``python -m sweep simulate --plot`` and the
paper's scripts (``scripts/figure*.py``, through ``sweep.cli.scenarios``) both draw it."""

from __future__ import annotations

import math
from pathlib import Path
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from sweep.figures.common import rail_text  # noqa: E402

# The two stops, in every panel and in the force panel's impacts: (impact_stop code, label,
# colour, line style, marker); fc > 0 at the upper stop (numerics §1)
STOPS = (
    (1, "upper stop x + g2", "C3", "-", "^"),
    (-1, "lower stop x − g1", "C1", "--", "v"),
)
TIP_LABEL = "tip u(0,t)"
FORCE_LABEL = "contact force fc = −σ(0, t) [1]"

# A window is steady when the tip's rms and the slider's mean position agree between its two
# halves: rms within STEADY_RMS_CHANGE (relative), mean slider position within
# STEADY_SLIDER_SHIFT of the gap g1 + g2 (measured on the paper's runs: the viscous Figure 7
# agrees to 1e-4; the elastic ones differ by 2–30 %, their free modes never decay)
STEADY_RMS_CHANGE = 0.05
STEADY_SLIDER_SHIFT = 0.05
# head room above the largest spectral line (a factor, on the log axis) and left of 0 (a
# fraction of the axis): a line at the first bins or at the top stays clear of the spines
SPECTRUM_HEADROOM = 4.0
SPECTRUM_LEFT_MARGIN = 0.015
# with no drive (E = 0) the spectrum is on frequency and reaches past this fraction of the power
UNDRIVEN_POWER = 0.999


def driven(ds: xr.Dataset) -> bool:
    """A run with a moving support (E ≠ 0): its spectrum is on frequency / ω."""
    return float(ds.attrs["E"]) != 0.0


def steady_window(time: np.ndarray, omega: float, drive: bool = True) -> slice:
    """Indices of the last half of a run, cut to a whole number of drive periods.

    A whole number of periods keeps the drive harmonics on FFT bins (numerics §8); with no
    drive (``drive`` False) it is the last half as it is. The name says where the window is,
    not that the run is steady there: :func:`steadiness` checks that.
    """
    n = time.size
    start = n // 2
    if not drive or n < 2:
        return slice(start, n)
    dt = time[1] - time[0]
    period = 2.0 * math.pi / omega
    span = time[-1] - time[start]
    periods = math.floor(span / period + 1e-9)
    if periods >= 1:
        count = int(round(periods * period / dt))
        return slice(n - count, n)
    return slice(start, n)


class Steadiness(NamedTuple):
    """How the two halves of the spectrum's window compare (:func:`steadiness`)."""

    start: float  # the window's first time
    end: float  # its last
    rms_change: float  # tip rms, (second half − first) / the larger one
    slider_shift: float  # mean slider position, second half − first, over g1 + g2
    steady: bool

    def title(self) -> str:
        """'steady window t = a…b', or 'transient window t = a…b' and, on a second line,
        why (still growing, decaying, or the slider drifting)."""
        span = f"t = {self.start:.3g}…{self.end:.3g}"
        if self.steady:
            return f"steady window {span}"
        why = []
        if abs(self.rms_change) > STEADY_RMS_CHANGE:
            trend = "still growing" if self.rms_change > 0 else "still decaying"
            why.append(f"{trend}: tip rms {100 * self.rms_change:+.0f} % between its halves")
        if abs(self.slider_shift) > STEADY_SLIDER_SHIFT:
            why.append(f"slider drifting {self.slider_shift:+.2f} (g1 + g2)")
        return f"transient window {span}\n({'; '.join(why)})".replace("-", "−")


def _halves(window: slice, time: np.ndarray, omega: float, drive: bool) -> tuple[slice, slice]:
    """The first and last halves of ``window``: whole drive periods each where it holds two
    or more (a periodic signal's rms then agrees between them), else half the samples."""
    n = window.stop - window.start
    half = n // 2
    if drive and n >= 2:
        per_period = 2.0 * math.pi / omega / (time[1] - time[0])
        periods = math.floor(n / per_period / 2.0 + 1e-9)
        if periods >= 1:
            half = int(round(periods * per_period))
    return (
        slice(window.start, window.start + half),
        slice(window.stop - half, window.stop),
    )


def steadiness(ds: xr.Dataset) -> Steadiness:
    """Whether the run is steady over :func:`steady_window`: its tip rms and mean slider
    position are compared between the window's two halves (a run still growing, decaying or
    drifting differs there; a periodic one does not)."""
    time = ds["time"].values
    omega, drive = float(ds.attrs["omega"]), driven(ds)
    window = steady_window(time, omega, drive)
    first, last = _halves(window, time, omega, drive)
    tip, slider = ds["tip"].values, ds["slider"].values

    def rms(part: slice) -> float:
        values = tip[part]
        return float(np.sqrt(np.mean((values - values.mean()) ** 2))) if values.size else 0.0

    before, after = rms(first), rms(last)
    larger = max(before, after)
    change = (after - before) / larger if larger > 0 else 0.0
    gap = float(ds.attrs["g1"]) + float(ds.attrs["g2"])
    if slider[first].size and slider[last].size:
        shift = float(slider[last].mean() - slider[first].mean())
    else:
        shift = 0.0
    shift = shift / gap if gap > 0 else (0.0 if shift == 0 else math.copysign(math.inf, shift))
    steady = abs(change) <= STEADY_RMS_CHANGE and abs(shift) <= STEADY_SLIDER_SHIFT
    return Steadiness(float(time[window.start]), float(time[-1]), change, shift, steady)


def tip_spectrum(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """(angular frequency, amplitude) of the tip over :func:`steady_window`."""
    time = ds["time"].values
    window = steady_window(time, float(ds.attrs["omega"]), driven(ds))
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

    The tip is drawn over the two stops (each its own colour and style, so they do not seem
    to cross); a long run's detail panel is its last ``DETAIL_PERIODS`` drive periods. The
    spectrum's title says whether its window is steady (:func:`steadiness`); with no drive
    (E = 0) it is on frequency, without drive orders. The force panel marks every impact
    event at its onset with its peak force, since samples ``output_dt`` apart can miss
    impacts shorter than that. One legend, below the panels, covers no data."""
    time = ds["time"].values
    omega = float(ds.attrs["omega"])
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), layout="constrained")
    freq, amp = tip_spectrum(ds)
    if driven(ds):
        period = 2.0 * math.pi / omega
        periods = (time[-1] - time[0]) / period
        whole = f"tip and stops ({periods:.3g} drive periods)"
    else:  # no drive: the detail's time scale is the period of the tip's largest line
        period = 2.0 * math.pi / freq[1 + int(np.argmax(amp[1:]))] if amp.size > 1 else 1.0
        periods = 0.0
        whole = "tip and stops (no drive: E = 0)"

    ax = axes[0, 0]
    _tip_and_stops(ax, ds, slice(None))
    ax.set(xlabel="time t [1]", ylabel="displacement [1]", title=whole)
    _spectrum(axes[0, 1], ds, freq, amp)
    _detail(axes[1, 0], ds, period, periods)
    _force(axes[1, 1], ds)

    a = ds.attrs
    fig.suptitle(
        f"ω = {a['omega']:g}, E = {a['E']:g}, m = {a['m']:g}, κ = {a['kappa']:g}, d = {a['d']:g}, "
        f"g1 = {a['g1']:g}, g2 = {a['g2']:g}, x'(0) = {a['xdot0']:g}{rail_text(a)}  "
        f"(M = {a['M']}, Δt = {a['dt']:g}, α = {a['alpha']:g}, {a['scheme']}, {a['forcing']})",
        fontsize=9,
    )
    _legend(fig)
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def _tip_and_stops(ax, ds: xr.Dataset, part: slice) -> None:
    """The two stops (x + g2, x − g1: seed §2) under the tip (zorder), the tip drawn last."""
    time = ds["time"].values[part]
    slider = ds["slider"].values[part]
    for code, label, colour, style, _ in STOPS:
        stop = slider + ds.attrs["g2"] if code > 0 else slider - ds.attrs["g1"]
        ax.plot(time, stop, lw=0.7, color=colour, ls=style, zorder=2, label=label)
    ax.plot(time, ds["tip"].values[part], lw=0.7, color="C0", zorder=3, label=TIP_LABEL)


def _spectrum(ax, ds: xr.Dataset, freq: np.ndarray, amp: np.ndarray) -> None:
    """The tip's spectrum: on frequency / ω with the drive orders for a driven run, on
    frequency for an undriven one; the largest line marked, with head room above it."""
    omega = float(ds.attrs["omega"])
    drive = driven(ds)
    x = freq / omega if drive else freq
    if drive:
        top = min(max(12.0, 400.0 / omega), x[-1])
    else:  # up to where the tip's spectrum holds UNDRIVEN_POWER of its power, and a quarter
        power = np.cumsum(amp[1:] ** 2)
        reach = int(np.searchsorted(power, UNDRIVEN_POWER * power[-1])) if power.size else 0
        top = min(1.25 * x[1 + reach], x[-1]) if x.size > 1 else 1.0
    keep = (x > 0) & (x <= top)
    shown = np.maximum(amp[keep], 1e-12)
    ax.semilogy(x[keep], shown, lw=0.8, color="C4")  # the y label names it
    if drive:  # odd harmonics solid, even dashed
        for k in range(1, int(top) + 1):
            odd = k % 2 == 1
            label = {1: "odd orders kω", 2: "even orders kω"}.get(k)  # once each in the legend
            ax.axvline(
                k, color="C3" if odd else "0.5", lw=0.6, alpha=0.45, ls="-" if odd else "--",
                label=label,
            )  # fmt: skip
    if shown.size:
        peak = int(np.argmax(shown))
        where = f"{x[keep][peak]:.3g}{'ω' if drive else ''}"
        ax.plot(
            x[keep][peak], shown[peak] * 1.6, "v", ms=6, color="k", ls="none", zorder=4,
            label=f"largest line: {shown[peak]:.3g} at {where}",
        )  # fmt: skip
        bottom = max(float(shown.min()), float(shown[peak]) * 1e-9) / 2.0
        ax.set_ylim(bottom, float(shown[peak]) * SPECTRUM_HEADROOM)
    ax.set_xlim(-SPECTRUM_LEFT_MARGIN * top, top)
    window = steadiness(ds)
    ax.set_title(f"tip spectrum, {window.title()}", fontsize=9)
    ax.set(
        xlabel="frequency / ω [1]" if drive else "angular frequency [1] (no drive: E = 0)",
        ylabel="|FFT(tip)| [1]",
    )


def _detail(ax, ds: xr.Dataset, period: float, periods: float) -> None:
    """A long run's last DETAIL_PERIODS drive periods, else a quarter ``period`` either side
    of the largest impact (by its event's peak force) in the run's last half."""
    time = ds["time"].values
    if periods > LONG_RUN_PERIODS:
        # from the last sample at or before T − 3 periods: the whole three are shown
        start = time[-1] - DETAIL_PERIODS * period
        first = max(int(np.searchsorted(time, start, side="right")) - 1, 0)
        part = slice(first, time.size)
        title = f"last {DETAIL_PERIODS} drive periods"
    else:
        steady = steady_window(time, float(ds.attrs["omega"]), driven(ds))
        onset, peaks = _events(ds)
        late = onset >= time[steady.start]
        if late.any():  # the event's peak lies after its onset: centre on the onset
            at = onset[late][int(np.argmax(np.abs(peaks[late])))]
            centre = min(int(np.searchsorted(time, at)), time.size - 1)
        else:
            fc = ds["contact_force"].values
            centre = steady.start + int(np.argmax(np.abs(fc[steady])))
        half = max(int(0.25 * period / (time[1] - time[0])), 5)
        part = slice(max(centre - half, 0), min(centre + half, time.size))
        title = "detail at the largest contact force"
    _tip_and_stops(ax, ds, part)
    ax.set(xlabel="time t [1]", ylabel="displacement [1]", title=title)


def _events(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray]:
    """(onset time, signed peak force) of every impact event the run kept: + at the upper
    stop, where fc > 0 (numerics §1); empty for a Dataset without events."""
    if "impact_time" not in ds:
        return np.empty(0), np.empty(0)
    sign = ds["impact_stop"].values.astype(float)
    return ds["impact_time"].values, sign * ds["impact_peak_force"].values


def _force(ax, ds: xr.Dataset) -> None:
    """The sampled contact force, and every impact as a stem at its onset up to its peak force,
    in its stop's colour: samples ``output_dt`` apart miss impacts shorter than that."""
    time = ds["time"].values
    ax.plot(
        time, ds["contact_force"].values, lw=0.5, color="C2", zorder=3,
        label=f"fc sampled every {float(ds.attrs.get('output_dt', time[1] - time[0])):.3g}",
    )  # fmt: skip
    onset, peaks = _events(ds)
    codes = ds["impact_stop"].values if "impact_time" in ds else np.empty(0)
    for code, stop, colour, _, marker in STOPS:
        hit = codes == code
        ax.vlines(onset[hit], 0.0, peaks[hit], color=colour, lw=0.5, alpha=0.6, zorder=2)
        ax.plot(
            onset[hit], peaks[hit], marker, ms=3, color=colour, ls="none", zorder=4,
            label=f"impact peak force, {stop} ({int(hit.sum())})",
        )  # fmt: skip
    kept, total = onset.size, int(ds["n_impacts"]) if "n_impacts" in ds else onset.size
    title = f"contact force: {total} impacts"
    if kept < total:  # max_memory held only some (sweep.simulate warns)
        title += f" ({kept} kept as events)"
    ax.set(xlabel="time t [1]", ylabel=FORCE_LABEL, title=title)


def _legend(fig: plt.Figure) -> None:
    """One legend for the four panels, below them (outside every axes, so it covers no data);
    an entry shared by two panels (the tip, the stops) is listed once."""
    handles, labels = [], []
    for ax in fig.axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=8, frameon=False)
