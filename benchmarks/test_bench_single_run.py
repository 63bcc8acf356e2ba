"""Single-run throughput at M = 25, contact and slider on (issue: ≥ 5e6 HHT steps/s, one core).

Run the timings with ``python -m pytest benchmarks --benchmark-enable``; in the normal test
run these execute once, untimed (``--benchmark-disable``), so they cannot rot.
Compilation is warmed up before anything is timed.
"""

import numpy as np
import pytest

import sweep
from benchmarks.conftest import record
from kernels.containers import COLUMN, Model, Numerics, Record
from kernels.point import single_run
from kernels.step.constants import prepare
from kernels.step.record import new_stats, no_events
from kernels.step.tangent import no_tangents

N_STEPS = 200_000
# the paper's elastic beam, a slider of the beam's mass, contact every drive period
CASE = dict(
    M=25,
    a2=300.0,
    d=0.0,
    m=1.0,
    kappa=1e4,
    g1=0.1,
    g2=0.1,
    E=0.2,
    omega=10.0,
    x0=0.0,
    xdot0=0.0,
    u0=0.0,
    v0=0.0,
    alpha=-0.01,
    dt=1e-5,
    scheme=0,
    forcing=0,
)


MODEL = Model(**{name: CASE[name] for name in Model._fields if name in CASE})  # rail terms 0
NUMERICS = Numerics(**{name: CASE[name] for name in Numerics._fields})


def fresh_state(energy):
    k, factors, state = prepare(MODEL, NUMERICS)
    record = Record(
        100, np.empty((N_STEPS // 100, len(COLUMN))), np.empty((0, 26)), energy, *no_events()
    )
    return k, factors, state, N_STEPS, record, new_stats(), no_tangents(NUMERICS.M)


@pytest.fixture(scope="module", autouse=True)
def warm():
    single_run.advance(*fresh_state(True))
    single_run.advance(*fresh_state(False))


@pytest.mark.parametrize("energy", [False, True], ids=["no-energy", "energy"])
def test_kernel_steps_per_second(benchmark, energy):
    def setup():
        return fresh_state(energy), {}

    _, _, code = benchmark.pedantic(single_run.advance, setup=setup, rounds=15, iterations=1)
    assert code == 0
    name = "single-run kernel, one run" + (" with energy terms" if energy else "")
    record(benchmark, f"{name} (steps/s)", N_STEPS, "steps/s")


@pytest.mark.parametrize("energy", [False, True])
def test_simulate_steps_per_second(benchmark, energy):
    """The whole ``sweep.simulate`` call with its defaults (validation, setup, kernel,
    Dataset), and with the energy terms."""
    kw = dict(T=N_STEPS * 1e-5, dt=1e-5, output_dt=1e-3)
    if energy:
        kw["energy"] = True
    sweep.simulate(**kw)
    ds = benchmark.pedantic(sweep.simulate, kwargs=kw, rounds=10, iterations=1)
    assert ds.attrs["steps"] == N_STEPS
    name = "sweep.simulate, whole call" + (", energy=True" if energy else ", defaults")
    record(benchmark, f"{name} (steps/s)", N_STEPS, "steps/s")
