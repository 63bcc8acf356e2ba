"""Floquet multipliers on the true period: Newton on the n-period stroboscopic map (numerics §9–11).

A point found periodic (period n) ended its window at drive phase 0 on, or very near, its
orbit. Its multipliers are those of the orbit itself: Newton on F(z) = Φⁿ(z) − z from that
state, Φ the orbit's map over n drive periods restarted at phase 0 (numerics §10, §13:
``period_map.OrbitMap``) and DΦⁿ that map's own derivative. The residual of the fixed
point is kept (``floquet_residual``). A settled point whose n-period fixed point is
unstable is not on it: its orbit has a longer period (a period-2n orbit split by less than
``period_tol``); then the 2n-period map is tried and, when its fixed point is stable, the
period corrected.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from kernels import PARAM, Numerics, reference_frequency, status
from sweep.periodic.period_map import OrbitMap

NEWTON_ITERATIONS = 8
# the relative residual (in the norm of ``scaled``) of a fixed point called converged
FLOQUET_TOL = 1e-10
# |μ| up to 1 + this is not unstable: a heavy slider's near-neutral mode reads 1.0000 (numerics §12)
NEUTRAL_MARGIN = 1e-3


class Orbit(NamedTuple):
    """A fixed point of the n-period map and its multipliers."""

    state: np.ndarray  # z = (u, v, a, x, ẋ, ẍ, fc) at drive phase 0
    residual: float  # |Φⁿ(z) − z| / |z| in the physical norm (``scaled``)
    multipliers: np.ndarray  # eigenvalues of DΦⁿ, by decreasing modulus
    period: int
    converged: bool


def scaled(z: np.ndarray, M: int, v_scale: float) -> np.ndarray:
    """The physical components of a state or a difference of states, as the Lyapunov norm
    weighs them (``kernels.step.tangent``): u, v·v_scale, x, ẋ·v_scale. a, ẍ and fc follow from
    them after one step (the HHT state's redundant parts, multipliers near 0)."""
    return np.concatenate((z[:M], v_scale * z[M : 2 * M], z[3 * M : 3 * M + 1],
                           v_scale * z[3 * M + 1 : 3 * M + 2]))  # fmt: skip


def fixed_point(row: np.ndarray, numerics: Numerics, steps: int, period: int,
                z0: np.ndarray) -> Orbit | None:  # fmt: skip
    """Newton on Φⁿ(z) − z from ``z0``: least-squares steps (the free slider's neutral
    direction makes DΦⁿ − I singular), halved while they do not lower the residual, with the
    Jacobian of ``z0`` (a chord method: a settled point starts within steady_tol of the
    orbit, and each Jacobian costs a run with the tangents), evaluated again at the fixed
    point if Newton moved it at all. None if a run fails."""
    M = numerics.M
    v_scale = 1.0 / reference_frequency(row[PARAM.a2])
    phi = OrbitMap(row, numerics, steps, period)
    eye = np.eye(z0.size)
    z = z0.copy()
    first = phi(z)
    end, J = first.end, first.jacobian
    if first.code in status.FATAL or not np.all(np.isfinite(J)):
        return None  # (LAPACK's least squares does not return on a non-finite matrix)

    def size(dz):
        return float(np.linalg.norm(scaled(dz, M, v_scale)))

    norm = max(size(z), 1e-300)
    res = size(end - z) / norm
    moved = 0.0
    for _ in range(NEWTON_ITERATIONS):
        if not np.isfinite(res) or res <= FLOQUET_TOL * 1e-2:
            break
        step = np.linalg.lstsq(J - eye, -(end - z), rcond=None)[0]
        for _ in range(6):
            trial = z + step
            t = phi(trial, jacobian_too=False)
            t_end = t.end
            t_res = size(t_end - trial) / norm if t.code not in status.FATAL else np.inf
            if t_res < res:
                break
            step = 0.5 * step
        else:
            break  # no step lowers the residual: as close as Newton gets
        z, end, res = trial, t_end, t_res
        moved += size(step) / norm
    # DΦⁿ taken even 4e-7 from an orbit near a graze moved its leading |μ| by 2 % (numerics §13)
    if moved > 0.0:
        again = phi(z)
        if again.code in status.FATAL:
            return None
        J = again.jacobian
        if not np.all(np.isfinite(J)):
            return None
    mu = np.linalg.eigvals(J)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    return Orbit(z, res, mu, period, bool(res <= FLOQUET_TOL))


def unstable(orbit: Orbit) -> bool:
    return bool(np.abs(orbit.multipliers[0]) > 1.0 + NEUTRAL_MARGIN)


def true_period_orbit(row: np.ndarray, numerics: Numerics, steps: int, period: int,
                      z0: np.ndarray, period_max: int) -> Orbit | None:  # fmt: skip
    """The orbit of a settled point found periodic with ``period`` n from its final state
    ``z0``: the n-period fixed point, or, when that one is unstable (the point cannot have
    settled on it), the 2n-period one if it is stable and 2n ≤ ``period_max``."""
    orbit = fixed_point(row, numerics, steps, period, z0)
    if orbit is None or not orbit.converged or not unstable(orbit) or 2 * period > period_max:
        return orbit
    double = fixed_point(row, numerics, steps, 2 * period, z0)
    if double is not None and double.converged and not unstable(double):
        return double
    return orbit
