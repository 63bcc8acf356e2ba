"""Figure 8: a very high driving frequency: irregular motion and a broadband spectrum.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
omega = 400 lies between the beam's second and third modes (379 and 1053 at M = 25); E = 0.01
is enough to hit the stops; many modes are excited and the tip spectrum fills a wide band.
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure8_high_frequency.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(omega=400.0, E=0.01, m=0.1, kappa=1e6, d=0.0, T=4.0, dt=5e-6, output_dt=5e-5)
DESCRIPTION = "Figure 8: a very high driving frequency: irregular motion and a broadband spectrum"


def main(argv=None):
    return run_scenario("figure8_high_frequency", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
