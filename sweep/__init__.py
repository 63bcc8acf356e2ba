"""Beam with a slider: single runs and sweeps (with continuation) of the model of Dumont,
Kuttler & Shillor (J. Eng. Math. 47, 2003), with the numerics of docs/numerics.md.

The public API. Each name is loaded from its wing when first used, so that ``import
sweep`` (and the command line's ``--help``) does not import NumPy's neighbours, xarray,
dask or Numba.
"""

from importlib import import_module

from sweep.version import __version__

# name → the wing that provides it
_FACE = {
    "run": "sweep.engine",
    "simulate": "sweep.single_run",
    "point": "sweep.single_run",
    "find_orbit": "sweep.orbits",
    "continue_orbit": "sweep.orbits",
    "continue_orbits": "sweep.orbits",
    "find_orbits": "sweep.orbits",
    "SweepError": "sweep.errors",
    "LimitError": "sweep.errors",
    "SimulationError": "sweep.errors",
    "LIMITS_DEFAULTS": "sweep.spec",
}

__all__ = ["__version__", *_FACE]


def __getattr__(name: str):
    if name not in _FACE:
        raise AttributeError(f"module 'sweep' has no attribute {name!r}")
    value = getattr(import_module(_FACE[name]), name)
    globals()[name] = value  # looked up once
    return value


def __dir__() -> list[str]:
    return sorted(set(__all__) | set(globals()))
