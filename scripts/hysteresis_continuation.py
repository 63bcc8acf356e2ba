"""Up and down continuation across the first resonance: a hysteresis window.

A heavy slider (m = 1e4: the stops barely move), soft stops (κ = 3e3), light damping
(d = 2.5e-3) and a small drive (E = 0.02), ω = 40 … 120 in 21 steps, each point started from
the final state of the one before it (numerics §10). Off resonance the tip stays inside the gaps
and both directions follow the one linear response; going up, the impacting branch hardens
towards higher ω and lasts to ω ≈ 86.8; going down, the response jumps onto it only at
ω ≈ 69.5. At ω = 72 … 84 the two directions differ by 42 … 74 % (tests/test_continuation.py
checks the case, and the jump with single runs carried by hand).

    python scripts/hysteresis_continuation.py [--out hysteresis.nc] [--F-r F]

``--F-r``: the same with a Coulomb friction limit F on the slider's rail (numerics §14).

About a second on 2 cores once the kernels are compiled.
"""

import argparse

import numpy as np

import sweep
from sweep.figures.curves import response_curves

GRID = {"omega": np.linspace(40.0, 120.0, 21)}
FIXED = {"E": 0.02, "kappa": 3e3, "d": 2.5e-3, "m": 1e4}
NUMERICS = {"transient_periods": 40, "record_periods": 20}
CONTINUATION = {"axis": "omega", "direction": "both"}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="hysteresis.nc")
    parser.add_argument("--F-r", type=float, default=0.0, help="rail friction limit [0]")
    args = parser.parse_args(argv)
    fixed = {**FIXED, "F_r": args.F_r}
    ds = sweep.run(GRID, fixed, NUMERICS, store=args.out, continuation=CONTINUATION, chunk_size=1)
    amp = ds.tip_amplitude.squeeze(("m", "kappa", "d"))
    up, down = amp.sel(direction="up").values, amp.sel(direction="down").values
    print("omega    up        down      |up-down|/max")
    for omega, a, b in zip(ds.omega.values, up, down, strict=True):
        print(f"{omega:5.0f}  {a:.6f}  {b:.6f}  {abs(a - b) / max(a, b):.3g}")
    png = args.out.rsplit(".", 1)[0] + "_response.png"
    response_curves(ds, path=png)
    print(f"wrote {args.out} and {png}")


if __name__ == "__main__":
    main()
