"""The one door to Numba: every kernel module takes ``njit`` (and what else it needs of
Numba) from here, so that Numba is configured before any kernel is decorated.

- Numba's cache checks only a function's own file, so a kernel inlining one from an edited
  file would load stale: each version of the kernels (a hash of all their files,
  ``kernels.version``) compiles into a folder of its own. Numba reads the folder when a
  ``cache=True`` function is decorated, hence here, before the first decoration.
- The batched kernel (``kernels/lanes``) relies on LLVM's SLP vectoriser, which Numba leaves
  off by default. It changes no result: without fastmath LLVM keeps every IEEE operation.
"""

import numba
from numba import njit, types
from numba.extending import intrinsic

from kernels import version

numba.config.SLP_VECTORIZE = 1
CACHE_FOLDER = version.use_keyed_cache()


def cached_signatures(dispatcher) -> list | None:
    """The signatures Numba's on-disk cache holds for a ``cache=True`` kernel (its index,
    read as Numba reads it: Numba has no public way to ask): [] if none, None if unsure."""
    try:
        return [key[0] for key in dispatcher._cache._cache_file._load_index()]
    except FileNotFoundError:
        return []
    except Exception:  # noqa: BLE001 (Numba's internals: unsure)
        return None


__all__ = ["CACHE_FOLDER", "cached_signatures", "intrinsic", "njit", "types"]
