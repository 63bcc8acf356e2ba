"""Every variable of every file the project writes against its one declaration
(``sweep.variables``): a sweep's maps (with its coordinates, resonance maps and a basin's
attractors), a run's file, an orbit's, a branch's and the orbits of a sweep. Each file is
written and read back, and each of its variables and coordinates must be declared, on the
declared dims, of the declared dtype, with the declared units, long name, flags and
comment; nothing is written that no table declares."""

import numpy as np
import pytest
import xarray as xr

import sweep
from sweep.analysis import INITIAL_STATE_AXES
from sweep.store import write_netcdf
from sweep.variables import (
    BASIN_COORDINATES,
    BASIN_VARIABLES,
    BRANCH_VARIABLES,
    CLOCK,
    COORDINATES,
    FROM_STATE,
    IMPACT_VARIABLES,
    LYAPUNOV_VARIABLES,
    MAP_COORDINATES,
    MAP_VARIABLES,
    ORBIT_COORDINATES,
    ORBIT_VARIABLES,
    RESONANCE_VARIABLES,
    RUN_SUMMARIES,
    RUN_VARIABLES,
    STICK_VARIABLES,
    SWEEP_ORBIT_VARIABLES,
    Variable,
    declared_attributes,
    parameter,
)
from sweep.variables.run import BEAM

NUMERICS = {
    "transient_periods": 20, "record_periods": 4, "samples_per_period": 16, "max_order": 4,
    "lyapunov_count": 1, "floquet": True, "refine": True,
}  # fmt: skip
# a linear stop law, impacting from the start (tests/test_orbit.py)
LINEAR = {"g1": 0.0, "g2": 0.0, "m": 1.0, "kappa": 1e4, "d": 0.01, "E": 0.05}


def same(a, b) -> bool:
    if isinstance(a, (np.ndarray, np.generic)) or isinstance(b, (np.ndarray, np.generic)):
        return np.array_equal(np.asarray(a), np.asarray(b))
    return a == b


def wrong(ds: xr.Dataset, declaration) -> list[str]:
    """What in ``ds`` differs from ``declaration(name)`` → (Variable, its dims in the file),
    or is not declared (None)."""
    out = []
    for name, da in {**ds.coords, **ds.data_vars}.items():
        found = declaration(name)
        if found is None:
            out.append(f"{name}: written, not declared")
            continue
        v, dims = found
        if da.dims != dims:
            out.append(f"{name}: dims {da.dims}, declared {dims}")
        if v.dtype != "S1" and da.dtype != np.dtype(v.dtype):
            out.append(f"{name}: dtype {da.dtype}, declared {v.dtype}")
        if v.dtype == "S1" and da.dtype.kind not in "OSU":
            out.append(f"{name}: dtype {da.dtype}, declared text")
        if v.units is None and "units" in da.attrs:
            out.append(f"{name}: units {da.attrs['units']!r}, declared none (a flag)")
        for key, value in declared_attributes(v).items():
            if key not in da.attrs or not same(da.attrs[key], value):
                out.append(f"{name}: {key} {da.attrs.get(key)!r}, declared {value!r}")
    return out


def written(ds: xr.Dataset, path) -> xr.Dataset:
    write_netcdf(ds, path)
    return xr.load_dataset(path)


# --- a sweep's maps, with a basin ----------------------------------------------------------


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    store = tmp_path_factory.mktemp("declared") / "maps.nc"
    grid = {"omega": [40.0, 55.0, 70.0], "v0": [0.0, 1.0]}
    continuation = {"axis": "omega", "direction": "both"}
    sweep.run(grid, LINEAR, NUMERICS, store=store, progress=False, continuation=continuation)
    return store, xr.load_dataset(store)


def test_every_variable_of_a_sweeps_maps_is_as_declared(maps):
    _, ds = maps
    grid = ds["status"].dims
    other = tuple(d for d in grid if d not in INITIAL_STATE_AXES)

    def declaration(name):
        if name in MAP_VARIABLES:
            return MAP_VARIABLES[name], (*grid, *MAP_VARIABLES[name].dims)
        if name in MAP_COORDINATES:
            return MAP_COORDINATES[name], MAP_COORDINATES[name].dims
        if name in RESONANCE_VARIABLES:
            return RESONANCE_VARIABLES[name], (*grid[1:], "peak")
        if name in BASIN_VARIABLES:
            v = BASIN_VARIABLES[name]
            return v, grid if not v.dims else (*other, *v.dims)
        if name in BASIN_COORDINATES:
            return BASIN_COORDINATES[name], ("attractor",)
        return None

    assert "direction" in ds.dims and "attractor_label" in ds and "refined_period" in ds
    assert not wrong(ds, declaration), wrong(ds, declaration)


def test_every_variable_of_the_orbits_of_a_sweep_is_as_declared(maps, tmp_path):
    store, _ = maps
    ds = written(sweep.find_orbits(store, workers=1), tmp_path / "orbits.nc")
    grid = ds["orbit_status"].dims

    def declaration(name):
        if name in SWEEP_ORBIT_VARIABLES:
            return SWEEP_ORBIT_VARIABLES[name], (*grid, *SWEEP_ORBIT_VARIABLES[name].dims)
        if name in MAP_COORDINATES:
            return MAP_COORDINATES[name], MAP_COORDINATES[name].dims
        return None

    assert (ds["orbit_status"] == 0).any()  # some orbit found: its values were declared
    assert not wrong(ds, declaration), wrong(ds, declaration)


# --- one run's file ------------------------------------------------------------------------


def test_every_variable_of_a_runs_file_is_as_declared(warm_simulate, tmp_path):
    run = warm_simulate(
        omega=30.0, m=1.0, kappa=1e5, d=0.01, F_r=5.0, c_r=0.05, k_r=10.0, c_s=1.0,
        T=0.5, dt=1e-5, output_dt=1e-3, energy=True, snapshots=True, lyapunov_count=1,
    )  # fmt: skip
    ds = written(run, tmp_path / "run.nc")
    tables = (RUN_VARIABLES, RUN_SUMMARIES, LYAPUNOV_VARIABLES, COORDINATES, IMPACT_VARIABLES)
    tables += (STICK_VARIABLES, CLOCK, {name: MAP_VARIABLES[name] for name in FROM_STATE})
    tables += ({"beam": BEAM, "node": MAP_COORDINATES["node"]},)

    def declaration(name):
        for table in tables:
            if name in table:
                return table[name], table[name].dims
        return None

    assert ds.sizes["impact"] > 0 and "beam" in ds and "lyapunov_running" in ds
    assert not wrong(ds, declaration), wrong(ds, declaration)


# --- an orbit and its branch ---------------------------------------------------------------


def test_every_variable_of_an_orbits_file_is_as_declared(tmp_path):
    ds = written(sweep.find_orbit({**LINEAR, "omega": 55.0}), tmp_path / "orbit.nc")
    tables = (ORBIT_VARIABLES, ORBIT_COORDINATES, {"node": MAP_COORDINATES["node"]})

    def declaration(name):
        for table in tables:
            if name in table:
                return table[name], table[name].dims
        return None

    assert int(ds.orbit_status) == 0
    assert not wrong(ds, declaration), wrong(ds, declaration)


def test_every_variable_of_a_branchs_file_is_as_declared(tmp_path):
    branch = sweep.continue_orbit({**LINEAR, "omega": 55.0}, "omega", 56.0, max_points=3)
    ds = written(branch, tmp_path / "branch.nc")

    def declaration(name):
        if name in BRANCH_VARIABLES:
            return BRANCH_VARIABLES[name], BRANCH_VARIABLES[name].dims
        if name == "omega":
            return parameter("omega", ("point",)), ("point",)
        if name == "node":
            return MAP_COORDINATES["node"], ("node",)
        return None

    assert ds.sizes["point"] >= 2
    assert not wrong(ds, declaration), wrong(ds, declaration)


def test_a_wrong_declaration_is_caught():
    """The check itself: a variable whose dims, dtype, units or long name differ from its
    declaration is reported, and so is one no table declares."""
    v = Variable(("time",), "f8", "1", "tip")
    da = xr.DataArray(np.zeros(3, dtype=np.float32), dims=("t",), attrs={"units": "m"})
    ds = xr.Dataset({"tip": da, "other": da})
    found = wrong(ds, lambda name: (v, v.dims) if name == "tip" else None)
    assert any("dims" in f for f in found) and any("dtype" in f for f in found)
    assert any("units 'm'" in f for f in found) and any("long_name" in f for f in found)
    assert "other: written, not declared" in found
