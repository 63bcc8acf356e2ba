"""Beam with a slider: single runs and sweeps (with continuation) of the model of Dumont,
Kuttler & Shillor (J. Eng. Math. 47, 2003), with the numerics of docs/numerics.md.

The public API. Each name is loaded from its wing when first used, so that ``import
sweep`` (and the command line's ``--help``) does not import NumPy's neighbours, xarray,
dask or Numba.
"""

from sweep.faces import lazy
from sweep.version import __version__

# name → the wing that provides it
_FACE = {
    "run": "engine",
    "simulate": "single_run",
    "point": "single_run",
    "find_orbit": "orbits",
    "continue_orbit": "orbits",
    "continue_orbits": "orbits",
    "find_orbits": "orbits",
    "SweepError": "errors",
    "LimitError": "errors",
    "SimulationError": "errors",
    "LIMITS_DEFAULTS": "spec",
}

__all__ = ["__version__", *_FACE]
__getattr__, __dir__ = lazy(__name__, _FACE)
