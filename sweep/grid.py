"""A sweep's specification: validated (ω, m, κ, d) axes, fixed parameters and numerics.

Everything is checked here, before any task is built (GUIDE practice 10), with the same
rules as ``simulate`` (``sweep.params``). The canonical JSON form of a spec and its hash
identify a store, so that a resume never mixes results of two different sweeps.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from numbers import Integral, Real
from pathlib import Path

import numpy as np

from sweep import params
from sweep.limits import (
    SweepEstimate,
    axis_sample,
    check_limits,
    check_sweep,
    sweep_estimate,
)

AXES = ("omega", "m", "kappa", "d")
FIXED_NAMES = tuple(n for n in params.MODEL_NAMES if n not in AXES)
SPEC_FORMAT = 1  # bump when the meaning of a stored spec changes

SWEEP_NUMERICS_DEFAULTS: dict[str, object] = {
    "dt": 1e-4,  # largest time step; each point uses the largest Δt_p ≤ dt fitting its period
    "transient_periods": 20,  # drive periods simulated before recording
    "record_periods": 40,  # drive periods recorded (even: ω/2 falls on an FFT bin)
    "M": 25,
    "alpha": -0.01,
    "scheme": "monolithic",
    "forcing": "consistent",
    "samples_per_period": 64,  # tip samples per drive period in the window
    "max_order": 16,  # spectrum kept up to this multiple of ω
    "period_max": None,  # longest period sought; None: min(8, record_periods / 2)
    "period_tol": 1e-3,  # stroboscopic repeat tolerance, relative to each signal's range
    "strobe_count": None,  # stroboscopic tip samples kept; None: min(32, record_periods + 1)
    "max_contact_resolution": 0.0,  # > 0: cap Δt_p so Δt_p·√(κ(2/h + 1/m)) ≤ it; 0: off
}
_INT_NUMERICS = {
    "transient_periods": 0,
    "record_periods": 2,
    "M": 5,
    "samples_per_period": 4,
    "max_order": 1,
    "period_max": 1,
    "strobe_count": 1,
}


@dataclass(frozen=True)
class SweepSpec:
    axes: dict[str, np.ndarray]  # the four axes, each strictly increasing, length ≥ 1
    fixed: dict[str, float]  # E, g1, g2, x0, xdot0, a2
    numerics: dict[str, object]
    # what it costs (sweep.limits), known before the axes were built; not part of its identity
    estimate: SweepEstimate | None = field(default=None, compare=False)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.axes[a].size for a in AXES)

    @property
    def n_points(self) -> int:
        return math.prod(self.shape)

    def canonical(self) -> dict:
        return {
            "format": SPEC_FORMAT,
            "grid": {a: [float(v) for v in self.axes[a]] for a in AXES},
            "fixed": dict(self.fixed),
            "numerics": dict(self.numerics),
        }

    def to_json(self) -> str:
        return json.dumps(self.canonical(), sort_keys=True)

    @property
    def hash(self) -> str:
        return hashlib.sha256(self.to_json().encode()).hexdigest()[:16]

    def points(self, start: int, stop: int) -> np.ndarray:
        """(omega, m, kappa, d) of flat points start … stop−1; ω varies fastest."""
        idx = np.arange(start, stop)
        i_omega, i_m, i_kappa, i_d = self.unravel(idx)
        return np.stack(
            [
                self.axes["omega"][i_omega],
                self.axes["m"][i_m],
                self.axes["kappa"][i_kappa],
                self.axes["d"][i_d],
            ],
            axis=1,
        )

    def unravel(self, flat: np.ndarray) -> tuple[np.ndarray, ...]:
        """Axis indices (i_omega, i_m, i_kappa, i_d) of flat point numbers (ω fastest)."""
        n_o, n_m, n_k, n_d = self.shape
        i_m, i_k, i_d, i_o = np.unravel_index(flat, (n_m, n_k, n_d, n_o))
        return i_o, i_m, i_k, i_d


@dataclass(frozen=True)
class AxisPlan:
    """A validated grid axis before its values exist: a long ``{start, stop, num}`` axis is
    only built once the limits (``sweep.limits``) have seen its length."""

    name: str
    length: int
    values: np.ndarray | None  # a list (or scalar) axis: its values
    table: tuple[float, float, bool] | None  # a table axis: (start, stop, log)

    def build(self, num: int | None = None) -> np.ndarray:
        """The axis' values (``num`` of them with the same rule, for a sample)."""
        if self.values is not None:
            return self.values
        start, stop, log = self.table
        num = self.length if num is None else num
        return np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)

    def sample(self) -> np.ndarray:
        return axis_sample(self.values, self.length, self.build)


def plan_axis(name: str, value: object) -> AxisPlan:
    """Validate an axis given as a list, a scalar or {start, stop, num, log}, building
    nothing: every value obeys the model's rule for ``name`` and the axis increases."""
    if isinstance(value, dict):
        allowed = {"start", "stop", "num", "log"}
        unknown = set(value) - allowed
        if unknown or not {"start", "stop", "num"} <= set(value):
            raise ValueError(
                f"grid axis {name} as a table needs start, stop, num (and optional log), "
                f"got keys {sorted(value)}"
            )
        start = params.check_real(name, value["start"])
        stop = params.check_real(name, value["stop"])
        num = value["num"]
        if isinstance(num, bool) or not isinstance(num, Integral) or num < 1:
            raise ValueError(f"grid axis {name}: num must be an integer >= 1, got {num!r}")
        log = value.get("log", False)
        if not isinstance(log, bool):
            raise ValueError(f"grid axis {name}: log must be true or false, got {log!r}")
        if log and (start <= 0 or stop <= 0):
            raise ValueError(
                f"grid axis {name}: a log axis needs start, stop > 0, got {start!r}, {stop!r}"
            )
        if num > 1 and not start < stop:
            raise ValueError(
                f"grid axis {name} must be strictly increasing: a table with num > 1 needs "
                f"start < stop, got start = {start!r}, stop = {stop!r}"
            )
        # the rules are intervals, so the ends obeying them (checked above) covers every value
        return AxisPlan(name, int(num), None, (start, stop, log))
    if isinstance(value, (str, bytes)):
        raise ValueError(f"grid axis {name} must be a number, a list or a table, got {value!r}")
    values = np.atleast_1d(np.asarray(value, dtype=object))
    if values.ndim != 1:
        raise ValueError(f"grid axis {name} must be one-dimensional, got shape {values.shape}")
    if values.size == 0:
        raise ValueError(f"grid axis {name} is empty; give at least one value")
    values = np.array([params.check_real(name, v) for v in values], dtype=float)
    _check_increasing(name, values)
    return AxisPlan(name, values.size, values, None)


def _check_increasing(name: str, values: np.ndarray) -> None:
    if values.size > 1 and not np.all(np.diff(values) > 0):
        shown = values.tolist() if values.size <= 20 else f"{values.size} values"
        raise ValueError(f"grid axis {name} must be strictly increasing, got {shown!r}")


def _check_numerics(numerics: dict) -> dict:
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
    out["dt"] = params.check_real("dt", out["dt"])
    out["alpha"] = params.check_real("alpha", out["alpha"])
    params.check_choice("scheme", out["scheme"], params.SCHEMES)
    params.check_choice("forcing", out["forcing"], params.FORCINGS)
    tol = out["period_tol"]
    if isinstance(tol, bool) or not isinstance(tol, Real) or not (0 < float(tol) < 1):
        raise ValueError(f"period_tol must be a number in (0, 1), got {tol!r}")
    out["period_tol"] = float(tol)
    res = out["max_contact_resolution"]
    if isinstance(res, bool) or not isinstance(res, Real) or not (float(res) >= 0):
        raise ValueError(f"max_contact_resolution must be a number >= 0 (0: off), got {res!r}")
    if not math.isfinite(float(res)):
        raise ValueError(f"max_contact_resolution must be finite, got {res!r}")
    out["max_contact_resolution"] = float(res)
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
    return out


def _mapping(name: str, value: object) -> dict:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ValueError(
            f"{name} must be a mapping of names to values (a TOML table), got {value!r}"
        )
    return dict(value)


def make_spec(
    grid: dict,
    fixed: dict | None = None,
    numerics: dict | None = None,
    limits: dict | None = None,
) -> SweepSpec:
    """Validate a grid description (the Python or TOML form) into a :class:`SweepSpec`.

    Before any axis is built, the sweep's cost is estimated from the axes' lengths and
    refused beyond ``limits`` (``sweep.limits``; None: the defaults, ``limits.NO_LIMITS``:
    none but the kernels' own bound).
    """
    if not isinstance(grid, dict):
        raise ValueError(f"grid must be a mapping of axis names to values, got {grid!r}")
    fixed = _mapping("fixed", fixed)
    numerics = _mapping("numerics", numerics)
    bounds = check_limits(limits)
    unknown = set(grid) - set(AXES)
    if unknown:
        raise ValueError(f"unknown grid axis name(s) {sorted(unknown)}; allowed: {list(AXES)}")
    unknown = set(fixed) - set(params.MODEL_NAMES)
    if unknown:
        raise ValueError(
            f"unknown fixed parameter name(s) {sorted(unknown)}; "
            f"allowed: {list(params.MODEL_NAMES)}"
        )
    both = set(grid) & set(fixed)
    if both:
        raise ValueError(f"parameter(s) {sorted(both)} given both as a grid axis and as fixed")
    plans = {}
    for name in AXES:
        value = grid[name] if name in grid else fixed.get(name, params.MODEL_DEFAULTS[name])
        plans[name] = plan_axis(name, value)
    fixed_values = {}
    for name in FIXED_NAMES:
        fixed_values[name] = params.check_real(name, fixed.get(name, params.MODEL_DEFAULTS[name]))
    params.check_initial_tip(fixed_values["x0"], fixed_values["g1"], fixed_values["g2"])
    checked = _check_numerics(numerics)
    estimate = sweep_estimate(
        {a: p.length for a, p in plans.items()}, {a: p.sample() for a, p in plans.items()}, checked
    )
    check_sweep(estimate, bounds)
    axes = {}
    for name, plan in plans.items():
        axes[name] = plan.build()
        _check_increasing(name, axes[name])
    return SweepSpec(axes=axes, fixed=fixed_values, numerics=checked, estimate=estimate)


def load_sweep_file(path: str | Path) -> dict[str, dict]:
    """The tables of a sweep's TOML file: grid, fixed, numerics and limits (each a dict)."""
    try:
        import tomllib
    except ModuleNotFoundError:  # Python < 3.11
        import tomli as tomllib
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"grid file must be an existing TOML file, got {str(path)!r}")
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError) as err:
        raise ValueError(f"grid file {str(path)!r} cannot be read: {err}") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"grid file {str(path)!r} is not valid TOML: {err}") from None
    tables = ("grid", "fixed", "numerics", "limits")
    unknown = set(data) - set(tables)
    if unknown:
        raise ValueError(
            f"grid file {str(path)!r}: unknown table(s) {sorted(unknown)}; "
            "allowed: [grid], [fixed], [numerics], [limits]"
        )
    if "grid" not in data:
        raise ValueError(f"grid file {str(path)!r} has no [grid] table")
    for name in tables:
        if not isinstance(data.get(name, {}), dict):
            raise ValueError(
                f"grid file {str(path)!r}: {name} must be a table ([{name}] with name = value "
                f"lines), got {data[name]!r}"
            )
    return {name: data.get(name, {}) for name in tables}


def load_toml(path: str | Path) -> tuple[dict, dict, dict]:
    """(grid, fixed, numerics) tables of a sweep's TOML file, for ``sweep.run(*…)``."""
    tables = load_sweep_file(path)
    return tables["grid"], tables["fixed"], tables["numerics"]
