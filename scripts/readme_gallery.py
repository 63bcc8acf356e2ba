"""Regenerate the README's figures (docs/figures) and print the numbers it quotes from them.

The default sweep (the main job) with its resonance, spectral, regime, Lyapunov, orbit and
period maps and the impact map of one of its points; the hysteresis case and the basin at
ω = 80 of "Continuation, basins"; the paper's Figures 2–8. What it prints (the not-settled
count, the hysteresis table, the basin's attractors) is what the README says of them.

    python scripts/readme_gallery.py [--work DIR] [--figures docs/figures]

About two minutes on 2 cores once the kernels are compiled (Figures 2–8 are most of it).
"""

import argparse
import importlib
import shutil
import sys
from pathlib import Path

import numpy as np

import sweep
from sweep.cli.commands import main as cli
from sweep.figures import maps as maps_plot
from sweep.spec.defaults import DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS

HERE = Path(__file__).resolve().parent
PAPER_FIGURES = (
    "figure2_heavy_slider", "figure3_lighter_slider", "figure4_near_resonance",
    "figure5_stationary_support", "figure6_moving_support_resonance", "figure7_viscous_beam",
    "figure8_high_frequency",
)  # fmt: skip
# the README's impact map: a point of the default sweep
IMPACT_POINT = ["omega=40", "m=0.1", "kappa=1e4", "d=0.01"]
BASIN_OMEGA = 80.0


def default_sweep(work: Path, figures: Path) -> None:
    store = work / "maps.nc"
    ds = sweep.run(DEFAULT_GRID, DEFAULT_FIXED, DEFAULT_NUMERICS, store=store, overwrite=True)
    kinds = ("resonance", "spectral", "regime", "lyapunov", "orbit", "period")
    for path in maps_plot.default_figures(ds, store, kinds=kinds, out_dir=figures):
        print("wrote", path)
    cli(["plot", str(store), "--kind", "impact", "--sel", *IMPACT_POINT, "--out", str(work)])
    shutil.copy(work / "maps_impact.png", figures / "maps_impact.png")
    settled = int(ds.steady.sum())
    print(f"default sweep: {ds.steady.size - settled} of {ds.steady.size} points not settled")


def hysteresis(work: Path, figures: Path) -> dict:
    sys.path.insert(0, str(HERE))
    case = importlib.import_module("hysteresis_continuation")
    case.main(["--out", str(work / "hysteresis.nc")])
    shutil.copy(work / "hysteresis_response.png", figures / "hysteresis_response.png")
    return case.FIXED


def basin(work: Path, figures: Path, fixed: dict) -> None:
    grid = {"omega": [BASIN_OMEGA], "u0": np.linspace(-0.08, 0.08, 9)}
    grid["v0"] = np.linspace(-10.0, 10.0, 9)
    numerics = {"transient_periods": 40, "record_periods": 20}
    ds = sweep.run(grid, fixed, numerics, store=work / "basin.nc", overwrite=True)
    maps_plot.basin_map(ds, path=figures / "basin_omega80.png")
    fractions = ds.basin_fraction.squeeze().values
    amplitudes = ds.attractor_tip_amplitude.squeeze().values
    for share, amplitude in zip(fractions, amplitudes, strict=True):
        if np.isfinite(share):
            print(f"basin at ω = {BASIN_OMEGA:g}: {share:.1%} on the orbit of amplitude "
                  f"{amplitude:.4f}")  # fmt: skip


def paper(work: Path, figures: Path) -> None:
    sys.path.insert(0, str(HERE))
    for name in PAPER_FIGURES:
        importlib.import_module(name).main(["--out", str(work)])
        shutil.copy(work / f"{name}.png", figures / f"{name}.png")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--work", default="gallery", help="folder for the runs' files [gallery]")
    parser.add_argument("--figures", default=str(HERE.parent / "docs" / "figures"))
    args = parser.parse_args(argv)
    work, figures = Path(args.work), Path(args.figures)
    work.mkdir(parents=True, exist_ok=True)
    figures.mkdir(parents=True, exist_ok=True)
    default_sweep(work, figures)
    basin(work, figures, hysteresis(work, figures))
    paper(work, figures)


if __name__ == "__main__":
    main()
