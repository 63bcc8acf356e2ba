"""The variables of one run's file (``simulate``), declared once with their units and long
names (style §5): the tip, slider and contact signals the kernel samples, the energy account,
the run's summaries, its Lyapunov exponents and its impacts, one entry per contact onset.
The sweep's map variables are in ``sweep.variables``."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from kernels import COLUMN, EVENT_COLUMNS, SAMPLE_COLUMNS, STICK_COLUMNS
from sweep.variables.declaration import Variable, declared

if TYPE_CHECKING:  # xarray is imported where a Dataset is built: `import sweep` stays light
    import xarray as xr

# what fills each table's variables
SIGNALS = "sweep.variables.run.run_dataset"
RUN = "sweep.single_run.simulation.simulate"
EXPONENTS = "sweep.single_run.kernel_loop.lyapunov_variables"
IMPACTS = "sweep.variables.run.impact_variables"
STICKS = "sweep.variables.run.stick_variables"


def _v(dims: tuple[str, ...], units: str, long_name: str, source: str, **more) -> Variable:
    return Variable(dims, more.pop("dtype", "f8"), units, long_name, computed_by=source, **more)


# the kernel records those named in containers.SAMPLE_COLUMNS, in that column; the others
# are derived here (run_dataset)
RUN_VARIABLES: dict[str, Variable] = {
    "tip": _v(("time",), "1", "beam tip displacement u(0,t)", SIGNALS),
    "tip_velocity": _v(("time",), "1", "beam tip velocity u_t(0,t)", SIGNALS),
    "slider": _v(("time",), "1", "slider position x(t)", SIGNALS),
    "slider_velocity": _v(("time",), "1", "slider velocity x'(t)", SIGNALS),
    "contact_force": _v(
        ("time",),
        "1",
        "force of the tip on the slider, kappa*[(u0-x-g2)+ - (x-g1-u0)+], positive towards +x",
        SIGNALS,
    ),
    "support": _v(
        ("time",),
        "1",
        "support displacement phi(t) = E sin(omega t)",
        SIGNALS,
    ),
    "kinetic_energy": _v(("time",), "1", "beam kinetic energy 1/2 v'Wv", SIGNALS),
    "elastic_energy": _v(
        ("time",),
        "1",
        "beam elastic energy -1/2 a2 w'WHw, w relative to the support",
        SIGNALS,
    ),
    "contact_energy": _v(("time",), "1", "energy stored in the compressed stop", SIGNALS),
    "slider_energy": _v(("time",), "1", "slider kinetic energy 1/2 m x'^2", SIGNALS),
    "support_work": _v(
        ("time",),
        "1",
        "work done on the beam by the support since t = 0",
        SIGNALS,
    ),
    "viscous_dissipation": _v(
        ("time",),
        "1",
        "energy dissipated by Kelvin-Voigt viscosity since t = 0",
        SIGNALS,
    ),
    "total_energy": _v(
        ("time",),
        "1",
        "kinetic + elastic + contact + slider energy",
        SIGNALS,
    ),
    "energy_balance_error": _v(
        ("time",),
        "1",
        "total_energy(t) - total_energy(0) - support_work + viscous_dissipation",
        SIGNALS,
    ),
}


# the energy account (with energy=True): the kernel's columns from kinetic_energy on, and
# the two derived from them
ENERGY_VARIABLES = (
    *SAMPLE_COLUMNS[SAMPLE_COLUMNS.index("kinetic_energy") :],
    "total_energy",
    "energy_balance_error",
)


RUN_SUMMARIES: dict[str, Variable] = {
    "n_impacts": _v((), "1", "number of impacts (contact onsets)", RUN),
    "contact_fraction": _v(
        (),
        "1",
        "fraction of time steps with the tip in contact",
        RUN,
    ),
    "max_penetration": _v(
        (),
        "1",
        "largest penetration of the tip into a stop",
        RUN,
    ),
    "max_contact_force": _v((), "1", "largest |contact_force|", RUN),
    "stick_fraction": _v(
        (),
        "1",
        "fraction of the run's time the rail's friction holds the slider at rest (stick phases)",
        RUN,
    ),
}


LYAPUNOV_VARIABLES: dict[str, Variable] = {
    "lyapunov": _v(
        ("exponent",),
        "1",
        "largest Lyapunov exponents of the HHT map per unit time (tangent map, numerics §9)",
        EXPONENTS,
    ),
    "lyapunov_running": _v(
        ("lyapunov_time", "exponent"),
        "1",
        "running estimate of the Lyapunov exponents: log-norm sums over the time so far",
        EXPONENTS,
    ),
}


COORDINATES: dict[str, Variable] = {
    "time": _v(("time",), "1", "nondimensional time", SIGNALS),
    "y": _v(("y",), "1", "position along the beam, 0 = free end (tip), 1 = clamp", SIGNALS),
    "exponent": _v(
        ("exponent",), "1", "Lyapunov exponent, by decreasing value", EXPONENTS, dtype="i8"
    ),
    "lyapunov_time": _v(("lyapunov_time",), "1", "time of the renormalisation", EXPONENTS),
}
# the beam's shape at each sample (snapshots=True)
BEAM = _v(("time", "y"), "1", "beam displacement u(y,t), true coordinates", SIGNALS)


def run_dataset(
    samples: np.ndarray, time: np.ndarray, snaps: np.ndarray | None, energy: bool
) -> xr.Dataset:
    """Dataset of one run from the kernel's sample rows (columns containers.COLUMN)."""
    data = {}
    col = COLUMN
    for name, v in RUN_VARIABLES.items():
        if name in ENERGY_VARIABLES and not energy:
            continue
        if name in SAMPLE_COLUMNS:
            values = samples[:, SAMPLE_COLUMNS.index(name)]
        elif name == "total_energy":
            parts = [col.kinetic_energy, col.elastic_energy, col.contact_energy, col.slider_energy]
            values = samples[:, parts].sum(axis=1)
        else:
            total = data["total_energy"].values
            values = (
                total
                - total[0]
                - samples[:, col.support_work]
                + samples[:, col.viscous_dissipation]
            )
        data[name] = declared(v, values)
    coords = {"time": declared(COORDINATES["time"], time)}
    if snaps is not None:
        M = snaps.shape[1] - 1
        coords["y"] = declared(COORDINATES["y"], np.arange(M + 1) / M)
        data["beam"] = declared(BEAM, snaps)
    import xarray as xr

    return xr.Dataset(data, coords=coords)


# --- a run's impacts: one entry per contact onset (kernels.step.record.impact_event) ---
IMPACT_VARIABLES: dict[str, Variable] = {
    "impact_time": _v(
        ("impact",),
        "1",
        "time of the contact onset, where the free-flight gap u(0,t) - x(t) crosses the stop",
        IMPACTS,
    ),
    "impact_stop": _v(
        ("impact",),
        "1",
        "stop struck: 1 the stop at x + g2 (upper), -1 the stop at x - g1",
        IMPACTS,
        dtype="i1",
        flags="stop",
    ),
    "impact_tip_velocity": _v(
        ("impact",),
        "1",
        "tip velocity u_t(0,t) at the last step before the onset",
        IMPACTS,
    ),
    "impact_slider_velocity": _v(
        ("impact",),
        "1",
        "slider velocity x'(t) at the last step before the onset",
        IMPACTS,
    ),
    "impact_velocity": _v(
        ("impact",),
        "1",
        "impact velocity |u_t(0,t) - x'(t)| at the last step before the onset (the approach)",
        IMPACTS,
    ),
    "impact_phase": _v(
        ("impact",),
        "rad",
        "drive phase omega t mod 2 pi at the onset",
        IMPACTS,
    ),
    "impact_duration": _v(
        ("impact",),
        "1",
        "time from the onset to where the gap crosses the stop back; NaN: in contact at the "
        "run's end",
        IMPACTS,
    ),
    "impact_peak_force": _v(
        ("impact",),
        "1",
        "largest |contact force| over the contact",
        IMPACTS,
    ),
}


def impact_variables(events: np.ndarray, omega: float) -> dict:
    """The ``impact``-dimension variables of a run from its events (rows of
    ``containers.EVENT_COLUMNS``), as declared."""
    col = {name: events[:, j] for j, name in enumerate(EVENT_COLUMNS)}
    values = {
        "impact_time": col["impact_time"],
        "impact_stop": col["impact_stop"],
        "impact_tip_velocity": col["impact_tip_velocity"],
        "impact_slider_velocity": col["impact_slider_velocity"],
        "impact_velocity": np.abs(col["impact_tip_velocity"] - col["impact_slider_velocity"]),
        "impact_phase": np.mod(omega * col["impact_time"], 2.0 * np.pi),
        "impact_duration": col["impact_duration"],
        "impact_peak_force": col["impact_peak_force"],
    }
    return {name: declared(IMPACT_VARIABLES[name], data) for name, data in values.items()}


# --- the slider's stick phases on the rail (F_r > 0): one entry each (record.stick_event) -----
STICK_VARIABLES: dict[str, Variable] = {
    "stick_time": _v(
        ("stick",),
        "1",
        "time the slider comes to rest on the rail, where its velocity reaches 0",
        STICKS,
    ),
    "stick_position": _v(
        ("stick",),
        "1",
        "slider position x where the rail's friction holds it",
        STICKS,
    ),
    "stick_slider_velocity": _v(
        ("stick",),
        "1",
        "slider velocity x'(t) at the start of the step it comes to rest in (0: from rest)",
        STICKS,
    ),
    "stick_duration": _v(
        ("stick",),
        "1",
        "time from the onset to the start of the step the slider slips again; NaN: stuck at "
        "the run's end",
        STICKS,
    ),
    "stick_peak_force": _v(
        ("stick",),
        "1",
        "largest |friction force| holding the slider over the phase (at most F_r)",
        STICKS,
    ),
}


def stick_variables(sticks: np.ndarray) -> dict:
    """The ``stick``-dimension variables of a run from its stick phases (rows of
    ``containers.STICK_COLUMNS``), as declared."""
    return {
        name: declared(STICK_VARIABLES[name], sticks[:, j]) for j, name in enumerate(STICK_COLUMNS)
    }


def stick_fraction(sticks: np.ndarray, t0: float, t_end: float) -> float:
    """The fraction of the run from ``t0`` to ``t_end`` that its stick phases hold, an open
    one (duration NaN) counted to the end; 0 without friction or phases."""
    if t_end <= t0 or sticks.shape[0] == 0:
        return 0.0
    start = sticks[:, STICK_COLUMNS.index("stick_time")]
    duration = sticks[:, STICK_COLUMNS.index("stick_duration")]
    held = np.where(np.isnan(duration), t_end - start, duration)
    return float(held.sum() / (t_end - t0))


# a run's clock and drive after its last step: what continuing it bitwise needs
# (sweep.single_run.state.final_state)
CLOCK: dict[str, Variable] = {
    "final_time": _v((), "1", "time at the end of the run", RUN),
    "final_step": _v((), "1", "time steps taken since t = 0", RUN, dtype="i8"),
    "final_drive_cos": _v(
        (), "1", "cos(omega t) at the end of the run, as the kernel carried it", RUN
    ),
    "final_drive_sin": _v(
        (), "1", "sin(omega t) at the end of the run, as the kernel carried it", RUN
    ),
    "final_xprev": _v((), "1", "slider position one step before the end (staggered scheme)", RUN),
    "final_support_work": _v((), "1", "work done by the support since t = 0", RUN),
    "final_viscous_dissipation": _v((), "1", "energy dissipated by viscosity since t = 0", RUN),
}
