"""kernels.lanes: the batched kernel's accessors and its eight-lane arithmetic."""

import numpy as np
from numba import njit

from kernels.lanes import vector as lanes
from kernels.step import banded, hht


@njit
def _round_trip(B, o):
    x = lanes.load(B, o)
    lanes.store(B, o + 8, x)
    lanes.add(B, 0, lanes.get(B, 1))
    lanes.put(B, 1, 7.5)


def test_accessors_read_and_write_the_elements_they_name():
    B = np.arange(24.0)
    _round_trip(B, 3)
    expected = np.arange(24.0)
    expected[11:19] = np.arange(3.0, 11.0)
    expected[0] = 0.0 + 1.0
    expected[1] = 7.5
    np.testing.assert_array_equal(B, expected)


interior = lanes.lanewise(banded.row_interior)
update = lanes.lanewise(hht.newmark_u)


@njit
def _lanes_of(args):
    return interior(args[0], args[1], args[2], args[3], args[4]), update(
        args[0], args[1], args[2], args[3], args[4], args[5], args[6]
    )


def test_lanewise_is_bitwise_the_scalar_function_on_each_lane():
    rng = np.random.default_rng(3)
    x = rng.standard_normal((7, 8)) * 10.0 ** rng.integers(-8, 8, (7, 8))
    got_interior, got_update = _lanes_of(tuple(tuple(row) for row in x))
    for lane in range(8):
        a = x[:, lane]
        assert got_interior[lane] == banded.row_interior(*a[:5])
        assert got_update[lane] == hht.newmark_u(*a)
    # and the element order is kept: lane 3 is not lane 4
    assert got_interior[3] != got_interior[4]


contact = lanes.lanewise(hht.contact, outputs=2)


@njit
def _contact_lanes(p, pv, q, inv, cs_k, g1, g2):
    return contact(p, pv, q, inv, cs_k, g1, g2)


def test_lanewise_regroups_a_tuple_result_by_value():
    """hht.contact returns (s, fc): on eight lanes, an 8-tuple of s and one of fc."""
    p = (0.3, -0.3, 0.0, 0.11, -0.11, 0.09, 1e300, -1e300)  # both stops, free, extremes
    q, inv = (1e-6,) * 8, (1.0 / (1e-6 + 1e-5),) * 8
    g = (0.1,) * 8
    zero = (0.0,) * 8
    s, fc = _contact_lanes(p, zero, q, inv, zero, g, g)
    for lane in range(8):
        assert (s[lane], fc[lane]) == hht.contact(p[lane], 0.0, q[lane], inv[lane], 0.0, 0.1, 0.1)
    assert fc[2] == 0.0 and fc[0] > 0.0 > fc[1]
