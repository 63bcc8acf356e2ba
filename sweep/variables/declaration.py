"""A variable of a file the project writes, declared once (style §5): :class:`Variable`,
and the one builder of its DataArray (:func:`declared`), which writes its units, long name,
CF flags, comment and the run values it records (:func:`declared_attributes`), so that no
file's attributes are built by hand. The maps of a sweep, a run's file, an orbit's, a
branch's, the orbits of a sweep and a basin's attractors each declare theirs in a table of
Variables (``maps``, ``run``, ``orbits``, ``basins``)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from sweep import params
from sweep.variables.flags import flag_attributes


class Variable(NamedTuple):
    """One variable of a written file: what it is, where its values come from, how it is
    stored.

    In a sweep's maps exactly one of ``kernel`` and ``computed_by`` is set: ``kernel`` =
    (a ``kernels.ChunkOutputs`` field, its component: on the strobe's and the slider's last
    axis, on the beam's second, None for the field as it is), copied as it is
    (``sweep.engine.compute.from_kernel``); ``computed_by`` the function that computes it.
    In the other files ``computed_by`` names the function that fills it."""

    dims: tuple[str, ...]  # a sweep file's: beyond its grid's (maps.EXTRA_DIM_SIZES)
    dtype: str  # numpy/netCDF type: f8 (fill NaN), i8, i4, i2 or i1 (no fill)
    units: str | None  # None: a CF flag variable, which has none
    long_name: str
    kernel: tuple[str, int | None] | None = None
    computed_by: str | None = None
    state: str | None = None  # the final state's kernels.containers.State field
    zlib: bool = True  # the encoding: deflated at complevel 4 (writer.MapsWriter), or not
    flags: str | None = None  # a CF flag variable: its table in flags.FLAG_TABLES
    comment: str | None = None
    parameters: tuple[str, ...] = ()  # run values recorded as its attributes


def declared_attributes(v: Variable, recorded: dict | None = None) -> dict:
    """The attributes ``v`` declares: units, long_name, what it ``recorded`` of its run (its
    ``parameters``; a map variable's numerics, ``attributes.numeric_attributes``), its
    flags' and its comment."""
    attrs = {} if v.units is None else {"units": v.units}
    attrs["long_name"] = v.long_name
    attrs.update(recorded or {})
    attrs.update(flag_attributes(v.flags))
    if v.comment is not None:
        attrs["comment"] = v.comment
    return attrs


def declared(v: Variable, values, dims: tuple[str, ...] | None = None, **parameters):
    """The DataArray of ``values`` as ``v`` declares it: its dtype and attributes, on its
    dims (``dims``: a sweep file's, the grid's and ``v.dims``)."""
    import xarray as xr

    if set(parameters) != set(v.parameters):
        raise TypeError(f"{v.long_name!r} records {v.parameters}, given {tuple(parameters)}")
    declared_dims, data, attrs = entry(v, values, parameters)
    return xr.DataArray(data, dims=declared_dims if dims is None else dims, attrs=attrs)


def parameter(name: str, dims: tuple[str, ...] = ()) -> Variable:
    """A model parameter as a file's variable or coordinate (a branch's axis, a grid's):
    declared once, in ``sweep.params.MODEL``."""
    return Variable(dims, "f8", "1", params.MODEL[name].long_name)


def entry(v: Variable, values, recorded: dict | None = None) -> tuple:
    """``v``'s (dims, values in its dtype, attributes) for a Dataset's constructor: what
    :func:`declared` wraps, and what a Dataset takes where it places its coordinates (a
    run's ``node``) after the variables."""
    return v.dims, np.asarray(values, dtype=np.dtype(v.dtype)), declared_attributes(v, recorded)
