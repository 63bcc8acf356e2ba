"""Figure 6: moving support and xdot0 = -1, close to resonance.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
omega = 27 is the first frequency of the beam with the slider stuck to its tip as a mass m = 1
(26.97, numerics §6): during long contact phases the system is near that resonance.
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure6_moving_support_resonance.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(
    omega=27.0, E=0.05, m=1.0, kappa=1e6, d=0.0, xdot0=-1.0, T=6.0, dt=1e-5, output_dt=1e-4
)
DESCRIPTION = "Figure 6: moving support and xdot0 = -1, close to resonance"


def main(argv=None):
    return run_scenario("figure6_moving_support_resonance", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
