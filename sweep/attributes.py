"""What a run's file and a sweep's maps say alike of their variables: units and long names
(``with_attrs``) and how the Lyapunov exponents were computed (``lyapunov_attributes``)."""

from __future__ import annotations

import xarray as xr

from kernels import LAMBDA1_SQUARED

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


def with_attrs(da: xr.DataArray, units: str, long_name: str) -> xr.DataArray:
    da.attrs.update(units=units, long_name=long_name)
    return da
