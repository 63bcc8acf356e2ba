"""This package's version, from its installed metadata (``0+unknown`` in a source tree that
was never installed)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("beam-slider-sweep")
except PackageNotFoundError:  # running from a source tree
    __version__ = "0+unknown"

__all__ = ["__version__"]
