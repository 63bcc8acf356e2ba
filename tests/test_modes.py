"""Eigenfrequencies of the semi-discrete beam (numerics §6)."""

import numpy as np
import pytest
import scipy.linalg

from kernels.step import banded
from tests.conftest import A2, OMEGA1_CONTINUUM, log_slope


def frequencies(M, tip_stiffness=0.0, tip_mass=0.0):
    """√ of the generalized eigenvalues of (−W a²ℍ + tip spring, W + tip mass)."""
    h = 1.0 / M
    ab = banded.h_band(M) * (A2 / h**4)
    H = np.zeros((M, M))
    for i in range(M):
        for j in range(max(0, i - 2), min(M, i + 3)):
            H[i, j] = ab[2 + i - j, j]
    w = np.r_[0.5 * h, np.full(M - 1, h)]
    K = -np.diag(w) @ H
    K = 0.5 * (K + K.T)
    K[0, 0] += tip_stiffness  # contact row: W₀·(2/h)κ = κ (numerics §2)
    mass = np.diag(w)
    mass[0, 0] += tip_mass
    return np.sqrt(scipy.linalg.eigh(K, mass, eigvals_only=True))


def test_first_frequencies_at_M25():
    om = frequencies(25)
    assert om[0] == pytest.approx(60.817, abs=0.01)
    assert om[1] == pytest.approx(379.05, abs=0.05)
    assert om[-1] == pytest.approx(43140, rel=1e-3)


def test_second_order_convergence_in_h():
    Ms = np.array([25, 50, 100, 200])
    errors = [OMEGA1_CONTINUUM - frequencies(M)[0] for M in Ms]
    assert OMEGA1_CONTINUUM == pytest.approx(60.899, abs=1e-3)
    assert all(e > 0 for e in errors)  # FD underestimates ω₁ monotonically
    assert log_slope(1.0 / Ms, errors) == pytest.approx(2.0, abs=0.05)


@pytest.mark.parametrize("kappa,expected", [(1e4, 179.2), (1e5, 254.6), (1e6, 264.9)])
def test_tip_spring_frequencies(kappa, expected):
    assert frequencies(25, tip_stiffness=kappa)[0] == pytest.approx(expected, abs=0.1)


def test_slider_stuck_to_tip():
    # a mass m = 1 glued to the tip: numerics §6 gives 26.97 for the continuum
    assert frequencies(25, tip_mass=1.0)[0] == pytest.approx(26.97, abs=0.05)
