"""The two-process cold compile (sweep.engine.warmup): the helper compiles the signatures
``run_pool`` asks for, and a helper that fails or stalls costs time, never a result."""

import subprocess
import sys

import numpy as np
import pytest
from numba import njit

from sweep.engine import warmup


@pytest.fixture(scope="module")
def warm():
    """The batched kernel in both versions, compiled or loaded once for the module."""
    from sweep.engine.compute import warm_kernels

    warm_kernels(0)
    warm_kernels(1)


@pytest.mark.parametrize("tangents", [True, False])
def test_the_helper_compiles_the_signatures_run_pool_asks_for(warm, tangents):
    """Every signature in the cache of a helped function is one :func:`warmup.helped`
    names: had ``run_pool`` asked for another (a changed argument type), this process
    would have compiled that one too and the cache would hold it beside the helper's."""
    import numba

    assert numba.config.CACHE_DIR
    versions = [(tangents, rail) for tangents in (True, False) for rail in (True, False)]
    wanted = {tuple(sig) for version in versions for _, sig in warmup.helped(*version)}
    for dispatcher, signature in warmup.helped(tangents):
        index = dispatcher._cache._cache_file._load_index()
        cached = {tuple(key[0]) for key in index}
        assert tuple(signature) in cached, (dispatcher.py_func.__name__, cached)
        assert cached <= wanted, (dispatcher.py_func.__name__, cached - wanted)


def test_the_kernel_knows_which_version_is_on_disk(warm):
    assert warmup.on_disk(True) and warmup.on_disk(False) and warmup.on_disk()


@njit
def _twice(x):
    return 2.0 * x


def _fake_helper(code: str) -> warmup._Helper:
    return warmup._Helper(
        subprocess.Popen(
            [sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE
        )
    )


def test_a_function_the_helper_wrote_is_waited_for_then_compiled():
    helper = _fake_helper("import time; time.sleep(0.3); print('_twice', flush=True)")
    assert helper.wait_for("_twice", timeout=60.0)
    assert helper.process.wait(timeout=60.0) == 0
    assert not helper.wait_for("something else", timeout=60.0)  # ended: no wait


def test_a_failed_helper_is_reported_and_the_function_compiled_here(caplog):
    """A helper that exits without writing the function: the wait ends at its exit (not at
    the timeout), the log says so with its last error line, the function compiles here."""
    helper = _fake_helper("import sys; sys.exit('no compiler here')")
    compile_ = warmup._waiting(_twice, helper)
    with caplog.at_level("INFO", logger="sweep"):
        compile_((_twice.typeof_pyval(1.5),))
        compile_((_twice.typeof_pyval(1.5),))  # Numba asks once per call site: said once
    assert "did not write _twice (exit 1: no compiler here)" in caplog.text
    assert caplog.text.count("did not write _twice") == 1
    assert _twice(np.float64(1.5)) == 3.0


def test_a_stalled_helper_is_stopped_at_the_timeout():
    helper = _fake_helper("import time; time.sleep(600)")
    assert not helper.wait_for("_twice", timeout=0.5)
    assert helper.process.returncode is not None  # killed, not left running


def test_the_helper_refuses_an_unknown_mode():
    run = subprocess.run(
        [sys.executable, "-m", "sweep.engine.warmup", "fast"], capture_output=True, text=True
    )
    assert run.returncode == 2
    assert "usage: python -m sweep.engine.warmup tangents|plain" in run.stderr
