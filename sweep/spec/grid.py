"""A sweep's specification: validated axes, fixed parameters, numerics and continuation.

Any model parameter can be an axis (``sweep.params.MODEL_NAMES``); ω, m, κ, d are always
dimensions of the file, and the other axes given follow them in the order given. With a
continuation (numerics §10) the points of each line along its axis run in order, up, down or
both, each from the final state of the one before it, and the file gains a ``direction``
dimension. Everything is checked here (each axis by ``sweep.spec.axes``, the numerics by
``sweep.spec.numerics``), before any task is built (style §10), with the same rules as
``simulate`` (``sweep.params``). The canonical JSON form of a spec and its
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

import numpy as np

from kernels import PARAM, Lines
from sweep import params
from sweep.spec.axes import check_increasing, plan_axis
from sweep.spec.limits import NO_LIMITS, SweepEstimate, check_limits, check_sweep, sweep_estimate
from sweep.spec.numerics import SweepNumerics, check_numerics, numerics_given
from sweep.spec.stability import check_offset, check_sweep_step

AXES = params.AXES  # dimensions of every sweep file (sweep.params.MODEL)
# bump when the meaning of a stored spec changes (3: the period test on the orbit's size, the
# contact cap by default, impact velocities; 4: contact events located inside the step,
# Floquet on the Newton-corrected orbit, lyapunov_error, regime; 5: the file's resonance
# peaks counted from 1, peak 1 the strongest, as exponent 1 is the largest; 6: the map
# stick_fraction, which an older store's chunks lack; 7: Floquet multipliers on the orbit's
# smooth map, the trapezoidal member with its own derivative, numerics §13; 8: those
# multipliers from DΦⁿ taken at the fixed point itself; 9: DΦⁿ from runs of whole steps as
# matrix powers, the same to its rounding, which can move Newton's fixed point within its
# tolerance; 10: refined runs from the base run's final state, with refined_steady and
# dt_sensitive_reason): a store of an older format is another sweep
SPEC_FORMAT = 10
DIRECTIONS = {"up": ("up",), "down": ("down",), "both": ("up", "down")}


@dataclass(frozen=True)
class SweepSpec:
    axes: dict[str, np.ndarray]  # ω, m, κ, d, then the other axes given; each increasing
    fixed: dict[str, float]  # the model parameters that are not axes
    numerics: SweepNumerics
    continuation: dict | None = None  # {"axis": name, "direction": "up" | "down" | "both"}
    # what it costs (sweep.spec.limits), known before the axes were built; not part of its identity
    estimate: SweepEstimate | None = field(default=None, compare=False)

    @property
    def directions(self) -> tuple[str, ...]:
        """The labels of the ``direction`` dimension; () without continuation."""
        return DIRECTIONS[self.continuation["direction"]] if self.continuation else ()

    @property
    def rail(self) -> bool:
        """True if some point has a rail term (params.RAIL: the batched kernel's step with
        them, numerics §14)."""
        names = params.RAIL
        fixed = any(self.fixed.get(name, 0.0) != 0.0 for name in names)
        return fixed or any(np.any(self.axes[name] != 0.0) for name in names if name in self.axes)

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
            "numerics": self.numerics.as_dict(),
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
    beyond ``limits`` (``sweep.spec.limits``; None: the defaults, ``limits.NO_LIMITS``: none but
    the kernels' own bound).
    """
    if not isinstance(grid, dict):
        raise ValueError(f"grid must be a mapping of axis names to values, got {grid!r}")
    fixed = _mapping("fixed", fixed)
    numerics = numerics_given(numerics)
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
    checked = check_numerics(numerics)
    params.check_rail_scheme(
        {**fixed_values, **{a: p.sample() for a, p in plans.items()}}, checked.scheme
    )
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
        check_increasing(name, axes[name])
    return SweepSpec(
        axes=axes,
        fixed=fixed_values,
        numerics=checked,
        continuation=continuation,
        estimate=estimate,
    )


def _check_continuation(continuation: object, plans: dict, numerics: SweepNumerics) -> dict | None:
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
    if numerics.forcing != "consistent":
        raise ValueError(
            "continuation needs forcing = 'consistent': it carries the beam's true state, which "
            "the paper variant's transformed variable ū = u − ηφ ties to the drive (numerics §3), "
            f"got forcing = {numerics.forcing!r}"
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


def _check_resolution(
    plans: dict, fixed: dict, numerics: SweepNumerics, estimate: SweepEstimate
) -> None:
    """The grid's steps against the beam and the drive, and its slider offsets against
    float64 (``sweep.spec.stability``), at the extremes of the axes: points beyond them would run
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
