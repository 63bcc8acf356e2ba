"""The independent RK4 reference for periodic orbits (tests/reference.py) checked on its own:
the linear case (gaps 0) against the eigenvalues of the first-order matrix, written here
again from numerics §9 with NumPy (nothing from kernels/ or sweep/)."""

import math

import numpy as np
import pytest

from tests.conftest import semi_discrete_matrix
from tests.reference import make_params, rk4_floquet, rk4_max_dt, rk4_periods


def test_notes_linear_multiplier_from_the_eigenvalues():
    """numerics §11's linear check value at M = 25 (ω 30, d 0.002, κ 1e4, m 1): 0.873267."""
    lam = np.linalg.eigvals(semi_discrete_matrix(300.0, 0.002, 1e4, 1.0, 25)).real.max()
    assert math.exp(lam * 2 * math.pi / 30.0) == pytest.approx(0.873267, abs=2e-6)


@pytest.mark.parametrize("period", [1, 2])
def test_linear_case_multiplier_matches_the_eigenvalues(period):
    """Gaps 0: the stop is the spring κ(u₀ − x) at all times and the forced response is a
    period-1 orbit with leading multiplier exp(λ₁·2πn/ω). M = 10 keeps RK4's stability
    limit (set by the viscous top mode, ∝ 1/(d M⁴)) at 3e-5, a few thousand steps a
    period; the formula holds at any M. Period 2 asks for the same orbit over 2 periods."""
    M, omega, d, kappa, m = 10, 30.0, 0.002, 1e4, 1.0
    p = make_params(omega=omega, E=0.02, m=m, kappa=kappa, d=d, g1=0.0, g2=0.0, M=M)
    P = 2 * math.pi / omega
    spp = math.ceil(P / (0.9 * rk4_max_dt(p)))
    assert spp < 10_000
    r = rk4_floquet(p, None, period, spp)
    lam = np.linalg.eigvals(semi_discrete_matrix(300.0, d, kappa, m, M)).real.max()
    expected = math.exp(lam * period * P)
    assert r["converged"] and r["iterations"] <= 2  # an affine map: one Newton step
    assert abs(r["mu1_modulus"] / expected - 1) < 1e-4
    assert r["lambda1"] == pytest.approx(lam, rel=1e-4)
    # the leading pair is complex (the coupled slider mode): the same modulus twice
    assert abs(r["multipliers"][1]) == pytest.approx(r["mu1_modulus"], rel=1e-8)
    assert r["tip_amplitude"] > 0.01 and r["impacts_per_period"] == 2.0  # one stop, then other


def test_batch_matches_single_states_and_the_step_is_guarded():
    p = make_params(d=0.01, M=8)
    P = 2 * math.pi / p["omega"]
    spp = math.ceil(P / (0.9 * rk4_max_dt(p)))
    rng = np.random.default_rng(0)
    Y = rng.normal(scale=0.05, size=(11, 2 * p["M"] + 2))
    batch = rk4_periods(Y, p, 1, spp)
    for k in (0, 5, 10):
        np.testing.assert_allclose(batch[k], rk4_periods(Y[k], p, 1, spp), rtol=1e-12, atol=1e-14)
    with pytest.raises(ValueError, match="exceeds its stability limit"):
        rk4_periods(Y[0], p, 1, spp // 2)


def test_impacting_orbit_multiplier_converges_with_split_steps():
    """An impacting period-1 orbit (the numerics §11 point, at M = 10 to keep RK4's stability
    limit at 6e-5): with the steps split at contact onsets and releases the multiplier
    does not depend on Δt (÷4) or on the difference step (×100) beyond 2e-5 (measured
    0.757552 ± 3e-6 from Δt 2.8e-5 to 1.7e-6); the plain fixed-step map's multiplier jumps
    about with Δt (0.57 … 1.27 over the same steps)."""
    p = make_params(M=10)
    P = 2 * math.pi / p["omega"]
    spp = 2 * math.ceil(P / (0.9 * rk4_max_dt(p)))  # ω_c·Δt ≈ 0.05
    coarse = rk4_floquet(p, None, 1, spp, transient_periods=200)
    assert coarse["converged"] and coarse["impacts_per_period"] == 2.0
    assert 0.0 < coarse["grazing_distance"] < 0.1  # free-flight turning points, clear of a stop
    fine = rk4_floquet(p, coarse["fixed_point"], 1, 4 * spp, diagnostics=False)
    other_fd = rk4_floquet(p, coarse["fixed_point"], 1, spp, fd_rel=1e-5, diagnostics=False)
    mu = coarse["mu1_modulus"]
    assert 0.7 < mu < 0.8
    assert abs(fine["mu1_modulus"] / mu - 1) < 2e-5
    assert abs(other_fd["mu1_modulus"] / mu - 1) < 2e-5
    assert np.linalg.norm(fine["fixed_point"] - coarse["fixed_point"]) < 1e-6 * np.linalg.norm(
        coarse["fixed_point"]
    )
