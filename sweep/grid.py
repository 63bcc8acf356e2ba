"""A sweep's specification: validated axes, fixed parameters, numerics and continuation.

Any model parameter can be an axis (``sweep.params.MODEL_NAMES``); ω, m, κ, d are always
dimensions of the file, and the other axes given follow them in the order given. With a
continuation (numerics §10) the points of each line along its axis run in order, up, down or
both, each from the final state of the one before it, and the file gains a ``direction``
dimension. Everything is checked here, before any task is built (style §10), with
the same rules as ``simulate`` (``sweep.params``). The canonical JSON form of a spec and its
hash identify a store, so that a resume never mixes results of two different sweeps.

Points are numbered in the order of ``exec_dims``: the direction (if any), the other axes in
the file's order, and the line's axis fastest (ω without continuation), so that a line is a
run of consecutive numbers and a chunk is a set of whole lines.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from numbers import Integral, Real
from pathlib import Path

import numpy as np

from kernels import PARAM, RESOLVED_CONTACT, Lines
from sweep import params
from sweep.limits import (
    NO_LIMITS,
    SweepEstimate,
    axis_sample,
    check_limits,
    check_sweep,
    sweep_estimate,
)
from sweep.stability import check_offset, check_sweep_step

AXES = ("omega", "m", "kappa", "d")  # dimensions of every sweep file
# bump when the meaning of a stored spec changes (3: the period test on the orbit's size, the
# contact cap by default, impact velocities; 4: contact events located inside the step,
# Floquet on the Newton-corrected orbit, lyapunov_error, regime; 5: the file's resonance
# peaks counted from 1, peak 1 the strongest, as exponent 1 is the largest): a store of an
# older format is another sweep
SPEC_FORMAT = 5
DIRECTIONS = {"up": ("up",), "down": ("down",), "both": ("up", "down")}

SWEEP_NUMERICS_DEFAULTS: dict[str, object] = {
    "dt": 1e-4,  # largest time step; each point uses the largest Δt_p ≤ dt fitting its period
    "transient_periods": 20,  # drive periods simulated before recording
    "record_periods": 40,  # drive periods recorded (even: ω/2 falls on an FFT bin)
    "M": 25,
    "alpha": -0.01,
    "scheme": "monolithic",
    "forcing": "consistent",
    # tip samples per drive period in the window: point samples, unfiltered, so the tip's
    # content beyond samples_per_period/2 orders folds onto the spectrum. 256 keeps the
    # broadband bins of the default grid's chaotic points within 0.3 % of 8192 samples a
    # period (64: 11 %, and 67 % before reductions._window_amplitudes corrected the
    # window's end); undamped stiff contacts ring at √(κ(2/h + 1/m)), which needs more than
    # twice that over ω
    "samples_per_period": 256,
    "max_order": 16,  # spectrum kept up to this multiple of ω
    "period_max": None,  # longest period sought; None: min(8, record_periods / 2)
    "period_tol": 1e-3,  # stroboscopic repeat tolerance, relative to the orbit's size
    "strobe_count": None,  # stroboscopic tip samples kept; None: min(32, record_periods + 1)
    # cap Δt_p so that Δt_p·√(κ(2/h + 1/m)) ≤ it (numerics §8: 0.1 resolves impacts); 0: off,
    # and points with impacts beyond 0.1 are flagged contact_under_resolved
    "max_contact_resolution": RESOLVED_CONTACT,
    "steady_tol": 1e-6,  # the stroboscopic state must repeat within this (relative) to be steady
    "max_transient_periods": None,  # the transient grows up to this; None: 10 × transient
    # largest Lyapunov exponents per point (tangent vectors); 0: off; None: 1 (0 for the
    # staggered scheme, which has no tangent map here)
    "lyapunov_count": None,
    "floquet": False,  # leading Floquet multiplier of the periodic points (3M + 4 tangents)
    "refine": False,  # every point again at Δt_p/2 (…/2^refine_levels): refined_*, dt_sensitive
    "refine_levels": 1,  # refined runs at Δt_p/2, Δt_p/4, …: 1 to 3 of them
    # an exponent moving by more than its error plus this, relative, is flagged dt_sensitive
    "refine_tol": 1e-2,
    "window": "none",  # taper of the spectrum: "none" or "hann" (reductions.spectral_reductions)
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
    axes: dict[str, np.ndarray]  # ω, m, κ, d, then the other axes given; each increasing
    fixed: dict[str, float]  # the model parameters that are not axes
    numerics: dict[str, object]
    continuation: dict | None = None  # {"axis": name, "direction": "up" | "down" | "both"}
    # what it costs (sweep.limits), known before the axes were built; not part of its identity
    estimate: SweepEstimate | None = field(default=None, compare=False)

    @property
    def directions(self) -> tuple[str, ...]:
        """The labels of the ``direction`` dimension; () without continuation."""
        return DIRECTIONS[self.continuation["direction"]] if self.continuation else ()

    @property
    def dims(self) -> tuple[str, ...]:
        """The file's grid dimensions: the axes, then ``direction`` with continuation."""
        return (*self.axes, *(("direction",) if self.continuation else ()))

    def size(self, dim: str) -> int:
        return len(self.directions) if dim == "direction" else self.axes[dim].size

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self.size(d) for d in self.dims)

    @property
    def line_axis(self) -> str:
        """The axis whose points form a line: the continuation's, else ω."""
        return self.continuation["axis"] if self.continuation else "omega"

    @property
    def line_length(self) -> int:
        return self.axes[self.line_axis].size

    @property
    def exec_dims(self) -> tuple[str, ...]:
        """The dims in the order of the flat point numbers, the fastest last (module doc)."""
        first = ("direction",) if self.continuation else ()
        rest = tuple(a for a in self.axes if a != self.line_axis)
        return (*first, *rest, self.line_axis)

    @property
    def exec_shape(self) -> tuple[int, ...]:
        return tuple(self.size(d) for d in self.exec_dims)

    @property
    def n_points(self) -> int:
        return math.prod(self.shape)

    def canonical(self) -> dict:
        return {
            "format": SPEC_FORMAT,
            "axes": list(self.axes),
            "grid": {a: [float(v) for v in values] for a, values in self.axes.items()},
            "fixed": dict(self.fixed),
            "numerics": dict(self.numerics),
            "continuation": dict(self.continuation) if self.continuation else None,
        }

    def to_json(self) -> str:
        return json.dumps(self.canonical(), sort_keys=True)

    @property
    def hash(self) -> str:
        return hashlib.sha256(self.to_json().encode()).hexdigest()[:16]

    def indices(self, flat: np.ndarray) -> dict[str, np.ndarray]:
        """Each dim's index of flat point numbers (``exec_dims`` order, the line's fastest)."""
        return dict(zip(self.exec_dims, np.unravel_index(flat, self.exec_shape), strict=True))

    def points(self, start: int, stop: int) -> np.ndarray:
        """The parameter rows (``kernels.containers.PARAM``) of flat points start … stop−1."""
        index = self.indices(np.arange(start, stop))
        out = np.empty((stop - start, len(PARAM)))
        for name in PARAM._fields:
            column = PARAM._fields.index(name)
            out[:, column] = self.axes[name][index[name]] if name in self.axes else self.fixed[name]
        return out

    def lines(self, start: int, stop: int) -> Lines:
        """The ``kernels.containers.Lines`` of flat points start … stop−1 (whole lines with
        continuation: each runs up or down its axis; without, each point alone)."""
        n = stop - start
        if not self.continuation:
            return Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))
        length = self.line_length
        if start % length or stop % length:
            raise ValueError(f"points {start}-{stop - 1} are not whole lines of {length}")
        first = np.arange(0, n + 1, length, dtype=np.int64)
        order = np.arange(n, dtype=np.int64)
        labels = self.directions
        for j in range(n // length):
            if labels[self.indices(np.array([start + j * length]))["direction"][0]] == "down":
                order[j * length : (j + 1) * length] = order[j * length : (j + 1) * length][::-1]
        return Lines(first, order)

    def previous(self, flat: int) -> int | None:
        """The point whose final state point ``flat`` starts from (None: its own)."""
        if not self.continuation:
            return None
        position = flat % self.line_length
        down = self.directions[self.indices(np.array([flat]))["direction"][0]] == "down"
        if down:
            return flat + 1 if position < self.line_length - 1 else None
        return flat - 1 if position > 0 else None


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


# the most values of a table axis: an int64 (the limits then refuse far fewer points, with
# the sweep's estimate); beyond it the count no longer fits the arrays that index points
MAX_NUM = 2**63 - 1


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
        if isinstance(num, bool) or not isinstance(num, Integral) or not 1 <= num <= MAX_NUM:
            big = isinstance(num, Integral) and abs(num) >= 10**20  # its digits, not a float
            shown = f"an integer of {len(str(abs(int(num))))} digits" if big else repr(num)
            raise ValueError(
                f"grid axis {name}: num must be an integer from 1 to 2**63 - 1 "
                f"(9.2e18; a limit refuses far fewer points first), got {shown}"
            )
        log = value.get("log", False)
        if not isinstance(log, bool):
            raise ValueError(f"grid axis {name}: log must be true or false, got {log!r}")
        if log and (start <= 0 or stop <= 0):
            raise ValueError(
                f"grid axis {name}: a log axis needs start, stop > 0, got {start!r}, {stop!r}"
            )
        if num == 1 and start != stop:
            raise ValueError(
                f"grid axis {name}: a table with num = 1 is the one value start = stop, got "
                f"start = {start!r}, stop = {stop!r} (give num >= 2, or the value alone)"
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
    tol = out["steady_tol"]
    if isinstance(tol, bool) or not isinstance(tol, Real) or not (0 < float(tol) < 1):
        raise ValueError(f"steady_tol must be a number in (0, 1), got {tol!r}")
    out["steady_tol"] = float(tol)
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
    count = out["lyapunov_count"]
    if count is None:
        count = 1 if out["scheme"] == "monolithic" else 0
    count = params.check_lyapunov_count(count, out["M"], out["scheme"])
    out["lyapunov_count"] = count
    if out["window"] not in ("none", "hann"):
        raise ValueError(f"window must be one of ['hann', 'none'], got {out['window']!r}")
    for name in ("floquet", "refine"):
        if not isinstance(out[name], bool):
            raise ValueError(f"{name} must be true or false, got {out[name]!r}")
    if out["floquet"] and out["scheme"] != "monolithic":
        raise ValueError(
            "floquet = true needs scheme = 'monolithic' (the tangent map of numerics §9: the "
            f"staggered scheme has none), got scheme = {out['scheme']!r}"
        )
    tol = out["refine_tol"]
    if isinstance(tol, bool) or not isinstance(tol, Real) or not 0 < float(tol) < math.inf:
        raise ValueError(f"refine_tol must be a number > 0, got {tol!r}")
    out["refine_tol"] = float(tol)
    levels = out["refine_levels"]
    if isinstance(levels, bool) or not isinstance(levels, Integral) or not 1 <= levels <= 3:
        raise ValueError(
            "refine_levels must be an integer from 1 to 3 (refined runs at time_step/2, /4, "
            f"/8), got {levels!r}"
        )
    out["refine_levels"] = int(levels)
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
    continuation: dict | None = None,
) -> SweepSpec:
    """Validate a grid description (the Python or TOML form) into a :class:`SweepSpec`.

    ``grid`` names any model parameters (``params.MODEL_NAMES``) as axes; ω, m, κ, d are
    axes whatever is given (one value from ``fixed`` or the defaults if not in ``grid``),
    the others follow in the order given. ``continuation``: None, or ``{"axis": name,
    "direction": "up" | "down" | "both"}`` over an axis with at least two values. Before
    any axis is built, the sweep's cost is estimated from the axes' lengths and refused
    beyond ``limits`` (``sweep.limits``; None: the defaults, ``limits.NO_LIMITS``: none but
    the kernels' own bound).
    """
    if not isinstance(grid, dict):
        raise ValueError(f"grid must be a mapping of axis names to values, got {grid!r}")
    fixed = _mapping("fixed", fixed)
    numerics = _mapping("numerics", numerics)
    bounds = check_limits(limits)
    unknown = [name for name in grid if name not in params.MODEL_NAMES]
    if unknown:
        raise ValueError(
            f"unknown grid axis name(s) {sorted(unknown)}; allowed: {list(params.MODEL_NAMES)}"
        )
    unknown = set(fixed) - set(params.MODEL_NAMES)
    if unknown:
        raise ValueError(
            f"unknown fixed parameter name(s) {sorted(unknown)}; "
            f"allowed: {list(params.MODEL_NAMES)}"
        )
    both = set(grid) & set(fixed)
    if both:
        raise ValueError(f"parameter(s) {sorted(both)} given both as a grid axis and as fixed")
    names = (*AXES, *(name for name in grid if name not in AXES))
    plans = {}
    for name, value in fixed.items():  # a list there is no axis, whichever parameter
        if isinstance(value, (list, tuple, dict, np.ndarray)):
            raise ValueError(
                f"fixed {name} must be one number, got {value!r}; to sweep {name}, give it "
                "in the grid"
            )
    for name in names:
        value = grid[name] if name in grid else fixed.get(name, params.MODEL_DEFAULTS[name])
        plans[name] = plan_axis(name, value)
    fixed_values = {}
    for name in params.MODEL_NAMES:
        if name not in plans:
            fixed_values[name] = params.check_real(
                name, fixed.get(name, params.MODEL_DEFAULTS[name])
            )
    checked = _check_numerics(numerics)
    continuation = _check_continuation(continuation, plans, checked)
    _check_initial_tips(plans, fixed_values)
    lengths = {a: p.length for a, p in plans.items()}
    if continuation:
        lengths["direction"] = len(DIRECTIONS[continuation["direction"]])
    samples = {a: p.sample() for a, p in plans.items()}
    estimate = sweep_estimate(lengths, samples, checked)
    check_sweep(estimate, bounds)
    _check_resolution(plans, fixed_values, checked, estimate)
    axes = {}
    for name, plan in plans.items():
        axes[name] = plan.build()
        _check_increasing(name, axes[name])
    return SweepSpec(
        axes=axes,
        fixed=fixed_values,
        numerics=checked,
        continuation=continuation,
        estimate=estimate,
    )


def _check_continuation(continuation: object, plans: dict, numerics: dict) -> dict | None:
    """``{"axis", "direction"}`` over a grid axis with ≥ 2 values, or None."""
    if continuation is None:
        return None
    if not isinstance(continuation, dict):
        raise ValueError(
            'continuation must be a mapping {"axis": name, "direction": "up" | "down" | '
            '"both"} (a TOML [continuation] table), got ' + repr(continuation)
        )
    unknown = set(continuation) - {"axis", "direction"}
    if unknown or "axis" not in continuation:
        raise ValueError(
            f"continuation takes axis and direction (up, down or both), got keys "
            f"{sorted(continuation)}"
        )
    axis = continuation["axis"]
    if not isinstance(axis, str) or axis not in plans:  # a list is no axis (not a TypeError)
        raise ValueError(
            f"continuation axis must be one of the grid's axes {list(plans)}, got {axis!r}"
        )
    if plans[axis].length < 2:
        raise ValueError(
            f"continuation axis {axis} has one value ({plans[axis].sample().tolist()}); a "
            "continuation needs an axis of at least two values"
        )
    direction = continuation.get("direction", "both")
    if not isinstance(direction, str) or direction not in DIRECTIONS:
        raise ValueError(
            f"continuation direction must be one of {sorted(DIRECTIONS)}, got {direction!r}"
        )
    if numerics["forcing"] != "consistent":
        raise ValueError(
            "continuation needs forcing = 'consistent': it carries the beam's true state, which "
            "the paper variant's transformed variable ū = u − ηφ ties to the drive (numerics §3), "
            f"got forcing = {numerics['forcing']!r}"
        )
    return {"axis": axis, "direction": direction}


def _check_initial_tips(plans: dict, fixed: dict) -> None:
    """Every point's initial tip u0 between its stops: x0 − g1 ≤ u0 ≤ x0 + g2 over the
    whole product of the axes, that is at its extremes."""

    def extremes(name: str) -> tuple[float, float]:
        if name in fixed:
            return fixed[name], fixed[name]
        sample = plans[name].sample()  # the rules are intervals: the ends are the extremes
        return float(sample.min()), float(sample.max())

    (x_lo, x_hi), (g1_lo, _), (g2_lo, _), (u_lo, u_hi) = (
        extremes(n) for n in ("x0", "g1", "g2", "u0")
    )
    if u_lo < x_hi - g1_lo:
        params.check_initial_tip(x_hi, g1_lo, g2_lo, u_lo)
    if u_hi > x_lo + g2_lo:
        params.check_initial_tip(x_lo, g1_lo, g2_lo, u_hi)


def _check_resolution(plans: dict, fixed: dict, numerics: dict, estimate: SweepEstimate) -> None:
    """The grid's steps against the beam and the drive, and its slider offsets against
    float64 (``sweep.stability``), at the extremes of the axes: points beyond them would run
    with status ok and wrong numbers. Checked whatever the limits (NO_LIMITS too): these are
    bounds of the method, not costs."""

    def extremes(name: str) -> tuple[float, float]:
        if name in fixed:
            return fixed[name], fixed[name]
        sample = plans[name].sample()
        return float(sample.min()), float(sample.max())

    check_sweep_step(estimate, extremes("a2")[1], extremes("omega")[1], numerics)
    (x_lo, x_hi), (g1_lo, _), (g2_lo, _), (u_lo, u_hi), (e_lo, _) = (
        extremes(n) for n in ("x0", "g1", "g2", "u0", "E")
    )
    # the largest offset with the smallest clearances that the grid's axes allow
    x0 = x_hi if abs(x_hi) >= abs(x_lo) else x_lo
    u0 = u_hi if abs(u_hi) >= abs(u_lo) else u_lo
    check_offset(x0, u0, g1_lo, g2_lo, e_lo, estimate.longest_steps, "this sweep's ")


def spec_from_json(text: str) -> SweepSpec:
    """The spec of ``SweepSpec.to_json()`` (a task's, a store's), checked again, no limits."""
    data = json.loads(text)
    grid = {name: data["grid"][name] for name in data["axes"]}
    return make_spec(grid, data["fixed"], data["numerics"], NO_LIMITS, data["continuation"])


def load_sweep_file(path: str | Path) -> dict[str, dict]:
    """The tables of a sweep's TOML file: grid, fixed, numerics and limits (each a dict),
    and continuation (a dict, or None without a [continuation] table)."""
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
    tables = ("grid", "fixed", "numerics", "limits", "continuation")
    unknown = set(data) - set(tables)
    if unknown:
        raise ValueError(
            f"grid file {str(path)!r}: unknown table(s) {sorted(unknown)}; "
            "allowed: [grid], [fixed], [numerics], [limits], [continuation]"
        )
    if "grid" not in data:
        raise ValueError(f"grid file {str(path)!r} has no [grid] table")
    for name in tables:
        if not isinstance(data.get(name, {}), dict):
            raise ValueError(
                f"grid file {str(path)!r}: {name} must be a table ([{name}] with name = value "
                f"lines), got {data[name]!r}"
            )
    out = {name: data.get(name, {}) for name in tables}
    out["continuation"] = data.get("continuation")  # absent: none
    return out


def load_toml(path: str | Path) -> tuple[dict, dict, dict]:
    """(grid, fixed, numerics) tables of a sweep's TOML file, for ``sweep.run(*…)``."""
    tables = load_sweep_file(path)
    return tables["grid"], tables["fixed"], tables["numerics"]
