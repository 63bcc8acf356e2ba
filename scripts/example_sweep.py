"""An example sweep of the full (ω, m, κ, d) grid: the place to start your own.

116 drive frequencies × 4 slider masses × 5 stop stiffnesses × 3 viscosities = 6960 points.
On this project's 2-core machine it takes about 70 s; on a dask cluster pass its address:

    python scripts/example_sweep.py --out maps_full.nc [--scheduler tcp://HOST:8786]

Choices: E = 0.2 reaches the stops at ω = 10 (contact needs E > 0.096, numerics §6); κ spans soft
stops (1e3, deep penetration flagged in `status`) to nearly rigid ones (1e7); the time step is
refined per point where the contact needs it, so that Δt·√(κ(2/h + 1/m)) ≤ 0.5 (numerics §8:
under-resolved impacts are inaccurate), which makes the stiff, light corner the slow one.
A killed run resumes where it stopped when started again with the same arguments.
"""

import argparse

import numpy as np

import sweep
from sweep.figures.maps import default_figures

GRID = {
    "omega": np.linspace(5.0, 120.0, 116),
    "m": [0.01, 0.1, 1.0, 10.0],
    "kappa": np.logspace(3, 7, 5),
    "d": [0.0, 0.001, 0.01],
}
FIXED = {"E": 0.2, "g1": 0.1, "g2": 0.1}
NUMERICS = {
    "dt": 1e-4,
    "transient_periods": 20,
    "record_periods": 40,
    "max_contact_resolution": 0.5,
}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="maps_full.nc")
    parser.add_argument("--scheduler", default=None, help="dask.distributed address")
    args = parser.parse_args(argv)
    ds = sweep.run(GRID, FIXED, NUMERICS, store=args.out, scheduler=args.scheduler, progress=True)
    kinds = ("resonance", "spectral", "orbit", "period", "noise", "impacts", "status", "response")
    for path in default_figures(ds, args.out, kinds=kinds, sel={"d": 0.001}):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
