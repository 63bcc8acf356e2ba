"""How a wing's face names its public API and loads each name from the module behind it
when the name is first used: importing one name (the command line's option tables, the
default sweep) does not import the whole wing and the libraries its other modules need
(xarray, SciPy, matplotlib, Numba), so ``import sweep`` and ``--help`` stay fast."""

from __future__ import annotations

import sys
from collections.abc import Callable
from importlib import import_module


def lazy(
    package: str, table: dict[str, str], modules: tuple[str, ...] = ()
) -> tuple[Callable, Callable]:
    """(``__getattr__``, ``__dir__``) of the face of ``package``: ``table`` maps each public
    name to the module of the wing that defines it (by its stem), ``modules`` names the
    wing's modules that the face exports as themselves."""

    def __getattr__(name: str):
        if name in table:
            value = getattr(import_module(f"{package}.{table[name]}"), name)
        elif name in modules:
            value = import_module(f"{package}.{name}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        setattr(sys.modules[package], name, value)  # looked up once
        return value

    def __dir__() -> list[str]:
        return sorted({*table, *modules, *vars(sys.modules[package])})

    return __getattr__, __dir__
