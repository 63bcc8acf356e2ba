"""What an orbit costs (numerics §13): a drive period with the 3M + 4 tangent
vectors of DΦ (the single-run kernel: the batched one carries at most 7 a point), a Newton
step of a branch point (a trial run without tangents and DΦⁿ afresh), a whole branch point,
and the branch of the hysteresis case on the default numerics, M = 25.

``python -m pytest benchmarks/test_bench_orbit.py --benchmark-enable`` prints them; in the
normal test run each executes once, untimed, and checks what it computed.
"""

import time

import numpy as np
import pytest

from benchmarks.conftest import RESULTS, record
from sweep.orbits import continuation as branch
from sweep.orbits.branches import branch_problem, continue_orbit
from sweep.orbits.orbit import setting, settled, solve
from sweep.periodic.newton import Problem, correct

HYSTERESIS = {"E": 0.02, "kappa": 3e3, "d": 2.5e-3, "m": 1e4, "v0": 12.0}


@pytest.fixture(scope="module")
def orbit():
    """The impacting period-1 orbit at ω = 80 on the branch's numerics, its problem along
    ω and its first branch point."""
    s = setting({**HYSTERESIS, "omega": 80.0}, None, axis_values=("omega", [95.0]))
    z0, _ = settled(s)
    n, sol, s = solve(s, z0, 1, 1)
    assert sol.converged and sol.evaluation.impacts == 2
    problem = branch_problem(s, "omega", n, 15.0)
    return problem, branch.start(problem, sol._replace(lam=80.0), 1.0)


def test_a_period_with_the_tangents(benchmark, orbit):
    problem, first = orbit
    phi = problem.phi()
    ev = benchmark.pedantic(phi, args=(first.solution.z,), rounds=10, iterations=1)
    # the corrector's DΦⁿ was taken at the converged orbit, this one at the same state
    J = first.solution.evaluation.jacobian
    assert np.abs(ev.jacobian - J).max() <= 1e-4 * np.abs(J).max()
    record(benchmark, "one period with 3M + 4 tangents (periods/s)", 1, "periods/s")


def test_a_newton_step_and_a_branch_point(benchmark, orbit):
    """A branch point (predictor, Newton steps, the final tangent run, ∂Φ/∂λ) from the one
    before, and its Newton steps alone: (point − a tangent period) / steps."""
    problem, first = orbit

    def point():
        return branch.step_from(problem, first, 0.02)

    new = benchmark.pedantic(point, rounds=5, iterations=1)
    assert new is not None and new.solution.residual <= 1e-10 and new.solution.iterations >= 1
    rate = record(benchmark, "one branch point (points/s)", 1, "points/s")
    tangent = RESULTS.get("one period with 3M + 4 tangents (periods/s)", (None,))[0]
    if rate and tangent:
        start = time.perf_counter()
        for _ in range(5):
            problem.phi()(first.solution.z, jacobian_too=True, every=1)
        with_tangents = (time.perf_counter() - start) / 5
        step = (1 / rate - with_tangents) / new.solution.iterations
        RESULTS["one Newton step / one tangent period (ratio)"] = (step * tangent, "x")


def test_the_hysteresis_branch(benchmark):
    def whole():
        return continue_orbit({**HYSTERESIS, "omega": 60.0}, "omega", 95.0)

    ds = benchmark.pedantic(whole, rounds=1, iterations=1)
    assert ds.attrs["termination"].startswith("reached omega = 95")
    # on the smooth map its steps grow where Newton converges at once: no hop, no crawl
    assert ds.sizes["point"] >= 40 and len(ds.attrs["hops"]) == 0
    record(benchmark, f"hysteresis branch, {ds.sizes['point']} points (branches/s)", 1, "1/s")


def test_correct_alone_from_a_settled_state(orbit):
    """Not timed: the corrector from the orbit's own state converges at once, and from the
    settled state of the sweep's kernel (HHT-α, the orbit's map being the trapezoidal member)
    in a few quadratic steps."""
    problem, first = orbit
    fixed = Problem(problem.row, None, problem.numerics, problem.steps, 1)
    sol = correct(fixed, first.solution.z)
    assert sol.converged and sol.iterations == 0
    s = setting({**HYSTERESIS, "omega": 80.0}, None, axis_values=("omega", [95.0]))
    z0, _ = settled(s)
    sol = correct(fixed, z0)
    assert sol.converged and 1 <= sol.iterations <= 4
