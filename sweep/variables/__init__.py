"""Every variable the project writes, declared once: dims, dtype, units, long name, flags
and where its numbers come from (style §5), each a :class:`Variable` and each written by
:func:`declared` (or, in a sweep's netCDF file, with :func:`declared_attributes`).

- ``declaration``: :class:`Variable`, ``declared`` and ``declared_attributes``, and a model
  parameter as a variable (``parameter``);
- ``maps``: the sweep maps' variables, coordinates and resonance maps, and their sizes;
- ``refined``: the refined runs' variables and the verdict on them (``refine``);
- ``run``: the variables of a run's file (``simulate``), its impacts, stick phases, clock;
- ``orbits``: an orbit's file, a branch's and the orbits of a sweep;
- ``basins``: a basin sweep's attractors;
- ``flags``: the CF flag tables (status, regime, orbit status, bifurcation, why a point
  is dt_sensitive);
- ``attributes``: what a variable's attributes say beyond units (methods, tolerances).

Imports only ``sweep.params`` and the kernels' face (status codes, sample columns)."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    **dict.fromkeys(
        ("lyapunov_attributes", "numeric_attributes"),
        "attributes",
    ),
    **dict.fromkeys(
        ("BASIN_COORDINATES", "BASIN_VARIABLES", "FEATURES"),
        "basins",
    ),
    **dict.fromkeys(
        ("declared", "declared_attributes", "entry", "parameter", "Variable"),
        "declaration",
    ),
    **dict.fromkeys(
        (
            "BEHAVIOUR_CHANGED",
            "BIFURCATIONS",
            "CHAOTIC",
            "DT_REASONS",
            "EXPONENT_MOVED",
            "FLAG",
            "flag_attributes",
            "FLAG_TABLES",
            "INVALID",
            "MULTIPLIER_MOVED",
            "NEUTRAL",
            "NOT_SETTLED",
            "ONE_RUN_FAILED",
            "ORBIT_STATUS",
            "PERIOD_CHANGED",
            "PERIODIC",
            "REGIMES",
            "SIGN_CHANGED",
            "STABILITY_CHANGED",
            "SWEEP_ORBIT_STATUS",
            "UNRESOLVED",
        ),
        "flags",
    ),
    **dict.fromkeys(
        (
            "CORE",
            "extra_size",
            "FORCE",
            "FROM_STATE",
            "KERNEL_SOURCES",
            "map_bytes_per_point",
            "MAP_COORDINATES",
            "MAP_VARIABLES",
            "map_variables",
            "MapVariable",
            "resonance_peak_count",
            "RESONANCE_VARIABLES",
        ),
        "maps",
    ),
    **dict.fromkeys(
        (
            "BRANCH_FROM_ORBIT",
            "BRANCH_VARIABLES",
            "ORBIT_COORDINATES",
            "ORBIT_STATE",
            "ORBIT_VARIABLES",
            "SWEEP_ORBIT_VARIABLES",
        ),
        "orbits",
    ),
    **dict.fromkeys(
        (
            "CLOCK",
            "COORDINATES",
            "ENERGY_VARIABLES",
            "IMPACT_VARIABLES",
            "impact_variables",
            "LYAPUNOV_VARIABLES",
            "run_dataset",
            "RUN_SUMMARIES",
            "RUN_VARIABLES",
            "stick_fraction",
            "STICK_VARIABLES",
            "stick_variables",
        ),
        "run",
    ),
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
