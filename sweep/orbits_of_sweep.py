"""``sweep.find_orbits``: every settled periodic point of a sweep file Newton-corrected onto
its orbit (numerics §13), with all its multipliers: a file on the sweep's own grid.

Each point found periodic (period n ≥ 1, steady, status ok) starts Newton from its final
state, at its own step (``time_step``) and period; a point on an n-period orbit that repeats
after a divisor of n is given that period (``find_orbit``'s rule), one whose n-period orbit
is unstable is tried on 2n periods as ``floquet = true`` does (``sweep.floquet``). The others
are ``not_periodic``. The file holds, per point, ``orbit_status``, ``newton_residual``,
``period``, ``floquet_modulus(…, multiplier)``, ``floquet_argument``, ``stable`` and
``neutral_multipliers``.
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr

from kernels import PARAM, Numerics, status
from sweep import params
from sweep.attributes import with_attrs
from sweep.floquet import NEUTRAL_MARGIN
from sweep.io import check_writable, provenance, write_netcdf
from sweep.orbit import STABILITY_MARGIN, Setting, solve
from sweep.orbit_map import leading, multipliers
from sweep.orbit_newton import Problem, correct
from sweep.point import open_sweep
from sweep.state import CORE, FORCE

STATUS = {0: "converged", 1: "not_converged", 2: "run_failed", 3: "not_periodic"}


def check_workers(workers) -> int:
    """The threads of ``find_orbits`` and ``continue_orbits``: None (the CPUs) or ≥ 1."""
    if workers is None:
        return os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be None (the CPUs) or an integer >= 1, got {workers!r}")
    return workers


def in_threads(function, items: list, workers: int) -> list:
    """``function`` of each item, in order, on ``workers`` threads: the kernels (``nogil``)
    and LAPACK release the GIL, so orbits run side by side."""
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(function, items))


def find_orbits(
    store: str | Path, out: str | Path | None = None, workers: int | None = None
) -> xr.Dataset:
    """The orbits of every settled periodic point of the sweep file ``store`` (module
    docstring); written to ``out`` if given. About one tangent run of its n periods a
    point (0.03 s a period at M = 25), on ``workers`` threads (default: the CPUs; the
    kernels and LAPACK release the GIL)."""
    workers = check_workers(workers)
    target = check_writable(out, "out") if out is not None else None
    ds, spec = open_sweep(store)
    with ds:
        grid = ds[[*CORE, FORCE, "period", "status", "steady", "time_step"]].load()
    dims, shape = spec.dims, spec.shape
    M, D = spec.numerics["M"], 3 * spec.numerics["M"] + 4
    codes = np.full(shape, 3, dtype=np.int8)
    residual, periods = np.full(shape, np.nan), np.zeros(shape, dtype=np.int64)
    modulus, argument = np.full((*shape, D), np.nan), np.full((*shape, D), np.nan)
    stable, neutral = np.zeros(shape, dtype=np.int8), np.zeros(shape, dtype=np.int8)
    steps = np.full(shape, np.nan)
    jobs = _periodic_points(spec, grid)
    found = in_threads(lambda job: _orbit(*job[1:]), jobs, workers)
    for (index, *_), (n, sol, dt) in zip(jobs, found, strict=True):
        codes[index] = 0 if sol.converged else (2 if not math.isfinite(sol.residual) else 1)
        residual[index], periods[index], steps[index] = sol.residual, n, dt
        if sol.converged:
            mu, neutral[index] = _spectrum(sol, M)
            modulus[index], argument[index] = np.abs(mu), np.angle(mu)
            stable[index] = leading(mu, neutral[index]) <= 1 + STABILITY_MARGIN
    result = _dataset(spec, dims, codes, residual, periods, modulus, argument, stable, neutral)
    result["time_step"] = with_attrs(
        xr.DataArray(steps, dims=dims),
        "1",
        "time step of the orbit: the point's, or finer where the map jumps there",
    )
    result.attrs.update(source_sweep=str(store), sweep_spec=spec.to_json())
    if target is not None:
        write_netcdf(result, target)
    return result


def _periodic_points(spec, grid: xr.Dataset) -> list:
    """(index, row, numerics, Δt, period, z) of each settled periodic point, in grid order."""
    rows = spec.points(0, spec.n_points)
    jobs = []
    for flat in range(spec.n_points):
        where = {d: int(i[0]) for d, i in spec.indices(np.array([flat])).items()}
        point = grid.isel(where)
        period = int(point["period"])
        if period < 1 or int(point["status"]) in status.FATAL or int(point["steady"]) != 1:
            continue
        z = np.concatenate([np.ravel(point[name].values) for name in (*CORE, FORCE)])
        index = tuple(where[d] for d in spec.dims)
        jobs.append((index, rows[flat], spec.numerics, float(point["time_step"]), period, z))
    return jobs


def _orbit(row, nm: dict, dt: float, period: int, z: np.ndarray):
    """(n, solution, Δt): the point's n-period orbit (``orbit.solve``: at the point's step,
    or finer where Newton stalls on a jump of the discrete map), or its 2n-period one where
    that one is the stable orbit the point settled on (``floquet.true_period_orbit``'s
    rule)."""
    omega = row[PARAM.omega]
    steps = round(2 * math.pi / omega / dt)
    disc = Numerics(
        nm["M"],
        2 * math.pi / omega / steps,
        nm["alpha"],
        params.SCHEMES[nm["scheme"]],
        params.FORCINGS[nm["forcing"]],
    )
    s = Setting(row, dict(zip(PARAM._fields, row, strict=True)), nm, disc, steps)
    n, sol, s = solve(s, z, period, period)
    if sol.converged and 2 * period <= nm["period_max"]:
        if leading(*_spectrum(sol, nm["M"])) > 1 + NEUTRAL_MARGIN:
            double = correct(Problem(row, None, s.discretisation, s.steps, 2 * period), z)
            if double.converged and leading(*_spectrum(double, nm["M"])) <= 1 + NEUTRAL_MARGIN:
                return 2 * period, double, s.discretisation.dt
    return period, sol, s.discretisation.dt


def _spectrum(sol, M: int) -> tuple:
    return multipliers(sol.evaluation.jacobian, M, sol.evaluation.coupled)


def _dataset(spec, dims, codes, residual, periods, modulus, argument, stable, neutral):
    coords = {name: spec.axes[name] for name in spec.axes}
    if spec.continuation:
        coords["direction"] = list(spec.directions)
    ds = xr.Dataset(
        coords=coords,
        attrs={**provenance(), "title": "orbits of a sweep's periodic points (sweep.find_orbits)"},
    )
    for name in spec.axes:
        ds[name].attrs.update(units="1", long_name=params.MODEL[name].long_name)
    status_var = xr.DataArray(codes, dims=dims)
    status_var.attrs.update(
        long_name="whether Newton found the point's orbit",
        flag_values=np.array(list(STATUS), dtype=np.int8),
        flag_meanings=" ".join(STATUS.values()),
    )
    ds["orbit_status"] = status_var
    ds["newton_residual"] = with_attrs(
        xr.DataArray(residual, dims=dims),
        "1",
        "relative residual |W(Phi^n(z) - z)|/|W z| of the orbit",
    )
    ds["period"] = with_attrs(
        xr.DataArray(periods, dims=dims),
        "1",
        "period of the orbit in drive periods (0: none found)",
    )
    many = (*dims, "multiplier")
    ds["floquet_modulus"] = with_attrs(
        xr.DataArray(modulus, dims=many),
        "1",
        "Floquet multiplier modulus, by decreasing modulus (a neutral pair first)",
    )
    ds["floquet_argument"] = with_attrs(
        xr.DataArray(argument, dims=many), "rad", "Floquet multiplier argument"
    )
    ds["stable"] = with_attrs(
        xr.DataArray(stable, dims=dims),
        "1",
        "1: every multiplier but the neutral ones within the unit circle",
    )
    ds["neutral_multipliers"] = with_attrs(
        xr.DataArray(neutral, dims=dims),
        "1",
        "multipliers 1 of the free slider's family, set apart",
    )
    return ds
