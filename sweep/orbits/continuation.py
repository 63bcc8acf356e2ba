"""A branch of periodic orbits, continued by pseudo-arclength along one parameter, with its
bifurcations located on it (numerics §13): the loop behind ``sweep.continue_orbit``.

From a corrected orbit y₀ = (z₀, λ₀) and its unit tangent t₀ (scaled, ``newton``),
each step predicts y₀ + h t₀ and corrects on the hyperplane through it normal to t₀, so
that folds are passed like any other point. The step h grows by 1.5 after a corrector of at
most 3 iterations (``newton``), shrinks by 0.7 after one of 6 or more,
and is halved and retried when Newton fails or the tangent turns by more than ``MAX_TURN``
(the curvature), then, if no smaller step works, a longer one hops a place where the map
is not smooth (``_next``). Between two points, a sign change of a test function (the tangent's λ
component: fold; ∏(μ − 1): a branch point; ∏(μ + 1): period doubling; |μ| − 1 of the
largest complex pair: Neimark–Sacker;
the gap's excursion beyond the nearer stop: grazing, ``period_map``) is located by the
Illinois secant on h along the earlier point's tangent, to ``LOCATE_TOL`` of λ, and the
point inserted in the branch with its flag.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from kernels import PARAM
from sweep import params
from sweep.periodic import (
    Arclength,
    Problem,
    Solution,
    correct,
    excursion,
    multipliers,
    parameter_derivative,
    repeats,
    tangent,
    test_values,
    turning_beyond,
)
from sweep.variables import FLAG

MAX_TURN = 0.3  # radians between consecutive tangents
GROW, SHRINK = 1.5, 0.7
HOPS = (1.7, 2.9, 4.3, 7.1, 11.3, 17.9, 31.7)  # multiples of the failed step tried for a hop
LOCATE_TOL = 1e-7  # of max(|λ|, the branch's range)
LOCATE_ITERATIONS = 40
# test values (t_λ, fold, flip, torus, excursion, turning points beyond a stop) within these
# of 0 are not trusted for a sign
NOISE = (0.0, 0.0, 0.0, 1e-5, 0.0, 0.0)


class Point(NamedTuple):
    """One orbit of a branch and what is read from it."""

    solution: Solution
    tangent: np.ndarray  # unit, scaled (ζ, λ)
    mu: np.ndarray  # multipliers by decreasing modulus, the neutral pair first
    neutral: int
    tests: tuple  # (t_λ, fold, flip, torus, excursion, turning points beyond a stop)
    bifurcation: int  # FLAG


class Branch(NamedTuple):
    points: list
    termination: str
    hops: list  # λ of the points reached by a hop (``_next``)


def read(problem: Problem, solution: Solution, previous: np.ndarray, bifurcation: int = 0) -> Point:
    """A corrected orbit as a point of the branch: tangent, multipliers, test values."""
    ev = solution.evaluation
    t = tangent(problem, solution, previous)
    M = problem.numerics.M
    mu, neutral = multipliers(ev.jacobian, M, ev.coupled)
    row = problem.at(solution.lam).row if problem.axis else problem.row
    g1, g2 = row[PARAM.g1], row[PARAM.g2]
    gap = excursion(ev.samples, solution.z, M, g1, g2)
    beyond = float(turning_beyond(ev.samples, solution.z, M, g1, g2))
    tests = (float(t[-1]), *test_values(mu, neutral), gap, beyond)
    return Point(solution, t, mu, neutral, tests, bifurcation)


def start(problem: Problem, solution: Solution, direction: float) -> Point:
    """The branch's first point, its tangent oriented towards ``direction`` (±1) in λ."""
    if solution.dphi is None:
        solution = solution._replace(
            dphi=parameter_derivative(problem, solution.z, solution.lam, solution.evaluation.end)
        )
    previous = np.zeros(solution.z.size + 1)
    previous[-1] = direction
    return read(problem, solution, previous)


def predicted(problem: Problem, point: Point, h: float) -> Arclength:
    n = point.solution.z.size
    z = point.solution.z + h * point.tangent[:n] / problem.weights
    lam = point.solution.lam + h * point.tangent[n] * problem.scale
    return Arclength(point.tangent, z, lam)


def step_from(problem: Problem, point: Point, h: float) -> Point | None:
    """The point at arclength ``h`` from ``point``, or None if Newton fails there or lands
    on an orbit of a shorter period (:func:`shorter_period`)."""
    arc = predicted(problem, point, h)
    if outside_model(problem, arc.lam):
        return None
    solution = correct(problem, arc.z, arc, near=point.solution)
    if (
        not solution.converged
        or outside_model(problem, solution.lam)
        or shorter_period(problem, solution)
    ):
        return None
    return read(problem, solution, point.tangent)


def outside_model(problem: Problem, lam: float) -> str:
    """What is wrong with λ as a value of the branch's parameter (its rule in
    ``sweep.params``: m, κ, ω, a² > 0, …), or "" if nothing is: the model ends there."""
    rule = params.MODEL[problem.axis]
    if math.isfinite(lam) and rule.test(lam):
        return ""
    return f"{problem.axis} must be {rule.allowed}"


def shorter_period(problem: Problem, solution: Solution) -> bool:
    """True if the period-n orbit ``solution`` repeats after n/p periods for a prime p | n
    (``newton.repeats``; every proper divisor divides one of those): the parent branch of a
    period doubling, to which a step from the young period-2n branch, close beside it, can
    fall back (its fixed point of Φ²ⁿ is as good)."""
    n = problem.period
    here = problem.at(solution.lam) if problem.axis else problem
    primes = (p for p in range(2, n + 1) if n % p == 0 and all(p % q for q in range(2, p)))
    return any(repeats(here.with_period(n // p), solution.z) for p in primes)


def trace(
    problem: Problem,
    first: Point,
    bounds: tuple,
    max_points: int,
    h: float,
    h_min: float,
    h_max: float,
) -> Branch:
    """Continue from ``first`` until λ leaves ``bounds`` (the point at the bound is added),
    ``max_points`` points are reached or Newton fails at the smallest step."""
    points, hops = [first], []
    while len(points) < max_points:
        here = points[-1]
        new, h, hopped = _next(problem, here, h, h_min, h_max)
        if new is None:
            lam = here.solution.lam
            bound = outside_model(problem, _lam_of(problem, here, h))
            if bound:
                return Branch(
                    points,
                    f"reached the model's bound beyond {problem.axis} = {lam:.9g}: {bound}",
                    hops,
                )
            return Branch(
                points,
                f"Newton failed beyond {problem.axis} = {lam:.9g} at every "
                f"step from {h_min:g} to {h * HOPS[-1]:g}{_near_grazing(points)}",
                hops,
            )
        if hopped:
            hops.append(new.solution.lam)
        its = new.solution.iterations
        h = min(h * GROW, h_max) if its <= 3 else (h * SHRINK if its >= 6 else h)
        lam = new.solution.lam
        outside = lam < bounds[0] or lam > bounds[1]
        if outside:
            bound = bounds[0] if lam < bounds[0] else bounds[1]
            new = _at_bound(problem, here, new, bound)
            if new is None:
                return Branch(
                    points, f"Newton failed at the bound {problem.axis} = {bound:g}", hops
                )
        points.extend(_located(problem, here, new))
        points.append(new)
        if outside:
            return Branch(points, f"reached {problem.axis} = {new.solution.lam:.9g}", hops)
    return Branch(points, f"stopped at max_points = {max_points}", hops)


def _next(problem: Problem, here: Point, h: float, h_min: float, h_max: float):
    """(the next point, the step taken, whether it hopped): the step ``h``, halved while
    Newton fails or the tangent turns by more than MAX_TURN, down to ``h_min``; then, if
    none worked, steps of HOPS × h. The orbit's map is continuous and smooth while an
    event's crossing stays in a step (numerics §13); it is not smooth near a graze, nor with
    damped stops or friction (the flow's tangent), where a longer step can land beyond the
    rough place."""
    trial = h
    while trial >= h_min:
        new = step_from(problem, here, trial)
        if new is not None and _turn(problem, here, new) <= MAX_TURN:
            return new, trial, False
        trial *= 0.5
    for factor in HOPS:
        trial = min(factor * h, h_max)
        new = step_from(problem, here, trial)
        if new is not None and _turn(problem, here, new) <= MAX_TURN:
            return new, trial, True
    return None, h, False


def _near_grazing(points: list) -> str:
    """What a failure next to a graze says: the map is not smooth there (numerics §13)."""
    last = points[-3:]
    impacts = [p.solution.evaluation.impacts for p in last]
    beyond = [p.tests[5] for p in last]
    if len(set(impacts)) > 1 or len(set(beyond)) > 1:
        return (
            f" (near a grazing: the impacts over the orbit went from {impacts[0]:g} to "
            f"{impacts[-1]:g} over the last {len(last) - 1} steps; the discrete map is not "
            "smooth where a contact shorter than a step appears)"
        )
    return ""


def _turn(problem: Problem, a: Point, b: Point) -> float:
    cosine = float((a.tangent * problem.mask) @ b.tangent)
    return math.acos(min(1.0, max(-1.0, cosine)))


def _lam_of(problem: Problem, point: Point, h: float) -> float:
    return point.solution.lam + h * point.tangent[-1] * problem.scale


def _at_bound(problem: Problem, here: Point, new: Point, bound: float) -> Point | None:
    """The point of the branch between ``here`` and ``new`` where λ = ``bound``: the secant
    on h (λ along the tangent is nearly linear over one step)."""
    h0, h1 = 0.0, _h_between(problem, here, new)
    f0, f1 = here.solution.lam - bound, new.solution.lam - bound
    point = _secant(problem, here, (h0, f0), (h1, f1), lambda p: p.solution.lam - bound)
    return point


def _h_between(problem: Problem, here: Point, new: Point) -> float:
    """The arclength coordinate of ``new`` on ``here``'s tangent (the corrector kept it)."""
    dy = np.concatenate(
        (
            problem.weights * (new.solution.z - here.solution.z),
            [(new.solution.lam - here.solution.lam) / problem.scale],
        )
    )
    return float((here.tangent * problem.mask) @ dy)


# which test changes sign for which bifurcation: (index in Point.tests, flag)
_TESTS = (
    (0, FLAG["fold"]),
    (2, FLAG["period_doubling"]),
    (3, FLAG["neimark_sacker"]),
    (4, FLAG["grazing"]),
)


def _located(problem: Problem, a: Point, b: Point) -> list:
    """The bifurcation points between consecutive points ``a`` and ``b``, located and
    flagged, in branch order. A sign change of ∏(μ − 1) without a fold is a branch point."""
    found = []
    h1 = _h_between(problem, a, b)
    for index, flag in _TESTS:
        if _changes(a.tests[index], b.tests[index], NOISE[index]):
            found.append((index, flag))
    if _changes(a.tests[1], b.tests[1]) and not _changes(a.tests[0], b.tests[0]):
        found.append((1, FLAG["branch_point"]))
    if a.tests[5] != b.tests[5] and not _changes(a.tests[4], b.tests[4]):
        found.append((5, FLAG["grazing"]))  # an inner turning point grazes: bisection
    out = []
    for index, flag in found:
        middle = 0.5 * (a.tests[5] + b.tests[5]) if index == 5 else 0.0
        point = _secant(
            problem,
            a,
            (0.0, a.tests[index] - middle),
            (h1, b.tests[index] - middle),
            lambda p, i=index, c=middle: p.tests[i] - c,
            bisect=index == 5,
        )
        if point is not None:
            out.append((_h_between(problem, a, point), point._replace(bifurcation=flag)))
    return [p for _, p in sorted(out, key=lambda hp: hp[0])]


def _changes(x: float, y: float, noise: float = 0.0) -> bool:
    return x * y < 0.0 and min(abs(x), abs(y)) > noise and math.isfinite(x * y)


def _secant(
    problem: Problem, a: Point, lo: tuple, hi: tuple, f, bisect: bool = False
) -> Point | None:
    """The point on ``a``'s tangent hyperplanes where f changes sign between h = lo[0] and
    hi[0] (values lo[1], hi[1]): the Illinois variant of regula falsi (``bisect``: halving,
    for a count), to LOCATE_TOL of λ."""
    (h0, f0), (h1, f1) = lo, hi
    tol = LOCATE_TOL * max(abs(a.solution.lam), problem.scale)
    best, side = None, 0
    for _ in range(LOCATE_ITERATIONS):
        h = (h0 * f1 - h1 * f0) / (f1 - f0) if f1 != f0 and not bisect else 0.5 * (h0 + h1)
        if not (min(h0, h1) < h < max(h0, h1)):
            h = 0.5 * (h0 + h1)
        point = step_from(problem, a, h)
        if point is None:
            return best
        best, fh = point, f(point)
        if fh == 0.0 or abs(_lam_of(problem, a, h1) - _lam_of(problem, a, h0)) <= tol:
            return best
        if fh * f1 < 0.0:
            h0, f0, h1, f1 = h1, f1, h, fh
            side = 0
        else:
            h1, f1 = h, fh
            f0 = 0.5 * f0 if side == 1 else f0
            side = 1
        if abs(h1 - h0) * problem.scale <= tol:
            return best
    return best
