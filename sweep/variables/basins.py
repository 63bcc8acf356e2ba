"""The variables of a basin sweep's attractors, declared once (style §5): written into a
sweep's file when its grid has initial-state axes (``sweep.analysis.basins``). Counted from
1, as peak and exponent are: attractor 1 the largest basin, label 0 no attractor.

The label is on the file's grid; the others on the basins (the grid less its initial-state
axes: one basin per value of the others) and ``attractor``."""

from __future__ import annotations

from sweep.variables.declaration import Variable

BASINS = "sweep.analysis.basins.basin_variables"

# what the grouping compares, each a displacement: the orbit's size, where it is at drive
# phase 0 (the lowest and highest stroboscopic tip: one value for a period-1 orbit, the
# ends of a period-n orbit's set; anti-phase orbits of one size differ there), and the
# slider's drift over a radian of drive
FEATURES = ("tip_amplitude", "strobe_tip_min", "strobe_tip_max", "slider_drift_per_radian")

BASIN_VARIABLES: dict[str, Variable] = {
    "attractor_label": Variable(
        (),
        "i2",
        "1",
        "attractor this initial state lands on, among those of its basin (the starts that "
        "share every other axis value; 1 = the largest basin); 0: status not ok or no final "
        "state, on no attractor",
        computed_by=BASINS,
        comment=f"starts grouped by {', '.join(FEATURES)} (sweep.analysis.basins), each within "
        "basin_tolerance times the orbit's size (the group's largest tip_amplitude)",
        parameters=("basin_tolerance",),
    ),
    "basin_fraction": Variable(
        ("attractor",),
        "f8",
        "1",
        "fraction of the basin's starts that land on this attractor (what the attractors "
        "leave of 1: starts whose status is not ok); NaN: the basin has fewer attractors",
        computed_by=BASINS,
    ),
    "attractor_tip_amplitude": Variable(
        ("attractor",),
        "f8",
        "1",
        "mean tip_amplitude over the starts that land on this attractor",
        computed_by=BASINS,
    ),
    "attractor_period": Variable(
        ("attractor",),
        "i4",
        "1",
        "the most common period >= 1 among the starts that land on this attractor (a slowly "
        "drifting slider leaves some of one orbit's starts unsettled); 0: none settled; -1: "
        "the basin has fewer attractors",
        computed_by=BASINS,
    ),
    "attractor_regime": Variable(
        ("attractor",),
        "i1",
        "1",
        "the most common regime among the starts that land on this attractor; -1: the basin "
        "has fewer attractors",
        computed_by=BASINS,
        flags="regime",
    ),
}
BASIN_COORDINATES: dict[str, Variable] = {
    "attractor": Variable(
        ("attractor",),
        "i4",
        "1",
        "attractor of a basin, by decreasing basin fraction (1 = the largest)",
        computed_by=BASINS,
    ),
}
