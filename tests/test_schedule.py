"""One point's schedule (kernels.point.schedule), the decisions both chunk kernels take."""

import pytest

from kernels import status
from kernels.point.schedule import carries, first_block, next_block, stopped
from sweep.engine.compute import chunk_config
from sweep.spec.defaults import DEFAULT_FIXED, DEFAULT_NUMERICS
from sweep.spec.grid import make_spec


def _blocks(config, steady_after=None):
    """The transient blocks a point runs: their lengths, until the window."""
    blocks, used = [], 0
    periods = first_block(config)
    while periods > 0:
        blocks.append(periods)
        used += periods
        steady = steady_after is not None and len(blocks) >= steady_after
        periods = next_block(config, used, steady)
    return blocks


@pytest.fixture(scope="module")
def config():
    spec = make_spec({"omega": [10.0]}, DEFAULT_FIXED, DEFAULT_NUMERICS)
    return chunk_config(spec)


def test_transient_blocks_until_steady_or_the_cap(config):
    """Blocks of transient_periods, the last one cut to what max_transient_periods leaves,
    none after a steady one, none at all without a transient."""
    c = config._replace(transient_periods=20, max_transient_periods=50)
    assert _blocks(c) == [20, 20, 10]
    assert _blocks(c, steady_after=2) == [20, 20]
    assert _blocks(c._replace(max_transient_periods=15)) == [15]
    assert _blocks(c._replace(transient_periods=0)) == []
    assert _blocks(c._replace(max_transient_periods=0)) == []


def test_a_stopped_point_is_not_carried():
    """Only a point that ran to its end hands its state to the next of its line."""
    assert not stopped(status.OK) and not stopped(status.DEEP_PENETRATION)
    assert stopped(status.NONFINITE) and stopped(status.STAGGERED_UNSTABLE)
    assert carries(3, status.OK) and carries(0, status.UNDER_RESOLVED)
    assert not carries(-1, status.OK) and not carries(3, status.NONFINITE)
