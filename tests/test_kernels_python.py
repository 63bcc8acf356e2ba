"""The HHT kernel's pure-Python body gives the compiled result (style §8)."""

import numpy as np
import pytest

from kernels.containers import COLUMN, Model, Numerics, Record
from kernels.point import single_run
from kernels.step.constants import prepare
from kernels.step.record import new_stats, no_events
from kernels.step.tangent import no_tangents

MODEL = Model(
    omega=30.0, E=0.2, m=0.5, kappa=1e5, d=0.01, g1=0.02, g2=0.03, x0=0.0, xdot0=0.0, a2=300.0
)


@pytest.mark.parametrize("scheme,forcing", [(0, 0), (1, 0), (0, 1)])
def test_advance_python_body_matches_compiled(scheme, forcing):
    numerics = Numerics(M=7, dt=1e-4, alpha=-0.05, scheme=scheme, forcing=forcing)
    runs = []
    for fn in (single_run.advance, single_run.advance.py_func):
        k, factors, state = prepare(MODEL, numerics)
        samples = np.zeros((30, len(COLUMN)))
        record = Record(10, samples, np.zeros((0, 8)), True, *no_events())
        state, stats, code = fn(k, factors, state, 300, record, new_stats(), no_tangents(7))
        runs.append((code, samples, stats, state.u))
    (c1, s1, t1, u1), (c2, s2, t2, u2) = runs
    assert c1 == c2 == 0
    assert t1.impacts >= 1  # the contact branch ran
    np.testing.assert_allclose(s2, s1, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(u2, u1, rtol=1e-10, atol=1e-13)
    np.testing.assert_array_equal(t2[:3], t1[:3])
