"""A sweep file read back: opened with its spec (``open_sweep``), a point located on its
grid by its axes' values (``locate``), and the state that point started from."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr

from sweep import params
from sweep.spec import SweepSpec, spec_from_json
from sweep.store.files import open_netcdf
from sweep.variables import (
    CORE,
    FORCE,
    RESONANCE_VARIABLES,
    map_variables,
)


def open_sweep(store: str | Path) -> tuple[xr.Dataset, SweepSpec]:
    """A finished sweep file and its spec; ValueError if ``store`` is not one."""
    path = Path(store)
    if not path.is_file():
        raise ValueError(f"store must be an existing sweep file (netCDF), got {str(path)!r}")
    ds = open_netcdf(path, f"store {str(path)!r} cannot be read as netCDF")
    try:
        spec = sweep_spec(ds, path)
    except ValueError:
        ds.close()
        raise
    return ds, spec


def sweep_spec(ds: xr.Dataset, path: Path) -> SweepSpec:
    """The spec of the sweep file ``ds`` (read from ``path``), after checking that it holds
    what this package writes: its ``spec`` attribute, the grid's coordinates at the spec's
    sizes, and every variable of the spec's maps. ValueError naming the file and what is
    missing otherwise: another tool's netCDF raised KeyError 'axes' or 'omega'."""
    where = f"store {str(path)!r}"
    lacks = ["the spec attribute"] if "spec" not in ds.attrs else []
    lacks += ["the final state (variable final_u)"] if "final_u" not in ds else []
    if lacks:
        raise ValueError(
            f"{where} is not a sweep file of this version: it lacks {' and '.join(lacks)}; "
            "it was not written by `python -m sweep run` of this package, or by an older "
            "version; rerun its sweep"
        )
    text = ds.attrs["spec"]
    try:
        spec = spec_from_json(text)
    except json.JSONDecodeError as err:
        raise ValueError(
            f"{where}: its spec attribute is not JSON ({err}; it starts {str(text)[:40]!r}): "
            "the file was not written by this package, or was edited; rerun its sweep"
        ) from None
    except (KeyError, TypeError, AttributeError, ValueError) as err:
        what = f"no {err}" if isinstance(err, KeyError) else f"{type(err).__name__}: {err}"
        raise ValueError(
            f"{where}: its spec attribute is not a sweep's spec ({what}): the file was not "
            "written by this version of the package, or was edited; rerun its sweep"
        ) from None
    wrong = [
        f"{d} (no coordinate)"
        if d not in ds.coords
        else f"{d} ({ds.sizes[d]} values, its spec {spec.size(d)})"
        for d in spec.dims
        if d not in ds.coords or ds.sizes[d] != spec.size(d)
    ]
    names = (*map_variables(spec.numerics), *RESONANCE_VARIABLES)
    missing = [name for name in names if name not in ds]
    # strings where numbers belong: np.isfinite raised TypeError, naming no variable
    text = [f"{n} ({ds[n].dtype})" for n in names if n in ds and ds[n].dtype.kind not in "fiub"]
    if text:
        raise ValueError(
            f"{where}: variable(s) {', '.join(text)} hold no numbers: the file was edited or "
            "not written by this package; rerun its sweep"
        )
    if wrong or missing:
        lacks = [f"the grid dims {', '.join(wrong)}"] if wrong else []
        lacks += [f"the variable(s) {missing}"] if missing else []
        raise ValueError(
            f"{where} is not a complete sweep file of this package: it lacks "
            f"{' and '.join(lacks)}, which its spec calls for; rerun its sweep"
        )
    return spec


def locate(spec: SweepSpec, at: dict, direction: str | None) -> dict[str, int]:
    """Each dim's index for the values ``at`` (and ``direction``); an off-grid value, or
    a dim of several values left out, is refused with the grid's values."""
    unknown = set(at) - set(spec.axes)
    if unknown:
        raise ValueError(
            f"unknown axis name(s) {sorted(unknown)} for this sweep; its axes: {list(spec.axes)}"
        )
    index = {}
    for name, values in spec.axes.items():
        if name not in at:
            if values.size > 1:
                raise ValueError(
                    f"{name} must be given: this sweep has {values.size} values of it, "
                    f"{_shown(values)}"
                )
            index[name] = 0
            continue
        value = params.check_real(name, at[name])
        hits = np.flatnonzero(np.isclose(values, value, rtol=1e-9, atol=0.0))
        if hits.size == 0:
            raise ValueError(f"{name} = {value!r} is not on the grid; its values: {_shown(values)}")
        index[name] = int(hits[0])
    if spec.continuation:
        labels = spec.directions
        if direction is None and len(labels) == 1:
            direction = labels[0]
        if direction not in labels:
            raise ValueError(
                f"direction must be one of {list(labels)} for this continuation sweep, "
                f"got {direction!r}"
            )
        index["direction"] = labels.index(direction)
    elif direction is not None:
        raise ValueError(f"direction is only for continuation sweeps, got {direction!r}")
    return index


def _shown(values: np.ndarray) -> str:
    if values.size <= 32:
        return str([float(v) for v in values])
    return f"{values.size} values from {float(values[0])!r} to {float(values[-1])!r}"


def point_start(ds: xr.Dataset, spec: SweepSpec, flat: int) -> xr.Dataset | None:
    """The state point ``flat`` started from: its line's previous point's final state (a
    sweep point, at drive phase 0), or None for its own initial state (the first point of
    a line, or one after a point that failed: what the kernel does)."""
    before = spec.previous(flat)
    if before is None:
        return None
    index = spec.indices(np.array([before]))
    where = {d: int(index[d][0]) for d in spec.dims}
    state = ds[[*CORE, FORCE]].isel(where).load()
    if not all(np.isfinite(state[name].values).all() for name in state.data_vars):
        return None  # the previous point failed: the kernel starts from its own state
    return state
