"""The resonance maps at the end of a sweep: the response along ω split into branches
(``same_branch``), the jumps where a continuation's up and down directions part
(``direction_jumps``), and the peaks of each branch."""

from __future__ import annotations

import numpy as np
from scipy.signal import find_peaks

from sweep.variables import NEUTRAL, PERIODIC

# neighbours along ω whose amplitudes differ by more than this factor (either way) are on two
# branches, not on one branch's flank: the steepest flank of one branch in the default sweep
# (Δω = 2.5, m = 0.1, κ = 1e5, d = 0.001, period 1 throughout) changes by a factor 2.1 and
# 2.2 a step (1.9 → 4.03, 3.58 → 1.6), a jump off a branch by 4.4 (0.1745 → 0.0401, the
# README's hysteresis going up) and 5.3 (0.012 → 0.064 at ω = 110)
JUMP_RATIO = 3.0


def on_branch(
    amplitude: np.ndarray, period: np.ndarray | None = None, regime: np.ndarray | None = None
) -> np.ndarray:
    """True where a point lies on a branch of steady orbits: a finite amplitude, and where
    they are given a regime periodic or neutral and a settled period (``period`` >= 1);
    a neutral point needs none (a torus, or a heavy slider drifting slowly, as the
    README's hysteresis case does off resonance, keeps a steady tip amplitude). Chaotic,
    unsettled, unresolved and invalid points are scatter, on no branch."""
    on = np.isfinite(amplitude)
    settled = np.asarray(period) >= 1 if period is not None else np.ones(on.shape, dtype=bool)
    if regime is not None:
        on &= (settled & (np.asarray(regime) == PERIODIC)) | (np.asarray(regime) == NEUTRAL)
    else:
        on &= settled
    return on


def same_branch(
    amplitude: np.ndarray,
    period: np.ndarray | None = None,
    regime: np.ndarray | None = None,
    jump_ratio: float = JUMP_RATIO,
) -> np.ndarray:
    """For curves along ω (axis 0): True for each pair of neighbours k, k+1 on one branch
    (``on_branch`` both, the same period, amplitudes within a factor ``jump_ratio`` of each
    other); False where the curve jumps, changes period, breaks off or scatters."""
    a = np.asarray(amplitude, dtype=float)
    on = on_branch(a, period, regime)
    joined = on[1:] & on[:-1]
    if period is not None:
        joined &= np.asarray(period)[1:] == np.asarray(period)[:-1]
    with np.errstate(invalid="ignore"):
        low = np.minimum(np.abs(a[1:]), np.abs(a[:-1]))
        high = np.maximum(np.abs(a[1:]), np.abs(a[:-1]))
        joined &= ~(high > jump_ratio * low)
    return joined


# up and down continuation curves on one branch agree to 4e-6 (the README's hysteresis
# case), on two branches they differ by 42 % or more
DIRECTIONS_AGREE = 1e-3


def direction_jumps(up: np.ndarray, down: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For the up and down curves of a continuation along ω (axis 0): True for each pair of
    neighbours where that curve jumps. The directions agree (DIRECTIONS_AGREE) on a branch
    they share and part where one leaves it; of the two, the one that changes more there
    jumped (going down in the README's case, 0.1332 → 0.0823 between ω = 68 and 72, a
    factor 1.6 only), the other stayed on its branch."""
    with np.errstate(invalid="ignore", divide="ignore"):
        agree = np.abs(up - down) <= DIRECTIONS_AGREE * np.fmax(np.abs(up), np.abs(down))
        change_up = np.abs(np.diff(up, axis=0)) / np.fmax(np.abs(up[1:]), np.abs(up[:-1]))
        change_down = np.abs(np.diff(down, axis=0)) / np.fmax(np.abs(down[1:]), np.abs(down[:-1]))
    part = agree[1:] != agree[:-1]
    return part & (change_up > change_down), part & (change_down >= change_up)


def branch_runs(joined: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) index ranges of the runs of points joined by ``same_branch`` (the
    pairs' flags, length n - 1): each run a piece of one branch, of 2 points or more."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], joined.astype(np.int8), [0]])))
    return [(int(a), int(b) + 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]


def _robust_noise(second: np.ndarray) -> float:
    """The standard deviation of white noise whose second differences are ``second``:
    1.4826 × their median absolute deviation / √6 (0 for none)."""
    if second.size == 0:
        return 0.0
    return float(1.4826 * np.median(np.abs(second - np.median(second))) / np.sqrt(6.0))


def jitter(curve: np.ndarray) -> float:
    """A curve's point-to-point noise: 1.4826 × the median |second difference| / √6, the
    standard deviation of white noise on a smooth curve (0 for fewer than 3 points)."""
    return _robust_noise(np.diff(curve, 2)) if curve.size >= 3 else 0.0


def resonance_maps(
    amplitude: np.ndarray,
    omega: np.ndarray,
    n_peaks: int,
    period: np.ndarray | None = None,
    regime: np.ndarray | None = None,
    paired_directions: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """For each curve along ω of ``amplitude`` (tip_amplitude on the grid's dims, ω first):
    the ω of its interior peaks, the ``n_peaks`` strongest first, on the other dims and
    ``peak``.

    A peak is a smooth maximum of one branch: it and its two neighbours are on one branch
    (``same_branch``, with the ``period`` and ``regime`` maps where given; with
    ``paired_directions``, the last axis the up and down directions of a continuation along
    ω, not where one leaves the other's branch, ``direction_jumps``), so neither a jump
    between branches (the higher side of it looks like a maximum) nor the scatter of
    chaotic or unsettled points is a peak. It must stand out of its branch's surroundings
    (scipy's prominence) by 10 % of the curve's range on its branches and by 5 × its noise:
    the scatter of its second differences along the branches (a robust MAD estimate), so a
    flat or monotone curve, or one that only jitters, has none. Unused slots are NaN.
    """
    rest = amplitude.shape[1:]
    curves = amplitude.reshape(amplitude.shape[0], -1)
    periods = None if period is None else np.asarray(period).reshape(curves.shape)
    regimes = None if regime is None else np.asarray(regime).reshape(curves.shape)
    jumps = np.zeros((curves.shape[0] - 1, curves.shape[1]), dtype=bool)
    if paired_directions:  # columns up, down, up, down, … (direction the last axis)
        pairs = curves.reshape(curves.shape[0], -1, 2)
        up, down = direction_jumps(pairs[..., 0], pairs[..., 1])
        jumps = np.stack([up, down], axis=-1).reshape(jumps.shape)
    res_omega = np.full((curves.shape[1], n_peaks), np.nan)
    res_amp = np.full((curves.shape[1], n_peaks), np.nan)
    for c in range(curves.shape[1]):
        curve = curves[:, c]
        per = None if periods is None else periods[:, c]
        reg = None if regimes is None else regimes[:, c]
        joined = same_branch(curve, per, reg) & ~jumps[:, c]
        runs = [(a, b) for a, b in branch_runs(joined) if b - a >= 3]
        if not runs:
            continue
        on = np.concatenate([curve[a:b] for a, b in runs])
        spread = float(on.max() - on.min())
        noise = _robust_noise(np.concatenate([np.diff(curve[a:b], 2) for a, b in runs]))
        prominence = max(0.1 * spread, 5.0 * noise, 1e-300)
        found = []
        for a, b in runs:
            peaks, _ = find_peaks(curve[a:b], prominence=prominence)
            found.extend(a + peaks)
        peaks = np.array(found, dtype=int)
        peaks = peaks[np.argsort(-curve[peaks], kind="stable")][:n_peaks]
        res_omega[c, : peaks.size] = omega[peaks]
        res_amp[c, : peaks.size] = curve[peaks]
    return res_omega.reshape(*rest, n_peaks), res_amp.reshape(*rest, n_peaks)
