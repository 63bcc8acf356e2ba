"""The variables of one run's file (``simulate``), declared once with their units and long
names (style §5): the tip, slider and contact signals the kernel samples, the energy account,
the run's summaries, its Lyapunov exponents and its impacts, one entry per contact onset.
The sweep's map variables are in ``sweep.variables``."""

from __future__ import annotations

import numpy as np
import xarray as xr

from kernels import COLUMN, EVENT_COLUMNS, SAMPLE_COLUMNS, STICK_COLUMNS
from sweep.attributes import flag_attributes, with_attrs

# name: (units, long_name); the kernel records those named in containers.SAMPLE_COLUMNS, in
# that column; the others are derived here
RUN_VARIABLES: dict[str, tuple[str, str]] = {
    "tip": ("1", "beam tip displacement u(0,t)"),
    "tip_velocity": ("1", "beam tip velocity u_t(0,t)"),
    "slider": ("1", "slider position x(t)"),
    "slider_velocity": ("1", "slider velocity x'(t)"),
    "contact_force": (
        "1",
        "force of the tip on the slider, kappa*[(u0-x-g2)+ - (x-g1-u0)+], positive towards +x",
    ),
    "support": ("1", "support displacement phi(t) = E sin(omega t)"),
    "kinetic_energy": ("1", "beam kinetic energy 1/2 v'Wv"),
    "elastic_energy": (
        "1",
        "beam elastic energy -1/2 a2 w'WHw, w relative to the support",
    ),
    "contact_energy": ("1", "energy stored in the compressed stop"),
    "slider_energy": ("1", "slider kinetic energy 1/2 m x'^2"),
    "support_work": ("1", "work done on the beam by the support since t = 0"),
    "viscous_dissipation": (
        "1",
        "energy dissipated by Kelvin-Voigt viscosity since t = 0",
    ),
    "total_energy": ("1", "kinetic + elastic + contact + slider energy"),
    "energy_balance_error": (
        "1",
        "total_energy(t) - total_energy(0) - support_work + viscous_dissipation",
    ),
}


# the energy account (with energy=True): the kernel's columns from kinetic_energy on, and
# the two derived from them
ENERGY_VARIABLES = (
    *SAMPLE_COLUMNS[SAMPLE_COLUMNS.index("kinetic_energy") :],
    "total_energy",
    "energy_balance_error",
)


RUN_SUMMARIES: dict[str, tuple[str, str]] = {
    "n_impacts": ("1", "number of impacts (contact onsets)"),
    "contact_fraction": ("1", "fraction of time steps with the tip in contact"),
    "max_penetration": ("1", "largest penetration of the tip into a stop"),
    "max_contact_force": ("1", "largest |contact_force|"),
    "stick_fraction": (
        "1",
        "fraction of the run's time the rail's friction holds the slider at rest (stick phases)",
    ),
}


LYAPUNOV_VARIABLES: dict[str, tuple[str, str]] = {
    "lyapunov": (
        "1",
        "largest Lyapunov exponents of the HHT map per unit time (tangent map, numerics §9)",
    ),
    "lyapunov_running": (
        "1",
        "running estimate of the Lyapunov exponents: log-norm sums over the time so far",
    ),
}


COORDINATES: dict[str, tuple[str, str]] = {
    "time": ("1", "nondimensional time"),
    "y": ("1", "position along the beam, 0 = free end (tip), 1 = clamp"),
}


def run_dataset(
    samples: np.ndarray, time: np.ndarray, snaps: np.ndarray | None, energy: bool
) -> xr.Dataset:
    """Dataset of one run from the kernel's sample rows (columns containers.COLUMN)."""
    data = {}
    col = COLUMN
    for name, (units, long_name) in RUN_VARIABLES.items():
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
        data[name] = with_attrs(xr.DataArray(values, dims=("time",)), units, long_name)
    coords = {"time": with_attrs(xr.DataArray(time, dims=("time",)), *COORDINATES["time"])}
    if snaps is not None:
        M = snaps.shape[1] - 1
        coords["y"] = with_attrs(xr.DataArray(np.arange(M + 1) / M, dims=("y",)), *COORDINATES["y"])
        data["beam"] = with_attrs(
            xr.DataArray(snaps, dims=("time", "y")),
            "1",
            "beam displacement u(y,t), true coordinates",
        )
    return xr.Dataset(data, coords=coords)


# --- a run's impacts: one entry per contact onset (kernels.record.impact_event) ---------------
IMPACT_VARIABLES: dict[str, tuple[str, str]] = {
    "impact_time": (
        "1",
        "time of the contact onset, where the free-flight gap u(0,t) - x(t) crosses the stop",
    ),
    "impact_stop": ("1", "stop struck: 1 the stop at x + g2 (upper), -1 the stop at x - g1"),
    "impact_tip_velocity": ("1", "tip velocity u_t(0,t) at the last step before the onset"),
    "impact_slider_velocity": ("1", "slider velocity x'(t) at the last step before the onset"),
    "impact_velocity": (
        "1",
        "impact velocity |u_t(0,t) - x'(t)| at the last step before the onset (the approach)",
    ),
    "impact_phase": ("rad", "drive phase omega t mod 2 pi at the onset"),
    "impact_duration": (
        "1",
        "time from the onset to where the gap crosses the stop back; NaN: in contact at the "
        "run's end",
    ),
    "impact_peak_force": ("1", "largest |contact force| over the contact"),
}
# the impact variables that are CF flags: their table (attributes.FLAG_TABLES)
IMPACT_FLAGS = {"impact_stop": "stop"}


def impact_variables(events: np.ndarray, omega: float) -> dict:
    """The ``impact``-dimension variables of a run from its events (rows of
    ``containers.EVENT_COLUMNS``), for an ``xr.Dataset`` constructor."""
    col = {name: events[:, j] for j, name in enumerate(EVENT_COLUMNS)}
    values = {
        "impact_time": col["impact_time"],
        "impact_stop": col["impact_stop"].astype(np.int8),
        "impact_tip_velocity": col["impact_tip_velocity"],
        "impact_slider_velocity": col["impact_slider_velocity"],
        "impact_velocity": np.abs(col["impact_tip_velocity"] - col["impact_slider_velocity"]),
        "impact_phase": np.mod(omega * col["impact_time"], 2.0 * np.pi),
        "impact_duration": col["impact_duration"],
        "impact_peak_force": col["impact_peak_force"],
    }
    out = {}
    for name, data in values.items():
        units, long_name = IMPACT_VARIABLES[name]
        attrs = {"units": units, "long_name": long_name}
        attrs.update(flag_attributes(IMPACT_FLAGS.get(name)))
        out[name] = (("impact",), data, attrs)
    return out


# --- the slider's stick phases on the rail (F_r > 0): one entry each (record.stick_event) -----
STICK_VARIABLES: dict[str, tuple[str, str]] = {
    "stick_time": ("1", "time the slider comes to rest on the rail, where its velocity reaches 0"),
    "stick_position": ("1", "slider position x where the rail's friction holds it"),
    "stick_slider_velocity": (
        "1",
        "slider velocity x'(t) at the start of the step it comes to rest in (0: from rest)",
    ),
    "stick_duration": (
        "1",
        "time from the onset to the start of the step the slider slips again; NaN: stuck at "
        "the run's end",
    ),
    "stick_peak_force": (
        "1",
        "largest |friction force| holding the slider over the phase (at most F_r)",
    ),
}


def stick_variables(sticks: np.ndarray) -> dict:
    """The ``stick``-dimension variables of a run from its stick phases (rows of
    ``containers.STICK_COLUMNS``), for an ``xr.Dataset`` constructor."""
    out = {}
    for j, name in enumerate(STICK_COLUMNS):
        units, long_name = STICK_VARIABLES[name]
        out[name] = (("stick",), sticks[:, j], {"units": units, "long_name": long_name})
    return out


def stick_fraction(sticks: np.ndarray, t0: float, t_end: float) -> float:
    """The fraction of the run from ``t0`` to ``t_end`` that its stick phases hold, an open
    one (duration NaN) counted to the end; 0 without friction or phases."""
    if t_end <= t0 or sticks.shape[0] == 0:
        return 0.0
    start = sticks[:, STICK_COLUMNS.index("stick_time")]
    duration = sticks[:, STICK_COLUMNS.index("stick_duration")]
    held = np.where(np.isnan(duration), t_end - start, duration)
    return float(held.sum() / (t_end - t0))
