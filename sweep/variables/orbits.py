"""The variables of the periodic-orbit files, declared once (style §5): one orbit
(``sweep.find_orbit``), a branch of them (``sweep.continue_orbit``: each orbit variable
along ``point``, with the branch's parameter and its bifurcations) and the orbits of a
sweep's periodic points (``sweep.find_orbits``: on the sweep's grid)."""

from __future__ import annotations

from sweep.variables.declaration import Variable

ORBIT = "sweep.orbits.orbit.orbit_dataset"
VALUES = "sweep.orbits.orbit.orbit_values"
SERIES = "sweep.orbits.orbit.time_series"


def _state(long_name: str, dims: tuple[str, ...] = ()) -> Variable:
    return Variable(
        dims, "f8", "1", long_name + " of the orbit at drive phase 0", computed_by=ORBIT
    )


def _series(long_name: str) -> Variable:
    return Variable(("orbit_time",), "f8", "1", long_name + " over the orbit", computed_by=SERIES)


# --- one orbit ---------------------------------------------------------------------------
ORBIT_VARIABLES: dict[str, Variable] = {
    "orbit_status": Variable(
        (), "i1", None, "whether Newton found the orbit", computed_by=ORBIT, flags="orbit_status"
    ),
    "newton_residual": Variable(
        (), "f8", "1", "relative residual |W(Phi^n(z) - z)|/|W z|", computed_by=ORBIT
    ),
    "newton_iterations": Variable((), "i8", "1", "Newton (Broyden) steps taken", computed_by=ORBIT),
    "period": Variable((), "i8", "1", "period of the orbit in drive periods", computed_by=ORBIT),
    "status": Variable(
        (),
        "i1",
        None,
        "kernel status of the orbit's run (as a sweep point's)",
        computed_by=ORBIT,
        flags="status",
    ),
    "floquet_modulus": Variable(
        ("multiplier",),
        "f8",
        "1",
        "Floquet multiplier modulus |mu|, by decreasing modulus (a neutral pair first)",
        computed_by=VALUES,
    ),
    "floquet_argument": Variable(
        ("multiplier",), "f8", "rad", "Floquet multiplier argument arg(mu)", computed_by=VALUES
    ),
    "neutral_multipliers": Variable(
        (),
        "i8",
        "1",
        "multipliers 1 of the free slider's family (an orbit without impacts), set apart",
        computed_by=VALUES,
    ),
    "stable": Variable(
        (),
        "i1",
        None,
        "every multiplier but the neutral ones within the unit circle",
        computed_by=VALUES,
        flags="yes_no",
    ),
    "tip_amplitude": Variable(
        (),
        "f8",
        "1",
        "tip amplitude, half the peak-to-peak u(0,t) over the orbit",
        computed_by=VALUES,
    ),
    "impacts_per_period": Variable(
        (), "f8", "1", "contact onsets per drive period over the orbit", computed_by=VALUES
    ),
    "stop_excursion": Variable(
        (),
        "f8",
        "1",
        "largest excursion of the gap u(0) - x beyond the nearer stop (> 0: penetration, "
        "< 0: clearance)",
        computed_by=VALUES,
    ),
    # the orbit's state z at drive phase 0 (numerics §9), on the node coordinate
    "orbit_u": _state("beam displacement u_i", ("node",)),
    "orbit_v": _state("beam velocity v_i", ("node",)),
    "orbit_a": _state("beam acceleration a_i (HHT state)", ("node",)),
    "orbit_x": _state("slider position x"),
    "orbit_xdot": _state("slider velocity x'"),
    "orbit_xddot": _state("slider acceleration x'' (HHT state)"),
    "orbit_contact_force": _state("contact force fc"),
    # the orbit over its n periods, at the numerics' samples per period
    "tip": _series("tip displacement u(0,t)"),
    "tip_velocity": _series("tip velocity"),
    "slider": _series("slider position x(t)"),
    "slider_velocity": _series("slider velocity"),
    "contact_force": _series("contact force fc(t)"),
}
ORBIT_COORDINATES: dict[str, Variable] = {
    "orbit_time": Variable(
        ("orbit_time",),
        "f8",
        "1",
        "time from drive phase 0 over the orbit's n periods",
        computed_by=SERIES,
    ),
}
# the orbit's state variables, in the order of z (numerics §9)
ORBIT_STATE = tuple(
    name for name in ORBIT_VARIABLES if name.startswith("orbit_") and name != "orbit_status"
)

# --- a branch: each point an orbit ---------------------------------------------------------
BRANCH = "sweep.orbits.branches.branch_dataset"
# the orbit variables a branch keeps, each along point
BRANCH_FROM_ORBIT = (
    "tip_amplitude",
    "status",
    "newton_residual",
    "newton_iterations",
    "impacts_per_period",
    "stop_excursion",
    "neutral_multipliers",
    "stable",
    "floquet_modulus",
    "floquet_argument",
    *ORBIT_STATE,
)
BRANCH_VARIABLES: dict[str, Variable] = {
    **{
        name: ORBIT_VARIABLES[name]._replace(dims=("point", *ORBIT_VARIABLES[name].dims))
        for name in BRANCH_FROM_ORBIT
    },
    "bifurcation": Variable(
        ("point",),
        "i1",
        None,
        "bifurcation located at this point of the branch",
        computed_by="sweep.orbits.continuation.trace",
        flags="bifurcation",
    ),
}

# --- the orbits of a sweep's periodic points, on its grid ----------------------------------
OF_SWEEP = "sweep.orbits.of_sweep.find_orbits"
SWEEP_ORBIT_VARIABLES: dict[str, Variable] = {
    "orbit_status": Variable(
        (),
        "i1",
        None,
        "whether Newton found the point's orbit",
        computed_by=OF_SWEEP,
        flags="sweep_orbit_status",
    ),
    "newton_residual": Variable(
        (),
        "f8",
        "1",
        "relative residual |W(Phi^n(z) - z)|/|W z| of the orbit",
        computed_by=OF_SWEEP,
    ),
    "period": Variable(
        (), "i8", "1", "period of the orbit in drive periods (0: none found)", computed_by=OF_SWEEP
    ),
    "floquet_modulus": Variable(
        ("multiplier",),
        "f8",
        "1",
        "Floquet multiplier modulus, by decreasing modulus (a neutral pair first)",
        computed_by=OF_SWEEP,
    ),
    "floquet_argument": Variable(
        ("multiplier",), "f8", "rad", "Floquet multiplier argument", computed_by=OF_SWEEP
    ),
    "stable": Variable(
        (),
        "i1",
        "1",
        "1: every multiplier but the neutral ones within the unit circle",
        computed_by=OF_SWEEP,
    ),
    "neutral_multipliers": Variable(
        (), "i1", "1", "multipliers 1 of the free slider's family, set apart", computed_by=OF_SWEEP
    ),
    "time_step": Variable(
        (),
        "f8",
        "1",
        "time step of the orbit: the point's, or finer where the map jumps there",
        computed_by=OF_SWEEP,
    ),
}
