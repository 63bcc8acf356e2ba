"""Status codes written by the kernels (style §3: kernels never raise).

The sweep stores them as a CF flag variable; ``sweep.simulate`` turns a fatal code into an
exception. Codes are small ints so Numba folds them as constants.
"""

OK = 0
NONFINITE = 1  # the state became NaN or ±inf: the run was stopped there
STAGGERED_UNSTABLE = 2  # scheme="staggered" with Δt ≥ 2√(m/κ) (numerics §5): refused, nothing run
DEEP_PENETRATION = 3  # a stop was penetrated by more than its own gap: κ too soft (run completed)
TASK_FAILED = 4  # the sweep could not run this point at all (its task raised); set by sweep/
UNDER_RESOLVED = 5  # impacts with Δt·√(κ(2/h + 1/m)) > 0.1 (numerics §8, window.RESOLVED_CONTACT)
# the state stayed finite but a sum of squares or the spectrum left float64's range (a tip
# beyond ~1e154 overflows, one below ~1e-154 underflows): those numbers are NaN, the rest
# kept; set by sweep/ after the kernel (sweep.engine.compute.out_of_range)
OUT_OF_RANGE = 6

MEANINGS = {
    OK: "ok",
    NONFINITE: "non_finite_state",
    STAGGERED_UNSTABLE: "staggered_step_beyond_stability_bound",
    DEEP_PENETRATION: "penetration_beyond_stop_gap",
    TASK_FAILED: "task_failed",
    UNDER_RESOLVED: "contact_under_resolved",
    OUT_OF_RANGE: "reduction_out_of_float64_range",
}

# a kernel's codes for a run that stopped or never started: its state cannot be carried on
STOPPED = (NONFINITE, STAGGERED_UNSTABLE)
# codes whose numbers must not be used: those, and a chunk whose task failed (the sweep's)
FATAL = (*STOPPED, TASK_FAILED)

# what each code means for the numbers, and what to change (diffrax's RESULTS messages)
ADVICE = {
    OK: "the run completed",
    NONFINITE: "the state became NaN or infinite{at}: the drive (E), the initial slider "
    "velocity (xdot0) or a2 is too large for float64, or the run diverged; lower them or dt",
    STAGGERED_UNSTABLE: "refused: the staggered slider step is unstable for dt >= 2*sqrt(m/kappa) "
    "(numerics §5); lower dt, or use scheme='monolithic' (unconditionally stable)",
    DEEP_PENETRATION: "the tip went deeper into a stop than that stop's gap{at}: kappa is too "
    "soft for this drive; raise kappa",
    TASK_FAILED: "the sweep's task for this point raised; rerun the same sweep to retry it",
    UNDER_RESOLVED: "impacts with dt*sqrt(kappa*(2/h + 1/m)) > 0.1 (numerics §8): the numbers are "
    "kept but their error grows as its square; lower dt or set max_contact_resolution <= 0.1",
    OUT_OF_RANGE: "the state stayed finite but the squares of the tip's motion left float64's "
    "range (beyond ~1e154 they overflow, below ~1e-154 they underflow): tip_rms, the spectrum, "
    "dominant_frequency and noise_fraction are NaN, the other numbers are kept; scale E (or "
    "the parameter that sets the motion's size) into that range",
}


def explain(code: int, t: float | None = None) -> str:
    """``meaning (status code): advice``, with ``t`` the time the run stopped at, if known."""
    at = "" if t is None else f" by t = {t:.6g}"
    return f"{MEANINGS[code]} (status {code}): {ADVICE[code].format(at=at)}"
