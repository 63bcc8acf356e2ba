"""One HHT-α step of the beam–slider system and everything it is built from (numerics §2–5,
§9, §11, §14): the wing a reader opens beside the numerics.

- ``hht``: the step itself (predict, contact solve, update) and its tangent;
- ``banded``: the banded operator ℍ and the pivot-free banded UL of the HHT matrix;
- ``coefficients``: the step's coefficients for a step of any length;
- ``constants``: a run's constants, factors and initial state, built once (``prepare``);
- ``rail``: the stops' contact law and the rail's damper, spring and Coulomb friction;
- ``events``: contact onsets and releases located inside a step;
- ``split``: the step split at a stop's crossing, each part with its own factors;
- ``tangent``: the tangent vectors' start, renormalisation (Lyapunov exponents) and
  runs of whole steps applied as powers of one matrix (the orbit's Jacobian);
- ``record``: a sample row, the energy account and a run's statistics;
- ``select``: a branch-free ``a if flag else b`` for the eight-lane step.

Imports only ``kernels.jit``, ``kernels.containers`` and ``kernels.status``."""

from kernels.step import banded, events, hht, rail
from kernels.step.coefficients import contact_resolution
from kernels.step.constants import carried_xprev, point_model, prepare, restart, resume
from kernels.step.events import crossed_stop, new_split_work
from kernels.step.hht import (
    add_step,
    drive,
    exact_phase,
    finite_gap,
    predict,
    resyncs,
    rotate_phase,
    slider_staggered,
    slider_step,
    solve_contact,
    staggered_refused,
    tangent_step,
    update_beam,
)
from kernels.step.rail import beyond_a_stop, stuck_step
from kernels.step.record import (
    impact_event,
    linear_fraction,
    max_contact_force,
    max_penetration,
    new_stats,
    no_events,
    sample,
    slider_loss,
    stick_event,
    too_deep,
    work_increments,
)
from kernels.step.split import split_step
from kernels.step.tangent import (
    apply_run,
    defer_step,
    identity_tangents,
    jacobian,
    new_tangents,
    no_powers,
    no_tangents,
    reference_frequency,
    renormalise,
    step_powers,
)

__all__ = [
    "add_step",
    "apply_run",
    "banded",
    "beyond_a_stop",
    "carried_xprev",
    "contact_resolution",
    "crossed_stop",
    "defer_step",
    "drive",
    "events",
    "exact_phase",
    "finite_gap",
    "hht",
    "identity_tangents",
    "impact_event",
    "jacobian",
    "linear_fraction",
    "max_contact_force",
    "max_penetration",
    "new_split_work",
    "new_stats",
    "new_tangents",
    "no_events",
    "no_powers",
    "no_tangents",
    "point_model",
    "predict",
    "prepare",
    "rail",
    "reference_frequency",
    "renormalise",
    "restart",
    "resume",
    "resyncs",
    "rotate_phase",
    "sample",
    "slider_loss",
    "slider_staggered",
    "slider_step",
    "solve_contact",
    "split_step",
    "staggered_refused",
    "step_powers",
    "stick_event",
    "stuck_step",
    "tangent_step",
    "too_deep",
    "update_beam",
    "work_increments",
]
