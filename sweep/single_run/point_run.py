"""From a sweep point to its run: ``sweep.point("maps.nc", omega=61, m=0.1, ...)``.

A point of a sweep file is rerun with the sweep's own numerics: its time step
(``time_step``), its transient as it ran (``transient_periods_used``) and window, samples
every period/``samples_per_period``, and, in a continuation, the state it started from (the
final state of the point before it on its line, numerics §10). The Dataset holds the run's
time series (``sweep.simulate``) and the point's summaries under the file's names, which
the sweep's own kernel recomputes from the same start: equal to the file's, bit for bit.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from kernels import PARAM, Starts, status
from sweep import params
from sweep.engine import compute_points
from sweep.store import locate, open_sweep, point_start
from sweep.variables import (
    CORE,
    FORCE,
    MAP_COORDINATES,
    MAP_VARIABLES,
    declared,
    declared_attributes,
)

# the summaries a point's Dataset takes from the sweep's kernel (the final state comes
# from its run, which the tests check equal)
SUMMARIES = tuple(name for name in MAP_VARIABLES if not name.startswith("final_"))


def point(store: str | Path, direction: str | None = None, **at: float) -> xr.Dataset:
    """Rerun one point of the sweep file ``store``: the values of its axes in ``at``
    (an axis of one value may be left out) and, for a continuation, its ``direction``.

    Returns the run's Dataset (``sweep.simulate``: time series and final state) with the
    point's summaries as variables (``tip_amplitude``, ``period``, ``strobe_tip``, …),
    equal to the file's. Raises ValueError for a value off the grid (with the grid's
    values) and ``SimulationError`` for a point whose run fails (see its ``status``).
    """
    from sweep.single_run.simulation import simulate

    ds, spec = open_sweep(store)
    try:
        index = locate(spec, at, direction)
        flat = int(np.ravel_multi_index([index[d] for d in spec.exec_dims], spec.exec_shape))
        start = point_start(ds, spec, flat)
    finally:
        ds.close()
    nm = spec.numerics
    rows = spec.points(flat, flat + 1)
    starts = None
    if start is not None:
        beam = np.stack([start[name].values for name in CORE[:3]])[None]
        slider = np.array([[float(start[n]) for n in (*CORE[3:], FORCE)]])
        starts = Starts(np.zeros(1, dtype=np.int64), beam, slider)
    summaries = compute_points(spec, rows, None, starts)
    code = int(summaries["status"][0])
    values = {name: float(rows[0, PARAM._fields.index(name)]) for name in params.MODEL_NAMES}
    dt = float(summaries["time_step"][0])
    period = 2 * math.pi / values["omega"]
    steps = round(period / dt)
    S, R = nm.samples_per_period, nm.record_periods
    used = int(summaries["transient_periods_used"][0])
    run = simulate(
        **values,
        M=nm.M,
        T=(used + R) * steps * dt,
        dt=dt,
        alpha=nm.alpha,
        scheme=nm.scheme,
        forcing=nm.forcing,
        output_dt=(steps // S) * dt,
        initial_state=start,
    )
    for name in (n for n in SUMMARIES if n in summaries):
        v = MAP_VARIABLES[name]
        run[name] = xr.DataArray(summaries[name][0], dims=v.dims, attrs=declared_attributes(v))
    c = MAP_COORDINATES
    run = run.assign_coords(
        order=declared(c["order"], np.arange(run.sizes["order"]) / R),
        strobe=declared(c["strobe"], np.arange(-run.sizes["strobe"], 0)),
    )
    if "exponent" in run.dims:
        run = run.assign_coords(
            exponent=declared(c["exponent"], np.arange(1, run.sizes["exponent"] + 1))
        )
    run.attrs.update(
        source=str(store),
        spec_hash=spec.hash,
        window_start=used * steps * dt,
        transient_periods_used=used,
        point_status=status.MEANINGS.get(code, str(code)),
        started_from="its own initial state" if start is None else "the previous point's state",
    )
    if spec.continuation:
        run.attrs["direction"] = spec.directions[index["direction"]]
    return run
