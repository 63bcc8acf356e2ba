"""Status codes written by the kernels (GUIDE practice 3: kernels never raise).

The sweep stores them as a CF flag variable; ``sweep.simulate`` turns a fatal code into an
exception. Codes are small ints so Numba folds them as constants.
"""

OK = 0
NONFINITE = 1  # the state became NaN or ±inf: the run was stopped there
STAGGERED_UNSTABLE = 2  # scheme="staggered" with Δt ≥ 2√(m/κ) (NOTES §5): refused, nothing run
DEEP_PENETRATION = 3  # a stop was penetrated by more than its own gap: κ too soft (run completed)
TASK_FAILED = 4  # the sweep could not run this point at all (its task raised); set by sweep/
UNDER_RESOLVED = 5  # impacts happened with Δt·√(κ(2/h + 1/m)) > 1 (NOTES §8): inaccurate

MEANINGS = {
    OK: "ok",
    NONFINITE: "non_finite_state",
    STAGGERED_UNSTABLE: "staggered_step_beyond_stability_bound",
    DEEP_PENETRATION: "penetration_beyond_stop_gap",
    TASK_FAILED: "task_failed",
    UNDER_RESOLVED: "contact_under_resolved",
}

# codes whose numbers must not be used (the run stopped or never started)
FATAL = (NONFINITE, STAGGERED_UNSTABLE, TASK_FAILED)
