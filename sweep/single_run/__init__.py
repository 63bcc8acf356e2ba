"""One run of the model and its file: ``sweep.simulate``, and a sweep point rerun as one.

- ``simulation``: :func:`simulate`, validate, call the kernels once, return a Dataset;
- ``plan``: a run's arguments checked and its step grid, cost and start worked out;
- ``kernel_loop``: the kernel's advance in slices, impacts and Lyapunov exponents;
- ``state``: a run's final state as variables, and a state to start from;
- ``point_run``: :func:`point`, one point of a sweep file rerun with its numerics."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    "point": "point_run",
    "simulate": "simulation",
    **dict.fromkeys(
        ("CLOCK", "node_coordinate", "read_start"),
        "state",
    ),
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
