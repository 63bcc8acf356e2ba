"""``sweep.continue_orbit``: a branch of periodic orbits along a model parameter, through
its folds, with its bifurcations located (``sweep.orbits.continuation``, numerics §13), and the
switch
onto the period-2n branch at a period doubling; as a Dataset on a ``point`` dimension in
continuation order, written as netCDF with the same CF care as the sweep's files.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from sweep import params
from sweep.orbits import continuation as branch
from sweep.orbits.of_sweep import check_workers, in_threads
from sweep.orbits.orbit import (
    STABILITY_MARGIN,
    Setting,
    first_orbit,
    orbit_dataset,
    setting,
)
from sweep.periodic import Arclength, Problem, correct
from sweep.single_run import node_coordinate
from sweep.spec import numerics_given
from sweep.store import check_writable, write_netcdf
from sweep.variables import (
    BRANCH_FROM_ORBIT,
    BRANCH_VARIABLES,
    ORBIT_STATE,
    declared,
    declared_attributes,
    parameter,
)

# the parameters a branch can follow (the initial-condition ones define no orbit)
AXES = ("omega", "E", "m", "kappa", "d", "g1", "g2", "a2", *params.RAIL)
FIRST_STEP, SMALLEST_STEP, LARGEST_STEP = 0.02, 1e-4, 0.1  # of the scaled arclength
MAX_POINTS = 400
# how far off the doubled orbit (relative to its size, along the eigenvector of μ = −1) a
# switched branch's first point is sought, the nearer tried where Newton fails from the
# farther: an impacting orbit's map can leave its linear regime within a few 1e-3 (at the
# cascade's second doubling 1e-2 off gives a residual of 0.09, 1e-3 off 2e-4, 1e-4 off
# 1e-5), while too near the pitchfork the new branch's tangent has no clear side in λ (at the
# cascade's first doubling, 1e-3 off, its first two points read as a fold)
SWITCH_OFFSETS = (1e-2, 1e-3, 1e-4)


def continue_orbit(
    start: dict,
    axis: str,
    stop: float,
    period: int | None = None,
    numerics: dict | None = None,
    initial_state: xr.Dataset | None = None,
    store: str | Path | None = None,
    max_points: int = MAX_POINTS,
    from_bifurcation: xr.Dataset | None = None,
    point: int | None = None,
) -> xr.Dataset:
    """The branch of periodic orbits from the point ``start`` (model parameters over the
    defaults) along ``axis`` (``AXES``) to ``stop``, by pseudo-arclength continuation with
    an adaptive step (``sweep.orbits.continuation``): through folds, stable and unstable parts
    alike,
    until λ leaves [start, stop] (the point at the bound is added) or ``max_points``. The
    first orbit is ``find_orbit``'s (``period``, ``initial_state``, ``numerics`` as there).
    With ``from_bifurcation`` (a Dataset this function returned) and ``point`` (the index of
    one of its period-doubling points), the branch is the period-2n one born there,
    continued towards ``stop``. Returns (and writes to ``store`` if given) a Dataset on
    ``point``: the axis parameter, ``tip_amplitude``, ``stable``, ``floquet_modulus(point,
    multiplier)``, ``floquet_argument``, ``newton_residual``, ``impacts_per_period``,
    ``stop_excursion``, ``neutral_multipliers``, ``bifurcation`` (none, fold,
    period_doubling, neimark_sacker, grazing, branch_point; located points are inserted)
    and the state ``orbit_u(point, node)``, …; ``termination`` says why it ended."""
    axis, stop, max_points = _check_branch(axis, stop, max_points)
    target = Path(store) if store is not None else None
    if target is not None:
        check_writable(target, "store")
    if from_bifurcation is not None:
        problem, first, bounds = _switched(from_bifurcation, point, axis, stop, numerics)
    else:
        problem, first, bounds = _first(start, axis, stop, period, numerics, initial_state)
    h = FIRST_STEP
    traced = branch.trace(problem, first, bounds, max_points, h, SMALLEST_STEP, LARGEST_STEP)
    ds = branch_dataset(problem, traced, bounds)
    if target is not None:
        write_netcdf(ds, target)
    return ds


def _check_branch(axis, stop, max_points):
    if axis not in AXES:
        raise ValueError(
            f"axis must be one of {list(AXES)} (a model parameter an orbit "
            f"depends on), got {axis!r}"
        )
    stop = params.check_real(axis, stop)
    if (
        isinstance(max_points, bool)
        or not isinstance(max_points, (int, np.integer))
        or not 2 <= max_points <= 100_000
    ):
        raise ValueError(f"max_points must be an integer from 2 to 100000, got {max_points!r}")
    return axis, stop, int(max_points)


def _first(start, axis, stop, period, numerics, initial_state):
    """The branch's problem, first point and λ range from a point's orbit."""
    if not isinstance(start, dict):
        raise ValueError(f"start must be a mapping of model parameter names, got {start!r}")
    lam0 = params.check_real(axis, start.get(axis, params.MODEL_DEFAULTS[axis]))
    if lam0 == stop:
        raise ValueError(f"stop must differ from the start's {axis} = {lam0!r}, got {stop!r}")
    n, sol, s = first_orbit(
        setting(start, numerics, axis_values=(axis, [stop])), period, initial_state
    )
    if not sol.converged:
        raise ValueError(
            f"no periodic orbit found at the start ({axis} = {lam0!r}): Newton's residual "
            f"{sol.residual:.3g} after {sol.iterations} steps (period {n}); give period= or "
            "initial_state= (a state on the orbit), or start where the motion settles"
        )
    # λ's scale in the arclength: the way to stop, but no more than ten times the start's
    # own size (a stop of 1e300 would make the first step leave every orbit behind)
    scale = abs(stop - lam0) if lam0 == 0.0 else min(abs(stop - lam0), 10.0 * abs(lam0))
    problem = branch_problem(s, axis, n, scale)
    bounds = (min(lam0, stop), max(lam0, stop))
    return (
        problem,
        branch.start(problem, sol._replace(lam=lam0), math.copysign(1.0, stop - lam0)),
        bounds,
    )


def branch_problem(s: Setting, axis: str, n: int, scale: float) -> Problem:
    """The branch's ``Problem`` along ``axis`` from the checked setting ``s``, with the
    model and numerics its Dataset is written with."""
    p = Problem(s.row, axis, s.discretisation, s.steps, n, scale)
    p.model, p.sweep_numerics = s.model, s.numerics
    return p


def _switched(ds: xr.Dataset, point, axis: str, stop: float, numerics):
    """The period-2n branch born at ``ds``'s period-doubling point ``point``: its first
    point a small step along the eigenvector of μ = −1 off the doubled orbit, on the
    hyperplane normal to it (the new branch is tangent to it there, the old one is not)."""
    if not isinstance(ds, xr.Dataset) or "bifurcation" not in ds or ds.attrs.get("axis") != axis:
        raise ValueError(
            "from_bifurcation must be a Dataset continue_orbit returned, along "
            f"the same axis {axis!r}"
        )
    flags = ds["bifurcation"].values
    doubling = [int(i) for i in np.nonzero(flags == branch.FLAG["period_doubling"])[0]]
    if isinstance(point, bool) or not isinstance(point, (int, np.integer)) or point not in doubling:
        raise ValueError(
            "point must be the index of a period-doubling point of from_bifurcation (those: "
            f"{doubling}), got {point!r}"
        )
    model = params.model_of_attrs(ds.attrs)
    lam = float(ds[axis].values[point])
    model[axis] = lam
    s = setting(model, {**_numerics_of(ds), **numerics_given(numerics)}, axis_values=(axis, [stop]))
    n = int(ds.attrs["period"])
    z = np.concatenate([np.ravel(ds[name].values[point]) for name in ORBIT_STATE])
    # the doubled orbit again, at the switch's own numerics (``numerics`` over the file's)
    at = correct(Problem(s.row, None, s.discretisation, s.steps, n), z)
    if not at.converged:
        raise ValueError(
            f"the period-{n} orbit at the doubling ({axis} = {lam!r}) could not be corrected "
            f"at {s.steps} steps a period: Newton's residual {at.residual:.3g}"
        )
    mu, vectors = np.linalg.eig(at.evaluation.jacobian)
    v = np.real(vectors[:, int(np.argmin(np.abs(mu + 1.0)))])
    # λ scaled as on the parent branch at least: a short way to stop would make the
    # arclength's steps in λ as short, and the new branch's first points crawl
    lo, hi = float(ds.attrs["range_low"]), float(ds.attrs["range_high"])
    problem = branch_problem(s, axis, 2 * n, max(abs(stop - lam), hi - lo))
    t = np.concatenate((problem.weights * v, [0.0]))
    t /= np.linalg.norm(t * problem.mask)
    size = max(problem.size(at.z * problem.mask[:-1]), 1e-6)
    for offset in SWITCH_OFFSETS:
        arc = Arclength(t, at.z + offset * size * t[:-1] / problem.weights, lam)
        off = correct(problem, arc.z, arc)
        if off.converged:
            break
    else:
        raise ValueError(
            f"the period-{2 * n} branch could not be entered at {axis} = {lam!r}: Newton's "
            f"residual {off.residual:.3g} at {SWITCH_OFFSETS[-1]:g} of the orbit's size off it"
        )
    # towards stop the branch ends there; the other way (a subcritical doubling) at the end
    # of the parent branch's range
    bounds = (stop, max(hi, lam)) if stop < lam else (min(lo, lam), stop)
    return problem, branch.read(problem, off, t), bounds


def _numerics_of(ds: xr.Dataset) -> dict:
    names = ("dt", "M", "alpha", "samples_per_period", "max_contact_resolution")
    return {name: ds.attrs[name] for name in names if name in ds.attrs}


def branch_dataset(problem: Problem, traced: branch.Branch, bounds: tuple) -> xr.Dataset:
    """The branch as a Dataset on ``point`` (``continue_orbit``)."""
    pts = traced.points
    M = problem.numerics.M
    ds = xr.Dataset()
    lam = np.array([p.solution.lam for p in pts])
    ds[problem.axis] = declared(parameter(problem.axis, ("point",)), lam)
    per = [
        orbit_dataset(
            _setting_at(problem, p.solution.lam), problem.period, p.solution, (p.mu, p.neutral)
        )
        for p in pts
    ]
    for name in BRANCH_FROM_ORBIT:  # each orbit's variable along point, as declared there
        ds[name] = xr.concat([d[name] for d in per], dim="point")
        ds[name].attrs = declared_attributes(BRANCH_VARIABLES[name])
    ds["bifurcation"] = declared(BRANCH_VARIABLES["bifurcation"], [p.bifurcation for p in pts])
    ds["node"] = node_coordinate(M)
    ds.attrs.update(per[0].attrs)
    nm = problem.sweep_numerics
    ds.attrs.update(
        title=f"branch of period-{problem.period} orbits along {problem.axis} "
        "(sweep.continue_orbit)",
        axis=problem.axis,
        period=problem.period,
        termination=traced.termination,
        hops=np.array(traced.hops, dtype=float),
        range_low=bounds[0],
        range_high=bounds[1],
        stability_margin=STABILITY_MARGIN,
        **{
            name: getattr(nm, name)
            for name in ("dt", "samples_per_period", "max_contact_resolution")
        },
    )
    ds.attrs[problem.axis] = float(lam[0])
    return ds


def _setting_at(problem: Problem, lam: float) -> Setting:
    here = problem.at(lam)
    model = {**problem.model, problem.axis: lam}
    return Setting(here.row, model, problem.sweep_numerics, here.phi().numerics, problem.steps)


def continue_orbits(
    starts: list, axis: str, stop: float, workers: int | None = None, **options
) -> list:
    """Several branches at once: ``continue_orbit(start, axis, stop, **options)`` for each
    start of ``starts``, on ``workers`` threads (default: the CPUs; the kernels and LAPACK
    release the GIL, so two branches take the time of one on two cores). Returns the
    Datasets in the order of ``starts``; the first error raised is raised (naming nothing
    else computed: each start is checked before any runs)."""
    if not isinstance(starts, (list, tuple)) or not starts:
        raise ValueError(
            f"starts must be a non-empty list of model parameter mappings, got {starts!r}"
        )
    workers = check_workers(workers)
    if "store" in options:
        raise ValueError("continue_orbits returns the branches; write each with its own store")
    _check_branch(axis, stop, options.get("max_points", MAX_POINTS))
    for start in starts:
        if not isinstance(start, dict):
            raise ValueError(
                f"each start must be a mapping of model parameter names, got {start!r}"
            )
    return in_threads(lambda s: continue_orbit(s, axis, stop, **options), starts, workers)
