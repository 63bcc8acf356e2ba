"""Beam with a slider: single runs and sweeps (with continuation) of the model of Dumont,
Kuttler & Shillor (J. Eng. Math. 47, 2003), with the numerics of NOTES.md."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("beam-slider-sweep")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0+unknown"

from sweep.simulate import SimulationError, simulate  # noqa: E402

__all__ = ["SimulationError", "simulate", "__version__"]

from sweep.engine import run  # noqa: E402
from sweep.errors import SweepError  # noqa: E402
from sweep.limits import LIMITS_DEFAULTS, LimitError  # noqa: E402
from sweep.point import point  # noqa: E402

__all__ += ["run", "point", "SweepError", "LimitError", "LIMITS_DEFAULTS"]
