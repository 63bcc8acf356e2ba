"""A point's time step and step counts: whole steps per drive period, at most ``dt`` and
resolving the stops' stiffness (numerics §8), for the kernels and the sweep's estimates."""

import math

import numpy as np

from kernels.containers import PARAM
from kernels.jit import njit


@njit(nogil=True, cache=True, inline="always")
def steps_per_period(omega, dt, samples_per_period, kappa, m, M, max_resolution):
    """A point's whole steps per drive period 2π/ω, a multiple of ``samples_per_period``,
    each at most ``dt`` and, with ``max_resolution`` > 0, small enough that
    Δt_p·√(κ(2/h + 1/m)) stays below it (numerics §8: under-resolved impacts are
    inaccurate). As a float; written once for both callers: :func:`point_time_step` in the
    kernels and, through ``.py_func`` on arrays in float64 (no overflow), the sweep's
    estimates (``sweep.spec.limits``)."""
    period = 2.0 * np.pi / omega
    limit = dt + 0.0 * omega
    if max_resolution > 0.0:
        limit = np.minimum(limit, max_resolution / np.sqrt(kappa * (2.0 * M + 1.0 / m)))
    per_sample = np.ceil(period / (limit * samples_per_period) * (1.0 - 1e-12))
    return samples_per_period * np.maximum(per_sample, 1.0)


@njit(nogil=True, cache=True)
def point_time_step(omega, dt, samples_per_period, kappa, m, M, max_resolution):
    """(Δt_p, steps per period) for one point: whole steps and samples in 2π/ω
    (:func:`steps_per_period`)."""
    steps = int(steps_per_period(omega, dt, samples_per_period, kappa, m, M, max_resolution))
    return 2.0 * math.pi / omega / steps, steps


@njit(nogil=True, cache=True)
def total_steps(points, dt, S, M, max_resolution, periods, divisor=1):
    """Steps each point needs (its Δt_p and whole periods), to group similar lanes."""
    out = np.empty(points.shape[0], dtype=np.int64)
    for p in range(points.shape[0]):
        _, steps = point_steps(points[p], dt, S, M, max_resolution, divisor)
        out[p] = periods * steps
    return out


@njit(nogil=True, cache=True)
def point_steps(point, dt, S, M, max_resolution, divisor=1):
    """(Δt_p, steps per period) of a sweep point (a row of ``containers.PARAM``); with
    ``divisor`` > 1, Δt_p/divisor and divisor × the steps (the refined run)."""
    dtp, steps = point_time_step(
        point[PARAM.omega], dt, S, point[PARAM.kappa], point[PARAM.m], M, max_resolution
    )
    if divisor == 1:
        return dtp, steps
    steps = steps * divisor
    return 2.0 * math.pi / point[PARAM.omega] / steps, steps
