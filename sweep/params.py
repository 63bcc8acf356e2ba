"""Parameter names, defaults and the validation rules shared by ``simulate`` and sweeps.

Every rule produces an error that names the parameter, shows the value and says what is
allowed (style §10), and runs before any kernel does.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

from kernels import (
    FORCING_CONSISTENT,
    FORCING_PAPER,
    SCHEME_MONOLITHIC,
    SCHEME_STAGGERED,
)

# Model parameters, named as in the paper (numerics §1), with the paper's values (§4 of the seed)
MODEL_DEFAULTS: dict[str, float] = {
    "omega": 10.0,  # drive frequency ω of φ(t) = E sin ωt
    "E": 0.2,  # drive amplitude
    "m": 1.0,  # slider mass
    "kappa": 1e4,  # stop stiffness κ
    "d": 0.0,  # Kelvin–Voigt viscosity
    "g1": 0.1,  # gap to the stop at x − g1
    "g2": 0.1,  # gap to the stop at x + g2
    "x0": 0.0,  # slider initial position
    "xdot0": 0.0,  # slider initial velocity
    "a2": 300.0,  # a² = EI/(Aρ)
    "u0": 0.0,  # initial tip displacement, the beam in its first discrete mode shape
    "v0": 0.0,  # initial tip velocity, in the same shape (0, 0: at rest)
}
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

# (test, what is allowed) for each real parameter
_RULES = {
    "omega": (lambda v: v > 0, "> 0"),
    "E": (lambda v: v >= 0, ">= 0"),
    "m": (lambda v: v > 0, "> 0"),
    "kappa": (lambda v: v > 0, "> 0"),
    "d": (lambda v: v >= 0, ">= 0"),
    "g1": (lambda v: v >= 0, ">= 0 (0: a stop touching the tip at rest)"),
    "g2": (lambda v: v >= 0, ">= 0 (0: a stop touching the tip at rest)"),
    "x0": (lambda v: True, "finite"),
    "xdot0": (lambda v: True, "finite"),
    "a2": (lambda v: v > 0, "> 0"),
    "u0": (lambda v: True, "finite"),
    "v0": (lambda v: True, "finite"),
    "alpha": (
        lambda v: -1.0 / 3.0 <= v <= 0.0,
        "in [-1/3, 0] (HHT-α is unconditionally stable there)",
    ),
    "T": (lambda v: v > 0, "> 0"),
    "dt": (lambda v: v > 0, "> 0"),
    "output_dt": (lambda v: v > 0, "> 0"),
}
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
