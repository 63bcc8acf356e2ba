"""``sweep.run``: a grid's chunks on dask, each one kernel call and its reductions,
persisted and written as they arrive.

- ``runner``: :func:`run`, from a spec to the finished file;
- ``compute``: one chunk of points, the function a dask task runs;
- ``refinement``: its refined runs from the final states, and the verdict on them;
- ``dispatch``: the chunks as tasks, submitted, checked, watched;
- ``scheduler``: the dask client, a local cluster or a scheduler that answers;
- ``warmup``: the batched kernel's cold compile shared with a helper process."""

from sweep.faces import lazy

# name → the module of this wing that defines it, loaded when the name is first used
_FACE = {
    "compute_points": "compute",
    "on_disk": "warmup",
    "run": "runner",
    "warm_sweep_kernels": "runner",
}
_MODULES = ()

__all__ = sorted([*_FACE, *_MODULES])
__getattr__, __dir__ = lazy(__name__, _FACE, _MODULES)
