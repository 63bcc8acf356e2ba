"""The dask.distributed client a sweep runs on: a local cluster, or a scheduler that answers.

``distributed.Client(address, timeout=…)`` waits for ever on a port that accepts a connection
and never speaks (its handshake read has no timeout), and reads an HTTP server's reply as a
frame length ("Unable to allocate 3.07 EiB"). So an address is first asked who it is, with a
deadline, in a thread of its own: a refused connection, a silent listener, a server that is
not a dask scheduler and a scheduler without workers each end in a :class:`SweepError` that
names the address, says what was tried and how long it waited.
"""

from __future__ import annotations

import asyncio
import os
import socket
import threading
from contextlib import contextmanager

from sweep.errors import SweepError

# The in-process cluster listens on the loopback interface only (local_client); its worker's
# statistical profiler (a stack sample every 10 ms) and its monitors only cost CPU that the
# kernels would use, and a 2-worker sweep on 2 cores shares that with its kernels.
LOCAL_CLUSTER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.system-monitor.interval": "10s",
    "distributed.worker.memory.monitor-interval": "1s",
}


@contextmanager
def local_client(threads: int | None = None):
    """A Client of an in-process cluster: one worker with ``threads`` threads (default: one
    per core; the kernels release the GIL), so it needs no setup and compiles once."""
    import dask
    from distributed import Client, LocalCluster

    with dask.config.set(LOCAL_CLUSTER_CONFIG):
        # inproc transport, and the scheduler's and worker's HTTP servers (which start even
        # without a dashboard) on the loopback interface at a free port: dask's default
        # :8787 served the scheduler's pages on every interface and printed "Port 8787 is
        # already in use" whenever another sweep ran
        cluster = LocalCluster(
            n_workers=1,
            threads_per_worker=threads or os.cpu_count() or 1,
            processes=False,
            dashboard_address="127.0.0.1:0",
            worker_dashboard_address="127.0.0.1:0",
        )
        with cluster, Client(cluster) as client:
            yield client


# dask's protocols that run over a TCP port: a refused one is told apart before dask's
# connect, which retries until the timeout (ws:// was then "accepted a connection")
OVER_TCP = ("tcp", "tls", "ws", "wss")


def _tcp_host_port(address: str) -> tuple[str, int] | None:
    """(host, port) of an address over TCP (``tcp://host:port``, ``host:port``, tls, ws,
    wss), None for another protocol dask knows; ValueError for one it does not, and for
    inproc, which no other process can reach."""
    from distributed.comm import parse_address, parse_host_port
    from distributed.comm.registry import get_backend

    scheme, location = parse_address(address)
    get_backend(scheme)  # ValueError: unknown address scheme
    if scheme == "inproc":
        raise ValueError(
            "an inproc:// address names a scheduler inside the process that started it; "
            "give its tcp:// address, or pass its Client from Python"
        )
    if scheme not in OVER_TCP:
        return None
    return parse_host_port(location)


def identify(address: str, timeout: float) -> dict:
    """Ask ``address`` for its identity within ``timeout`` seconds (module docstring)."""
    from distributed.comm import connect

    try:
        host_port = _tcp_host_port(address)
    except (ValueError, TypeError) as err:
        raise ValueError(
            f"scheduler must be a dask.distributed address such as tcp://host:8786, got "
            f"{address!r} ({err})"
        ) from None
    if host_port is not None:
        _tcp_reachable(address, host_port, timeout)

    from distributed.security import Security

    async def ask() -> dict:
        # dask's TLS settings (distributed.comm.tls.*) as a Client would use them: without
        # them tls:// failed as "not dask's protocol" (TypeError: TLS expects ssl_context)
        try:
            comm = await connect(
                address, timeout=timeout, **Security().get_connection_args("client")
            )
        except (TypeError, ImportError, NotImplementedError) as err:
            # raised before a byte was read (no TLS settings, a transport not installed):
            # a foreign reply's errors (frames of exabytes, bad headers) are told below
            outcome["connect"] = err
            raise
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    outcome: dict = {}

    def worker() -> None:  # a thread of its own: the caller may already run an event loop
        try:
            outcome["info"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as err:  # noqa: BLE001 (reported below, whatever it is)
            outcome["error"] = err

    thread = threading.Thread(target=worker, name="sweep-identify", daemon=True)
    thread.start()
    thread.join(timeout + 2.0)
    return _identity(address, timeout, outcome, thread.is_alive(), host_port is not None)


def _tcp_reachable(address: str, host_port: tuple, timeout: float) -> None:
    """A refused port answers at once; dask's own connect would retry until the timeout."""
    try:
        with socket.create_connection(host_port, timeout=timeout):
            pass
    except OSError as err:
        reason = "timed out" if isinstance(err, socket.timeout) else err.strerror or err
        raise SweepError(
            f"cannot reach the dask scheduler at {address}: {reason} (TCP connect, waited "
            f"up to {timeout:g} s); check that the scheduler runs and the address is right"
        ) from None


def _identity(address: str, timeout: float, outcome: dict, alive: bool, connected: bool) -> dict:
    """The scheduler's identity from what the asking thread found (``outcome``; ``alive``:
    it had not finished), or SweepError saying what answered instead; ``connected``: a TCP
    connect succeeded before it asked."""
    error = outcome.get("error")
    if alive or isinstance(error, (asyncio.TimeoutError, TimeoutError)):
        if not connected:  # no TCP connect tried first: nothing known to have accepted
            raise SweepError(
                f"the dask scheduler at {address} did not answer within {timeout:g} s; check "
                "that it runs and the address is right"
            )
        raise SweepError(
            f"{address} accepted a connection but did not answer as a dask scheduler within "
            f"{timeout:g} s; check the address (is it the scheduler's port, not its dashboard?)"
        )
    if "connect" in outcome:  # dask's connect could not begin: a setting or a transport lacks
        err = outcome["connect"]
        hint = (
            " (tls:// and wss:// need dask's TLS settings, distributed.comm.tls.*)"
            if address.startswith(("tls://", "wss://"))
            else ""
        )
        raise SweepError(
            f"cannot connect to the dask scheduler at {address}: {type(err).__name__}: "
            f"{err!s:.160}{hint}; check the protocol and dask's settings"
        )
    info = outcome.get("info")
    if error is not None or not isinstance(info, dict) or info.get("type") != "Scheduler":
        if error is None:
            detail = f"it replied {info!r:.80}"
        elif isinstance(error, (MemoryError, ValueError, TypeError)):
            # a foreign reply read as dask's frames: lengths of exabytes, bad headers
            detail = f"its reply is not dask's protocol: {type(error).__name__}: {error!s:.80}"
        else:
            detail = f"{type(error).__name__}: {error!s:.120}"
        raise SweepError(
            f"{address} answered, but not as a dask scheduler ({detail}); check the address "
            "(an HTTP server or the dashboard's port?)"
        )
    return info


def wait_for_workers(client, address: str, timeout: float) -> None:
    """Refuse a scheduler that has no worker within ``timeout`` seconds."""
    try:
        client.wait_for_workers(1, timeout=timeout)
    except (TimeoutError, asyncio.TimeoutError):
        raise SweepError(
            f"the dask scheduler at {address} has no workers (waited {timeout:g} s); start "
            f"some with `dask worker {address}`, or pass a longer timeout"
        ) from None


@contextmanager
def dask_client(scheduler, timeout: float):
    """A Client: the one given, one at an address (asked first, :func:`identify`), or
    :func:`local_client`; in each case with at least one worker."""
    from distributed import Client

    if scheduler is None:
        with local_client() as client:
            yield client
    elif isinstance(scheduler, Client):
        if scheduler.status != "running":
            raise SweepError(f"the dask Client given is {scheduler.status}, not running")
        wait_for_workers(scheduler, str(scheduler.scheduler.address), timeout)
        yield scheduler
    elif isinstance(scheduler, str):
        identify(scheduler, timeout)
        try:
            client = Client(scheduler, timeout=timeout)
        except Exception as err:  # noqa: BLE001 (it answered the identity request just now)
            raise SweepError(
                f"cannot connect a dask Client to {scheduler}: {type(err).__name__}: {err}"
            ) from None
        with client:
            wait_for_workers(client, scheduler, timeout)
            yield client
    else:
        raise ValueError(
            f"scheduler must be None, a dask.distributed address or Client, got {scheduler!r}"
        )


def total_threads(client) -> int:
    """Worker threads of the cluster now (at least 1)."""
    try:
        return max(1, sum(client.nthreads().values()))
    except Exception:  # noqa: BLE001 (only used to size the queue of tasks)
        return 1
