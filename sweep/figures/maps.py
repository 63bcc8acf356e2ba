"""Pictures of a sweep's maps (a Dataset written by ``sweep.run``).

Each function takes the Dataset, an optional selection ``sel`` ({axis: value}, values on
the grid; ``direction``: "up" or "down") and an optional output path; it returns the
Figure. Panels are drawn for every combination of the grid's dims (``grid_axes``: ω, m,
κ, d, any other axes, ``direction``) left over after the selection and the plot's own axes.

Every map draws a point whose ``status`` is not ok hatched and never in a colour or at a
value a valid point could have, and says in its title how many it hatched and why (their
status meanings): 114 of the default sweep's 564 points (all at κ = 1e4) went deeper into a
stop than its gap.

The maps live in modules named for what they own: ``common`` (grid dims, selection,
axes, panels, figures, the hatching of points not ok and the title's notes), ``grid_maps``
(the maps over ω against a second axis), ``floquet_map``, ``spectral``,
``curves`` (orbit diagram, response curves) and ``basins`` (basin and impact
maps). This module is their face: callers import every map, ``PLOTS``, ``unavailable``
and ``default_figures`` from here.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import xarray as xr

from sweep.analysis import INITIAL_STATE_AXES
from sweep.figures.basins import basin_map, impact_map
from sweep.figures.common import (
    BELOW,
    CENTRED_CMAP,
    GRID_AXES,
    HATCH,
    HATCH_COLOUR,
    MAX_PANELS,
    REGIME_COLOURS,
    REGIME_MARKERS,
    SYMBOLS,
    TITLE_CHARACTERS_PER_INCH,
    _save,
    _second_axis,
    axis_layout,
    edges,
    grid_dims,
    is_log_axis,
    not_ok,
    select,
    status_note,
    title_of,
)
from sweep.figures.curves import ORBIT_SIZES, RUG_STEP, orbit_diagram, response_curves
from sweep.figures.floquet_map import ARGUMENT_TICKS, floquet_map
from sweep.figures.grid_maps import (
    impacts_map,
    lyapunov_map,
    noise_map,
    period_map,
    regime_map,
    resonance_map,
    status_map,
)
from sweep.figures.spectral import MaxPooledImage, max_pool, spectral_map

__all__ = [
    "ARGUMENT_TICKS",
    "BELOW",
    "CENTRED_CMAP",
    "GRID_AXES",
    "HATCH",
    "HATCH_COLOUR",
    "MAX_PANELS",
    "ORBIT_SIZES",
    "PLOTS",
    "REGIME_COLOURS",
    "REGIME_MARKERS",
    "RUG_STEP",
    "SYMBOLS",
    "TITLE_CHARACTERS_PER_INCH",
    "MaxPooledImage",
    "_save",  # the tests save a figure with it
    "axis_layout",
    "basin_map",
    "default_figures",
    "edges",
    "floquet_map",
    "grid_dims",
    "impact_map",
    "impacts_map",
    "is_log_axis",
    "lyapunov_map",
    "max_pool",
    "noise_map",
    "not_ok",
    "orbit_diagram",
    "period_map",
    "regime_map",
    "resonance_map",
    "response_curves",
    "select",
    "spectral_map",
    "status_map",
    "status_note",
    "title_of",
    "unavailable",
]

PLOTS = {
    "resonance": resonance_map,
    "spectral": spectral_map,
    "orbit": orbit_diagram,
    "period": period_map,
    "noise": noise_map,
    "lyapunov": lyapunov_map,
    "regime": regime_map,
    "floquet": floquet_map,
    "impacts": impacts_map,
    "status": status_map,
    "response": response_curves,
    "basin": basin_map,
}


def unavailable(ds: xr.Dataset, kind: str) -> str | None:
    """Why the sweep file ``ds`` has no ``kind`` map (None if it has): the command line's
    default, every map, skips these with a note instead of stopping at the first (a sweep
    without Floquet multipliers exited 2 after drawing seven maps)."""
    if kind == "floquet" and "floquet_modulus" not in ds:
        return "it ran with floquet = false"
    if kind in ("regime", "lyapunov") and "regime" not in ds:
        return "it has no regime variable"
    if kind == "basin":
        found = [a for a in grid_dims(ds) if a in INITIAL_STATE_AXES and ds.sizes[a] > 1]
        if len(found) < 2:
            return f"it has {len(found)} of the two initial-state axes a basin map needs"
    return None


def default_figures(
    ds: xr.Dataset,
    store: str | Path,
    kinds=("resonance", "spectral"),
    out_dir: str | Path | None = None,
    fmt: str = "png",
    sel=None,
) -> list[Path]:
    """Write the named figures as ``<store stem>_<kind>.<fmt>`` next to the store."""
    store = Path(store)
    out_dir = Path(out_dir) if out_dir is not None else store.parent
    written = []
    if "regime" in ds and "regime" not in kinds:
        kinds = (*kinds, "regime")  # what each point is, beside the resonance and spectral maps
    if "lyapunov" in ds and "regime" in ds and "lyapunov" not in kinds:
        kinds = (*kinds, "lyapunov")
    if "direction" in ds.dims and "response" not in kinds:
        kinds = (*kinds, "response")  # a continuation: its up/down curves
    for kind in kinds:
        if kind not in PLOTS:
            raise ValueError(f"unknown plot {kind!r}; allowed: {sorted(PLOTS)}")
        path = out_dir / f"{store.stem}_{kind}.{fmt}"
        sub = select(ds, sel)
        if kind in ("spectral", "orbit"):  # one panel per m, the rest at one value
            sub = _first_values(sub, keep=("omega", "m"))
        elif len(list(_combinations(sub))) > MAX_PANELS:  # the rest at one value
            sub = _first_values(sub, keep=("omega", "m", "kappa", "d", "direction"))
        PLOTS[kind](sub, path=path)
        written.append(path)
    return written


def _first_values(ds: xr.Dataset, keep: tuple[str, ...]) -> xr.Dataset:
    """Keep the panel count readable: the first value of the other axes, the last of κ."""
    for a in grid_dims(ds):
        if a not in keep and ds.sizes[a] > 1:
            ds = ds.isel({a: [-1 if a == "kappa" else 0]})
    return ds


def _combinations(ds: xr.Dataset):
    """The panels a map of ω against its second axis would draw."""
    dims = [a for a in grid_dims(ds) if a not in ("omega", _second_axis(ds, None))]
    return itertools.product(*(range(ds.sizes[a]) for a in dims))
