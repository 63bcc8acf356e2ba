"""A sweep's numerics: their defaults and the rules each value must obey (checked before any
task is built, style §10), with what ``None`` stands for resolved from the others; checked,
they are a frozen, typed :class:`SweepNumerics` (``spec.numerics.dt``), whose fields are
generated from the table below, in its order (the order of the spec's JSON)."""

from __future__ import annotations

import dataclasses
import math
from numbers import Integral, Real

from kernels import RESOLVED_CONTACT
from sweep import params

_RUN = params.RUN_NUMERICS_DEFAULTS

# name: (type once checked, default); a default None is resolved from the others
NUMERICS: dict[str, tuple[type, object]] = {
    # largest time step; each point uses the largest Δt_p ≤ dt fitting its period
    "dt": (float, 1e-4),
    "transient_periods": (int, 20),  # drive periods simulated before recording
    "record_periods": (int, 40),  # drive periods recorded (even: ω/2 falls on an FFT bin)
    # the discretisation and the scheme: a single run's (sweep.params.RUN_NUMERICS_DEFAULTS)
    "M": (int, _RUN["M"]),
    "alpha": (float, _RUN["alpha"]),
    "scheme": (str, _RUN["scheme"]),
    "forcing": (str, _RUN["forcing"]),
    # tip samples per drive period in the window: point samples, unfiltered, so the tip's
    # content beyond samples_per_period/2 orders folds onto the spectrum. 256 keeps the
    # broadband bins of the default grid's chaotic points within 0.3 % of 8192 samples a
    # period (64: 11 %); undamped stiff contacts ring at √(κ(2/h + 1/m)), which needs more
    # than twice that over ω
    "samples_per_period": (int, 256),
    "max_order": (int, 16),  # spectrum kept up to this multiple of ω
    "period_max": (int, None),  # longest period sought; None: min(8, record_periods / 2)
    "period_tol": (float, 1e-3),  # stroboscopic repeat tolerance, relative to the orbit's size
    # stroboscopic tip samples kept; None: min(32, record_periods + 1)
    "strobe_count": (int, None),
    # cap Δt_p so that Δt_p·√(κ(2/h + 1/m)) ≤ it (numerics §8: 0.1 resolves impacts); 0: off,
    # and points with impacts beyond 0.1 are flagged contact_under_resolved
    "max_contact_resolution": (float, RESOLVED_CONTACT),
    # the stroboscopic state must repeat within this (relative) to be steady
    "steady_tol": (float, 1e-6),
    "max_transient_periods": (int, None),  # the transient grows up to this; None: 10 × transient
    # largest Lyapunov exponents per point (tangent vectors); 0: off; None: 1 (0 for the
    # staggered scheme, which has no tangent map here)
    "lyapunov_count": (int, None),
    "floquet": (bool, False),  # leading Floquet multiplier of the periodic points (3M + 4 tangents)
    # every point again at Δt_p/2 (…/2^refine_levels): refined_*, dt_sensitive
    "refine": (bool, False),
    "refine_levels": (int, 1),  # refined runs at Δt_p/2, Δt_p/4, …: 1 to 3 of them
    # an exponent moving by more than its error plus this, relative, is flagged dt_sensitive
    "refine_tol": (float, 1e-2),
    # taper of the spectrum: "none" or "hann" (sweep.analysis.spectra.spectral_reductions)
    "window": (str, "none"),
}

SWEEP_NUMERICS_DEFAULTS: dict[str, object] = {name: d for name, (_, d) in NUMERICS.items()}


class _Methods:
    def as_dict(self) -> dict:
        """The values by name, in the table's order (the spec's JSON, a file's attributes)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def replace(self, **changes) -> SweepNumerics:
        """A copy with ``changes``, checked again by the rules."""
        return check_numerics({**self.as_dict(), **changes})


SweepNumerics = dataclasses.make_dataclass(
    "SweepNumerics",
    [(name, kind) for name, (kind, _) in NUMERICS.items()],
    bases=(_Methods,),
    frozen=True,
)
SweepNumerics.__module__ = __name__  # found by pickle (a task's spec travels to workers)
SweepNumerics.__doc__ = (
    "A sweep's numerics, checked (:func:`check_numerics`): one typed field per entry of "
    "``NUMERICS``, no None left."
)


_INT_NUMERICS = {
    "transient_periods": 0,
    "record_periods": 2,
    "M": 5,
    "samples_per_period": 4,
    "max_order": 1,
    "period_max": 1,
    "strobe_count": 1,
}


def _in_unit_interval(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not (0 < float(value) < 1):
        raise ValueError(f"{name} must be a number in (0, 1), got {value!r}")
    return float(value)


def _contact_cap(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not (float(value) >= 0):
        raise ValueError(f"{name} must be a number >= 0 (0: off), got {value!r}")
    if not math.isfinite(float(value)):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return float(value)


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, Real) or not 0 < float(value) < math.inf:
        raise ValueError(f"{name} must be a number > 0, got {value!r}")
    return float(value)


def _boolean(name: str, value) -> bool:
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be true or false, got {value!r}")
    return value


def _refine_levels(name: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or not 1 <= value <= 3:
        raise ValueError(
            f"{name} must be an integer from 1 to 3 (refined runs at time_step/2, /4, /8), "
            f"got {value!r}"
        )
    return int(value)


def _window(name: str, value) -> str:
    if value not in ("none", "hann"):
        raise ValueError(f"{name} must be one of ['hann', 'none'], got {value!r}")
    return value


# the rule of each numerics value that stands alone (the integers are _INT_NUMERICS'; those
# whose rule depends on another value are checked after, in check_numerics)
_RULES = {
    "dt": params.check_real,
    "alpha": params.check_real,
    "period_tol": _in_unit_interval,
    "max_contact_resolution": _contact_cap,
    "steady_tol": _in_unit_interval,
    "window": _window,
    "floquet": _boolean,
    "refine": _boolean,
    "refine_tol": _positive,
    "refine_levels": _refine_levels,
}


def numerics_given(numerics: object, name: str = "numerics") -> dict:
    """The numerics a caller gave, as a mapping: None (the defaults), a mapping of names to
    values, or checked numerics (a sweep's ``spec.numerics``); ValueError otherwise."""
    if numerics is None:
        return {}
    if isinstance(numerics, SweepNumerics):
        return numerics.as_dict()
    if not isinstance(numerics, dict):
        raise ValueError(
            f"{name} must be a mapping of names to values (a TOML table) or a sweep's "
            f"numerics, got {numerics!r}"
        )
    return dict(numerics)


def check_numerics(numerics) -> SweepNumerics:
    """``numerics`` (a mapping, or checked numerics) over the defaults, each value checked
    by its rule, the Nones resolved; ValueError naming the first value that breaks its
    rule."""
    if isinstance(numerics, SweepNumerics):
        numerics = numerics.as_dict()
    unknown = set(numerics) - set(SWEEP_NUMERICS_DEFAULTS)
    if unknown:
        raise ValueError(
            f"unknown numerics name(s) {sorted(unknown)}; "
            f"allowed: {sorted(SWEEP_NUMERICS_DEFAULTS)}"
        )
    out = dict(SWEEP_NUMERICS_DEFAULTS)
    out.update(numerics)
    record = out["record_periods"]
    if isinstance(record, Integral) and not isinstance(record, bool):
        if out["period_max"] is None:
            out["period_max"] = max(1, min(8, int(record) // 2))
        if out["strobe_count"] is None:
            out["strobe_count"] = min(32, int(record) + 1)
    for name, low in _INT_NUMERICS.items():
        value = out[name]
        if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
            raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        out[name] = int(value)
    if out["record_periods"] % 2:
        raise ValueError(
            "record_periods must be an even integer (so that the subharmonic ω/2 falls on an "
            f"FFT bin), got {out['record_periods']!r}"
        )
    for name in ("dt", "alpha"):
        out[name] = _RULES[name](name, out[name])
    params.check_choice("scheme", out["scheme"], params.SCHEMES)
    params.check_choice("forcing", out["forcing"], params.FORCINGS)
    for name in ("period_tol", "max_contact_resolution", "steady_tol"):
        out[name] = _RULES[name](name, out[name])
    _check_transient_cap(out)
    count = out["lyapunov_count"]
    if count is None:
        count = 1 if out["scheme"] == "monolithic" else 0
    out["lyapunov_count"] = params.check_lyapunov_count(count, out["M"], out["scheme"])
    for name in ("window", "floquet", "refine"):
        out[name] = _RULES[name](name, out[name])
    if out["floquet"] and out["scheme"] != "monolithic":
        raise ValueError(
            "floquet = true needs scheme = 'monolithic' (the tangent map of numerics §9: the "
            f"staggered scheme has none), got scheme = {out['scheme']!r}"
        )
    for name in ("refine_tol", "refine_levels"):
        out[name] = _RULES[name](name, out[name])
    _check_sampling(out)
    return SweepNumerics(**out)


def _check_transient_cap(out: dict) -> None:
    cap = out["max_transient_periods"]
    if cap is None:
        cap = 10 * out["transient_periods"]
    if isinstance(cap, bool) or not isinstance(cap, Integral) or cap < out["transient_periods"]:
        raise ValueError(
            "max_transient_periods must be an integer >= transient_periods = "
            f"{out['transient_periods']} (the transient grows in blocks of transient_periods up "
            f"to it), got {cap!r}"
        )
    out["max_transient_periods"] = int(cap)


def _check_sampling(out: dict) -> None:
    """The rules between the window's integers: the spectrum within Nyquist, the period
    detector and the stroboscopic samples within the window."""
    if 2 * out["max_order"] > out["samples_per_period"]:
        raise ValueError(
            f"max_order must be <= samples_per_period / 2 = {out['samples_per_period'] // 2} "
            f"(the sampling's Nyquist order), got {out['max_order']!r}"
        )
    if out["samples_per_period"] % 2:
        raise ValueError(
            f"samples_per_period must be an even integer, got {out['samples_per_period']!r}"
        )
    if out["period_max"] > out["record_periods"] // 2:
        raise ValueError(
            f"period_max must be <= record_periods / 2 = {out['record_periods'] // 2} (the "
            f"detector compares the window's second half), got {out['period_max']!r}"
        )
    if out["strobe_count"] > out["record_periods"] + 1:
        raise ValueError(
            f"strobe_count must be <= record_periods + 1 = {out['record_periods'] + 1}, "
            f"got {out['strobe_count']!r}"
        )
