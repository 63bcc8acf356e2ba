"""A chunk's refined runs (``refine``, numerics §11): the same points at Δt_p/2 (and /4, /8),
each from its base run's final state, and the verdict on them, behaviour or numerical noise
(``sweep.analysis.verdict``). ``compute.compute_points`` calls it after the base run."""

from __future__ import annotations

import numpy as np

from kernels import PARAM, ChunkOutputs, Lines, Starts, chunk_outputs, status
from sweep.analysis import verdict
from sweep.engine.compute import Cancelled, chaos, chunk_config
from sweep.spec import SweepSpec


def refine(spec: SweepSpec, rows: np.ndarray, out: ChunkOutputs, kernel, flag) -> list[dict]:
    """The refined runs of a chunk's points (numerics §11), one dict a level: each from the
    base run's final state, alone, with one block of transient (it starts where the point
    is: what is left is the step change's own transient), its period that of its window,
    settled or not (``verdict.window_periods``; ``steady`` says which), and its Floquet
    multipliers on that period."""
    nm = spec.numerics
    n = rows.shape[0]
    alone = Lines(np.arange(n + 1, dtype=np.int64), np.arange(n, dtype=np.int64))
    where = final_states(out)
    config = chunk_config(spec)
    config = config._replace(max_transient_periods=config.transient_periods)
    levels = []
    for level in range(1, nm.refine_levels + 1):
        fine = chunk_outputs(n, nm.record_periods, nm.samples_per_period, nm.M, nm.lyapunov_count)
        if kernel(rows, config._replace(step_divisor=2**level), alone, where, fine, flag):
            raise Cancelled("the chunk was stopped part-way (the sweep was interrupted)")
        fine.periods[:] = window_periods(nm, rows, fine)
        levels.append({"tip_amplitude": fine.tip_amplitude, "steady": fine.steady,
                       **chaos(spec, rows, fine)})  # fmt: skip
    return levels


def window_periods(nm, rows: np.ndarray, out: ChunkOutputs, only=None) -> np.ndarray:
    """``verdict.window_periods`` of a chunk's run (of the points ``only``, where given)."""
    omega = rows[:, PARAM.omega]
    return verdict.window_periods(
        out.strobe, out.tips, omega, out.periods, nm.period_max, nm.period_tol, only
    )


def final_states(out: ChunkOutputs) -> Starts:
    """``Starts`` from each point's final state (drive phase 0), where its run reached it
    (its own initial state where it stopped: status.STOPPED)."""
    ran = ~np.isin(out.codes, status.STOPPED)
    index = np.where(ran, np.arange(out.codes.shape[0]), -1).astype(np.int64)
    return Starts(index, out.final_beam, out.final_slider)


def refined(nm: dict, result: dict, levels: list[dict], out: ChunkOutputs, rows) -> dict:
    """The refined runs' amplitude, period, steady flag, leading exponent (and leading |μ|)
    on the ``refinement`` dimension, ``dt_sensitive`` and why (``verdict.dt_sensitive_reason``,
    against the base run ``out``)."""

    def stack(name):
        return np.stack([lv[name] for lv in levels], axis=1)

    lead = [lv["lyapunov"][:, 0] if lv["lyapunov"].shape[1] else
            np.full(lv["period"].shape, np.nan) for lv in levels]  # fmt: skip
    # the base run's period as the refined runs' is taken: its window's, settled or not
    settled = out.steady == 1
    windows = window_periods(nm, rows, out, only=~settled)
    base = {**result, "period": np.where(settled, result["period"], windows)}
    reason = verdict.dt_sensitive_reason(base, levels, nm.refine_tol)
    out = {
        "refined_tip_amplitude": stack("tip_amplitude"),
        "refined_period": stack("period"),
        "refined_lyapunov": np.stack(lead, axis=1),
        "refined_steady": stack("steady"),
        "dt_sensitive": (reason != 0).astype(np.int8),
        "dt_sensitive_reason": reason,
    }
    if nm.floquet:
        out["refined_floquet_modulus"] = stack("floquet_modulus")
    return out
