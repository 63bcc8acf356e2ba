"""Periodic orbits as users ask for them: one orbit, its branch, and the orbits of a sweep.

- ``orbit``: :func:`find_orbit`, an orbit from a settled run or a given state;
- ``branches``: :func:`continue_orbit`, a branch along a parameter and the switch at a
  period doubling;
- ``continuation``: the pseudo-arclength loop and its located bifurcations;
- ``of_sweep``: :func:`find_orbits`, every settled periodic point of a sweep file."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    **dict.fromkeys(
        ("continue_orbit", "continue_orbits"),
        "branches",
    ),
    "find_orbits": "of_sweep",
    "find_orbit": "orbit",
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
