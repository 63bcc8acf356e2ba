"""The CF flag tables every file shares, declared once: the kernel's status, the regime and
its rules (numerics §11), an orbit's status and a branch's bifurcations; and the
``flag_values``/``flag_meanings`` attributes built from them."""

from __future__ import annotations

import numpy as np

from kernels import status

# the regime flag: value → meaning (a CF flag variable; the maps draw these categories)
REGIMES = {
    0: "periodic",
    1: "quasi_periodic_or_neutral",
    2: "chaotic",
    3: "not_settled",
    4: "numerically_unresolved",
    5: "invalid",
}


PERIODIC, NEUTRAL, CHAOTIC, NOT_SETTLED, UNRESOLVED, INVALID = range(6)


REGIME_RULES = {
    PERIODIC: "settled on a period-n orbit with impacts: its leading |Floquet multiplier| below "
    "1 (numerics floquet), else its leading exponent below 0 by more than 3 errors",
    NEUTRAL: "leading exponent within 3 errors of 0 or |Floquet multiplier| within 1e-3 of 1 "
    "(a torus, a near-neutral slider), or no impacts in the window (the motion is linear "
    "there: the free slider's exponent is 0)",
    CHAOTIC: "not settled, with impacts, leading exponent above 0 by more than 3 errors",
    NOT_SETTLED: "not settled, leading exponent below 0 (still converging) or not computed",
    UNRESOLVED: "the refined runs disagree on the behaviour (dt_sensitive_reason: period, "
    "stability, the exponent's sign, a failed run), or a settled point whose orbit's leading "
    "|Floquet multiplier| exceeds 1 or contradicts its leading exponent",
    INVALID: "status is not ok",
}


def _status_flags():
    codes = sorted(status.MEANINGS)
    return codes, status.MEANINGS, "; ".join(status.explain(c) for c in codes)


def _regime_flags():
    codes = sorted(REGIMES)
    return codes, REGIMES, "; ".join(f"{REGIMES[c]}: {REGIME_RULES[c]}" for c in codes)


BIFURCATIONS = ("none", "fold", "period_doubling", "neimark_sacker", "grazing", "branch_point")
FLAG = {name: code for code, name in enumerate(BIFURCATIONS)}
BIFURCATION_RULES = (
    "fold: the branch turns in the axis (a real multiplier through +1); "
    "period_doubling: a real multiplier through -1; neimark_sacker: a complex pair "
    "through the unit circle; grazing: the gap's turning point reaches a stop; "
    "branch_point: a multiplier through +1 where the branch does not turn"
)
ORBIT_STATUS = {0: "converged", 1: "not_converged", 2: "run_failed"}
# a sweep point's orbit (sweep.find_orbits): or none sought, the point not periodic
SWEEP_ORBIT_STATUS = {**ORBIT_STATUS, 3: "not_periodic"}


# why a point is dt_sensitive, one bit a reason (a CF flag_masks variable, numerics §11)
PERIOD_CHANGED, STABILITY_CHANGED, EXPONENT_MOVED, ONE_RUN_FAILED, MULTIPLIER_MOVED = (
    1, 2, 4, 8, 16
)  # fmt: skip
SIGN_CHANGED = 32
DT_REASONS = {
    PERIOD_CHANGED: "period_changed",
    STABILITY_CHANGED: "stability_changed",
    EXPONENT_MOVED: "exponent_moved",
    ONE_RUN_FAILED: "one_run_failed",
    MULTIPLIER_MOVED: "multiplier_moved",
    SIGN_CHANGED: "exponent_sign_changed",
}
# the reasons that put the behaviour itself in doubt (the regime is then
# numerically_unresolved); the others flag a number that moved, not what the point is
BEHAVIOUR_CHANGED = PERIOD_CHANGED | STABILITY_CHANGED | ONE_RUN_FAILED | SIGN_CHANGED
DT_REASON_RULES = (
    "period_changed: a refined run's period differs (0: it did not settle); "
    "stability_changed: the leading |Floquet multiplier| crosses 1 between the runs; "
    "exponent_moved: an exponent moves by more than 3 errors of the difference plus "
    "refine_tol of its size; one_run_failed: one of the two runs left float64 or stopped; "
    "multiplier_moved: the leading |Floquet multiplier| moves by more than refine_tol of "
    "its size; exponent_sign_changed: the leading exponent is above, within or below 3 "
    "errors of 0 in one run and not in the other. The regime is numerically_unresolved for "
    "period_changed, stability_changed, one_run_failed and exponent_sign_changed; the "
    "others flag a number, not the behaviour"
)
# flag variables whose codes are bits (CF flag_masks), each set alone or together
MASK_TABLES = {"dt_reason"}

# a flag variable's (codes, their meanings, a comment or None), by Variable.flags
FLAG_TABLES = {
    "status": _status_flags,
    "regime": _regime_flags,
    "yes_no": lambda: ([0, 1], {0: "no", 1: "yes"}, None),
    "stop": lambda: ([-1, 1], {-1: "lower", 1: "upper"}, None),  # a run's impact_stop
    "orbit_status": lambda: (list(ORBIT_STATUS), ORBIT_STATUS, None),
    "sweep_orbit_status": lambda: (list(SWEEP_ORBIT_STATUS), SWEEP_ORBIT_STATUS, None),
    "bifurcation": lambda: (list(FLAG.values()), dict(enumerate(BIFURCATIONS)), BIFURCATION_RULES),
    "dt_reason": lambda: (list(DT_REASONS), DT_REASONS, DT_REASON_RULES),
}


def flag_attributes(table: str | None) -> dict:
    """The CF flag attributes (flag_values, flag_meanings, and what each means) of a flag
    variable whose ``Variable.flags`` is ``table``; {} for None (not a flag)."""
    if table is None:
        return {}
    codes, meanings, comment = FLAG_TABLES[table]()
    attrs = {
        "flag_masks" if table in MASK_TABLES else "flag_values": np.array(codes, dtype=np.int8),
        "flag_meanings": " ".join(meanings[c] for c in codes),
    }
    if comment:
        attrs["comment"] = comment
    return attrs
