"""Figure 7: a viscous beam, d = 0.01: a more regular solution.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
As Figure 3 but d = 0.01 (zeta_1 = 0.30, higher modes overdamped, numerics §6): the chatter of the
higher modes is damped away.
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure7_viscous_beam.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(omega=10.0, E=0.2, m=1.0, kappa=1e6, d=0.01, T=8.0, dt=1e-5, output_dt=1e-4)
DESCRIPTION = "Figure 7: a viscous beam, d = 0.01: a more regular solution"


def main(argv=None):
    return run_scenario("figure7_viscous_beam", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
