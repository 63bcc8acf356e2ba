"""Figure 4: a light slider driven near the beam's first natural frequency.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
omega = 58 is just below omega_1 = 60.8 of the clamped beam (numerics §6), where the tip/support
ratio is about 10, so a small E = 0.02 already drives the tip into the stops; m = 0.1 is light.
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure4_near_resonance.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(omega=58.0, E=0.02, m=0.1, kappa=1e6, d=0.0, T=4.0, dt=1e-5, output_dt=1e-4)
DESCRIPTION = "Figure 4: a light slider driven near the beam's first natural frequency"


def main(argv=None):
    return run_scenario("figure4_near_resonance", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
