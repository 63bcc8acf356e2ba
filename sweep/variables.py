"""Every variable of a sweep's maps declared once: dims, units, long_name (style §5); those
of one run's file are in ``sweep.run_variables``, those of a basin sweep's attractors in
``sweep.basins``.

The tables drive the datasets built by ``simulate`` and the sweep, their netCDF
attributes, and the README's variable list. All quantities are nondimensional (numerics
intro): CF spells that unit "1", rates per unit of nondimensional time too (the Lyapunov
exponents were "1/time", which UDUNITS cannot parse: the CF checker's one error).
"""

from __future__ import annotations

import numpy as np

from kernels import (
    RESOLVED_CONTACT,
    status,
)
from sweep import params
from sweep.attributes import lyapunov_attributes
from sweep.verdict import REGIME_RULES, REGIMES

# --- sweep maps: name → (dims beyond the grid's, dtype, units, long_name) ------------------
MAP_VARIABLES: dict[str, tuple[tuple[str, ...], str, str, str]] = {
    "tip_amplitude": ((), "f8", "1", "tip amplitude, half the peak-to-peak u(0,t) over the window"),
    "tip_rms": ((), "f8", "1", "root mean square of u(0,t) over the window"),
    "slider_range": ((), "f8", "1", "range (max - min) of the slider position over the window"),
    "slider_drift": ((), "f8", "1", "mean slider velocity over the window"),
    "spectrum": (
        ("order",),
        "f8",
        "1",
        "one-sided amplitude spectrum of u(0,t) over the window, twice the modulus of its "
        "Fourier coefficients (spectrum_estimate; 2|FFT(w u)|/sum(w) with numerics window "
        "hann), on frequency / omega",
    ),
    "dominant_frequency": (
        (),
        "f8",
        "1",
        "angular frequency of the largest non-constant spectral line of u(0,t)",
    ),
    "noise_fraction": (
        (),
        "f8",
        "1",
        "fraction of the tip's spectral energy away from the multiples of omega/n, n the "
        "detected period (omega/2 when none): broadband",
    ),
    "impacts_per_period": ((), "f8", "1", "contact onsets per drive period over the window"),
    "contact_fraction": ((), "f8", "1", "fraction of the window with the tip in contact"),
    "max_penetration": ((), "f8", "1", "largest penetration of the tip into a stop in the window"),
    "max_contact_force": ((), "f8", "1", "largest |contact force| in the window"),
    "mean_impact_velocity": (
        (),
        "f8",
        "1",
        "mean impact velocity |u_t(0,t) - x'(t)| over the window's contact onsets, at the "
        "last step before each (the approach); 0 without impacts",
    ),
    "max_impact_velocity": (
        (),
        "f8",
        "1",
        "largest impact velocity |u_t(0,t) - x'(t)| over the window's contact onsets; 0 "
        "without impacts",
    ),
    "period": (
        (),
        "i4",
        "1",
        "smallest n <= period_max with stroboscopic (tip, tip velocity, gap) repeating every "
        "n drive periods within period_tol times the orbit's size (the tip's range over the "
        "window; omega times it for the velocity); 0: none or not steady (quasi-periodic, "
        "chaotic or still settling); -1: not computed",
    ),
    "strobe_tip": (
        ("strobe",),
        "f8",
        "1",
        "tip u(0,t) at the last drive-period boundaries of the window (stroboscopic samples)",
    ),
    "strobe_tip_velocity": (
        ("strobe",),
        "f8",
        "1",
        "tip velocity u_t(0,t) at the same drive-period boundaries (Poincare section)",
    ),
    "strobe_slider": (
        ("strobe",),
        "f8",
        "1",
        "slider position x(t) at the same drive-period boundaries (Poincare section)",
    ),
    "transient_periods_used": (
        (),
        "i4",
        "1",
        "drive periods of transient simulated before the window (grown in blocks of "
        "transient_periods until steady, up to max_transient_periods)",
    ),
    "steady": (
        (),
        "i1",
        "1",
        "1 where the window began on a stroboscopic state repeating every n <= period_max "
        "periods within steady_tol; 0: not settled (quasi-periodic, chaotic or too slow)",
    ),
    "time_step": ((), "f8", "1", "time step used at this point (whole steps per drive period)"),
    "contact_resolution": (
        (),
        "f8",
        "1",
        "time step times the contact frequency sqrt(kappa (2/h + 1/m)); impacts are resolved "
        f"up to {RESOLVED_CONTACT:g} (numerics §8), beyond it with impacts status is "
        "contact_under_resolved",
    ),
    "status": ((), "i1", "1", "kernel status of the grid point"),
    # the state at the window's end (drive phase 0): what a continuation carries (numerics §10)
    "final_u": (("node",), "f8", "1", "beam displacement u at the nodes at the window's end"),
    "final_v": (("node",), "f8", "1", "beam velocity u_t at the nodes at the window's end"),
    "final_a": (
        ("node",),
        "f8",
        "1",
        "beam acceleration of the HHT state at the nodes at the window's end",
    ),
    "final_x": ((), "f8", "1", "slider position x at the window's end"),
    "final_xdot": ((), "f8", "1", "slider velocity x' at the window's end"),
    "final_xddot": ((), "f8", "1", "slider acceleration x'' of the HHT state at the window's end"),
    "final_contact_force": ((), "f8", "1", "contact force fc at the window's end"),
    "lyapunov": (
        ("exponent",),
        "f8",
        "1",
        "largest Lyapunov exponents of the HHT map over the window per unit time, by "
        "decreasing value (exact tangent map, contact events located inside the step, numerics "
        "§9, §11); judge their sign with lyapunov_error, or read regime",
    ),
    "lyapunov_error": (
        ("exponent",),
        "f8",
        "1",
        "error of each exponent: the standard error of the means of 8 consecutive blocks of "
        "the window (whole orbits of a periodic point), or half the range of the running "
        "estimate over the last block where larger (a tangent vector turned by a complex "
        "pair of multipliers)",
    ),
    "regime": (
        (),
        "i1",
        "1",
        "what the point is, from status, dt_sensitive, impacts, period and the leading "
        "exponent with its error (never the sign of a raw exponent alone); see comment",
    ),
    "floquet_modulus": (
        (),
        "f8",
        "1",
        "largest |Floquet multiplier| of the periodic orbit: eigenvalues of the Jacobian of "
        "the period-n stroboscopic map at its Newton-corrected fixed point, n the true period; "
        "NaN: not periodic or Newton did not converge",
    ),
    "floquet_argument": (
        (),
        "f8",
        "rad",
        "argument of that multiplier: pi at a period doubling, 0 at a fold, else a "
        "Neimark-Sacker pair",
    ),
    "floquet_residual": (
        (),
        "f8",
        "1",
        "relative residual |P^n(z) - z| / |z| of the fixed point the multipliers belong to, "
        "in the norm (u, v/omega_ref, x, x'/omega_ref); converged <= 1e-10",
    ),
    "refined_tip_amplitude": (
        ("refinement",),
        "f8",
        "1",
        "tip_amplitude of the same point run at time_step / refinement",
    ),
    "refined_period": (("refinement",), "i4", "1", "period of the same point run there"),
    "refined_lyapunov": (
        ("refinement",),
        "f8",
        "1",
        "leading Lyapunov exponent of the same point run there",
    ),
    "refined_floquet_modulus": (
        ("refinement",),
        "f8",
        "1",
        "floquet_modulus of the same point run there",
    ),
    "dt_sensitive": (
        (),
        "i1",
        "1",
        "1 where a refined run changes the period, takes |mu| across 1, or moves an exponent "
        "by more than its error plus refine_tol of its size: numerical, not physical, "
        "behaviour (an amplitude that jitters, as chaos does, is not a flag)",
    ),
}
# variables a sweep writes only when its numerics ask for them
OPTIONAL_VARIABLES = {
    "refined_tip_amplitude": lambda nm: nm["refine"],
    "refined_period": lambda nm: nm["refine"],
    "refined_lyapunov": lambda nm: nm["refine"],
    "refined_floquet_modulus": lambda nm: nm["refine"] and nm["floquet"],
    "dt_sensitive": lambda nm: nm["refine"],
    "lyapunov": lambda nm: nm["lyapunov_count"] > 0,
    "lyapunov_error": lambda nm: nm["lyapunov_count"] > 0,
    "floquet_modulus": lambda nm: nm["floquet"],
    "floquet_argument": lambda nm: nm["floquet"],
    "floquet_residual": lambda nm: nm["floquet"],
}


def map_variables(numerics: dict) -> dict:
    """The map variables a sweep with these numerics writes (MAP_VARIABLES, less those of
    OPTIONAL_VARIABLES it does not ask for)."""
    return {
        name: spec
        for name, spec in MAP_VARIABLES.items()
        if name not in OPTIONAL_VARIABLES or OPTIONAL_VARIABLES[name](numerics)
    }


# attributes a map variable takes from the numerics: the tolerances its test used
NUMERIC_ATTRIBUTES = {
    "period": ("period_tol", "period_max"),
    "steady": ("steady_tol", "max_transient_periods"),
    "contact_resolution": ("max_contact_resolution",),
    "dt_sensitive": ("refine_tol", "refine_levels"),
    "spectrum": ("samples_per_period", "record_periods", "max_order", "window"),
    "dominant_frequency": ("samples_per_period", "record_periods"),
    "noise_fraction": ("samples_per_period", "record_periods"),
}
# how the spectrum is computed from the tip's samples (sweep.reductions.spectral_reductions)
SPECTRUM_METHOD = {
    "spectrum_sampling": (
        "u(0,t) at t_start + i*P/samples_per_period, i = 0 ... record_periods*samples_per_period"
        " - 1, P = 2*pi/omega: point samples, no filter before them (content beyond "
        "samples_per_period/2 orders folds onto the bins); bin j is order j/record_periods"
    ),
    "spectrum_estimate": (
        "window none: over whole periods of the detected orbit (period n dividing "
        "record_periods) the plain FFT, 2|FFT(u)|/N; any other window the Fourier coefficients "
        "(1/T) integral of u exp(-i omega_j t) over the window T, the FFT with its end corrected "
        "(trapezoid rule and Euler-Maclaurin to second order in the sample interval, u(T) and "
        "the end slopes extrapolated from the samples). window hann: 2|FFT(w u)|/sum(w)"
    ),
}


# the map variables computed from the tangent vectors (lyapunov_attributes)
LYAPUNOV_MAP_VARIABLES = ("lyapunov", "lyapunov_error", "refined_lyapunov")


def numeric_attributes(name: str, numerics: dict) -> dict:
    """``name``'s NUMERIC_ATTRIBUTES with this sweep's values, for an exponent's variable
    how its tangent vectors were normed, started and renormalised, and for the spectrum how
    it was sampled and estimated (SPECTRUM_METHOD)."""
    attrs = {key: numerics[key] for key in NUMERIC_ATTRIBUTES.get(name, ())}
    if name in LYAPUNOV_MAP_VARIABLES:
        attrs.update(lyapunov_attributes())
    if name == "spectrum":
        attrs.update(SPECTRUM_METHOD)
    return attrs


def flag_attributes(name: str) -> dict:
    """The CF flag attributes (flag_values, flag_meanings, and what each means) of a flag
    variable; {} for any other."""
    if name == "status":
        codes = sorted(status.MEANINGS)
        meanings, comment = status.MEANINGS, "; ".join(status.explain(c) for c in codes)
    elif name == "regime":
        codes = sorted(REGIMES)
        meanings = REGIMES
        comment = "; ".join(f"{REGIMES[c]}: {REGIME_RULES[c]}" for c in codes)
    elif name in ("steady", "dt_sensitive"):
        codes, meanings, comment = [0, 1], {0: "no", 1: "yes"}, None
    else:
        return {}
    attrs = {
        "flag_values": np.array(codes, dtype=np.int8),
        "flag_meanings": " ".join(meanings[c] for c in codes),
    }
    if comment:
        attrs["comment"] = comment
    return attrs


# Which kernel output fills each map variable the kernels compute under another name or as a
# component (kernels.ChunkOutputs field; the component on the strobe's and the slider's last
# axis, on the beam's second, or None for the field as it is); those named as
# their field (ChunkOutputs' per-point fields, before "tips") are copied as they are, the
# others are reductions (sweep.reductions, sweep.floquet, sweep.verdict). The strobe
# variables keep the last strobe_count rows (extra_size "strobe").
KERNEL_SOURCES: dict[str, tuple[str, int | None]] = {
    "strobe_tip": ("strobe", 0),
    "strobe_tip_velocity": ("strobe", 1),
    "strobe_slider": ("strobe", 3),
    "status": ("codes", None),
    "transient_periods_used": ("transient_used", None),
    "steady": ("steady", None),
    "final_u": ("final_beam", 0),
    "final_v": ("final_beam", 1),
    "final_a": ("final_beam", 2),
    "final_x": ("final_slider", 0),
    "final_xdot": ("final_slider", 1),
    "final_xddot": ("final_slider", 2),
    "final_contact_force": ("final_slider", 3),
}
# stored without zlib: the spectrum's full-precision amplitudes over many decades compress
# by 13 % and cost more time than every other variable together (store.MapsWriter)
UNCOMPRESSED = frozenset({"spectrum"})


# the size of each dimension a map variable adds beyond the grid's, from the numerics
# (flox's new_dims_func): the file, failed chunks and the size limits all use these
EXTRA_DIM_SIZES = {
    "order": lambda nm: nm["max_order"] * nm["record_periods"] + 1,  # FFT bins kept
    "strobe": lambda nm: nm["strobe_count"],
    "node": lambda nm: nm["M"],  # the beam's unknowns u_0 … u_{M−1}
    "exponent": lambda nm: nm["lyapunov_count"],
    "refinement": lambda nm: nm["refine_levels"],
}


def extra_size(numerics: dict, dim: str) -> int:
    """Length of a map variable's extra dimension ``dim`` (EXTRA_DIM_SIZES)."""
    return int(EXTRA_DIM_SIZES[dim](numerics))


def map_bytes_per_point(numerics: dict) -> int:
    """Bytes one grid point takes in the map variables, uncompressed."""
    total = 0
    for extra, dtype, _, _ in map_variables(numerics).values():
        count = 1
        for dim in extra:
            count *= extra_size(numerics, dim)
        total += count * np.dtype(dtype).itemsize
    return total


# the model parameters' from their table (sweep.params.MODEL), then the other dims'
MAP_COORDINATES: dict[str, tuple[str, str]] = {
    **{name: ("1", p.long_name) for name, p in params.MODEL.items()},
    "direction": ("1", "continuation direction along its axis: up (ascending) or down"),
    "node": ("1", "beam node position y_i = i/M (0 = free end)"),
    "exponent": ("1", "Lyapunov exponent, by decreasing value"),
    "refinement": ("1", "time step divisor of a refined run (time_step / refinement)"),
    "order": ("1", "frequency / omega (harmonic order)"),
    "strobe": ("1", "stroboscopic sample, counted back from the last (-1 = last)"),
    # counted from 1, as exponent: peak 1 the strongest, as exponent 1 is the largest
    "peak": ("1", "resonance peak, by decreasing tip amplitude (1 = the strongest)"),
}
RESONANCE_VARIABLES: dict[str, tuple[str, str]] = {
    "resonance_omega": ("1", "omega of a peak of tip_amplitude along omega"),
    "resonance_amplitude": ("1", "tip_amplitude at that peak"),
}
