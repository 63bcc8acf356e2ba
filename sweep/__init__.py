"""Beam with a slider: single runs and sweeps (with continuation) of the model of Dumont,
Kuttler & Shillor (J. Eng. Math. 47, 2003), with the numerics of docs/numerics.md."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("beam-slider-sweep")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0+unknown"

import sys  # noqa: E402

try:  # NumPy, xarray, dask and the kernels take seconds to import
    from sweep.engine import run
    from sweep.errors import SweepError
    from sweep.limits import LIMITS_DEFAULTS, LimitError
    from sweep.orbit import find_orbit
    from sweep.orbit_branch import continue_orbit, continue_orbits
    from sweep.orbits_of_sweep import find_orbits
    from sweep.point import point
    from sweep.run_loop import SimulationError
    from sweep.simulate import simulate
except KeyboardInterrupt:
    # `python -m sweep` (argv[0] is "-m" while the package is found) stopped before its CLI
    # could catch Ctrl-C: a message, not a traceback of the imports (issue 19)
    if sys.argv[:1] == ["-m"]:
        sys.stderr.write("interrupted while starting: nothing was done\n")
        raise SystemExit(130) from None
    raise

__all__ = [
    "SimulationError", "simulate", "__version__", "run", "point", "SweepError", "LimitError",
    "LIMITS_DEFAULTS", "find_orbit", "continue_orbit",
    "find_orbits", "continue_orbits",
]  # fmt: skip
