"""A sweep's bad input is refused before any task is built, naming what is wrong."""

import math

import numpy as np
import pytest

import sweep
from sweep.spec.grid import make_spec
from sweep.store.parts import ChunkStore

GRID = {"omega": [20.0, 30.0], "m": [1.0]}
QUICK = {"transient_periods": 2, "record_periods": 2, "samples_per_period": 16, "max_order": 4}


@pytest.mark.parametrize(
    "grid,fixed,numerics,match",
    [
        ({"Omega": [1.0]}, {}, {}, r"unknown grid axis name\(s\) \['Omega'\]"),
        ({"E": [0.1, 0.2], "Ee": [1.0]}, {}, {}, r"unknown grid axis name\(s\) \['Ee'\]"),
        ({"u0": [0.0, float("nan")]}, {}, {}, r"u0 must be finite, got nan"),
        ({"v0": float("inf")}, {}, {}, r"v0 must be finite, got inf"),
        ({"u0": [0.0, 0.15]}, {}, {}, r"x0 = 0.0 and u0 = 0.15 put the initial tip"),
        (GRID, {}, {"max_transient_periods": 3}, r"max_transient_periods must be an integer >= "),
        (GRID, {}, {"steady_tol": 0.0}, r"steady_tol must be a number in \(0, 1\), got 0.0"),
        (GRID, {"Q": 1.0}, {}, r"unknown fixed parameter name\(s\) \['Q'\]"),
        # fixed m = [0.5, 1] was silently an axis, fixed E = [...] refused
        ({"omega": [10.0]}, {"m": [0.5, 1]}, {}, r"fixed m must be one number, got \[0.5, 1\]"),
        ({"omega": [10.0]}, {"E": [0.1, 0.2]}, {}, r"fixed E must be one number, got \[0.1, 0"),
        (GRID, {}, {"dtt": 1e-4}, r"unknown numerics name\(s\) \['dtt'\]"),
        ({"omega": []}, {}, {}, r"grid axis omega is empty"),
        ({"m": [1.0, math.nan]}, {}, {}, r"m must be finite and > 0, got nan"),
        ({"kappa": [1e4, -1.0]}, {}, {}, r"kappa must be > 0, got -1.0"),
        ({"d": [-0.01]}, {}, {}, r"d must be >= 0, got -0.01"),
        ({"omega": [30.0, 20.0]}, {}, {}, r"grid axis omega must be strictly increasing"),
        ({"omega": [20.0, 20.0]}, {}, {}, r"grid axis omega must be strictly increasing"),
        ({"omega": {"start": 1, "stop": 2}}, {}, {}, r"grid axis omega as a table needs"),
        ({"omega": {"start": 1, "stop": 2, "num": 0}}, {}, {}, r"integer from 1 .* got 0"),
        ({"kappa": {"start": 0, "stop": 1e4, "num": 3, "log": True}}, {}, {}, r"kappa must be > 0"),
        ({"omega": "fast"}, {}, {}, r"grid axis omega must be a number, a list or a table"),
        (GRID, {"E": -1.0}, {}, r"E must be >= 0, got -1.0"),
        (GRID, {"x0": 0.5}, {}, r"x0 = 0.5 and u0 = 0.0 put the initial tip"),
        ({"m": [1.0]}, {"m": 2.0}, {}, r"given both as a grid axis and as fixed"),
        (GRID, {}, {"transient_periods": 20.5}, r"transient_periods must be an integer >= 0"),
        (GRID, {}, {"record_periods": 3}, r"record_periods must be an even integer"),
        (GRID, {}, {"record_periods": 0}, r"record_periods must be an integer >= 2"),
        (GRID, {}, {"dt": 0.0}, r"dt must be > 0, got 0.0"),
        (GRID, {}, {"alpha": 0.5}, r"alpha must be in \[-1/3, 0\]"),
        (GRID, {}, {"scheme": "rk4"}, r"scheme must be one of"),
        (GRID, {}, {"forcing": "exact"}, r"forcing must be one of"),
        (GRID, {}, {"M": 3}, r"M must be an integer >= 5"),
        (GRID, {}, {"max_order": 129}, r"max_order must be <= samples_per_period / 2 = 128"),
        (GRID, {}, {"period_max": 30}, r"period_max must be <= record_periods / 2"),
        (GRID, {}, {"period_tol": 0.0}, r"period_tol must be a number in \(0, 1\)"),
        (GRID, {}, {"max_contact_resolution": -1}, r"max_contact_resolution must be"),
    ],
)
def test_bad_spec_is_refused(tmp_path, grid, fixed, numerics, match):
    with pytest.raises(ValueError, match=match):
        sweep.run(grid, fixed, numerics, store=tmp_path / "x.nc")
    assert not list(tmp_path.iterdir())  # nothing was started


def test_unwritable_store(tmp_path):
    with pytest.raises(ValueError, match=r"store must be in an existing folder"):
        sweep.run(GRID, numerics=QUICK, store=tmp_path / "missing" / "x.nc")


@pytest.mark.parametrize("chunk_size", [0, -3, 2.5, True])
def test_bad_chunk_size(tmp_path, chunk_size):
    with pytest.raises(ValueError, match=r"chunk_size must be an integer >= 1"):
        sweep.run(GRID, numerics=QUICK, store=tmp_path / "x.nc", chunk_size=chunk_size)


def test_bad_scheduler(tmp_path):
    with pytest.raises(ValueError, match=r"scheduler must be None, a dask.distributed address"):
        sweep.run(GRID, numerics=QUICK, store=tmp_path / "x.nc", scheduler=42)


def test_resume_against_a_different_spec_is_refused(tmp_path):
    store = tmp_path / "x.nc"
    ChunkStore.open(store, make_spec(GRID, numerics=QUICK), 64, "test")  # an unfinished sweep
    other = dict(QUICK, transient_periods=4)
    with pytest.raises(ValueError, match=r"holds an unfinished sweep of a different spec"):
        sweep.run(GRID, numerics=other, store=store)


def test_finished_store_is_reused_or_protected(tmp_path):
    store = tmp_path / "x.nc"
    first = sweep.run(GRID, numerics=QUICK, store=store).load()
    stamp = store.stat().st_mtime_ns
    again = sweep.run(GRID, numerics=QUICK, store=store).load()  # same spec: nothing to do
    assert store.stat().st_mtime_ns == stamp
    np.testing.assert_array_equal(first.tip_amplitude.values, again.tip_amplitude.values)
    other = dict(QUICK, transient_periods=4)
    with pytest.raises(ValueError, match=r"holds another sweep .*overwrite=True"):
        sweep.run(GRID, numerics=other, store=store)
    replaced = sweep.run(GRID, numerics=other, store=store, overwrite=True)
    assert replaced.attrs["transient_periods"] == 4


def test_toml_errors(tmp_path):
    from sweep.spec.grid_file import load_toml

    bad = tmp_path / "bad.toml"
    bad.write_text("[grid\nomega = 1")
    with pytest.raises(ValueError, match=r"is not valid TOML"):
        load_toml(bad)
    bad.write_text("[grid]\nomega = [1.0]\n[extra]\nx = 1\n")
    with pytest.raises(ValueError, match=r"unknown table\(s\) \['extra'\]"):
        load_toml(bad)
    with pytest.raises(ValueError, match=r"grid file must be an existing TOML file"):
        load_toml(tmp_path / "none.toml")


def test_numerics_are_a_frozen_typed_object_that_callers_may_pass_back():
    """Checked numerics are a frozen SweepNumerics (attributes, not string keys), in the
    table's order; a sweep's own numerics may be passed where numerics are asked for, and
    anything else that is not a mapping is refused naming the parameter."""
    import dataclasses

    from sweep.orbits.orbit import setting
    from sweep.spec import NUMERICS, SweepNumerics

    nm = make_spec({"omega": [10.0]}, {}, {"record_periods": 10}).numerics
    assert isinstance(nm, SweepNumerics) and nm.record_periods == 10 and nm.period_max == 5
    assert list(nm.as_dict()) == list(NUMERICS)
    with pytest.raises(dataclasses.FrozenInstanceError):
        nm.dt = 1.0
    assert make_spec({"omega": [10.0]}, {}, nm).numerics == nm
    assert setting({"omega": 30.0}, nm).numerics.record_periods == 10
    for bad in ([1], "dt=1e-5"):
        with pytest.raises(ValueError, match=r"numerics must be a mapping .* got"):
            make_spec({"omega": [10.0]}, {}, bad)
        with pytest.raises(ValueError, match=r"numerics must be a mapping .* got"):
            setting({"omega": 30.0}, bad)
    with pytest.raises(ValueError, match="record_periods must be an even integer"):
        nm.replace(record_periods=11)


def test_simulate_takes_keywords_only():
    """``simulate(30.0)`` would be ω by position and E by the next: every argument is named."""
    import inspect

    params_ = inspect.signature(sweep.simulate).parameters.values()
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in params_)
    with pytest.raises(TypeError, match="positional"):
        sweep.simulate(30.0)
