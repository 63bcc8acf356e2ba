"""Every figure: the maps of a sweep's file, a branch, a basin and one run's panels.

- ``maps``: the maps a sweep draws (``PLOTS``, ``default_figures``);
- ``names``: their names, for the command line without matplotlib;
- ``common``: what every map shares (selection, axes, panels, colour bars);
- ``grid_maps``: maps over ω against a second axis;
- ``curves``: the orbit diagram and response curves;
- ``spectral``: the spectral map;
- ``floquet_map``: the leading Floquet multiplier's map;
- ``basins``: the basin map and the impact map;
- ``branch``: the figure of a branch of periodic orbits;
- ``run``: the paper's four panels of one run."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    "MAP_NAMES": "names",
    "impact_map": "basins",
    **dict.fromkeys(
        ("branch_figure", "is_branch_file"),
        "branch",
    ),
    "select": "common",
    **dict.fromkeys(
        ("default_figures", "PLOTS", "unavailable"),
        "maps",
    ),
    "run_figure": "run",
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
