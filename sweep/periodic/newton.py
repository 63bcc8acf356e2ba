"""Newton on the periodic-orbit equations (numerics §13): F(z, λ) = Φⁿ(z; λ) − z = 0 at a
fixed parameter (``sweep.find_orbit``), or with λ free and one more equation, the
pseudo-arclength condition of a branch (``sweep.continue_orbit``).

Unknowns and equations are scaled by one weight vector per problem (``Problem.weights``):
u, x by 1, v, ẋ by 1/ω_ref, a, ẍ by 1/ω_ref², fc by 1/(m ω_ref²) (ω_ref = the beam's first
frequency, the Lyapunov norm's), λ by the branch's range, so that a least-squares step, a
residual and an arclength weigh displacement, velocity and parameter alike. An orbit that
touches no stop is one of a family (the free slider rests anywhere, numerics §13): the
slider's position is then pinned where it is, one more equation, so that Newton and the
branch's tangent stay determined. Each iteration is one run of Φⁿ without tangents (the
trial step, halved while it does not lower the residual) and, unless the step lowered the
residual tenfold (a chord step), one with its tangent vectors, DΦⁿ the discrete map's own
derivative (numerics §13, ``period_map.OrbitMap``); ∂Φⁿ/∂λ is a forward difference (one
run without them).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from kernels import PARAM, Numerics, reference_frequency, status
from sweep.periodic.period_map import Evaluation, OrbitMap

NEWTON_TOL = 1e-10  # |W(Φⁿ(z) − z)| / |W z| of a converged orbit
MAX_ITERATIONS = 10
HALVINGS = 8
# a step that lowers the residual by less than this factor takes DΦⁿ afresh
STALLED = 0.5
# Newton with the map's own derivative that has not lowered the residual by PROGRESS after
# PATIENCE steps is not near an orbit (from a settled start it converges in 1 to 3): it stops
PATIENCE, PROGRESS = 5, 0.1
# a step that lowered the residual by this factor or more keeps DΦⁿ for the next (a chord
# step): near the orbit it converges as fast, one tangent run fewer. The converged orbit's
# multipliers come from DΦⁿ taken at the orbit itself: 1e-7 away, near a graze, they can be
# off by per cent (numerics §13)
CHORD = 0.1
# an orbit of n periods that repeats within this (relative) after d | n periods has period d
REPEAT_TOL = 1e-7
# ∂Φⁿ/∂λ by a forward difference of this much of max(|λ|, the branch's range)
DIFFERENCE = 1e-7


class Problem:
    """One point's orbit problem: its parameter row, the axis λ (``None``: fixed), the
    discretisation, the steps per drive period (fixed along a branch) and the period n."""

    def __init__(
        self,
        row: np.ndarray,
        axis: str | None,
        numerics: Numerics,
        steps: int,
        period: int,
        scale: float = 1.0,
    ):
        self.row, self.axis, self.numerics = np.array(row, dtype=float), axis, numerics
        self.steps, self.period, self.scale = int(steps), int(period), float(scale)
        M = numerics.M
        w = 1.0 / reference_frequency(self.row[PARAM.a2])
        self.weights = np.concatenate(
            (
                np.ones(M),
                np.full(M, w),
                np.full(M, w * w),
                [1.0, w, w * w, w * w / self.row[PARAM.m]],
            )
        )
        self.x_index = 3 * M
        # the map's own derivative (numerics §13): elastic stops and no rail friction; a
        # damped stop's force jumps at onset and a sticking slider is a mode of its own
        # (numerics §14), where the split step's tangent is the flow's
        self.exact = bool(self.row[PARAM.c_s] == 0.0 and self.row[PARAM.F_r] == 0.0)
        # the branch's metric: u, v, x, ẋ and λ; the accelerations and the force follow
        # from them after one step (where the flow's tangent is taken they have only O(1)
        # after an event, and a tangent normed with them jitters by several per cent)
        self.mask = np.concatenate((np.ones(2 * M), np.zeros(M), [1.0, 1.0, 0.0, 0.0, 1.0]))

    def value(self) -> float:
        return float(self.row[getattr(PARAM, self.axis)]) if self.axis else math.nan

    def at(self, lam: float) -> Problem:
        """The same problem with λ = ``lam``."""
        other = self._copy()
        other.row = self.row.copy()
        other.row[getattr(PARAM, self.axis)] = lam
        return other

    def with_period(self, period: int) -> Problem:
        """The same problem on the ``period``-period map."""
        other = self._copy()
        other.period = int(period)
        return other

    def _copy(self) -> Problem:
        other = Problem.__new__(Problem)
        other.__dict__.update(self.__dict__)
        return other

    def phi(self) -> OrbitMap:
        omega = self.row[PARAM.omega]
        numerics = self.numerics._replace(dt=2.0 * math.pi / omega / self.steps)
        return OrbitMap(self.row, numerics, self.steps, self.period)

    def size(self, dz: np.ndarray) -> float:
        return float(np.linalg.norm(self.weights * dz))


class Solution(NamedTuple):
    """A corrected orbit: its state, parameter, the run of Φⁿ there (with DΦⁿ and every
    step's samples), and how Newton got there."""

    z: np.ndarray
    lam: float
    evaluation: Evaluation
    dphi: np.ndarray | None  # ∂Φⁿ/∂λ (λ free), unscaled
    residual: float
    iterations: int
    converged: bool


class Arclength(NamedTuple):
    """The branch's extra equation: t · (y − y_pred) = 0 in the scaled (z, λ) space."""

    tangent: np.ndarray  # (3M + 5,), unit, scaled
    z: np.ndarray  # the predicted point
    lam: float


def repeats(problem: Problem, z: np.ndarray) -> bool:
    """True if Φⁿ(z) = z within REPEAT_TOL (a run without tangents): z, an orbit of a
    multiple of n periods, has period n (or a divisor of it)."""
    end = problem.phi()(z, jacobian_too=False).end
    return problem.size(end - z) <= REPEAT_TOL * problem.size(z)


def relative(problem: Problem, z: np.ndarray, end: np.ndarray) -> float:
    return problem.size(end - z) / max(problem.size(z), 1e-300)


def correct(
    problem: Problem, z0: np.ndarray, arc: Arclength | None = None, near: Solution | None = None
) -> Solution:
    """Newton from ``z0`` at the problem's λ (``arc`` None) or from the predicted point with λ
    free on the hyperplane ``arc``. The Jacobian is DΦⁿ of a tangent run at ``z0``, or that
    of ``near`` (a corrected orbit close by: the branch's previous point) for the first step.

    With elastic stops and no friction (``Problem.exact``) DΦⁿ is the discrete map's own
    derivative (numerics §13): an accepted step that lowered the residual less than CHORD
    takes it afresh at the new point (Newton, quadratic), one that lowered it more keeps it
    (a chord step, as fast this close to the orbit), but for ``near``'s, another λ's.
    Elsewhere the split step's tangent is the flow's (numerics §11), whose acceleration
    components differ from the map's derivative by O(1) after an event: there Broyden's
    rank-one updates learn that difference after each step (a run without tangents each),
    and a step that does not halve the residual takes DΦⁿ afresh. A step is halved while it
    does not lower the residual (each trial a run without tangents). The converged orbit
    gets one tangent run, for its multipliers and tangent (none with the map's own
    derivative taken at that very state: a run without tangents).
    Not converged: the best iterate, ``converged`` False (a run that failed: residual inf)."""
    z, lam = np.array(z0, dtype=float), problem.value() if arc is None else arc.lam
    pin = z[problem.x_index]
    if near is None:
        first = _at(problem, lam, arc).phi()(z, jacobian_too=True)
        J, dphi = first.jacobian, parameter_derivative(problem, z, lam, first.end) if arc else None
        taken = (z.copy(), lam)  # where J was taken
    else:
        first, J, dphi = None, near.evaluation.jacobian, near.dphi
        taken = None  # another λ's
    pinned = not (first if first is not None else near.evaluation).coupled
    A = _matrix(problem, J, dphi, arc, pinned)
    G = _residual(problem, z, lam, arc, pin, pinned, first)
    iterations = 0
    start = _merit(problem, G)
    while iterations < MAX_ITERATIONS and _size(problem, G, z) > NEWTON_TOL:
        if problem.exact and iterations >= PATIENCE and _merit(problem, G) > PROGRESS * start:
            break  # far from any orbit (a chaotic point's state): not converging
        if not np.all(np.isfinite(A)):
            break  # a tangent run that left float64: no step (LAPACK would not return)
        d = np.linalg.lstsq(A, -G, rcond=None)[0]
        for _ in range(HALVINGS):
            trial_z, trial_lam = _moved(problem, z, lam, d, arc)
            trial = _residual(problem, trial_z, trial_lam, arc, pin, pinned)
            if _merit(problem, trial) < _merit(problem, G):
                break
            d = 0.5 * d
        else:
            break  # no step lowers the residual: as close as Newton gets
        iterations += 1
        if problem.exact or _merit(problem, trial) > STALLED * _merit(problem, G):
            # the map's own derivative afresh (or Broyden's matrix has drifted)
            lowered = _merit(problem, trial) <= CHORD * _merit(problem, G)
            z, lam, G = trial_z, trial_lam, trial
            if _size(problem, G, z) <= NEWTON_TOL:
                break
            if problem.exact and lowered and taken is not None:
                continue  # the last DΦⁿ (taken at this λ) serves again: a chord step
            here = _at(problem, lam, arc).phi()(z, jacobian_too=True)
            J, taken = here.jacobian, (z.copy(), lam)
            dphi = parameter_derivative(problem, z, lam, here.end) if arc else None
            A = _matrix(problem, J, dphi, arc, pinned)
            G = _residual(problem, z, lam, arc, pin, pinned, here)
            continue
        n = z.size  # Broyden's update of the map's rows (the others are exact)
        A[:n] += np.outer(trial[:n] - G[:n] - A[:n] @ d, d) / float(d @ d)
        z, lam, G = trial_z, trial_lam, trial
    return _finish(problem, z, lam, arc, iterations, J, taken)


def _finish(problem, z, lam, arc, iterations, J, taken) -> Solution:
    """The solution at Newton's last iterate: one run with every step's samples and DΦⁿ
    (``J`` itself if it was ``taken`` at z, the map's own derivative)."""
    here = _at(problem, lam, arc)
    # the converged orbit's DΦⁿ: that of the last tangent run if it was taken at this state
    reuse = problem.exact and _close(problem, z, lam, taken)
    ev = here.phi()(z, jacobian_too=not reuse, every=1)
    if reuse:
        ev = ev._replace(jacobian=J)
    # a run stopped by a non-finite state is no orbit, whatever its last good state's residual
    # (nor one whose DΦⁿ left float64: its multipliers and tangent would be garbage, and
    # LAPACK's least squares does not return on a non-finite matrix)
    finite = (
        ev.code not in status.FATAL
        and bool(np.all(np.isfinite(ev.end)))
        and bool(np.all(np.isfinite(ev.jacobian)))
    )
    res = relative(here, z, ev.end) if finite else math.inf
    dphi = (
        parameter_derivative(here, z, lam, ev.end)
        if arc is not None and math.isfinite(res)
        else None
    )
    return Solution(z, lam, ev, dphi, res, iterations, res <= NEWTON_TOL)


def _close(problem: Problem, z: np.ndarray, lam: float, taken) -> bool:
    """True if DΦⁿ was ``taken`` at (z, λ) itself (no step since)."""
    if taken is None or taken[1] != lam and not (math.isnan(lam) and math.isnan(taken[1])):
        return False
    return bool(np.array_equal(taken[0], z))


def _at(problem: Problem, lam: float, arc: Arclength | None) -> Problem:
    return problem if arc is None else problem.at(lam)


def parameter_derivative(
    problem: Problem, z: np.ndarray, lam: float, end: np.ndarray
) -> np.ndarray:
    delta = DIFFERENCE * max(abs(lam), problem.scale)
    moved = problem.at(lam + delta).phi()(z, jacobian_too=False)
    return (moved.end - end) / delta


def _matrix(problem, J, dphi, arc, pinned):
    """The scaled system's matrix: rows W(Φⁿ − z), [arclength], [pin]; columns ζ, [λ]."""
    W = problem.weights
    n = W.size
    A = (W[:, None] * (J - np.eye(n))) / W[None, :]
    if arc is not None:
        row = (arc.tangent * problem.mask)[None, :]
        A = np.vstack((np.hstack((A, (W * dphi * problem.scale)[:, None])), row))
    if pinned:
        row = np.zeros(A.shape[1])
        row[problem.x_index] = 1.0
        A = np.vstack((A, row[None, :]))
    return A


def _residual(problem, z, lam, arc, pin, pinned, ev=None):
    """The scaled residual of every equation at (z, λ) (a run without tangents unless
    ``ev`` is the run there); inf where the run fails."""
    if ev is None:
        ev = _at(problem, lam, arc).phi()(z, jacobian_too=False)
    if ev.code in status.FATAL:
        return np.full(z.size + (arc is not None) + pinned, np.inf)
    parts = [problem.weights * (ev.end - z)]
    if arc is not None:
        y = np.concatenate((problem.weights * (z - arc.z), [(lam - arc.lam) / problem.scale]))
        parts.append([float((arc.tangent * problem.mask) @ y)])
    if pinned:
        parts.append([z[problem.x_index] - pin])
    out = np.concatenate(parts)
    return out if np.all(np.isfinite(out)) else np.full(out.size, np.inf)


def _merit(problem, G):
    """The residual a step must lower: every row with the map's own derivative; with the
    flow's, the map's rows in the branch's metric (u, v, x, ẋ: the rows of the accelerations
    and the force, where that tangent is off by O(1) after an event, would make a Newton step
    look uphill), the others whole."""
    if problem.exact:
        return float(np.linalg.norm(G))
    n = problem.weights.size
    return float(np.hypot(np.linalg.norm(G[:n] * problem.mask[:n]), np.linalg.norm(G[n:])))


def _size(problem, G, z):
    return float(np.linalg.norm(G)) / max(problem.size(z), 1e-300)


def _moved(problem, z, lam, d, arc):
    n = z.size
    return z + d[:n] / problem.weights, (lam + d[n] * problem.scale if arc is not None else lam)


def tangent(problem: Problem, solution: Solution, previous: np.ndarray) -> np.ndarray:
    """The tangent of the branch at ``solution`` (scaled (ζ, λ), of unit length in the
    branch's metric ``Problem.mask``), oriented along ``previous``: the null vector of
    [W(DΦⁿ − I)W⁻¹, W ∂Φⁿ/∂λ] (with the pin row of a non-impacting orbit), found with the
    previous tangent as the extra row."""
    ev, W, mask = solution.evaluation, problem.weights, problem.mask
    n = solution.z.size
    A = (W[:, None] * (ev.jacobian - np.eye(n))) / W[None, :]
    A = np.hstack((A, (W * solution.dphi * problem.scale)[:, None]))
    rows = [A, (previous * mask)[None, :]]
    rhs = [np.zeros(n), [1.0]]
    if not ev.coupled:
        pin = np.zeros(n + 1)
        pin[problem.x_index] = 1.0
        rows.append(pin[None, :])
        rhs.append([0.0])
    t = np.linalg.lstsq(np.vstack(rows), np.concatenate(rhs), rcond=None)[0]
    t /= np.linalg.norm(t * mask)
    return t if (t * mask) @ previous >= 0.0 else -t
