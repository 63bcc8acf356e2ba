"""The HHT kernel's pure-Python body gives the compiled result (GUIDE practice 8)."""

import numpy as np
import pytest

from kernels import hht


@pytest.mark.parametrize("scheme,forcing", [(0, 0), (1, 0), (0, 1)])
def test_advance_python_body_matches_compiled(scheme, forcing):
    args = (7, 300.0, 0.01, 0.5, 1e5, 0.02, 0.03, 0.2, 30.0, 0.0, 0.0, -0.05, 1e-4, scheme, forcing)
    runs = []
    for fn in (hht.advance, hht.advance.py_func):
        k, lu, w, fa, fb, st, u, v, a = hht.prepare(*args)
        samples = np.zeros((30, hht.N_FIELDS))
        stats = hht.new_stats()
        code = fn(k, st, u, v, a, lu, w, fa, fb, 300, 10, samples, np.zeros((0, 8)), stats, True)
        runs.append((code, samples, stats, u))
    (c1, s1, t1, u1), (c2, s2, t2, u2) = runs
    assert c1 == c2 == 0
    assert t1[hht.T_IMPACTS] >= 1  # the contact branch ran
    np.testing.assert_allclose(s2, s1, rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(u2, u1, rtol=1e-10, atol=1e-13)
    np.testing.assert_array_equal(t2[:3], t1[:3])
