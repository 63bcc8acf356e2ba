"""What a sweep is before it runs: its grid, fixed parameters, numerics, continuation and
limits, each value validated by its rule (style §10).

- ``axes``: one axis of the grid (list, scalar or start/stop/num table);
- ``grid``: :class:`SweepSpec`, the whole specification, and its JSON;
- ``grid_file``: the TOML file of ``python -m sweep run grid.toml``;
- ``numerics``: the numerics' defaults and rules;
- ``limits``: what a sweep or run will cost, estimated before any work, and the limits;
- ``stability``: the time step against the beam, the drive and the slider's offset;
- ``defaults``: the main job's sweep (the README's quick start)."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    **dict.fromkeys(
        ("DEFAULT_CHUNK_SIZE", "DEFAULT_FIXED", "DEFAULT_GRID", "DEFAULT_NUMERICS"),
        "defaults",
    ),
    **dict.fromkeys(
        ("make_spec", "spec_from_json", "SweepSpec"),
        "grid",
    ),
    "load_sweep_file": "grid_file",
    **dict.fromkeys(
        ("check_limits", "check_run", "LIMITS_DEFAULTS", "run_memory"),
        "limits",
    ),
    **dict.fromkeys(
        ("check_numerics", "NUMERICS", "numerics_given", "SweepNumerics"),
        "numerics",
    ),
    **dict.fromkeys(
        ("check_offset", "check_run_step", "squares_out_of_range"),
        "stability",
    ),
}
_MODULES = ("limits",)  # modules of the wing exported as themselves

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
