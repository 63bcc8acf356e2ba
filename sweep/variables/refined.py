"""The variables of a sweep's refined runs (``refine``: the same points at Δt_p/2, /4, /8
from the base run's final state, numerics §11) and the verdict on them, declared once
(``declaration.Variable``); ``maps.MAP_VARIABLES`` holds them among the sweep's maps."""

from __future__ import annotations

from sweep.variables.declaration import Variable as MapVariable

REFINED_VARIABLES: dict[str, MapVariable] = {
    "refined_tip_amplitude": MapVariable(
        ("refinement",),
        "f8",
        "1",
        "tip_amplitude of the same point run at time_step / refinement",
        computed_by="sweep.engine.refinement.refined",
    ),
    "refined_period": MapVariable(
        ("refinement",),
        "i4",
        "1",
        "period of the same point run there: the period its window repeats with within "
        "period_tol, settled or not (refined_steady)",
        computed_by="sweep.engine.refinement.refined",
    ),
    "refined_lyapunov": MapVariable(
        ("refinement",),
        "f8",
        "1",
        "leading Lyapunov exponent of the same point run there",
        computed_by="sweep.engine.refinement.refined",
    ),
    "refined_floquet_modulus": MapVariable(
        ("refinement",),
        "f8",
        "1",
        "floquet_modulus of the same point run there",
        computed_by="sweep.engine.refinement.refined",
    ),
    "refined_steady": MapVariable(
        ("refinement",),
        "i1",
        "1",
        "steady of the same point run there (from the base run's final state)",
        computed_by="sweep.engine.refinement.refined",
        flags="yes_no",
    ),
    "dt_sensitive": MapVariable(
        (),
        "i1",
        "1",
        "1 where a refined run changes the period, takes |mu| across 1 or moves it by more "
        "than refine_tol of its size, or moves an exponent by more than its error plus "
        "refine_tol of its size (an amplitude that jitters, as chaos does, is not a flag); "
        "why: dt_sensitive_reason, which also says whether the behaviour or only a number "
        "is in doubt",
        computed_by="sweep.engine.refinement.refined",
        flags="yes_no",
    ),
    "dt_sensitive_reason": MapVariable(
        (),
        "i1",
        "1",
        "why dt_sensitive is set: the bits of the reasons any refined run gives (0: none)",
        computed_by="sweep.engine.refinement.refined",
        flags="dt_reason",
    ),
}
