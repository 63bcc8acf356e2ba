"""Every output variable declared once: dims, units, long_name (style §5).

The tables drive the datasets built by ``simulate`` and the sweep, their netCDF
attributes, and the README's variable list. All quantities are nondimensional (numerics
intro): CF spells that unit "1", rates per unit of nondimensional time too (the Lyapunov
exponents were "1/time", which UDUNITS cannot parse: the CF checker's one error).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from kernels import (
    COLUMN,
    EVENT_COLUMNS,
    LAMBDA1_SQUARED,
    RESOLVED_CONTACT,
    SAMPLE_COLUMNS,
    status,
)
from sweep.verdict import REGIME_RULES, REGIMES

# name: (units, long_name); the kernel records those named in containers.SAMPLE_COLUMNS, in
# that column; the others are derived here
RUN_VARIABLES: dict[str, tuple[str, str]] = {
    "tip": ("1", "beam tip displacement u(0,t)"),
    "tip_velocity": ("1", "beam tip velocity u_t(0,t)"),
    "slider": ("1", "slider position x(t)"),
    "slider_velocity": ("1", "slider velocity x'(t)"),
    "contact_force": (
        "1",
        "force of the tip on the slider, kappa*[(u0-x-g2)+ - (x-g1-u0)+], positive towards +x",
    ),
    "support": ("1", "support displacement phi(t) = E sin(omega t)"),
    "kinetic_energy": ("1", "beam kinetic energy 1/2 v'Wv"),
    "elastic_energy": (
        "1",
        "beam elastic energy -1/2 a2 w'WHw, w relative to the support",
    ),
    "contact_energy": ("1", "energy stored in the compressed stop"),
    "slider_energy": ("1", "slider kinetic energy 1/2 m x'^2"),
    "support_work": ("1", "work done on the beam by the support since t = 0"),
    "viscous_dissipation": (
        "1",
        "energy dissipated by Kelvin-Voigt viscosity since t = 0",
    ),
    "total_energy": ("1", "kinetic + elastic + contact + slider energy"),
    "energy_balance_error": (
        "1",
        "total_energy(t) - total_energy(0) - support_work + viscous_dissipation",
    ),
}
ENERGY_VARIABLES = (
    "kinetic_energy",
    "elastic_energy",
    "contact_energy",
    "slider_energy",
    "support_work",
    "viscous_dissipation",
    "total_energy",
    "energy_balance_error",
)
RUN_SUMMARIES: dict[str, tuple[str, str]] = {
    "n_impacts": ("1", "number of impacts (contact onsets)"),
    "contact_fraction": ("1", "fraction of time steps with the tip in contact"),
    "max_penetration": ("1", "largest penetration of the tip into a stop"),
    "max_contact_force": ("1", "largest |contact_force|"),
}
LYAPUNOV_VARIABLES: dict[str, tuple[str, str]] = {
    "lyapunov": (
        "1",
        "largest Lyapunov exponents of the HHT map per unit time (tangent map, numerics §9)",
    ),
    "lyapunov_running": (
        "1",
        "running estimate of the Lyapunov exponents: log-norm sums over the time so far",
    ),
}
# How the tangent vectors behind the exponents are normed, started and renormalised
# (kernels.tangent, numerics §9): the exponents' numbers depend on each, so a run's and a
# sweep's Lyapunov variables carry them as attributes (lyapunov_attributes)
LYAPUNOV_METHOD: dict[str, str] = {
    "lyapunov_norm": (
        "|dz|^2 = sum_i (du_i^2 + (dv_i/omega_ref)^2) + dx^2 + (dxdot/omega_ref)^2 for the "
        "tangent dz = (du_i, dv_i, da_i, dx, dxdot, dxddot, dfc), omega_ref = "
        f"{LAMBDA1_SQUARED!r}*sqrt(a2) (the continuum beam's first frequency); da_i, dxddot, "
        "dfc are carried, not weighed"
    ),
    "lyapunov_start": (
        "tangent vector j = 0 ... k-1: du_i, dv_i, da_i = sin(1 + 0.7*i + 1.3*c + 2.9*j) with "
        "c = 0, 1, 2 at node i = 0 ... M-1, and dx, dxdot, dxddot, dfc = "
        "cos(0.5 + 1.1*c + 2.3*j) with c = 0 ... 3; then orthonormalised in lyapunov_norm by "
        "modified Gram-Schmidt, in order of j: the same at every start"
    ),
}
# when the vectors are renormalised and over what time their logs are counted
LYAPUNOV_SCHEDULE = {
    "sweep": {
        "lyapunov_renormalisation": (
            "modified Gram-Schmidt in lyapunov_norm once a drive period 2*pi/omega (a whole "
            "number of the point's time_step); an exponent is the sum of the logs of its "
            "vector's norms there over the window's length in time"
        ),
        "lyapunov_counted": (
            "over the window (record_periods drive periods); the vectors start with the "
            "point (lyapunov_start, a continuation's point too) and are renormalised, "
            "uncounted, through its transient"
        ),
    },
    "run": {
        "lyapunov_renormalisation": (
            "modified Gram-Schmidt in lyapunov_norm every lyapunov_renormalisation_steps "
            "steps of time_step (lyapunov_renormalisation_interval: the drive period 2*pi/omega "
            "to the nearest whole step); an exponent is the sum of the logs of its vector's "
            "norms there over the time counted"
        ),
        "lyapunov_counted": "over the whole run, from its start (lyapunov_start_time)",
    },
}


def lyapunov_attributes(run: dict | None = None) -> dict:
    """The attributes of the Lyapunov variables: LYAPUNOV_METHOD and the schedule of a sweep
    (``run`` None) or of one run, whose numbers ``run`` gives (renormalisation interval and
    steps, reference frequency, start time) as ``lyapunov_<name>``."""
    schedule = LYAPUNOV_SCHEDULE["sweep" if run is None else "run"]
    numbers = {f"lyapunov_{name}": value for name, value in (run or {}).items()}
    return {**LYAPUNOV_METHOD, **schedule, **numbers}


COORDINATES: dict[str, tuple[str, str]] = {
    "time": ("1", "nondimensional time"),
    "y": ("1", "position along the beam, 0 = free end (tip), 1 = clamp"),
}


def with_attrs(da: xr.DataArray, units: str, long_name: str) -> xr.DataArray:
    da.attrs.update(units=units, long_name=long_name)
    return da


def run_dataset(
    samples: np.ndarray, time: np.ndarray, snaps: np.ndarray | None, energy: bool
) -> xr.Dataset:
    """Dataset of one run from the kernel's sample rows (columns containers.COLUMN)."""
    data = {}
    col = COLUMN
    for name, (units, long_name) in RUN_VARIABLES.items():
        if name in ENERGY_VARIABLES and not energy:
            continue
        if name in SAMPLE_COLUMNS:
            values = samples[:, SAMPLE_COLUMNS.index(name)]
        elif name == "total_energy":
            parts = [col.kinetic_energy, col.elastic_energy, col.contact_energy, col.slider_energy]
            values = samples[:, parts].sum(axis=1)
        else:
            total = data["total_energy"].values
            values = (
                total
                - total[0]
                - samples[:, col.support_work]
                + samples[:, col.viscous_dissipation]
            )
        data[name] = with_attrs(xr.DataArray(values, dims=("time",)), units, long_name)
    coords = {"time": with_attrs(xr.DataArray(time, dims=("time",)), *COORDINATES["time"])}
    if snaps is not None:
        M = snaps.shape[1] - 1
        coords["y"] = with_attrs(xr.DataArray(np.arange(M + 1) / M, dims=("y",)), *COORDINATES["y"])
        data["beam"] = with_attrs(
            xr.DataArray(snaps, dims=("time", "y")),
            "1",
            "beam displacement u(y,t), true coordinates",
        )
    return xr.Dataset(data, coords=coords)


# --- a run's impacts: one entry per contact onset (kernels.record.impact_event) ---------------
IMPACT_VARIABLES: dict[str, tuple[str, str]] = {
    "impact_time": (
        "1",
        "time of the contact onset, where the free-flight gap u(0,t) - x(t) crosses the stop",
    ),
    "impact_stop": ("1", "stop struck: 1 the stop at x + g2 (upper), -1 the stop at x - g1"),
    "impact_tip_velocity": ("1", "tip velocity u_t(0,t) at the last step before the onset"),
    "impact_slider_velocity": ("1", "slider velocity x'(t) at the last step before the onset"),
    "impact_velocity": (
        "1",
        "impact velocity |u_t(0,t) - x'(t)| at the last step before the onset (the approach)",
    ),
    "impact_phase": ("rad", "drive phase omega t mod 2 pi at the onset"),
    "impact_duration": (
        "1",
        "time from the onset to where the gap crosses the stop back; NaN: in contact at the "
        "run's end",
    ),
    "impact_peak_force": ("1", "largest |contact force| over the contact"),
}


def impact_variables(events: np.ndarray, omega: float) -> dict:
    """The ``impact``-dimension variables of a run from its events (rows of
    ``containers.EVENT_COLUMNS``), for an ``xr.Dataset`` constructor."""
    col = {name: events[:, j] for j, name in enumerate(EVENT_COLUMNS)}
    values = {
        "impact_time": col["impact_time"],
        "impact_stop": col["impact_stop"].astype(np.int8),
        "impact_tip_velocity": col["impact_tip_velocity"],
        "impact_slider_velocity": col["impact_slider_velocity"],
        "impact_velocity": np.abs(col["impact_tip_velocity"] - col["impact_slider_velocity"]),
        "impact_phase": np.mod(omega * col["impact_time"], 2.0 * np.pi),
        "impact_duration": col["impact_duration"],
        "impact_peak_force": col["impact_peak_force"],
    }
    out = {}
    for name, data in values.items():
        units, long_name = IMPACT_VARIABLES[name]
        attrs = {"units": units, "long_name": long_name}
        if name == "impact_stop":
            attrs.update(flag_values=np.array([-1, 1], dtype=np.int8), flag_meanings="lower upper")
        out[name] = (("impact",), data, attrs)
    return out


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


MAP_COORDINATES: dict[str, tuple[str, str]] = {
    "omega": ("1", "drive angular frequency omega of phi(t) = E sin(omega t)"),
    "m": ("1", "slider mass m"),
    "kappa": ("1", "stop stiffness kappa"),
    "d": ("1", "Kelvin-Voigt viscosity d"),
    "E": ("1", "drive amplitude E"),
    "g1": ("1", "gap g1 to the stop at x - g1"),
    "g2": ("1", "gap g2 to the stop at x + g2"),
    "x0": ("1", "slider initial position x0"),
    "xdot0": ("1", "slider initial velocity xdot0"),
    "a2": ("1", "a2 = EI/(A rho)"),
    "u0": ("1", "initial tip displacement u0 (beam in its first discrete mode shape)"),
    "v0": ("1", "initial tip velocity v0 (beam in its first discrete mode shape)"),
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

# --- a basin sweep's attractors (sweep.basins), written when the grid has initial-state axes.
# name → (dims, dtype, units, long_name); dims "grid": the file's grid dims, "basin": those
# less the initial-state axes (one basin per value of the others), then attractor. Counted
# from 1, as peak and exponent are: attractor 1 the largest basin, label 0 no attractor.
BASIN_VARIABLES: dict[str, tuple[str, str, str, str]] = {
    "attractor_label": (
        "grid",
        "i2",
        "1",
        "attractor this initial state lands on, among those of its basin (the starts that "
        "share every other axis value; 1 = the largest basin); 0: status not ok or no final "
        "state, on no attractor",
    ),
    "basin_fraction": (
        "basin",
        "f8",
        "1",
        "fraction of the basin's starts that land on this attractor (what the attractors "
        "leave of 1: starts whose status is not ok); NaN: the basin has fewer attractors",
    ),
    "attractor_tip_amplitude": (
        "basin",
        "f8",
        "1",
        "mean tip_amplitude over the starts that land on this attractor",
    ),
    "attractor_period": (
        "basin",
        "i4",
        "1",
        "the most common period >= 1 among the starts that land on this attractor (a slowly "
        "drifting slider leaves some of one orbit's starts unsettled); 0: none settled; -1: "
        "the basin has fewer attractors",
    ),
    "attractor_regime": (
        "basin",
        "i1",
        "1",
        "the most common regime among the starts that land on this attractor; -1: the basin "
        "has fewer attractors",
    ),
}
BASIN_COORDINATES: dict[str, tuple[str, str]] = {
    "attractor": ("1", "attractor of a basin, by decreasing basin fraction (1 = the largest)"),
}
