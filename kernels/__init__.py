"""Numba kernels of the beam–slider model: arrays in, arrays out, integer status codes.

The wings (each with a face of its own, ``kernels/<wing>/__init__.py``):

- ``step``: one time step of the semi-discrete model, the HHT-α step (``step/hht.py``, read
  beside numerics §4–5) with its banded operator, coefficients, contact and rail laws
  (§14), events inside the step (§11), the split step, the tangent map (§9), the samples and
  statistics a step records, and a run's constants, factors and initial state
  (``prepare``);
- ``point``: one point over time: the single-run loop (``advance``), a point's time step,
  its schedule (start, transient blocks, window, finish: numerics §10), the reductions of
  its window, and the reference chunk kernel (one point after the other);
- ``lanes``: the same step and schedule for eight points at once, in one flat buffer and in
  vector registers, and the lane pool that runs a chunk through it.

Beside them: ``containers`` (the named tuples the kernels take and return, column tables
and codes: no Numba, so the user layer reads them without compiling anything), ``status``
(codes, with what each means and what to change), ``cancel`` (the stop flag the chunk
kernels read between blocks of steps), ``version`` (the kernels' hash, which names the
folder of Numba's on-disk cache) and ``jit`` (the one door to Numba).

This file is the face the user layer (``sweep/``) calls: it names everything ``sweep``
imports, and loads a name's module only when the name is first used, so that reading a
status code or a column table does not import Numba.
"""

from importlib import import_module

# name → the wing (or module) that names it in its face
_FACE = {
    **dict.fromkeys(
        (
            "COLUMN", "EVENT_COLUMNS", "FORCING_CONSISTENT", "FORCING_PAPER", "LAMBDA1_SQUARED",
            "PARAM", "RESOLVED_CONTACT", "SAMPLE_COLUMNS", "SCHEME_MONOLITHIC",
            "SCHEME_STAGGERED", "SPLIT_MAP", "STICK_COLUMNS", "ChunkConfig", "ChunkOutputs",
            "Lines", "Model", "Numerics", "Record", "Starts",
        ),
        "kernels.containers",
    ),
    **dict.fromkeys(("KERNELS_HASH", "source_files", "source_hash"), "kernels.version"),
    "new_flag": "kernels.cancel",
    "cached_signatures": "kernels.jit",
    **dict.fromkeys(
        (
            "max_contact_force", "max_penetration", "new_stats", "no_events", "sample",
        ),
        "kernels.step",
    ),
    **dict.fromkeys(("point_model", "prepare", "restart", "resume", "split_step"), "kernels.step"),
    "contact_resolution": "kernels.step",
    **dict.fromkeys(
        (
            "identity_tangents", "jacobian", "new_tangents", "no_tangents",
            "reference_frequency", "step_powers",
        ),
        "kernels.step",
    ),
    "advance": "kernels.point",
    **dict.fromkeys(("steps_per_period", "total_steps"), "kernels.point"),
    **dict.fromkeys(
        ("chunk_outputs", "detect_period", "N_STROBE_COMPONENTS", "orbit_scale"), "kernels.point"
    ),
    "run_chunk": "kernels.point",
    **dict.fromkeys(("run_chunk_batched", "run_pool"), "kernels.lanes"),
    **dict.fromkeys(("LANES", "buffer_size"), "kernels.lanes"),
    "helper_signatures": "kernels.lanes",
}  # fmt: skip
_MODULES = ("status",)  # a table of codes, kept a module

__all__ = sorted([*_FACE, *_MODULES])


def __getattr__(name: str):
    if name in _FACE:
        value = getattr(import_module(_FACE[name]), name)
    elif name in _MODULES:
        value = import_module(f"kernels.{name}")
    else:
        raise AttributeError(f"module 'kernels' has no attribute {name!r}")
    globals()[name] = value  # looked up once
    return value


def __dir__() -> list[str]:
    return __all__
