"""Shared test helpers. The dense ℍ here is written from numerics §2 independently of kernels/."""

import math
import signal

import numpy as np
import pytest

A2 = 300.0
# continuum cantilever: ω₁ = λ₁² a with λ₁ the first root of 1 + cos λ cosh λ = 0
LAMBDA1 = 1.8751040687119611
OMEGA1_CONTINUUM = LAMBDA1**2 * math.sqrt(A2)


def dense_H(M: int) -> np.ndarray:
    """ℍ of numerics §2 (with the 1/h⁴), M unknowns, ghost points at both ends."""
    h = 1.0 / M
    H = np.zeros((M, M))
    for i in range(M):
        for j, c in zip(range(i - 2, i + 3), (-1.0, 4.0, -6.0, 4.0, -1.0), strict=True):
            if 0 <= j < M:
                H[i, j] = c
    H[0, :3] = [-2.0, 4.0, -2.0]
    H[1, :4] = [2.0, -5.0, 4.0, -1.0]
    H[M - 1, M - 1] = -7.0
    return H / h**4


def semi_discrete_matrix(a2, d, kappa, m, M=25):
    """The first-order matrix of numerics §9 for g1 = g2 = 0: beam [[0, I], [a²ℍ, a²dℍ]], the
    tip row −(2/h)κ(u₀ − x), the slider ẍ = κ(u₀ − x)/m; written from the notes with NumPy."""
    h = 1.0 / M
    H = dense_H(M)
    n = 2 * M + 2
    A = np.zeros((n, n))
    A[:M, M : 2 * M] = np.eye(M)
    A[M : 2 * M, :M] = a2 * H
    A[M : 2 * M, M : 2 * M] = a2 * d * H
    A[M, 0] -= 2.0 / h * kappa
    A[M, 2 * M] += 2.0 / h * kappa
    A[2 * M, 2 * M + 1] = 1.0
    A[2 * M + 1, 0] = kappa / m
    A[2 * M + 1, 2 * M] = -kappa / m
    return A


def transmissibility(omega: float, a2: float = A2) -> float:
    """Tip/support amplitude of the continuum cantilever, no contact (numerics §6)."""
    lam = math.sqrt(omega / math.sqrt(a2))
    return (math.cos(lam) + math.cosh(lam)) / (1.0 + math.cos(lam) * math.cosh(lam))


def harmonic(t: np.ndarray, y: np.ndarray, omega: float) -> complex:
    """Complex amplitude of y at angular frequency omega over a window of whole periods."""
    return 2.0 / y.size * np.sum(y * np.exp(-1j * omega * t))


def log_slope(x, y) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


@pytest.fixture(scope="session")
def warm_simulate():
    """``sweep.simulate`` with its kernels compiled once for the session (tiny warm-up run)."""
    import sweep

    sweep.simulate(T=1e-3, dt=1e-4, output_dt=1e-4)
    return sweep.simulate


def failing_first_chunk(real):
    """``sweep.engine.dispatch.compute_chunk`` whose task for the chunk starting at point 0
    raises."""

    def flaky(spec_json, start, stop, token):
        if start == 0:
            raise RuntimeError("simulated worker crash")
        return real(spec_json, start, stop, token)

    return flaky


@pytest.fixture(scope="module")
def client():
    """An in-process cluster of two workers, one per test module that asks for it."""
    from sweep.engine.scheduler import local_client

    with local_client(2) as c:
        yield c


@pytest.fixture(scope="module")
def reference(tmp_path_factory, client):
    """A clean sweep of tests.adversary's grid, to compare resumed and recovered files with."""
    from tests.adversary import clean, run

    return clean(run(tmp_path_factory.mktemp("ref") / "ref.nc", client))


# the small sweep the map tests draw (tests/test_maps_masks.py, test_maps_rendering.py):
# ω across the first mode, two slider masses, κ from too soft (penetration beyond the gap)
# to stiff, so that every regime and a status that is not ok appear
MAPS_GRID = {
    "omega": [30.0, 45.0, 60.0, 75.0], "m": [0.1, 1.0], "kappa": [1e4, 1e5, 1e6], "d": [0.01]
}  # fmt: skip
MAPS_NUMERICS = {
    "transient_periods": 2, "record_periods": 4, "samples_per_period": 16, "max_order": 8
}  # fmt: skip


@pytest.fixture(scope="session")
def small_maps(tmp_path_factory):
    """(store, Dataset) of the map tests' sweep, run once per session."""
    import sweep

    store = tmp_path_factory.mktemp("small_maps") / "maps.nc"
    ds = sweep.run(MAPS_GRID, {"E": 0.2}, MAPS_NUMERICS, store=store, progress=False)
    return store, ds.load()


@pytest.fixture
def close_figures():
    """The test's figures closed after it: pyplot keeps them all otherwise."""
    import matplotlib.pyplot as plt

    yield
    plt.close("all")


def sigint_default() -> None:
    """A child's SIGINT back to its default (``subprocess.Popen(preexec_fn=...)``). A job a
    non-interactive shell starts in the background (``cmd &``, as some CI runners and load
    harnesses do) inherits SIGINT ignored, Python then never raises KeyboardInterrupt, and a
    test of Ctrl-C would test that instead of the code: they start from what a terminal
    gives."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


@pytest.fixture
def terminal_sigint():
    """This process's SIGINT raising KeyboardInterrupt for the test (see sigint_default)."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)
