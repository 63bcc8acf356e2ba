"""Figure 2: a very heavy slider at omega = 10 behaves like fixed rigid stops; symmetric stops
give odd harmonics only.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
m = 1000 is a thousand times the beam's mass, so the slider barely moves; kappa = 1e6 keeps the
penetration near 1e-3 (the paper: "almost no interpenetration"); E = 0.2 > 0.096, the least
amplitude that reaches the stops at omega = 10 (numerics §6).
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure2_heavy_slider.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(omega=10.0, E=0.2, m=1000.0, kappa=1e6, d=0.0, T=12.0, dt=1e-5, output_dt=1e-4)
DESCRIPTION = (
    "Figure 2: a very heavy slider at omega = 10 behaves like fixed rigid stops; symmetric "
    "stops give odd harmonics only"
)


def main(argv=None):
    return run_scenario("figure2_heavy_slider", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
