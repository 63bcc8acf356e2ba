"""The default grid without and with a small rail friction (numerics §14): how many points
settle, the slider's drift, the impacts, and the tip's resonance curves side by side; the
README section "The slider's rail". Run as ``python scripts/rail_friction.py [F_r]`` (default
1e-3), it writes ``rail_F0.nc``, ``rail_F<F_r>.nc`` and ``docs/figures/rail_friction.png``."""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import sweep  # noqa: E402
from sweep.spec.defaults import DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS  # noqa: E402

FIGURE = Path(__file__).resolve().parents[1] / "docs" / "figures" / "rail_friction.png"


def summary(ds) -> dict:
    """Counts over the grid: points, ok, settled, impacting; the median |drift|."""
    ok = ds.status.values == 0
    drift = abs(ds.slider_drift.values[ok])
    return {
        "points": int(ds.status.size),
        "ok": int(ok.sum()),
        "settled": int((ds.steady.values[ok] == 1).sum()),
        "impacting": int((ds.impacts_per_period.values[ok] > 0).sum()),
        "median |drift|": float(np.median(drift)),
        "drift > 1e-4": int((drift > 1e-4).sum()),
    }


def main(F_r: float) -> None:
    runs = {}
    for value in (0.0, F_r):
        store = Path(f"rail_F{value:g}.nc")
        fixed = {**DEFAULT_FIXED, "F_r": value}
        runs[value] = sweep.run(
            DEFAULT_GRID, fixed, DEFAULT_NUMERICS, store, overwrite=True, progress=False
        )
        print(f"F_r = {value:g}:", summary(runs[value]))
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
    for ax, m in zip(axes, DEFAULT_GRID["m"], strict=True):
        for value, style in ((0.0, "-"), (F_r, "--")):
            amp = runs[value].tip_amplitude.sel(m=m, kappa=1e4, d=0.01)
            ax.semilogy(amp.omega, amp, style, label=f"F_r = {value:g}")
        ax.set_title(f"m = {m:g}, κ = 1e4, d = 0.01")
        ax.set_xlabel("ω")
    axes[0].set_ylabel("tip amplitude")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(FIGURE, dpi=110)
    print(f"wrote {FIGURE}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 1e-3)
