"""The tip spectrum against aliasing: the default sampling against a finely
sampled one at the same time step, and the window's Fourier coefficients against analytic ones.

The kernel samples the tip every period/samples_per_period with no filter before it, so the
default must sample fast enough, and the window's end, where a chaotic tip does not come back
to its start, must not fill the broadband bins (``reductions._window_amplitudes``).
"""

import math

import numpy as np
import pytest

from sweep.analysis.spectra import _amplitudes, spectral_reductions
from sweep.engine.compute import compute_points
from sweep.spec.grid import make_spec
from sweep.spec.numerics import SWEEP_NUMERICS_DEFAULTS
from sweep.variables.attributes import numeric_attributes

DEFAULT_S = SWEEP_NUMERICS_DEFAULTS["samples_per_period"]
FINE_S = 16 * DEFAULT_S  # the reference: 4096 samples a period
R = 8  # record periods: a short window, 8 × 16 + 1 bins
SHORT = {"record_periods": R, "transient_periods": 20, "max_transient_periods": 20}
# E = 0.2 broadband points, period 0 (not settled) in a 20-period transient: A chaotic on the
# brief's line (its spectrum is aliased beyond order 64 and 128), B from the default grid
# (nearly all broadband, its window's end jumps by 0.6 of its amplitude)
POINTS = {
    "A": {"omega": 15.0, "m": 0.1, "kappa": 1e5, "d": 0.001},
    "B": {"omega": 42.5, "m": 1.0, "kappa": 1e4, "d": 0.001},
}


def fixed_step(point: dict) -> float:
    """A dt that every sampling here divides into whole steps of one Δt_p: the contact cap's
    step rounded down to P/(FINE_S·k), so only the sampling differs between the runs."""
    period = 2 * math.pi / point["omega"]
    cap = 0.1 / math.sqrt(point["kappa"] * (2 * 25 + 1 / point["m"]))
    return period / (FINE_S * math.ceil(period / (cap * FINE_S))) * (1 + 1e-9)


def run_point(point: dict, samples_per_period: int | None = None) -> dict:
    numerics = {**SHORT, "dt": fixed_step(point)}
    if samples_per_period is not None:
        numerics["samples_per_period"] = samples_per_period
    spec = make_spec({name: [value] for name, value in point.items()}, {"E": 0.2}, numerics)
    return compute_points(spec, spec.points(0, 1))


def broadband_error(spectrum: np.ndarray, reference: np.ndarray) -> float:
    """The largest relative error over the broadband bins (off the integer orders) holding at
    least 1e-3 of the largest line."""
    order = np.arange(reference.size)
    kept = (order % R != 0) & (reference >= 1e-3 * reference[1:].max())
    assert kept.sum() >= 40  # broadband: most of the 128 bins between the lines count
    return float(np.max(np.abs(spectrum[kept] / reference[kept] - 1)))


@pytest.mark.parametrize("name", sorted(POINTS))
def test_broadband_spectrum_at_the_default_sampling_matches_a_fine_one(name):
    point = POINTS[name]
    fine = run_point(point, FINE_S)
    default = run_point(point)
    old = run_point(point, 64)  # the default before the aliasing check
    for run in (fine, default, old):
        assert run["status"][0] == 0 and run["period"][0] == 0
        assert run["time_step"][0] == fine["time_step"][0]  # one Δt_p: only the sampling differs
    assert fine["noise_fraction"][0] > 1e-3
    reference = fine["spectrum"][0]
    assert broadband_error(default["spectrum"][0], reference) < 0.02
    assert broadband_error(old["spectrum"][0], reference) > 0.02


def test_a_window_that_does_not_close_reads_its_fourier_coefficients():
    """u = exp(−λt/T) over the window: c_j = (1 − e^{−λ})/(λ + 2πij) exactly. The corrected
    coefficients are off by Euler–Maclaurin's next term, (ω_jΔ)⁴/720 relative (3.2e-5 at
    order 16, 256 samples a period). The plain FFT, the trapezoid rule with u(T) taken as
    u(0), is off by (u(0) − u(T))/(2N) in every bin: 20 % of c_j at order 16, where it
    reads amplitudes 0.7 % high."""
    nm = make_spec({"omega": [10.0]}, {}, {"record_periods": R}).numerics
    n = R * DEFAULT_S
    decay = np.exp(-3.0 * np.arange(n) / n)
    j = np.arange(16 * R + 1)
    exact = np.abs((1 - np.exp(-3.0)) / (3.0 + 2j * np.pi * j))
    exact[1:] *= 2
    spectrum = spectral_reductions(decay[None], nm, np.array([0]))["spectrum"][0]
    phase = 2 * np.pi * j / DEFAULT_S / R  # ω_j·Δ
    np.testing.assert_array_less(np.abs(spectrum / exact - 1), 1e-12 + 1.1 * phase**4 / 720)
    assert np.abs(spectrum / exact - 1).max() > 0.5 * phase[-1] ** 4 / 720  # the next term
    coefficients = (1 - np.exp(-3.0)) / (3.0 + 2j * np.pi * j)
    offset = np.fft.rfft(decay)[: j.size] / n - coefficients
    np.testing.assert_allclose(offset, (1 - np.exp(-3.0)) / (2 * n), rtol=0.1)
    assert abs(offset[-1] / coefficients[-1]) == pytest.approx(np.pi * j[-1] / n, rel=0.01)
    assert _amplitudes(decay)[j[-1]] / exact[-1] - 1 > 5e-3


def test_a_sine_reads_its_amplitude_on_its_bin_at_the_default_sampling():
    """A sine of amplitude 0.3 at order 3.25 on a bin: exactly 0.3 there when the window is
    known to close (period 4, dividing the 8 periods), within the end estimate's error
    otherwise, nothing elsewhere; its dominant order 3.25 and no broadband energy."""
    nm = make_spec({"omega": [10.0]}, {}, {"record_periods": R}).numerics
    assert nm.samples_per_period == DEFAULT_S == 256
    t = np.arange(R * DEFAULT_S) / DEFAULT_S  # in drive periods
    sine = 0.3 * np.sin(2 * np.pi * 3.25 * t + 0.4)
    out = spectral_reductions(np.stack([sine, sine]), nm, np.array([4, 0]))
    closed, unknown = out["spectrum"]
    line = int(3.25 * R)
    assert closed[line] == pytest.approx(0.3, rel=1e-12)
    assert np.delete(closed, line).max() < 1e-14
    assert unknown[line] == pytest.approx(0.3, rel=1e-8)
    assert np.delete(unknown, line).max() < 1e-9
    assert out["dominant_order"].tolist() == [3.25, 3.25]
    assert out["noise_fraction"][0] < 1e-25  # on the lines of period 4


def test_a_line_beyond_max_order_no_longer_folds_onto_the_kept_bins():
    """A sine at order 60, beyond max_order 16: at 64 samples a period it folds onto order
    64 − 60 = 4 with its whole amplitude; at the default 256 the kept bins never see it."""
    for samples, folded in ((64, 0.3), (DEFAULT_S, 0.0)):
        nm = make_spec(
            {"omega": [10.0]}, {}, {"record_periods": R, "samples_per_period": samples}
        ).numerics
        t = np.arange(R * samples) / samples
        spectrum = spectral_reductions(0.3 * np.sin(2 * np.pi * 60 * t)[None], nm, np.array([1]))
        assert spectrum["spectrum"][0][4 * R] == pytest.approx(folded, abs=1e-12)
        assert np.delete(spectrum["spectrum"][0], 4 * R).max() < 1e-12


def test_the_spectrum_says_how_it_was_sampled_and_max_order_stays_below_nyquist():
    nm = make_spec({"omega": [10.0]}, {}, {}).numerics
    attrs = numeric_attributes("spectrum", nm)
    assert attrs["samples_per_period"] == 256 and attrs["record_periods"] == 40
    assert attrs["max_order"] == 16 and attrs["window"] == "none"
    assert "no filter" in attrs["spectrum_sampling"]
    assert "Euler-Maclaurin" in attrs["spectrum_estimate"]
    for name in ("dominant_frequency", "noise_fraction"):
        assert numeric_attributes(name, nm)["samples_per_period"] == 256
    assert make_spec({"omega": [10.0]}, {}, {"max_order": 128}).numerics.max_order == 128
    with pytest.raises(ValueError, match=r"max_order must be <= samples_per_period / 2 = 128"):
        make_spec({"omega": [10.0]}, {}, {"max_order": 129})
