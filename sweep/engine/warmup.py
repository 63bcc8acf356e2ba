"""The cold compile of the batched kernel on two cores: a helper process compiles the two
largest of its functions into Numba's on-disk cache while this one compiles the rest.

Numba compiles a kernel and everything it calls in one thread, and ``kernels.run_pool``
is some fifty functions; about half of the time goes to two that a second process can
compile from their signatures alone (``kernels/lanes/cold_compile.py``) and leave in the cache,
where this process, typing ``run_pool``, finds them: each of the two ``compile`` methods
here waits until the helper has said that function is written (a line on its stdout)
before it looks (``Dispatcher.compile`` reads the cache first). Where the helper fails or
the signature it compiled is not the one asked for, this process compiles the function
itself, as without a helper: slower, never wrong. Run as ``python -m sweep.engine.warmup MODE``
(the helper; MODE ``tangents`` or ``plain``, ``block.step``'s two versions, and ``rail`` after
it for their versions with the rail's terms).
"""

from __future__ import annotations

import contextlib
import gc
import logging
import os
import subprocess
import sys
import threading
import time
from collections.abc import Iterator

log = logging.getLogger("sweep")

# a helper that has not finished in this long is stopped and its functions compiled here
HELPER_TIMEOUT = 600.0  # s, many times what its compile takes


def helped(tangents: bool, rail: bool = False) -> list[tuple[object, tuple]]:
    """(dispatcher, signature) of what the helper compiles (``kernels.helper_signatures``)."""
    from kernels import helper_signatures

    return helper_signatures(tangents, rail)


def on_disk(tangents: bool | None = None, rail: bool = False) -> bool:
    """True if Numba's cache folder holds ``run_pool`` already (``kernels.cached_signatures``)
    in the version ``tangents`` names (None: either) and ``rail`` (with the rail's terms or
    without); True when unsure, so that nothing is announced or started for nothing."""
    from kernels import cached_signatures, run_pool

    signatures = cached_signatures(run_pool)
    if signatures is None:
        return True
    wanted = {None: ("bool", "none"), True: ("bool",), False: ("none",)}[tangents]
    rail_type = "bool" if rail else "none"
    try:
        return any(str(sig[-2]) in wanted and str(sig[-1]) == rail_type for sig in signatures)
    except (TypeError, IndexError):
        return True


def _helper_main(argv: list[str]) -> int:
    """The helper: compile :func:`helped` into the cache, in order, and exit."""
    if (
        len(argv) not in (1, 2)
        or argv[0] not in ("tangents", "plain")
        or argv[1:]
        not in (
            [],
            ["rail"],
        )
    ):
        print("usage: python -m sweep.engine.warmup tangents|plain [rail]", file=sys.stderr)
        return 2
    gc.disable()  # see compiling(): the compile's objects are garbage only at its end
    for dispatcher, signature in helped(argv[0] == "tangents", argv[1:] == ["rail"]):
        dispatcher.compile(signature)
        print(dispatcher.py_func.__name__, flush=True)  # compiling() waits for this line
    return 0


@contextlib.contextmanager
def compiling(tangents: bool, parallel: bool = True, rail: bool = False) -> Iterator[None]:
    """Around a cold compile of ``run_pool``: start the helper (``parallel``, and more than
    one core to run it on) and make :func:`helped`'s dispatchers wait for it; the garbage
    collector is held for the compile (it walks the millions of live objects of Numba's
    typing again and again), and run once after."""
    import numba

    hooked: list[object] = []
    helper = None
    if parallel and (os.cpu_count() or 1) > 1 and numba.config.CACHE_DIR:
        helper = _Helper.start(tangents, rail)
    if helper is not None:
        for dispatcher, _ in helped(tangents, rail):
            dispatcher.compile = _waiting(dispatcher, helper)
            hooked.append(dispatcher)
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        for dispatcher in hooked:
            del dispatcher.compile  # the class's method again
        if helper is not None:
            helper.stop()
        if enabled:
            gc.enable()
        gc.collect()


class _Helper:
    """The helper process, and the names it has said it wrote to the cache (read from its
    stdout by a thread, as its stderr is, so that neither pipe can fill and stall it)."""

    def __init__(self, process: subprocess.Popen):
        self.process = process
        self.written: set[str] = set()
        self.errors: list[str] = []
        self.changed = threading.Condition()
        self.ended = False
        threading.Thread(target=self._read_stdout, daemon=True).start()
        self._stderr = threading.Thread(target=self._read_stderr, daemon=True)
        self._stderr.start()

    @classmethod
    def start(cls, tangents: bool, rail: bool = False) -> _Helper | None:
        mode = ["tangents" if tangents else "plain", *(["rail"] if rail else [])]
        try:
            process = subprocess.Popen(
                [sys.executable, "-m", "sweep.engine.warmup", *mode],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
                env={**os.environ, "NUMBA_CACHE_DIR": _cache_base()},
            )
        except OSError as error:
            log.info("compiling in one process (the helper could not start: %s)", error)
            return None
        return cls(process)

    def _read_stdout(self) -> None:
        for line in self.process.stdout:
            with self.changed:
                self.written.add(line.decode(errors="replace").strip())
                self.changed.notify_all()
        with self.changed:
            self.ended = True
            self.changed.notify_all()

    def _read_stderr(self) -> None:
        for line in self.process.stderr:
            self.errors = [*self.errors[-9:], line.decode(errors="replace").rstrip()]

    def wait_for(self, name: str, timeout: float) -> bool:
        """Wait until the helper has written ``name`` (True) or ended without it, or
        ``timeout`` passed (False: then it is stopped)."""
        with self.changed:
            done = self.changed.wait_for(lambda: name in self.written or self.ended, timeout)
        if not done:
            self.stop()
        return name in self.written

    def stop(self) -> None:
        """End the helper (killed if still running) and read the rest of its stderr."""
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait()
        self._stderr.join(timeout=5.0)


def _cache_base() -> str:
    """The base folder this process compiles below (``kernels.version``): the helper must
    compile into the same one."""
    import numba

    return os.path.dirname(numba.config.CACHE_DIR)


def _waiting(dispatcher, helper: _Helper):
    """``dispatcher.compile`` that first waits until the helper has written it."""
    compile_here = type(dispatcher).compile.__get__(dispatcher)
    name = dispatcher.py_func.__name__

    asked = []  # Numba calls compile once per call site: wait, and report, the first time

    def compile(sig):
        if not asked:
            asked.append(sig)
            start = time.perf_counter()
            if helper.wait_for(name, HELPER_TIMEOUT):
                waited = time.perf_counter() - start
                log.debug("waited %.1f s for the compile helper's %s", waited, name)
            else:
                helper.stop()  # its exit status and the last of its stderr, for the message
                tail = helper.errors[-1:]
                log.info(
                    "the compile helper did not write %s (exit %s%s); compiling it here",
                    name,
                    helper.process.returncode,
                    f": {tail[0]}" if tail else "",
                )
        return compile_here(sig)

    return compile


if __name__ == "__main__":
    raise SystemExit(_helper_main(sys.argv[1:]))
