"""Attractors of a basin sweep: which orbit each initial state lands on.

A grid with initial-state axes (``INITIAL_STATE_AXES``) holds a basin for each value of its
other axes: starts that differ only in where they begin. Starts that land on one attractor
end on one orbit, up to what is left of their transients; coexisting attractors differ by
far more (the README's basin at ω = 80: tip amplitudes 0.0531 and 0.1633). So the final
states of a basin are grouped by the numbers that tell coexisting orbits apart
(``FEATURES``), all of them displacements compared with a tolerance times the orbit's
size. ``attractors`` is the array core; ``basin_variables`` and ``write_basins`` are the
adapters to the Dataset and the file (``BASIN_VARIABLES``).

Not features, though the file holds them: the period (a heavy slider drifting slowly leaves
some starts of one orbit with period none: at ω = 80, 50 of the 81 starts, on both orbits)
and the slider's offset (without impacts the free slider rests anywhere between its stops: a
continuum, not distinct attractors; the lower orbit's starts there differ by 7 % of its
size). The period and the regime describe each attractor instead.
"""

from __future__ import annotations

import logging
from typing import NamedTuple

import netCDF4
import numpy as np
import xarray as xr

from kernels import status
from sweep.variables import BASIN_COORDINATES, BASIN_VARIABLES, REGIMES, declared

log = logging.getLogger("sweep")

INITIAL_STATE_AXES = ("u0", "v0", "x0", "xdot0")
# Two starts are on one attractor where each feature differs by at most this times the
# orbit's size (the largest tip amplitude of the group): ten times period_tol (1e-3 of the
# orbit's size), what one orbit's stroboscopic samples may still differ by when settled,
# and far below what tells coexisting orbits apart (0.0531 and 0.1633 at ω = 80; 0.0418 and
# 0.0740, two period-1 orbits)
BASIN_TOLERANCE = 1e-2
# each BASIN_VARIABLES entry's field of Attractors
FIELDS = {
    "attractor_label": "label",
    "basin_fraction": "fraction",
    "attractor_tip_amplitude": "tip_amplitude",
    "attractor_period": "period",
    "attractor_regime": "regime",
}
# basins described one line each in the log; the rest are in the file
LOG_LINES = 8


class Attractors(NamedTuple):
    """A basin per row: ``label`` (n_basins, n_starts), 1 … K by decreasing basin, 0 none;
    the rest (n_basins, K), padded (NaN, -1) where a basin has fewer attractors."""

    label: np.ndarray
    fraction: np.ndarray
    tip_amplitude: np.ndarray
    period: np.ndarray
    regime: np.ndarray


def _split(values: np.ndarray, members: np.ndarray, gap: float) -> list[np.ndarray]:
    """``members`` in runs of their sorted ``values`` no further apart than ``gap`` (single
    linkage along one feature: the same groups whatever the starts' order)."""
    order = members[np.argsort(values[members], kind="stable")]
    cuts = np.flatnonzero(np.diff(values[order]) > gap) + 1
    return np.split(order, cuts)


def _groups(features: np.ndarray, size: np.ndarray, tolerance: float) -> list[np.ndarray]:
    """Indices of the starts (rows of ``features``, finite) grouped until no feature splits a
    group: a group splits where its sorted feature leaps by more than ``tolerance`` times
    its largest ``size``; repeated, since a split shrinks a group's size and its spread."""
    groups = [np.arange(features.shape[0])]
    while True:
        out = groups
        for column in features.T:
            out = [
                part
                for members in out
                for part in _split(column, members, tolerance * float(size[members].max()))
            ]
        if len(out) == len(groups):
            return out
        groups = out


def _most_common(values: np.ndarray) -> int:
    kinds, counts = np.unique(values, return_counts=True)
    return int(kinds[np.argmax(counts)]) if kinds.size else 0


def attractors(
    features: np.ndarray,
    period: np.ndarray,
    regime: np.ndarray,
    ok: np.ndarray,
    tolerance: float = BASIN_TOLERANCE,
) -> Attractors:
    """Group each basin's final states into attractors.

    ``features`` (n_basins, n_starts, len(FEATURES)), the first the tip amplitude, which
    sets the orbit's size; ``period``, ``regime`` and ``ok`` (status ok) (n_basins,
    n_starts). Starts are one attractor where every feature differs by at most
    ``tolerance`` (relative: a fraction of the group's largest tip amplitude) from a
    neighbour's (single linkage, feature by feature until nothing splits). Starts that are
    not ok or have a NaN feature are on none (label 0).
    """
    n_basins, n_starts = features.shape[:2]
    labels = np.zeros((n_basins, n_starts), dtype=np.int16)
    found = []
    for b in range(n_basins):
        usable = np.flatnonzero(ok[b] & np.isfinite(features[b]).all(axis=1))
        rows = features[b, usable]
        size = np.maximum(np.abs(rows[:, 0]), np.finfo(float).tiny)
        groups = [usable[g] for g in _groups(rows, size, tolerance)] if usable.size else []
        # the largest basin first; of equal ones, the smaller orbit
        groups.sort(key=lambda g: (-g.size, float(features[b, g, 0].mean())))
        for k, members in enumerate(groups, start=1):
            labels[b, members] = k
        found.append(groups)
    count = max([len(g) for g in found] + [1])
    fraction = np.full((n_basins, count), np.nan)
    amplitude = np.full((n_basins, count), np.nan)
    periods = np.full((n_basins, count), -1, dtype=np.int32)
    regimes = np.full((n_basins, count), -1, dtype=np.int8)
    for b, groups in enumerate(found):
        for k, members in enumerate(groups):
            fraction[b, k] = members.size / n_starts
            amplitude[b, k] = features[b, members, 0].mean()
            settled = period[b, members]
            periods[b, k] = _most_common(settled[settled >= 1])
            regimes[b, k] = _most_common(regime[b, members])
    return Attractors(labels, fraction, amplitude, periods, regimes)


def initial_state_dims(ds: xr.Dataset) -> tuple[str, ...]:
    """The grid's initial-state axes, if one of them has several values (a basin); else ()."""
    names = str(ds.attrs.get("grid_axes", "")).split() or list(ds.dims)
    found = tuple(a for a in names if a in INITIAL_STATE_AXES and a in ds.dims)
    return found if any(ds.sizes[a] > 1 for a in found) else ()


def _feature_stack(ds: xr.Dataset) -> xr.DataArray:
    strobe = ds["strobe_tip"]
    parts = [
        ds["tip_amplitude"],
        strobe.min("strobe"),
        strobe.max("strobe"),
        ds["slider_drift"] / ds["omega"],
    ]
    return xr.concat([p.drop_vars(list(p.coords)) for p in parts], dim="feature")


def basin_variables(ds: xr.Dataset, tolerance: float = BASIN_TOLERANCE) -> xr.Dataset:
    """The BASIN_VARIABLES of a sweep's Dataset whose grid has initial-state axes
    (``initial_state_dims``), on its dims (``attractor_label``) or on the others and
    ``attractor``; an empty Dataset when it has none."""
    starts = initial_state_dims(ds)
    if not starts:
        return xr.Dataset()
    names = str(ds.attrs.get("grid_axes", "")).split() or [d for d in ds["status"].dims]
    grid = [d for d in names if d in ds["status"].dims]
    other = [d for d in grid if d not in starts]
    shape = (int(np.prod([ds.sizes[d] for d in other], dtype=int)), -1)

    def rows(da: xr.DataArray, *extra: str) -> np.ndarray:
        values = da.transpose(*other, *starts, *extra).values
        return values.reshape(*shape, *values.shape[len(grid) :])

    found = attractors(
        rows(_feature_stack(ds), "feature"),
        rows(ds["period"]),
        rows(ds["regime"]),
        rows(ds["status"]) == status.OK,
        tolerance,
    )
    count = found.fraction.shape[1]
    dims = {"grid": (*other, *starts), "basin": (*other, "attractor")}
    sizes = {
        kind: [count if d == "attractor" else ds.sizes[d] for d in dims[kind]] for kind in dims
    }
    out = {}
    for name, v in BASIN_VARIABLES.items():
        kind = "basin" if "attractor" in v.dims else "grid"
        values = getattr(found, FIELDS[name]).reshape(sizes[kind])
        given = {"basin_tolerance": tolerance} if v.parameters else {}
        da = declared(v, values, dims[kind], **given)
        out[name] = da.transpose(*(d for d in grid if d in da.dims), ...)  # the file's order
    attractor = declared(BASIN_COORDINATES["attractor"], np.arange(1, count + 1))
    result = xr.Dataset(out, coords={"attractor": attractor})
    for d in other:  # the basins' coordinates, for describing them
        result.coords[d] = ds[d]
    return result


def describe(basins: xr.Dataset) -> list[str]:
    """One line a basin: where it is, and each attractor's fraction, period, size, regime."""
    other = [d for d in basins["basin_fraction"].dims if d != "attractor"]
    stacked = basins.stack(basin=other) if other else basins.expand_dims(basin=[0])
    lines = []
    for b in range(stacked.sizes["basin"]):
        one = stacked.isel(basin=b)
        where = ", ".join(f"{d} = {float(one[d]):g}" for d in other if d != "direction")
        if "direction" in other:
            where += f", direction {one['direction'].values}"
        parts = []
        for k in range(one.sizes["attractor"]):
            fraction = float(one["basin_fraction"][k])
            if not np.isfinite(fraction):
                continue
            period = int(one["attractor_period"][k])
            regime = REGIMES.get(int(one["attractor_regime"][k]), "?").replace("_", " ")
            parts.append(
                f"attractor {k + 1} {100 * fraction:.1f} % (period "
                f"{period if period >= 1 else 'none'}, tip amplitude "
                f"{float(one['attractor_tip_amplitude'][k]):.4g}, {regime})"
            )
        left = 1.0 - float(np.nansum(one["basin_fraction"].values))
        parts.append(f"status not ok {100 * max(left, 0.0):.1f} %")
        lines.append(f"basin at {where}: " + "; ".join(parts))
    return lines


def write_basins(path, tolerance: float = BASIN_TOLERANCE) -> xr.Dataset:
    """Add the BASIN_VARIABLES to the sweep file at ``path`` when its grid has initial-state
    axes, and log each basin's fractions; returns them (empty without such axes)."""
    with xr.open_dataset(path) as ds:
        basins = basin_variables(ds, tolerance).load()
    if not basins.data_vars:
        return basins
    with netCDF4.Dataset(path, "a") as nc:
        nc.createDimension("attractor", basins.sizes["attractor"])
        coordinate = BASIN_COORDINATES["attractor"]
        var = nc.createVariable("attractor", coordinate.dtype, coordinate.dims)
        var[:] = basins["attractor"].values
        var.setncatts(basins["attractor"].attrs)
        for name, v in BASIN_VARIABLES.items():
            da = basins[name]
            fill = np.nan if v.dtype == "f8" else None
            var = nc.createVariable(name, v.dtype, da.dims, zlib=True, fill_value=fill)
            var[:] = da.values
            var.setncatts(da.attrs)
    lines = describe(basins)
    for line in lines[:LOG_LINES]:
        log.info("%s", line)
    if len(lines) > LOG_LINES:
        log.info("… and %d more basins: variable basin_fraction", len(lines) - LOG_LINES)
    return basins
