"""λ and |μ| of impacting periodic orbits at Δt, Δt/2, Δt/4 against an independent RK4.

Each case runs as a one-point sweep at the default numerics with ``floquet`` and
``refine_levels = 2`` (the HHT map with its contact events located inside the step, numerics
§11; Newton on its n-period map), and again by the RK4 of ``tests/reference.py`` (written
from the notes alone, its own steps split at the stops, Newton with a finite-difference
monodromy) from the sweep's final state. Prints the README's table:

    python3 scripts/floquet_convergence.py [--dt-ref 1e-6] [--only NAME]

Each case takes about a minute (the RK4 reference at Δt ≈ 1e-6 dominates).
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import sweep  # noqa: E402
from sweep.variables.flags import REGIMES  # noqa: E402
from tests.reference import make_params, rk4_floquet, rk4_max_dt  # noqa: E402

BASE = {"E": 0.05, "m": 0.1, "d": 0.001}
CASES = {
    # numerics §11's two points
    "notes-75": dict(BASE, omega=75.0, kappa=1e5),
    "notes-30": dict(BASE, omega=30.0, kappa=1e4),
    # a period-2 orbit of the default grid (κ 1e5, d 0.001, E 0.2; 4.5 impacts a period)
    "period-2": dict(omega=85.0, E=0.2, m=0.1, kappa=1e5, d=0.001),
    # near grazing: a free-flight turning point of the gap 2.5e-4 from a stop (of a gap
    # of 0.1), two low-velocity impacts after a fast one (at ω 68 one is gone)
    "grazing": dict(BASE, omega=66.0, kappa=1e5),
}


def hht_levels(case: dict) -> dict:
    """The sweep's numbers at Δt, Δt/2, Δt/4 and its final state."""
    with tempfile.TemporaryDirectory() as tmp:
        fixed = {k: v for k, v in case.items() if k != "omega"}
        numerics = {"floquet": True, "refine": True, "refine_levels": 2}
        ds = sweep.run({"omega": [case["omega"]]}, fixed, numerics, store=Path(tmp) / "c.nc",
                       progress=False).load()  # fmt: skip
    p = ds.squeeze()
    return {
        "period": int(p.period),
        "mu": [float(p.floquet_modulus), *map(float, p.refined_floquet_modulus.values)],
        "lam": [float(p.lyapunov.values.ravel()[0]), *map(float, p.refined_lyapunov.values)],
        "lam_error": float(p.lyapunov_error.values.ravel()[0]),
        "periods": [int(p.period), *map(int, p.refined_period.values)],
        "dt": float(p.time_step),
        "impacts": float(p.impacts_per_period),
        "regime": int(p.regime),
        "state": np.concatenate(
            [p.final_u.values, p.final_v.values, [float(p.final_x), float(p.final_xdot)]]
        ),
    }


def reference(case: dict, state: np.ndarray, period: int, dt_ref: float) -> dict:
    params = make_params(**case)
    P = 2 * math.pi / case["omega"]
    step = min(dt_ref, 0.95 * rk4_max_dt(params))
    return rk4_floquet(params, state, period, math.ceil(P / step), transient_periods=20)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dt-ref", type=float, default=1e-6)
    parser.add_argument("--only", choices=sorted(CASES))
    args = parser.parse_args(argv)
    print(
        "| case | Δt | n at Δt, Δt/2, Δt/4 | \\|μ\\| at Δt, Δt/2, Δt/4 | RK4 \\|μ\\| (n) | "
        "error at Δt | λ at Δt, Δt/2, Δt/4 (± error at Δt) | RK4 λ | error at Δt | regime |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name, case in CASES.items():
        if args.only and name != args.only:
            continue
        hht = hht_levels(case)
        # the RK4 orbit of each period the levels found, from the sweep's final state
        periods = sorted({n for n in hht["periods"] if n >= 1})
        refs = {n: reference(case, hht["state"], n, args.dt_ref) for n in periods}
        ref = refs.get(hht["period"])
        mu, lam = hht["mu"], hht["lam"]
        mu_ref = ref["mu1_modulus"] if ref else float("nan")
        lam_ref = ref["lambda1"] if ref else float("nan")
        print(
            f"| {name} (ω {case['omega']:g}, κ {case['kappa']:g}, E {case['E']:g}, m "
            f"{case['m']:g}, d {case['d']:g}) | {hht['dt']:.3g} | "
            + ", ".join(str(n) for n in hht["periods"])
            + " | " + ", ".join(f"{v:.5f}" for v in mu) + " | "
            + ", ".join(f"{r['mu1_modulus']:.5f} ({n})" for n, r in refs.items())
            + f" | {abs(mu[0] / mu_ref - 1):.2%} | "
            + ", ".join(f"{v:.3f}" for v in lam)
            + f" (± {hht['lam_error']:.2f}) | {lam_ref:.3f} | {abs(lam[0] / lam_ref - 1):.1%} | "
            + f"{REGIMES[hht['regime']]} |",
            flush=True,
        )  # fmt: skip
        for n, r in refs.items():
            print(f"  {name}: RK4 period {n}: residual {r['residual']:.2g}, impacts a period "
                  f"{r['impacts_per_period']}, grazing distance {r.get('grazing_distance')}",
                  file=sys.stderr)  # fmt: skip


if __name__ == "__main__":
    main()
