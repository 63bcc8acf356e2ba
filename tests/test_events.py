"""Contact events located inside the step (numerics §11): the crossing itself, then the
multipliers and exponents of impacting periodic orbits at the default numerics against
numbers from outside the kernels (numerics §11's, and the independent RK4 of
tests/reference.py)."""

import math

import numpy as np
import pytest
from numba import njit

import sweep
from kernels.step.events import crossed_stop, crossing_fraction, event_candidate, kept
from sweep.variables.flags import PERIODIC
from tests.reference import make_params, rk4_floquet, rk4_max_dt


@pytest.mark.parametrize(
    "s0,rate,curvature,level",
    [
        (0.09, 0.02, -0.005, 0.1),  # a tip slowing as it reaches the stop
        (0.0, 0.3, 0.5, 0.1),  # speeding up
        (0.2, -0.5, 0.2, 0.1),  # a release, from beyond the stop
        (0.0999, 1e-4, 0.05, 0.1),  # a graze: almost no rate at the step's start
        (-0.05, -0.2, 0.1, -0.1),  # the lower stop
    ],
)
def test_crossing_fraction_is_exact_for_a_constant_acceleration(s0, rate, curvature, level):
    """The gap s(θ) = s0 + rate·θ + curvature·θ² (a constant relative acceleration over the
    step): θ puts it on the stop, where the linear interpolation would miss."""
    s1 = s0 + rate + curvature
    theta = crossing_fraction.py_func(s0, rate, s1, level)
    assert 0.0 <= theta <= 1.0
    assert s0 + rate * theta + curvature * theta**2 == pytest.approx(level, abs=1e-15)
    assert crossing_fraction(s0, rate, s1, level) == theta  # compiled, the same
    linear = (level - s0) / (s1 - s0)
    assert abs(linear - theta) > 1e-4  # the curvature matters here


def test_crossing_fraction_of_a_straight_gap_is_the_linear_one():
    assert crossing_fraction(0.0, 0.2, 0.2, 0.1) == pytest.approx(0.5, abs=1e-15)


def test_which_steps_cross_a_stop():
    g = 0.1
    assert crossed_stop(0.05, 0.12, 0.0, 3.0, g, g) == g  # onset at the upper stop
    assert crossed_stop(-0.05, -0.12, 0.0, -3.0, g, g) == -g  # at the lower one
    assert crossed_stop(0.11, 0.09, 2.0, 0.0, g, g) == g  # a release
    assert np.isnan(crossed_stop(0.11, 0.12, 0.0, 5.0, g, g))  # started beyond: no crossing
    assert np.isnan(crossed_stop(0.05, 0.06, 0.0, 0.0, g, g))  # free throughout
    assert np.isnan(crossed_stop(0.11, 0.12, 2.0, 3.0, g, g))  # in contact throughout


@njit(cache=True)
def _candidates(cases):
    out = np.empty((cases.shape[0], 4))
    for j in range(cases.shape[0]):
        s0, p, fc, fc_new, g1, g2, split, tangent = cases[j]
        out[j, 0] = event_candidate(split, tangent, s0, p, fc, fc_new, g1, g2)
        out[j, 1] = crossed_stop(s0, p, fc, fc_new, g1, g2)
        out[j, 2] = kept(1.0, s0, p)
        out[j, 3] = kept(0.0, s0, p)
    return out


def test_the_eight_lane_crossing_test_is_crossed_stop():
    """events.event_candidate, the branch-free test kernels.lanes.block runs on its lanes, flags
    exactly the steps crossed_stop splits (on a point's own lane, events located): the
    fix-up pass redoes every lane it flags, and the lanes it does not flag keep the vector
    step's result, so a disagreement would break the bitwise equality of the kernels."""
    rng = np.random.default_rng(3)
    n = 4000
    g = rng.choice([0.05, 0.1], size=(n, 2))
    level = np.where(rng.random(n) < 0.5, g[:, 1], -g[:, 0])
    s0 = level + rng.choice([-1.0, 1.0], n) * rng.choice([0.0, 1e-3, 0.02], n)
    p = level + rng.choice([-1.0, 1.0], n) * rng.choice([0.0, 1e-3, 0.03], n)
    force = rng.choice([0.0, 0.0, 2.0, -2.0], size=(n, 2))
    split = rng.choice([0.0, 1.0, 1.0], n)
    tangent = rng.choice([0.0, 0.0, 1.0], n)
    cases = np.column_stack([s0, p, force, g, split, tangent])
    out = _candidates(cases)
    own = (split != 0.0) & (tangent == 0.0)
    expected = own & ~np.isnan(out[:, 1])
    assert expected.sum() > 100  # the cases hold crossings, and of both stops
    assert np.array_equal(out[:, 0] == 1.0, expected)
    assert np.all((out[:, 0] == 0.0) | (out[:, 0] == 1.0))
    assert np.array_equal(out[:, 2], s0) and np.array_equal(out[:, 3], p)


@pytest.fixture(scope="module")
def notes_points(tmp_path_factory):
    """numerics §11's two points at the default numerics, with Floquet multipliers and the
    refined runs at Δt/2 and Δt/4 (two grid points beside them come with the grid)."""
    store = tmp_path_factory.mktemp("notes") / "n.nc"
    grid = {"omega": [30.0, 75.0], "kappa": [1e4, 1e5]}
    fixed = {"E": 0.05, "m": 0.1, "d": 0.001}
    numerics = {"floquet": True, "refine": True, "refine_levels": 2}
    return sweep.run(grid, fixed, numerics, store=store, progress=False).load()


@pytest.mark.parametrize(
    "omega,kappa,mu,lam",
    [(75.0, 1e5, 0.48726, -8.59), (30.0, 1e4, 0.6997, -1.705)],  # numerics §11, from the ODE
)
def test_notes_points_meet_the_goal_at_the_default_step(notes_points, omega, kappa, mu, lam):
    """|μ| within 0.5 % and λ within 10 % of the ODE at the default numerics (measured
    0.24 % and 4.0 %, 0.01 % and 1.7 %); the period-1 fixed point converged;
    Δt/2 and Δt/4 agree; the verdict is periodic. At ω 75 the step that decided the
    contact once per step gave |μ| 1.2157 at argument π and period 1 (a split orbit)."""
    p = notes_points.sel(omega=omega, kappa=kappa).squeeze()
    assert int(p.period) == 1 and float(p.floquet_residual) < 1e-10
    levels = np.r_[float(p.floquet_modulus), p.refined_floquet_modulus.values]
    # within 0.5 % at every level (measured at ω 75: +0.24 %, +0.07 %, +0.02 %: the orbit's
    # map converges at second order, numerics §13); where the default step's error shows,
    # each refinement lowers it
    errors = np.abs(levels / mu - 1)
    assert errors.max() < 5e-3, levels
    if errors[0] > 1e-3:
        assert errors[2] < errors[1] < errors[0] / 2, levels
    assert abs(float(p.lyapunov.values.ravel()[0]) / lam - 1) < 0.1
    assert int(p.dt_sensitive) == 0 and int(p.regime) == PERIODIC
    assert (p.refined_period.values == 1).all()


def test_period_2_orbit_against_the_independent_rk4(tmp_path):
    """A period-2 orbit of the default grid (ω 85, κ 1e5, E 0.2, m 0.1, d 0.001: 4.5 impacts a
    period): Newton on the HHT's 2-period map against Newton on the RK4 map of the same
    ODE (its steps split at the stops, a finite-difference monodromy), from the sweep's
    final state: |μ| within 0.3 % (measured 0.05 %), λ within 10 % (3.0 %)."""
    case = {"omega": 85.0, "E": 0.2, "m": 0.1, "kappa": 1e5, "d": 0.001}
    fixed = {k: v for k, v in case.items() if k != "omega"}
    ds = sweep.run({"omega": [85.0]}, fixed, {"floquet": True}, store=tmp_path / "p2.nc")
    p = ds.squeeze()
    assert int(p.period) == 2 and int(p.regime) == PERIODIC
    state = np.concatenate(
        [p.final_u.values, p.final_v.values, [float(p.final_x), float(p.final_xdot)]]
    )
    params = make_params(**case)
    steps = math.ceil(2 * math.pi / 85.0 / (0.95 * rk4_max_dt(params)))
    ref = rk4_floquet(params, state, 2, steps)
    assert ref["converged"] and ref["period"] == 2
    assert float(p.floquet_modulus) == pytest.approx(ref["mu1_modulus"], rel=3e-3)
    assert float(p.lyapunov.values.ravel()[0]) == pytest.approx(ref["lambda1"], rel=0.1)
