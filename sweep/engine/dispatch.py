"""A sweep's chunks as dask tasks: submitted longest first, a few per worker thread at a
time; each result checked for the code that computed it, persisted and written into the
maps as it arrives; the workers watched, so that a sweep whose workers are all gone stops
with its chunks kept instead of waiting for ever."""

from __future__ import annotations

import logging
import math
import sys
import time
import uuid

from kernels import new_flag
from sweep.engine.compute import CODE_KEY, compute_chunk
from sweep.engine.scheduler import dask_client, total_threads
from sweep.errors import SweepError
from sweep.spec import SweepSpec
from sweep.store import (
    PACKAGE_FOLDER,
    ChunkStore,
    KeptChunks,
    code_hash,
    failed_chunk,
    held_interrupts,
    writing_store,
)

log = logging.getLogger("sweep")


def progress_bar(total: int, initial: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(
        total=total,
        initial=initial,
        unit="pt",
        desc="sweep",
        disable=not enabled,
        smoothing=0.1,
        mininterval=0.5 if sys.stderr.isatty() else 10.0,
    )


# beyond this many chunks the submission order is left as it is: the tail of a long queue
# is a small part of its time, and estimating every chunk would cost a pass over the grid
MAX_ORDERED_CHUNKS = 20_000


def longest_first(spec: SweepSpec, chunks: ChunkStore, todo: list[int]) -> list[int]:
    """The chunks ``todo`` in decreasing estimated cost, so that the last tasks are short
    and no worker idles long at the end (longest-processing-time-first scheduling).

    A chunk's cost is its kernel's block steps: its points' steps (the kernels' own count,
    window.total_steps, with the nominal transient) shared by the lanes, or its longest
    line, whichever is more (a line runs in one lane). With chunks of unequal cost (the
    contact cap makes the stiff points' steps shorter) the order alone took the default
    sweep on 2 workers from 1.70 × one worker to 1.98 × (README, Performance)."""
    from kernels import LANES, total_steps

    if len(todo) > MAX_ORDERED_CHUNKS or len(todo) < 3:
        return list(todo)
    nm = spec.numerics
    periods = nm.transient_periods + nm.record_periods
    lanes = max(LANES // (1 + nm.lyapunov_count), 1)
    cost = {}
    for i in todo:
        lo, hi = chunks.chunk_range(i)
        steps = total_steps(
            spec.points(lo, hi), nm.dt, nm.samples_per_period, nm.M,
            nm.max_contact_resolution, periods,
        )  # fmt: skip
        lines = spec.lines(lo, hi)
        longest = max(
            steps[lines.order[a:b]].sum()
            for a, b in zip(lines.first[:-1], lines.first[1:], strict=True)
        )
        cost[i] = max(steps.sum() / lanes, longest)
    return sorted(todo, key=lambda i: -cost[i])


def compute_chunks(
    spec, chunks, todo, scheduler, timeout, state, bar, maps, failed, expected=None
) -> float:
    """Run the chunks ``todo`` on dask; persist and write each as it arrives. Returns the
    seconds it took (the kernels are warm already). ``expected(threads)``, once the
    cluster is up, says how long that should take.

    Tasks are submitted a few per worker thread at a time, so a grid of a million chunks
    costs the scheduler no more than one of a hundred. On any exit that is not the end
    (Ctrl-C, a write failure), the sweep's stop flag makes the kernels still running in this
    process return within a block of steps, and the outstanding tasks are cancelled.
    """
    from distributed import as_completed

    from sweep.engine.compute import STOP_FLAGS

    spec_json = spec.to_json()
    token = uuid.uuid4().hex[:12]
    STOP_FLAGS[token] = stop = new_flag()
    futures: dict = {}
    start_time = time.perf_counter()  # the local cluster's start-up counts, as before
    try:
        with dask_client(scheduler, timeout) as client:
            queue = iter(todo)
            running = as_completed()

            def submit_next() -> None:
                i = next(queue, None)
                if i is not None:
                    lo, hi = chunks.chunk_range(i)
                    key = f"sweep-{spec.hash}-{token}-chunk-{i}"
                    fut = client.submit(
                        compute_chunk, spec_json, lo, hi, token, pure=False, key=key
                    )
                    futures[fut] = i
                    running.add(fut)

            threads = total_threads(client)
            if expected is not None:
                expected(threads)
            for _ in range(4 * threads + 4):
                submit_next()
            try:
                for fut in _completed(running, client, timeout, state):
                    i = futures.pop(fut)
                    lo, hi = chunks.chunk_range(i)
                    try:
                        result = fut.result()
                    except Exception as err:  # a failed task must not lose the others
                        failed[i] = f"{type(err).__name__}: {err}"
                        log.warning("chunk %d (points %d-%d) failed: %s", i, lo, hi - 1, failed[i])
                        result = failed_chunk(spec, lo, hi)
                    else:
                        _check_code(result.pop(CODE_KEY, None), client, fut, i, state)
                    # a Ctrl-C during the writes is held until they are done: landing inside
                    # netCDF4's C calls it was swallowed and the sweep ran on
                    with held_interrupts():
                        if i not in failed:
                            with writing_store(chunks.chunk_path(i), state):
                                chunks.write_chunk(i, result)
                            state.kept += 1
                        with writing_store(chunks.parts, state):
                            maps.add(lo, hi, result)
                    bar.update(hi - lo)
                    fut.release()
                    submit_next()
            except BaseException:
                stop[0] = 1
                client.cancel(list(futures))
                raise
            return time.perf_counter() - start_time
    finally:
        stop[0] = 1
        STOP_FLAGS.pop(token, None)


# how often the scheduler is asked whether it still has workers while no result comes
WORKERS_POLL = 1.0


def _completed(running, client, timeout: float, state: KeptChunks):
    """The futures of ``running`` (an ``as_completed``) as they finish, like iterating it,
    but raising :class:`SweepError` once the scheduler has had no worker for ``timeout``
    seconds: dask keeps a task whose workers are all gone waiting for ever for one to join
    (every worker killed mid-sweep: no message and no progress)."""
    gone_since = None
    asked = -math.inf
    while running.count():
        if running.has_ready():
            yield next(running)
            gone_since = None
            continue
        now = time.monotonic()
        if now - asked >= WORKERS_POLL:
            asked = now
            try:
                workers = len(client.nthreads())
            except Exception:  # noqa: BLE001 (a scheduler that does not answer has none)
                workers = 0
            if workers:
                gone_since = None
            elif gone_since is None:
                gone_since = now
            elif now - gone_since >= timeout:
                address = getattr(client.scheduler, "address", "the scheduler")
                raise SweepError(
                    f"the dask workers are gone: the scheduler at {address} has had none for "
                    f"{timeout:g} s (the scheduler timeout) with chunks still to compute. "
                    f"{state.kept_message()}; start workers (`dask worker {address}`) and "
                    "rerun the same command to resume, or pass a longer timeout (--timeout) "
                    "to wait for them"
                )
        # as_completed itself waits on this condition, 0.1 s at a time
        condition = getattr(running, "thread_condition", None)
        if condition is None:
            time.sleep(0.05)
        else:
            with condition:
                condition.wait(timeout=0.1)


def _check_code(identity, client, fut, i: int, state: KeptChunks) -> None:
    """Refuse the result of a task whose worker runs other code (``sweep.store.code``): it is not
    written, and the sweep stops (with its chunks kept) rather than mixing two codes' numbers
    in one file. A result without an identity is from a version before tasks reported one."""
    theirs = identity.get("code_hash") if isinstance(identity, dict) else None
    if theirs == code_hash():
        return
    try:  # the worker that holds the result: the one that computed it
        worker = ", ".join(client.who_has([fut]).get(fut.key, ())) or "unknown"
    except Exception:  # noqa: BLE001 (only to name it)
        worker = "unknown"
    folder = identity.get("folder") if isinstance(identity, dict) else None
    where = f", its sweep package in {folder!r}" if folder else ""
    raise SweepError(
        f"the dask worker {worker} runs other code than this client (code "
        f"{theirs or 'unknown: a version before tasks reported it'}{where}; this client's "
        f"code {code_hash()}, from {str(PACKAGE_FOLDER)!r}): its result for chunk {i} is "
        "not written, "
        f"so that no file mixes two codes' numbers. {state.kept_message()}; install the same "
        "version of the package (and of NumPy, SciPy, Numba) on every worker, then rerun the "
        "same sweep to resume"
    )
