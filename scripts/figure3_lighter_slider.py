"""Figure 3: a lighter slider; contact is lost briefly inside contact phases and the contact
force oscillates.

Parameters (the paper's tables were lost; chosen to match its text and docs/numerics.md):
m = 1 equals the beam's mass: the slider is kicked by each impact, so more frequencies are
excited, each weaker; the beam's own modes (omega_1 = 60.8) make the tip chatter on the stop.
Common to all the paper's runs: a2 = 300, M = 25 (h = 0.04), g1 = g2 = 0.1, alpha = -0.01.

Run: python scripts/figure3_lighter_slider.py [--T 2] [--out DIR]
"""

from sweep.cli.scenarios import run_scenario

PARAMETERS = dict(omega=10.0, E=0.2, m=1.0, kappa=1e6, d=0.0, T=8.0, dt=1e-5, output_dt=1e-4)
DESCRIPTION = (
    "Figure 3: a lighter slider; contact is lost briefly inside contact phases and the contact "
    "force oscillates"
)


def main(argv=None):
    return run_scenario("figure3_lighter_slider", DESCRIPTION, PARAMETERS, argv)


if __name__ == "__main__":
    main()
