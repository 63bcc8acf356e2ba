"""Parameter names, defaults and the validation rules shared by ``simulate`` and sweeps.

Every rule produces an error that names the parameter, shows the value and says what is
allowed (style §10), and runs before any kernel does.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from numbers import Integral, Real
from typing import NamedTuple

import numpy as np

from kernels import FORCING_CONSISTENT, FORCING_PAPER, SCHEME_MONOLITHIC, SCHEME_STAGGERED


class Parameter(NamedTuple):
    """One model parameter: everything the package says of it, in one place."""

    default: float  # the paper's value (§4 of the seed)
    test: Callable[[float], bool]  # the rule a finite value obeys
    allowed: str  # the rule, as the error messages say it
    symbol: str  # in figures
    long_name: str  # of its coordinate in a sweep's file (ASCII, as CF asks)
    help: str  # of its command-line option
    always_axis: bool  # a dimension of every sweep file (ω, m, κ, d)


def _positive(v: float) -> bool:
    return v > 0


def _non_negative(v: float) -> bool:
    return v >= 0


def _any(v: float) -> bool:
    return True


_STOP_AT_REST = ">= 0 (0: a stop touching the tip at rest)"
_MODE_SHAPE = "(beam in its first discrete mode shape)"

# Model parameters, named as in the paper (numerics §1), with the paper's values (§4 of the
# seed): the defaults, rules, figure symbols, coordinates, options and axes derive from it
MODEL: dict[str, Parameter] = {
    "omega": Parameter(
        10.0, _positive, "> 0", "ω", "drive angular frequency omega of phi(t) = E sin(omega t)",
        "drive frequency ω of φ(t) = E sin ωt", True,
    ),
    "E": Parameter(0.2, _non_negative, ">= 0", "E", "drive amplitude E", "drive amplitude", False),
    "m": Parameter(1.0, _positive, "> 0", "m", "slider mass m", "slider mass", True),
    "kappa": Parameter(
        1e4, _positive, "> 0", "κ", "stop stiffness kappa", "stop stiffness κ", True
    ),
    "d": Parameter(
        0.0, _non_negative, ">= 0", "d", "Kelvin-Voigt viscosity d",
        "Kelvin–Voigt viscosity (≥ 0)", True,
    ),
    "g1": Parameter(
        0.1, _non_negative, _STOP_AT_REST, "g₁", "gap g1 to the stop at x - g1",
        "gap to the stop at x − g1", False,
    ),
    "g2": Parameter(
        0.1, _non_negative, _STOP_AT_REST, "g₂", "gap g2 to the stop at x + g2",
        "gap to the stop at x + g2", False,
    ),
    "x0": Parameter(
        0.0, _any, "finite", "x₀", "slider initial position x0", "slider initial position",
        False,
    ),
    "xdot0": Parameter(
        0.0, _any, "finite", "ẋ₀", "slider initial velocity xdot0", "slider initial velocity",
        False,
    ),
    "a2": Parameter(300.0, _positive, "> 0", "a²", "a2 = EI/(A rho)", "a² = EI/(Aρ)", False),
    "u0": Parameter(
        0.0, _any, "finite", "u₀", f"initial tip displacement u0 {_MODE_SHAPE}",
        "initial tip displacement (beam in its first mode shape)", False,
    ),
    "v0": Parameter(
        0.0, _any, "finite", "v₀", f"initial tip velocity v0 {_MODE_SHAPE}",
        "initial tip velocity (beam in its first mode shape)", False,
    ),
    # the slider's rail and the stops' damping (numerics §14): 0, the paper's model, bitwise
    "F_r": Parameter(
        0.0, _non_negative, ">= 0 (0: no friction)", "F_r",
        "Coulomb friction limit F_r = mu_r N_r of the slider on the rail",
        "Coulomb friction limit μ_r·N_r of the slider on the rail (≥ 0)", False,
    ),
    "c_r": Parameter(
        0.0, _non_negative, ">= 0", "c_r", "viscous damping c_r of the slider on the rail",
        "viscous damping of the slider on the rail (≥ 0)", False,
    ),
    "k_r": Parameter(
        0.0, _non_negative, ">= 0", "k_r", "rail spring k_r holding the slider to x = 0",
        "spring holding the slider to x = 0 on the rail (≥ 0)", False,
    ),
    "c_s": Parameter(
        0.0, _non_negative, ">= 0", "c_s", "stop damping c_s (Kelvin-Voigt stops)",
        "damping of the stops: force κ·penetration + c_s·its rate, never pulling (≥ 0)",
        False,
    ),
}  # fmt: skip
MODEL_DEFAULTS: dict[str, float] = {name: p.default for name, p in MODEL.items()}
AXES = tuple(name for name, p in MODEL.items() if p.always_axis)  # dims of every sweep file
RUN_NUMERICS_DEFAULTS: dict[str, object] = {
    "M": 25,  # unknowns u_0 … u_{M−1}, h = 1/M (numerics §2)
    "T": 2.0,  # simulated time
    "dt": 1e-5,  # HHT time step
    "alpha": -0.01,  # HHT α (seed §4)
    "scheme": "monolithic",
    "forcing": "consistent",
    "output_dt": 1e-3,
}
SCHEMES = {"monolithic": SCHEME_MONOLITHIC, "staggered": SCHEME_STAGGERED}
FORCINGS = {"consistent": FORCING_CONSISTENT, "paper": FORCING_PAPER}

# (test, what is allowed) for each real parameter: the model's, then the run's numerics'
_RULES = {name: (p.test, p.allowed) for name, p in MODEL.items()}
_RULES.update(
    alpha=(
        lambda v: -1.0 / 3.0 <= v <= 0.0,
        "in [-1/3, 0] (HHT-α is unconditionally stable there)",
    ),
    T=(_positive, "> 0"),
    dt=(_positive, "> 0"),
    output_dt=(_positive, "> 0"),
)
MODEL_NAMES = tuple(MODEL_DEFAULTS)


def check_real(name: str, value: object) -> float:
    """Return ``value`` as a float if it is a finite real obeying ``name``'s rule."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    test, allowed = _RULES[name]
    if not math.isfinite(v):
        rule = "finite" if allowed == "finite" else f"finite and {allowed}"
        raise ValueError(f"{name} must be {rule}, got {value!r}")
    if not test(v):
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return v


def check_M(value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral):
        raise ValueError(f"M must be an integer >= 5, got {value!r}")
    if int(value) < 5:
        raise ValueError(f"M must be an integer >= 5 (the stencil needs five nodes), got {value!r}")
    return int(value)


def check_choice(name: str, value: object, choices: dict) -> int:
    # a list or any other unhashable value is not a choice either (not a TypeError)
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {sorted(choices)}, got {value!r}")
    return choices[value]


def check_initial_tip(x0: float, g1: float, g2: float, u0: float = 0.0) -> None:
    """The tip starts at u(0,0) = u0 and must lie between the stops x0 − g1 and x0 + g2."""
    if not (x0 - g1 <= u0 <= x0 + g2):
        raise ValueError(
            f"x0 = {x0!r} and u0 = {u0!r} put the initial tip u(0,0) = u0 outside the stops "
            f"[x0 - g1, x0 + g2] = [{x0 - g1!r}, {x0 + g2!r}]; need x0 - g1 <= u0 <= x0 + g2"
        )


def run_grid(T: float, dt: float, output_dt: float) -> tuple[float, int, int, float]:
    """(step, steps, steps between samples, sample interval) of a run of duration T: dt
    itself where T and output_dt are whole multiples of it (and T of output_dt); otherwise,
    as a sweep point's Δt_p ≤ dt, round(T/output_dt) samples (at least 1) spread evenly up
    to T, and the largest step ≤ dt that puts whole steps between them."""
    n = round(T / dt)
    every = round(output_dt / dt)
    whole = (
        n >= 1
        and every >= 1
        and abs(n * dt - T) <= 1e-9 * max(T, dt)
        and abs(every * dt - output_dt) <= 1e-9 * max(output_dt, dt)
        and n % every == 0
    )
    if whole:
        return dt, n, every, output_dt
    n_rec = max(1, round(T / output_dt))
    interval = T / n_rec
    every = max(1, math.ceil(interval / dt * (1.0 - 1e-12)))
    return interval / every, n_rec * every, every, interval


def validate_model(values: dict) -> dict:
    """Check every model parameter of ``values`` (a full set); return them as floats."""
    unknown = set(values) - set(MODEL_DEFAULTS)
    if unknown:
        raise ValueError(
            f"unknown model parameter(s) {sorted(unknown)}; allowed: {list(MODEL_NAMES)}"
        )
    out = {name: check_real(name, values[name]) for name in MODEL_NAMES}
    check_initial_tip(out["x0"], out["g1"], out["g2"], out["u0"])
    return out


RAIL = ("F_r", "c_r", "k_r", "c_s")  # the rail's and the stops' damping terms (numerics §14)


def model_of_attrs(attrs: dict) -> dict:
    """The model parameters a file's attributes record, as floats. A file written before the
    rail's terms existed records none of them: the model it ran had them at 0. Any other
    missing one: the file is not this package's (ValueError naming it)."""
    missing = [n for n in MODEL_NAMES if n not in attrs and n not in RAIL]
    if missing:
        raise ValueError(
            f"the file records no model parameter(s) {missing} in its attributes: not a file "
            "this package wrote"
        )
    return {n: float(attrs.get(n, 0.0)) for n in MODEL_NAMES}


def check_rail_scheme(values: dict, scheme: str) -> None:
    """The rail's friction, damper and spring and the stops' damping are terms of the
    monolithic step (numerics §14): with the staggered scheme (the seed's explicit slider
    step, (3.7)) they must be 0. ``values``: each name's value or values (an axis)."""
    if scheme == "monolithic":
        return
    for name in RAIL:
        given = np.atleast_1d(np.asarray(values.get(name, 0.0), dtype=float))
        if (given != 0.0).any():
            raise ValueError(
                f"{name} = {float(given[given != 0.0][0])!r} needs scheme = 'monolithic' (the "
                "seed's staggered slider step has no rail friction, rail damper or spring and no "
                f"stop damping, numerics §14), got scheme = {scheme!r}; set {name} = 0 or use the "
                "monolithic scheme"
            )


def check_lyapunov_count(value: object, M: int, scheme: str) -> int:
    """k tangent vectors: an integer from 0 to the state's dimension 3M + 4 (numerics §9),
    monolithic scheme only (the staggered slider step has no tangent map here)."""
    dimension = 3 * M + 4
    if isinstance(value, bool) or not isinstance(value, Integral) or not 0 <= value <= dimension:
        raise ValueError(
            f"lyapunov_count must be an integer from 0 (off) to the state's dimension 3M + 4 = "
            f"{dimension}, got {value!r}"
        )
    if value and scheme != "monolithic":
        raise ValueError(
            "lyapunov_count > 0 needs scheme = 'monolithic' (the tangent map of numerics §9), "
            f"got scheme = {scheme!r}"
        )
    return int(value)
