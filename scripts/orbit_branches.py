"""The README's two branches of periodic orbits (numerics §13), with their
bifurcations: the hysteresis window (m 1e4, κ 3e3, d 2.5e-3, E 0.02, ω 60 → 95: two folds
and a grazing point) and the period-doubling cascade (m 1, κ 1e5, d 0.01, E 0.2, ω 122 →
100: period 1 → 2 → 4), the period-2 branch switched to at the first doubling.

    python scripts/orbit_branches.py [--out-dir .]

Writes hysteresis_branch.nc, cascade_branch.nc, cascade_branch_2.nc and their figures, and
prints each branch's located points. About 40 s on 2 cores once the kernels are compiled.
"""

import argparse
from pathlib import Path

import numpy as np

import sweep
from sweep.figures.branch import branch_figure
from sweep.variables.flags import BIFURCATIONS, FLAG

HYSTERESIS = {"E": 0.02, "kappa": 3e3, "d": 2.5e-3, "m": 1e4, "v0": 12.0}
CASCADE = {"E": 0.2, "kappa": 1e5, "d": 0.01, "m": 1.0}


def report(name, ds):
    print(
        f"{name}: {ds.sizes['point']} points, period {ds.attrs['period']}, "
        f"{ds.attrs['termination']}"
    )
    for i in np.flatnonzero(ds.bifurcation.values):
        mu = ds.floquet_modulus.values[i, int(ds.neutral_multipliers[i])]
        print(
            f"  {BIFURCATIONS[int(ds.bifurcation[i])]:<16} omega = {float(ds.omega[i]):.6f}  "
            f"tip amplitude {float(ds.tip_amplitude[i]):.5f}  |mu| {mu:.6f}"
        )


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", default=".")
    out = Path(parser.parse_args(argv).out_dir)
    hysteresis = sweep.continue_orbit(
        {**HYSTERESIS, "omega": 60.0}, "omega", 95.0, store=out / "hysteresis_branch.nc"
    )
    report("hysteresis", hysteresis)
    cascade = sweep.continue_orbit(
        {**CASCADE, "omega": 122.0}, "omega", 100.0, store=out / "cascade_branch.nc"
    )
    report("cascade, period 1", cascade)
    k = int(np.flatnonzero(cascade.bifurcation.values == FLAG["period_doubling"])[0])
    doubled = sweep.continue_orbit(
        None, "omega", 100.0, from_bifurcation=cascade, point=k, store=out / "cascade_branch_2.nc"
    )
    report("cascade, period 2", doubled)
    for name, ds in (
        ("hysteresis_branch", hysteresis),
        ("cascade_branch", cascade),
        ("cascade_branch_2", doubled),
    ):
        branch_figure(ds, out / f"{name}.png")
    print(f"wrote the branches and figures in {out}")


if __name__ == "__main__":
    main()
