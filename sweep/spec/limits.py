"""What a sweep or a run will cost, estimated from its spec before any work, and the limits.

A grid of 1e9 points, ``omega = 1e-4`` (2e9 steps for one point), ``dt = 1e-300`` or
``simulate(T=1e9)`` would otherwise run for years, exhaust memory or overflow the step count
in the middle of the work. Every estimate here is computed from the axes' lengths and at most
``SAMPLE`` values of each axis (O(axes), whatever the grid's size), and is refused beyond a
documented limit, with the estimate, unless the user raises that limit explicitly
(``limits={"max_points": 2e9}``, ``--limit max_points=2e9`` or a TOML ``[limits]`` table).
Limits are not part of a sweep's spec: raising one does not change the store's hash.

The step counts are those of ``kernels.point.time_step.steps_per_period`` (whole steps and samples
per
drive period), in floating point so that nothing overflows; they are exact for grids whose
axes have at most ``SAMPLE`` values and a sample-based average beyond. A step's work grows
with the beam's nodes and the lanes (tangent vectors) it carries, so the work is limited as
node-steps, M × steps × lanes, beside the steps themselves. The numerical bounds on the step
and the slider's offset are not limits (``sweep.spec.stability``).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from numbers import Real

import numpy as np

from sweep.errors import LimitError
from sweep.spec.numerics import SweepNumerics
from sweep.variables import map_bytes_per_point

LIMITS_DEFAULTS: dict[str, float] = {
    "max_points": 1e7,  # grid points of one sweep
    "max_point_steps": 1e12,  # time steps summed over the grid (≈ 7 h on one core)
    "max_steps_per_point": 1e9,  # time steps of the longest point, or of one simulate run
    # the work: beam nodes M × time steps × lanes (a point's own and one per tangent vector),
    # which the step counts above miss (simulate --M 1000000 ran 50 minutes unrefused): the
    # defaults are the step limits' at M = 25 and one lane
    "max_node_steps": 2.5e13,  # summed over the grid (≈ 7 h on one core)
    "max_node_steps_per_point": 2.5e10,  # of the longest point, or of one simulate run
    "max_memory": 8 * 2.0**30,  # bytes this process holds for the maps and kernels
    "max_file_size": 32 * 2.0**30,  # bytes of the netCDF file, uncompressed
}
# Not raisable: the kernels count steps in 64-bit integers and time as n·Δt in float64,
# which is exact only below 2^53.
HARD_MAX_STEPS = 2.0**53
NO_LIMITS = {name: math.inf for name in LIMITS_DEFAULTS}
# The single-run kernel's rate on one core at M = 25 (README, Performance), for the time a
# refused run would have taken; a sweep's expected time is measured on the machine itself
# once its kernels are warm (``compute.measure_rate``, ``runner._log_expected``).
STEPS_PER_SECOND = 6e6
SAMPLE = 257  # axis values the estimates look at (all of them for a shorter axis)


def check_limits(limits: dict | None) -> dict[str, float]:
    """The full set of limits: the defaults with ``limits`` (a mapping of name → number >
    0, ``inf`` for none) applied."""
    if limits is None:
        return dict(LIMITS_DEFAULTS)
    if not isinstance(limits, dict):
        raise ValueError(f"limits must be a mapping of limit names to numbers, got {limits!r}")
    unknown = set(limits) - set(LIMITS_DEFAULTS)
    if unknown:
        raise ValueError(
            f"unknown limit name(s) {sorted(unknown)}; allowed: {sorted(LIMITS_DEFAULTS)}"
        )
    out = dict(LIMITS_DEFAULTS)
    for name, value in limits.items():
        if isinstance(value, bool) or not isinstance(value, Real) or not float(value) > 0:
            raise ValueError(f"limit {name} must be a number > 0 (inf for none), got {value!r}")
        out[name] = float(value)
    return out


def axis_sample(values: np.ndarray | None, length: int, build) -> np.ndarray:
    """At most SAMPLE values of an axis, its ends included: all of ``values`` if given and
    short, else ``build(k)``, the same rule with k points (linspace/geomspace)."""
    if values is not None:
        if values.size <= SAMPLE:
            return values
        return values[np.linspace(0, values.size - 1, SAMPLE).round().astype(int)]
    return build(min(length, SAMPLE))


def steps_per_period(omega, m, kappa, numerics: SweepNumerics) -> np.ndarray:
    """The kernels' steps per drive period (``kernels.steps_per_period``, the same code), in
    float64, broadcast over ω, m, κ."""
    from kernels import steps_per_period as kernel_steps_per_period  # Numba: where it is used

    dt, S, M = numerics.dt, numerics.samples_per_period, numerics.M
    res = numerics.max_contact_resolution
    omega, m, kappa = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (omega, m, kappa)))
    with np.errstate(over="ignore", divide="ignore"):  # beyond float64: inf, refused
        return kernel_steps_per_period.py_func(omega, dt, S, kappa, m, M, res)


@dataclass(frozen=True)
class SweepEstimate:
    """What a sweep will cost (bytes, steps)."""

    n_points: int
    file_bytes: float  # the netCDF file, uncompressed (the parts take as much again)
    maps_bytes: float  # what the process holds for the whole grid (tip amplitudes, chunks)
    point_steps: float  # time steps summed over the grid
    longest_steps: float  # time steps of the longest point
    M: int
    lanes: int = 1  # kernel lanes a point takes: its own and one per tangent vector
    # the longest point's Δt_p where max_contact_resolution (not dt) set it; 0 otherwise
    contact_capped_dt: float = 0.0
    max_contact_resolution: float = 0.0
    # over the sampled points (sweep.spec.stability): the largest Δt_p, and the fewest steps a
    # drive period with the ω where they are
    largest_step: float = 0.0
    fewest_steps_per_period: float = math.inf
    fewest_steps_omega: float = 0.0

    @property
    def node_steps(self) -> float:
        """The work summed over the grid: nodes × steps × lanes."""
        return self.lanes * self.M * self.point_steps

    @property
    def longest_node_steps(self) -> float:
        return self.lanes * self.M * self.longest_steps

    def describe(self) -> str:
        return (
            f"{format_number(self.n_points)} points, {format_bytes(self.file_bytes)} of file, "
            f"{format_bytes(self.maps_bytes)} of maps in memory, "
            f"up to {format_number(self.point_steps)} point-steps (every transient at "
            f"max_transient_periods"
            + (f", {self.lanes} lanes a point with the tangent vectors" if self.lanes > 1 else "")
            + f"), {format_number(self.node_steps)} node-steps (M = {self.M} nodes × steps"
            + (f" × {self.lanes} lanes" if self.lanes > 1 else "")
            + f"), longest point {format_number(self.longest_steps)} steps"
            + (
                f" (its Δt_p = {format_number(self.contact_capped_dt)} is set by "
                f"max_contact_resolution = {self.max_contact_resolution:g}, numerics §8; 0 turns "
                "that cap off and flags under-resolved points instead)"
                if self.contact_capped_dt > 0.0
                else ""
            )
        )


def sweep_estimate(lengths: dict, samples: dict, numerics: SweepNumerics) -> SweepEstimate:
    """The cost of a grid with axes of ``lengths`` whose values ``samples`` represent."""
    n_points = math.prod(lengths.values())
    # the worst case: every point's transient extended to the cap (numerics §10, steady state)
    periods = numerics.max_transient_periods + numerics.record_periods
    om = samples["omega"][:, None, None]
    if numerics.max_contact_resolution > 0.0:  # Δt_p depends on (ω, m, κ)
        m, kappa = samples["m"][None, :, None], samples["kappa"][None, None, :]
    else:  # on ω alone
        m, kappa = np.ones((1, 1, 1)), np.ones((1, 1, 1))
    per_period = steps_per_period(om, m, kappa, numerics)  # over the samples
    steps = periods * per_period
    # numerics refine: each point again at Δt_p/2, …, Δt_p/2^refine_levels
    finest = 2**numerics.refine_levels if numerics.refine else 1
    runs = 2 * finest - 1  # 1 + 2 + … + finest
    # did the contact cap, not dt, set the longest point's step? (only that point: the
    # refusal's hint; the sampled grid can hold 257³ values)
    longest = np.unravel_index(np.argmax(steps), steps.shape)
    om_l = om[longest[0], 0, 0]
    uncapped = steps_per_period(om_l, 1.0, 1.0, replace(numerics, max_contact_resolution=0.0))
    capped_dt = 0.0
    if per_period[longest] > float(uncapped):
        capped_dt = float(2.0 * math.pi / om_l / per_period[longest])
    point_steps = float(steps.mean()) * n_points * runs
    fewest = np.unravel_index(np.argmin(per_period), per_period.shape)
    with np.errstate(over="ignore", divide="ignore"):  # ω 1e-300: inf, refused as steps
        largest_step = float((2.0 * math.pi / om / per_period).max())
    n_extra = n_points // lengths["omega"]  # resonance curves along ω
    file_bytes = n_points * map_bytes_per_point(numerics) + n_extra * 16 * 8  # + resonances
    # the tip amplitudes kept for the resonance maps, and the axes
    maps_bytes = 8.0 * n_points + 16.0 * sum(lengths.values())
    return SweepEstimate(
        n_points=n_points,
        file_bytes=float(file_bytes),
        maps_bytes=maps_bytes,
        point_steps=point_steps,
        longest_steps=float(steps.max()) * finest,
        M=numerics.M,
        lanes=1 + numerics.lyapunov_count,
        contact_capped_dt=capped_dt,
        max_contact_resolution=float(numerics.max_contact_resolution),
        largest_step=largest_step,
        fewest_steps_per_period=float(per_period[fewest]),
        fewest_steps_omega=float(om[fewest[0], 0, 0]),
    )


def chunk_bytes(numerics: SweepNumerics, chunk_size: int) -> float:
    """Memory of one chunk in a task: the kernel's outputs and buffers, its summaries."""
    from kernels import LANES, buffer_size  # Numba: where it is used

    R, S, M = numerics.record_periods, numerics.samples_per_period, numerics.M
    per_point = 8.0 * (2 * R * S + 3 * (R + 1) + 32) + 2.0 * map_bytes_per_point(numerics)
    lanes = 8.0 * (LANES * 3 * (R * S + 1) + buffer_size(M))
    return chunk_size * per_point + lanes


def refuse(what: str, exceeded: list[tuple[str, float, float]], limits: dict) -> None:
    """Raise :class:`LimitError` for the (limit name, estimate, limit) triples exceeded."""
    if not exceeded:
        return
    over = "; ".join(
        f"{name} = {_format(name, limit)} (estimated {_format(name, value)})"
        for name, value, limit in exceeded
    )
    example = ", ".join(f"'{name}': {_suggest(value)}" for name, value, _ in exceeded)
    cli = " ".join(f"--limit {name}={_suggest(value)}" for name, value, _ in exceeded)
    raise LimitError(
        f"refused before any work: {what} exceeds {over}. Raise a limit only if you mean "
        f"it: limits={{{example}}} in Python, {cli} on the command line, or a [limits] "
        "table in TOML"
    )


def check_sweep(estimate: SweepEstimate, limits: dict) -> None:
    """Refuse a sweep whose estimate exceeds a limit (:func:`refuse`)."""
    if estimate.longest_steps > HARD_MAX_STEPS:
        raise LimitError(
            f"refused: the longest point needs {format_number(estimate.longest_steps)} time "
            f"steps, more than the kernels can count exactly (2^53 = "
            f"{format_number(HARD_MAX_STEPS)}); raise dt "
            "(or max_contact_resolution; 0 turns its cap on Δt_p off), shorten the windows or "
            "raise omega"
        )
    checks = [
        ("max_points", estimate.n_points),
        ("max_file_size", estimate.file_bytes),
        ("max_memory", estimate.maps_bytes),
        ("max_point_steps", estimate.point_steps),
        ("max_steps_per_point", estimate.longest_steps),
        ("max_node_steps", estimate.node_steps),
        ("max_node_steps_per_point", estimate.longest_node_steps),
    ]
    exceeded = [(n, v, limits[n]) for n, v in checks if v > limits[n]]
    refuse(f"this sweep ({estimate.describe()})", exceeded, limits)


def run_memory(n_samples: float, columns: int, M: int) -> float:
    """Bytes of one run: its samples and the Dataset built on them, and the kernel's ~20
    vectors of M (its impact events come out of what ``max_memory`` leaves)."""
    return 2.0 * 8.0 * n_samples * columns + 8.0 * 20 * M


def check_run(
    n_steps: float, n_samples: float, columns: int, M: int, limits: dict, what: str, lanes: int = 1
) -> None:
    """Refuse one run of ``n_steps`` of an M-node beam (``lanes``: its own and one per
    tangent vector) recording ``n_samples`` rows of ``columns`` floats."""
    if n_steps > HARD_MAX_STEPS:
        raise LimitError(
            f"refused: {what} needs {format_number(n_steps)} time steps, more than the kernel "
            f"can count exactly (2^53 = {format_number(HARD_MAX_STEPS)}); shorten T or raise dt"
        )
    memory = run_memory(n_samples, columns, M)
    node_steps = float(n_steps) * M * lanes
    seconds = node_steps / 25.0 / STEPS_PER_SECOND
    exceeded = [
        (n, v, limits[n])
        for n, v in (
            ("max_steps_per_point", n_steps),
            ("max_memory", memory),
            ("max_node_steps_per_point", node_steps),
        )
        if v > limits[n]
    ]
    lanes_text = f" × {lanes} lanes" if lanes > 1 else ""
    refuse(
        f"{what} ({format_number(n_steps)} steps ≈ {format_seconds(seconds)} at "
        f"{format_number(STEPS_PER_SECOND)} steps/s of M = 25 nodes, "
        f"{format_number(node_steps)} node-steps (M = {M} nodes × steps{lanes_text}), "
        f"{format_bytes(memory)} of memory)",
        exceeded,
        limits,
    )


def format_number(x: float) -> str:
    """3 significant digits, exponents without padding: 9.22e18, 1e-05 → 1e-5."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m[1] == "-" else "") + m[2], f"{x:.3g}")


def format_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024.0 or unit == "PiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{n:.0f} B"
        n /= 1024.0
    return f"{n:.3g} PiB"


def format_seconds(s: float) -> str:
    for unit, size in (("years", 365.25 * 86400), ("days", 86400), ("h", 3600), ("min", 60)):
        if s >= size:
            return f"{format_number(s / size)} {unit}"
    return f"{s:.2g} s"


def _format(name: str, value: float) -> str:
    if name in ("max_memory", "max_file_size") and math.isfinite(value):
        return format_bytes(value)
    return format_number(value)


def _suggest(value: float) -> str:
    """A limit at or just above ``value``: two significant digits, rounded up."""
    if not math.isfinite(value):
        return "inf"
    if value < 100:
        return str(math.ceil(value))
    scale = 10.0 ** (math.floor(math.log10(value)) - 1)
    return format_number(math.ceil(value / scale) * scale)
