"""What the maps say beyond the kernels' numbers: arrays in, arrays out.

- ``spectra``: the spectral reductions of each task's tip samples;
- ``resonance``: resonance maps, branches along ω and the jumps between directions;
- ``verdict``: each point's regime and ``dt_sensitive`` (numerics §11);
- ``basins``: the attractors of a basin sweep and each one's basin."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    **dict.fromkeys(
        ("basin_variables", "INITIAL_STATE_AXES", "write_basins"),
        "basins",
    ),
    **dict.fromkeys(
        ("direction_jumps", "JUMP_RATIO", "resonance_maps", "same_branch"),
        "resonance",
    ),
    "spectral_reductions": "spectra",
}
_MODULES = ("verdict",)  # modules of the wing exported as themselves

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
