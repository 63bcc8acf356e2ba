"""Figure 5: stationary support, a very light slider launched at xdot0 = -1.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
E = 0: the support does not move (f = 0); m = 0.01 and xdot0 = -1 as in the paper; dt = 5e-6
resolves the impact (dt*sqrt(kappa(2/h + 1/m)) = 0.06, numerics §8).
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure5_stationary_support.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(
    omega=10.0, E=0.0, m=0.01, kappa=1e6, d=0.0, xdot0=-1.0, T=4.0, dt=5e-6, output_dt=5e-5
)
DESCRIPTION = "Figure 5: stationary support, a very light slider launched at xdot0 = -1"


def main(argv=None):
    return run_scenario("figure5_stationary_support", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
