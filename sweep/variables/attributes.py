"""What a run's file and a sweep's maps say of their variables beyond their declarations
(``declaration.attributes``): how the Lyapunov exponents were computed
(``lyapunov_attributes``) and the tolerances and methods a map variable's numbers depend on
(``numeric_attributes``)."""

from __future__ import annotations

from kernels import LAMBDA1_SQUARED

# How the tangent vectors behind the exponents are normed, started and renormalised
# (kernels.step.tangent, numerics §9): the exponents' numbers depend on each, so a run's and a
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
# how the spectrum is computed from the tip's samples (sweep.analysis.spectra.spectral_reductions)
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


def numeric_attributes(name: str, numerics) -> dict:
    """``name``'s NUMERIC_ATTRIBUTES with this sweep's values, for an exponent's variable
    how its tangent vectors were normed, started and renormalised, and for the spectrum how
    it was sampled and estimated (SPECTRUM_METHOD)."""
    attrs = {key: getattr(numerics, key) for key in NUMERIC_ATTRIBUTES.get(name, ())}
    if name in LYAPUNOV_MAP_VARIABLES:
        attrs.update(lyapunov_attributes())
    if name == "spectrum":
        attrs.update(SPECTRUM_METHOD)
    return attrs
