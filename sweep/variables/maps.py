"""Every variable of a sweep's maps declared once (a ``declaration.Variable``, style §5):
dims, dtype, units, long_name, what fills it (a kernel output and component, or the sweep
function that computes it), its encoding and its CF flags; with the maps' coordinates and
resonance maps. The refined runs' (``refine``) are in ``refined``, a run's file's in ``run``,
a basin sweep's attractors' in ``basins``, the orbit files' in ``orbits``.

The tables drive the datasets built by ``simulate`` and the sweep, their netCDF
attributes, and the docs' variable list. All quantities are nondimensional (numerics
intro): CF spells that unit "1", rates per unit of nondimensional time too (the Lyapunov
exponents were "1/time", which UDUNITS cannot parse: the CF checker's one error).
"""

from __future__ import annotations

import numpy as np

from kernels import RESOLVED_CONTACT
from sweep import params
from sweep.variables.declaration import Variable, parameter
from sweep.variables.refined import REFINED_VARIABLES

# a sweep map's variable: the one declaration of every file's (declaration.Variable)
MapVariable = Variable


def scalar(long_name: str, **source) -> MapVariable:
    """A map variable of one float64 per grid point, nondimensional: the most common kind."""
    return MapVariable((), "f8", "1", long_name, **source)


# --- sweep maps ----------------------------------------------------------------------------
MAP_VARIABLES: dict[str, MapVariable] = {
    "tip_amplitude": scalar(
        "tip amplitude, half the peak-to-peak u(0,t) over the window",
        kernel=("tip_amplitude", None),
    ),
    "tip_rms": scalar("root mean square of u(0,t) over the window", kernel=("tip_rms", None)),
    "slider_range": scalar(
        "range (max - min) of the slider position over the window", kernel=("slider_range", None)
    ),
    "slider_drift": scalar("mean slider velocity over the window", kernel=("slider_drift", None)),
    "spectrum": MapVariable(
        ("order",),
        "f8",
        "1",
        "one-sided amplitude spectrum of u(0,t) over the window, twice the modulus of its "
        "Fourier coefficients (spectrum_estimate; 2|FFT(w u)|/sum(w) with numerics window "
        "hann), on frequency / omega",
        computed_by="sweep.analysis.spectra.spectral_reductions",
        # stored without zlib: full-precision amplitudes over many decades compress by 13 %
        # and cost more time than every other variable together
        zlib=False,
    ),
    "dominant_frequency": scalar(
        "angular frequency of the largest non-constant spectral line of u(0,t)",
        computed_by="sweep.analysis.spectra.spectral_reductions",
    ),
    "noise_fraction": scalar(
        "fraction of the tip's spectral energy away from the multiples of omega/n, n the "
        "detected period (omega/2 when none): broadband",
        computed_by="sweep.analysis.spectra.spectral_reductions",
    ),
    "impacts_per_period": scalar(
        "contact onsets per drive period over the window", kernel=("impacts_per_period", None)
    ),
    "contact_fraction": scalar(
        "fraction of the window with the tip in contact", kernel=("contact_fraction", None)
    ),
    "max_penetration": scalar(
        "largest penetration of the tip into a stop in the window", kernel=("max_penetration", None)
    ),
    "max_contact_force": scalar(
        "largest |contact force| in the window", kernel=("max_contact_force", None)
    ),
    "mean_impact_velocity": scalar(
        "mean impact velocity |u_t(0,t) - x'(t)| over the window's contact onsets, at the "
        "last step before each (the approach); 0 without impacts",
        kernel=("mean_impact_velocity", None),
    ),
    "max_impact_velocity": scalar(
        "largest impact velocity |u_t(0,t) - x'(t)| over the window's contact onsets; 0 "
        "without impacts",
        kernel=("max_impact_velocity", None),
    ),
    "stick_fraction": scalar(
        "fraction of the window's time steps that end with the slider stuck to the rail "
        "(F_r > 0; 0 without rail friction)",
        kernel=("stick_fraction", None),
    ),
    "period": MapVariable(
        (),
        "i4",
        "1",
        "smallest n <= period_max with stroboscopic (tip, tip velocity, gap) repeating every "
        "n drive periods within period_tol times the orbit's size (the tip's range over the "
        "window; omega times it for the velocity); 0: none or not steady (quasi-periodic, "
        "chaotic or still settling); -1: not computed",
        computed_by="sweep.engine.compute.chaos",
    ),
    "strobe_tip": MapVariable(
        ("strobe",),
        "f8",
        "1",
        "tip u(0,t) at the last drive-period boundaries of the window (stroboscopic samples)",
        kernel=("strobe", 0),
    ),
    "strobe_tip_velocity": MapVariable(
        ("strobe",),
        "f8",
        "1",
        "tip velocity u_t(0,t) at the same drive-period boundaries (Poincare section)",
        kernel=("strobe", 1),
    ),
    "strobe_slider": MapVariable(
        ("strobe",),
        "f8",
        "1",
        "slider position x(t) at the same drive-period boundaries (Poincare section)",
        kernel=("strobe", 3),
    ),
    "transient_periods_used": MapVariable(
        (),
        "i4",
        "1",
        "drive periods of transient simulated before the window (grown in blocks of "
        "transient_periods until steady, up to max_transient_periods)",
        kernel=("transient_used", None),
    ),
    "steady": MapVariable(
        (),
        "i1",
        "1",
        "1 where the window began on a stroboscopic state repeating every n <= period_max "
        "periods within steady_tol; 0: not settled (quasi-periodic, chaotic or too slow)",
        kernel=("steady", None),
        flags="yes_no",
    ),
    "time_step": scalar(
        "time step used at this point (whole steps per drive period)", kernel=("time_step", None)
    ),
    "contact_resolution": scalar(
        "time step times the contact frequency sqrt(kappa (2/h + 1/m)); impacts are resolved "
        f"up to {RESOLVED_CONTACT:g} (numerics §8), beyond it with impacts status is "
        "contact_under_resolved",
        kernel=("contact_resolution", None),
    ),
    "status": MapVariable(
        (), "i1", "1", "kernel status of the grid point", kernel=("codes", None), flags="status"
    ),
    # the state at the window's end (drive phase 0): what a continuation carries (numerics §10)
    "final_u": MapVariable(
        ("node",),
        "f8",
        "1",
        "beam displacement u at the nodes at the window's end",
        kernel=("final_beam", 0),
        state="u",
    ),
    "final_v": MapVariable(
        ("node",),
        "f8",
        "1",
        "beam velocity u_t at the nodes at the window's end",
        kernel=("final_beam", 1),
        state="v",
    ),
    "final_a": MapVariable(
        ("node",),
        "f8",
        "1",
        "beam acceleration of the HHT state at the nodes at the window's end",
        kernel=("final_beam", 2),
        state="a",
    ),
    "final_x": scalar(
        "slider position x at the window's end", kernel=("final_slider", 0), state="x"
    ),
    "final_xdot": scalar(
        "slider velocity x' at the window's end", kernel=("final_slider", 1), state="xd"
    ),
    "final_xddot": scalar(
        "slider acceleration x'' of the HHT state at the window's end",
        kernel=("final_slider", 2),
        state="xa",
    ),
    "final_contact_force": scalar(
        "contact force fc at the window's end", kernel=("final_slider", 3), state="fc"
    ),
    "lyapunov": MapVariable(
        ("exponent",),
        "f8",
        "1",
        "largest Lyapunov exponents of the HHT map over the window per unit time, by "
        "decreasing value (exact tangent map, contact events located inside the step, numerics "
        "§9, §11); judge their sign with lyapunov_error, or read regime",
        computed_by="sweep.engine.compute.chaos",
    ),
    "lyapunov_error": MapVariable(
        ("exponent",),
        "f8",
        "1",
        "error of each exponent: the standard error of the means of 8 consecutive blocks of "
        "the window (whole orbits of a periodic point), or half the range of the running "
        "estimate over the last block where larger (a tangent vector turned by a complex "
        "pair of multipliers)",
        computed_by="sweep.engine.compute.chaos",
    ),
    "regime": MapVariable(
        (),
        "i1",
        "1",
        "what the point is, from status, dt_sensitive, impacts, period and the leading "
        "exponent with its error (never the sign of a raw exponent alone); see comment",
        computed_by="sweep.analysis.verdict.regime",
        flags="regime",
    ),
    "floquet_modulus": scalar(
        "largest |Floquet multiplier| of the periodic orbit: eigenvalues of the Jacobian of "
        "the period-n stroboscopic map at its Newton-corrected fixed point, n the true period; "
        "NaN: not periodic or Newton did not converge",
        computed_by="sweep.engine.compute.floquet",
    ),
    "floquet_argument": MapVariable(
        (),
        "f8",
        "rad",
        "argument of that multiplier: pi at a period doubling, 0 at a fold, else a "
        "Neimark-Sacker pair",
        computed_by="sweep.engine.compute.floquet",
    ),
    "floquet_residual": scalar(
        "relative residual |P^n(z) - z| / |z| of the fixed point the multipliers belong to, "
        "in the norm (u, v/omega_ref, x, x'/omega_ref); converged <= 1e-10",
        computed_by="sweep.engine.compute.floquet",
    ),
    **REFINED_VARIABLES,
}
# variables a sweep writes only when its numerics ask for them
OPTIONAL_VARIABLES = {
    "refined_tip_amplitude": lambda nm: nm.refine,
    "refined_period": lambda nm: nm.refine,
    "refined_lyapunov": lambda nm: nm.refine,
    "refined_floquet_modulus": lambda nm: nm.refine and nm.floquet,
    "refined_steady": lambda nm: nm.refine,
    "dt_sensitive": lambda nm: nm.refine,
    "dt_sensitive_reason": lambda nm: nm.refine,
    "lyapunov": lambda nm: nm.lyapunov_count > 0,
    "lyapunov_error": lambda nm: nm.lyapunov_count > 0,
    "floquet_modulus": lambda nm: nm.floquet,
    "floquet_argument": lambda nm: nm.floquet,
    "floquet_residual": lambda nm: nm.floquet,
}


def map_variables(numerics) -> dict:
    """The map variables a sweep with these numerics writes (MAP_VARIABLES, less those of
    OPTIONAL_VARIABLES it does not ask for)."""
    return {
        name: spec
        for name, spec in MAP_VARIABLES.items()
        if name not in OPTIONAL_VARIABLES or OPTIONAL_VARIABLES[name](numerics)
    }


# the map variables the kernel fills (MapVariable.kernel): name → (ChunkOutputs field,
# component); the strobe variables keep the last strobe_count rows (extra_size "strobe")
KERNEL_SOURCES: dict[str, tuple[str, int | None]] = {
    name: spec.kernel for name, spec in MAP_VARIABLES.items() if spec.kernel is not None
}
# the final state's variables and the kernels.containers.State field each is: the beam's three
# vectors, the slider's three values, then the contact force (sweep.single_run.state)
FROM_STATE: dict[str, str] = {
    name: spec.state for name, spec in MAP_VARIABLES.items() if spec.state is not None
}


# the size of each dimension a map variable adds beyond the grid's, from the numerics
# (flox's new_dims_func): the file, failed chunks and the size limits all use these
EXTRA_DIM_SIZES = {
    "order": lambda nm: nm.max_order * nm.record_periods + 1,  # FFT bins kept
    "strobe": lambda nm: nm.strobe_count,
    "node": lambda nm: nm.M,  # the beam's unknowns u_0 … u_{M−1}
    "exponent": lambda nm: nm.lyapunov_count,
    "refinement": lambda nm: nm.refine_levels,
}


def extra_size(numerics, dim: str) -> int:
    """Length of a map variable's extra dimension ``dim`` (EXTRA_DIM_SIZES)."""
    return int(EXTRA_DIM_SIZES[dim](numerics))


def map_bytes_per_point(numerics) -> int:
    """Bytes one grid point takes in the map variables, uncompressed."""
    total = 0
    for v in map_variables(numerics).values():
        count = 1
        for dim in v.dims:
            count *= extra_size(numerics, dim)
        total += count * np.dtype(v.dtype).itemsize
    return total


# the model parameters' from their table (sweep.params.MODEL), then the other dims'
def _coordinate(name: str, dtype: str, long_name: str) -> Variable:
    return Variable((name,), dtype, "1", long_name, computed_by="sweep.store.writer.MapsWriter")


MAP_COORDINATES: dict[str, Variable] = {
    **{name: parameter(name, (name,)) for name in params.MODEL},
    "direction": _coordinate(
        "direction", "S1", "continuation direction along its axis: up (ascending) or down"
    ),
    "node": _coordinate("node", "f8", "beam node position y_i = i/M (0 = free end)"),
    "exponent": _coordinate("exponent", "i8", "Lyapunov exponent, by decreasing value"),
    "refinement": _coordinate(
        "refinement", "i8", "time step divisor of a refined run (time_step / refinement)"
    ),
    "order": _coordinate("order", "f8", "frequency / omega (harmonic order)"),
    "strobe": _coordinate(
        "strobe", "i8", "stroboscopic sample, counted back from the last (-1 = last)"
    ),
    # counted from 1, as exponent: peak 1 the strongest, as exponent 1 is the largest
    "peak": _coordinate(
        "peak", "i8", "resonance peak, by decreasing tip amplitude (1 = the strongest)"
    ),
}
# on the grid's dims but omega, and peak (sweep.analysis.resonance.resonance_maps)
RESONANCE_VARIABLES: dict[str, Variable] = {
    "resonance_omega": Variable(
        ("peak",),
        "f8",
        "1",
        "omega of a peak of tip_amplitude along omega",
        computed_by="sweep.analysis.resonance.resonance_maps",
    ),
    "resonance_amplitude": Variable(
        ("peak",),
        "f8",
        "1",
        "tip_amplitude at that peak",
        computed_by="sweep.analysis.resonance.resonance_maps",
    ),
}


def resonance_peak_count(n_omega: int) -> int:
    """Room for the peaks along ω: at most one per two ω values, capped at 8."""
    return max(1, min(8, n_omega // 2))


# FROM_STATE: the beam's three vectors, the slider's three values, then the contact force
CORE = tuple(FROM_STATE)[:6]


FORCE = tuple(FROM_STATE)[6]
