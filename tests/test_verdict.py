"""The per-point verdict (``sweep.analysis.verdict``): the regime flag and dt_sensitive, rule by
rule
on hand-made rows, then on sweeps whose answer is known (a free slider, Figure 3's chaos,
Figure 7's periodic orbit)."""

import numpy as np
import pytest

import sweep
from sweep.analysis import verdict
from sweep.variables.flags import (
    CHAOTIC,
    EXPONENT_MOVED,
    INVALID,
    MULTIPLIER_MOVED,
    NEUTRAL,
    NOT_SETTLED,
    ONE_RUN_FAILED,
    PERIOD_CHANGED,
    PERIODIC,
    REGIMES,
    SIGN_CHANGED,
    STABILITY_CHANGED,
    UNRESOLVED,
)


def rows(**columns):
    """A result dict of n points from per-point lists (lyapunov and its error: the leading
    exponent only)."""
    out = {name: np.asarray(values) for name, values in columns.items()}
    for name in ("lyapunov", "lyapunov_error"):
        if name in out:
            out[name] = out[name].reshape(-1, 1).astype(float)
    return out


def test_regime_rules():
    # one point per rule: periodic, a settled orbit whose exponent is 0 within its error,
    # chaos, still converging, a growing exponent without impacts (the free slider's
    # linear growth), a bad status
    result = rows(
        status=[0, 0, 0, 0, 0, 3],
        steady=[1, 1, 0, 0, 0, 1],
        period=[1, 2, 0, 0, 0, 1],
        impacts_per_period=[2.0, 1.0, 3.0, 1.0, 0.0, 2.0],
        lyapunov=[-8.2, -0.01, 16.5, -0.5, 0.41, -3.0],
        lyapunov_error=[0.8, 0.02, 1.0, 0.1, 0.01, 0.1],
    )
    expected = [PERIODIC, NEUTRAL, CHAOTIC, NOT_SETTLED, NEUTRAL, INVALID]
    np.testing.assert_array_equal(verdict.regime(result), expected)
    # a positive exponent only 2 errors above 0 is not chaos, and a settled orbit with a
    # positive exponent is no chaos either (its near-neutral mode)
    weak = rows(
        status=[0, 0], steady=[0, 1], period=[0, 1], impacts_per_period=[2.0, 2.0],
        lyapunov=[2.0, 3.0], lyapunov_error=[1.0, 0.5],
    )  # fmt: skip
    np.testing.assert_array_equal(verdict.regime(weak), [NEUTRAL, NEUTRAL])


def test_unresolved_beats_the_motion_and_invalid_beats_all():
    result = rows(
        status=[0, 0, 5], steady=[1, 1, 1], period=[1, 1, 1],
        impacts_per_period=[2.0, 2.0, 2.0], lyapunov=[-4.0, -4.0, -4.0],
        lyapunov_error=[0.1, 0.1, 0.1], dt_sensitive=np.array([1, 0, 1]),
        floquet_modulus=np.array([0.6, 1.2, 0.6]),
    )  # fmt: skip
    # 0: the refinement disagrees; 1: |μ| > 1 while λ < 0 by 40 errors: a contradiction
    np.testing.assert_array_equal(verdict.regime(result), [UNRESOLVED, UNRESOLVED, INVALID])


def test_a_number_that_moved_is_flagged_and_a_behaviour_that_changed_is_unresolved():
    """dt_sensitive_reason decides the regime: a period that changed, a stability or an
    exponent's sign that changed, a failed run leave the point numerically_unresolved; a
    |μ| or an exponent that moved beyond its tolerance at the same period, stable and of the
    same sign at every level, flag the number and leave the point what it is (κ 1e6, ω 75:
    |μ| 0.674 at Δt_p, 0.689 at Δt_p/2, period 1 in both)."""
    numbers = [MULTIPLIER_MOVED, EXPONENT_MOVED, MULTIPLIER_MOVED | EXPONENT_MOVED]
    behaviour = [PERIOD_CHANGED, STABILITY_CHANGED, ONE_RUN_FAILED, EXPONENT_MOVED | SIGN_CHANGED]
    reasons = numbers + behaviour
    n = len(reasons)
    result = rows(
        status=[0] * n, steady=[1] * n, period=[1] * n, impacts_per_period=[2.0] * n,
        lyapunov=[-4.0] * n, lyapunov_error=[0.1] * n, floquet_modulus=np.full(n, 0.674),
        dt_sensitive=np.ones(n, dtype=np.int8), dt_sensitive_reason=np.array(reasons, np.int8),
    )  # fmt: skip
    expected = [PERIODIC] * 3 + [UNRESOLVED] * 4
    np.testing.assert_array_equal(verdict.regime(result), expected)
    # the sign test of a moved exponent: −4 ± 0.1 against −0.1 ± 0.1 (within 3 errors of 0)
    base = rows(period=[1, 1], tip_amplitude=[0.1, 0.1], lyapunov=[-4.0, -4.0],
                lyapunov_error=[0.1, 0.1])  # fmt: skip
    fine = rows(period=[1, 1], tip_amplitude=[0.1, 0.1], lyapunov=[-0.1, -3.0],
                lyapunov_error=[0.1, 0.1])  # fmt: skip
    got = verdict.dt_sensitive_reason(base, [fine], 1e-2)
    np.testing.assert_array_equal(got, [EXPONENT_MOVED | SIGN_CHANGED, EXPONENT_MOVED])


def test_regime_without_exponents():
    result = rows(status=[0, 0, 0], steady=[1, 0, 1], period=[2, 0, 1],
                  impacts_per_period=[1.0, 1.0, 0.0],
                  lyapunov=np.empty((3, 0)), lyapunov_error=np.empty((3, 0)))  # fmt: skip
    result["lyapunov"] = np.empty((3, 0))
    np.testing.assert_array_equal(verdict.regime(result), [PERIODIC, NOT_SETTLED, NEUTRAL])


def test_dt_sensitive_rules():
    base = {
        "period": np.array([1, 1, 1, 0, 1]),
        "tip_amplitude": np.array([0.1, 0.1, 0.1, 0.1, np.nan]),
        "lyapunov": np.array([[-5.0], [-5.0], [-5.0], [16.0], [np.nan]]),
        "lyapunov_error": np.array([[0.05], [0.05], [0.05], [1.0], [np.nan]]),
        "floquet_modulus": np.array([0.7, 0.97, 0.7, np.nan, np.nan]),
    }
    fine = {
        # period 1 → 2; |μ| 0.97 → 1.08; λ −5 → −5.4 beyond 3 × 0.07 + 1 %; chaos 16 → 15.3
        # within its error; a point only the base run lost
        "period": np.array([2, 1, 1, 0, 1]),
        "tip_amplitude": np.array([0.1, 0.1, 0.1, 0.13, 0.1]),
        "lyapunov": np.array([[-5.0], [-5.0], [-5.4], [15.3], [-1.0]]),
        "lyapunov_error": np.array([[0.05], [0.05], [0.05], [1.0], [0.1]]),
        "floquet_modulus": np.array([0.7, 1.08, 0.7, np.nan, 0.5]),
    }
    reasons = verdict.dt_sensitive_reason(base, [fine], tol=1e-2)
    changed, crossed = PERIOD_CHANGED, STABILITY_CHANGED
    moved, failed, shifted = EXPONENT_MOVED, ONE_RUN_FAILED, MULTIPLIER_MOVED
    np.testing.assert_array_equal(reasons, [changed, crossed | shifted, moved, 0, failed])
    # |μ| 0.78 → 0.724 (the grazing point of docs/verdicts.md): off, though stable in both
    near = {**fine, "period": base["period"], "lyapunov": base["lyapunov"],
            "floquet_modulus": np.array([0.724, 0.97, 0.7, np.nan, np.nan])}  # fmt: skip
    base_near = {**base, "floquet_modulus": np.array([0.78, 0.9705, 0.7, np.nan, np.nan])}
    np.testing.assert_array_equal(
        verdict.dt_sensitive_reason(base_near, [near], 1e-2)[:3], [shifted, 0, 0]
    )
    # over two refined runs the reasons combine: the period changes at one, λ moves at both
    again = verdict.dt_sensitive_reason(base, [fine, {**fine, "period": base["period"]}], 1e-2)
    assert again[0] == changed and again[2] == moved
    # a near-neutral multiplier moving from 1.0004 to 0.9996 does not cross the circle
    assert not verdict.crosses_unit_circle(np.array([1.0004]), np.array([0.9996]))[0]


@pytest.fixture(scope="module")
def figures_3_7_and_free(tmp_path_factory):
    """Figure 3 (elastic: chaos), Figure 7 (viscous: periodic) at κ = 1e5, and a free slider
    that never reaches the stops (E tiny), with refinement."""
    grid = {"omega": [10.0], "d": [0.0, 0.01], "E": [0.002, 0.2]}
    numerics = {"dt": 2e-5, "transient_periods": 8, "record_periods": 24,
                "max_transient_periods": 16, "refine": True, "lyapunov_count": 2}  # fmt: skip
    store = tmp_path_factory.mktemp("v") / "v.nc"
    return sweep.run(grid, {"m": 1.0, "kappa": 1e5}, numerics, store=store, progress=False)


def test_regimes_of_known_points(figures_3_7_and_free):
    ds = figures_3_7_and_free.squeeze(("omega", "m", "kappa"))
    regime = ds.regime.sel(E=0.2).values
    assert list(regime) == [CHAOTIC, PERIODIC]  # d = 0, 0.01
    assert (ds.regime.sel(E=0.002).values == NEUTRAL).all()
    assert (ds.impacts_per_period.sel(E=0.002).values == 0).all()
    # chaos at Δt/2 changes its amplitude, not its verdict
    assert int(ds.dt_sensitive.sel(E=0.2, d=0.0)) == 0
    assert ds.regime.attrs["flag_meanings"].split() == list(REGIMES.values())
    lam, err = ds.lyapunov.values, ds.lyapunov_error.values
    assert (np.diff(lam, axis=-1) <= 0).all()  # sorted by decreasing value
    assert np.isfinite(err).all() and (err >= 0).all()  # 0: a periodic growth, every block alike
    chaos = ds.sel(E=0.2, d=0.0)
    assert float(chaos.lyapunov[0]) > 3 * float(chaos.lyapunov_error[0]) > 0
    free = ds.sel(E=0.002)
    # the free slider's exponent: within 3 errors of 0 or a small positive growth
    # (its Jordan block), never read as chaos
    assert (np.abs(free.lyapunov.isel(exponent=0).values) < 0.2).all()
