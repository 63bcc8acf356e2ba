"""The four-panel run figure (``sweep.figures.run.run_figure``: ``simulate --plot`` and the paper's
``scripts/figure*.py``) read back from its plotted data: every impact in the force panel, the
spectrum's window named for what the data show, Figure 5 on frequency, head room above the
largest line, two distinct stops, the force's sign, a legend that covers no data."""

import importlib.util
import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest

from sweep.figures.run import SPECTRUM_HEADROOM, run_figure

SCRIPTS = Path(__file__).parents[1] / "scripts"
# ω 250 with samples 2.5e-3 apart: impacts last ~7e-4, so most fall between samples
SHORT_IMPACTS = dict(omega=250.0, E=0.2, m=0.1, kappa=1e6, d=0.001, T=0.3, dt=1e-5,
                     output_dt=2.5e-3)  # fmt: skip
NO_CONTACT = dict(g1=10.0, g2=10.0)


def script_parameters(name: str) -> dict:
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return dict(module.PARAMETERS)


def lines(ax, starts: str) -> list:
    return [line for line in ax.get_lines() if line.get_label().startswith(starts)]


def spectrum_line(ax):
    """The spectrum trace: the one line with more than two points (the others are the order
    lines and the largest line's marker)."""
    (trace,) = [line for line in ax.get_lines() if len(line.get_xdata()) > 2]
    return trace


def last_periods_rms(ds, omega: float) -> tuple[float, float]:
    """Tip rms over the run's last-but-one and last drive periods (by time: an independent
    check of the window's premise, not the plot's own rule)."""
    t, tip = ds.time.values, ds.tip.values
    period, end = 2 * math.pi / omega, t[-1]
    a = tip[(t > end - 2 * period) & (t <= end - period)]
    b = tip[t > end - period]
    return float(np.std(a)), float(np.std(b))


@pytest.fixture(scope="module")
def short_impacts(warm_simulate):
    ds = warm_simulate(**SHORT_IMPACTS)
    fig = run_figure(ds)
    yield ds, fig
    plt.close(fig)


def test_force_panel_shows_every_impact_between_samples(short_impacts):
    ds, fig = short_impacts
    peak = float(ds.impact_peak_force.max())
    sampled = float(np.abs(ds.contact_force).max())
    # the premise: the samples miss most of each impact (as reported: none of 931 seen)
    assert int(ds.n_impacts) == ds.sizes["impact"] >= 50
    assert sampled < 0.5 * peak
    ax = fig.axes[3]
    marks = lines(ax, "impact peak force")
    assert sum(len(line.get_xdata()) for line in marks) == ds.sizes["impact"]
    plotted = max(np.abs(line.get_ydata()).max() for line in ax.get_lines())
    assert plotted == pytest.approx(peak, rel=1e-12)
    stems = [c for c in ax.collections if len(c.get_segments())]
    assert sum(len(c.get_segments()) for c in stems) == ds.sizes["impact"]
    assert ax.get_ylim()[0] < -0.9 * peak or ax.get_ylim()[1] > 0.9 * peak
    # each mark at its event's onset, + at the upper stop (fc > 0 there: numerics §1)
    upper, lower = (lines(ax, f"impact peak force, {s}")[0] for s in ("upper", "lower"))
    hit = ds.impact_stop.values == 1
    np.testing.assert_array_equal(upper.get_xdata(), ds.impact_time.values[hit])
    np.testing.assert_array_equal(upper.get_ydata(), ds.impact_peak_force.values[hit])
    np.testing.assert_array_equal(lower.get_ydata(), -ds.impact_peak_force.values[~hit])
    assert ax.get_title() == f"contact force: {int(ds.n_impacts)} impacts"


def test_force_axis_is_minus_sigma_and_positive_at_the_upper_stop(short_impacts):
    ds, fig = short_impacts
    assert fig.axes[3].get_ylabel() == "contact force fc = −σ(0, t) [1]"
    # seed (2.7): σ(0,t) = −κ[(u0 − x − g2)₊ − …], so fc = −σ > 0 where the tip is past x + g2
    past = ds.tip.values - ds.slider.values - ds.attrs["g2"]
    force = ds.contact_force.values
    assert (past > 0).any() and (force[past > 0] > 0).all()
    assert (force[ds.tip.values - ds.slider.values + ds.attrs["g1"] < 0] < 0).all()


def test_two_stops_in_two_styles_at_x_plus_g2_and_x_minus_g1(warm_simulate):
    ds = warm_simulate(omega=30.0, E=0.1, m=1.0, kappa=1e5, d=0.01, g1=0.05, g2=0.15, T=0.5,
                       dt=4e-5)  # fmt: skip
    fig = run_figure(ds)
    for ax in (fig.axes[0], fig.axes[2]):
        (upper,), (lower,) = lines(ax, "upper stop x + g2"), lines(ax, "lower stop x − g1")
        n = len(upper.get_xdata())
        slider = ds.slider.values
        part = slice(None) if n == slider.size else slice(
            int(np.searchsorted(ds.time.values, upper.get_xdata()[0])), None
        )  # fmt: skip
        np.testing.assert_allclose(upper.get_ydata(), (slider + 0.15)[part][:n])
        np.testing.assert_allclose(lower.get_ydata(), (slider - 0.05)[part][:n])
        assert upper.get_color() != lower.get_color()
        assert upper.get_linestyle() != lower.get_linestyle()
        assert ax.get_lines()[-1].get_label() == "tip u(0,t)"  # over the stops
    plt.close(fig)


def test_legend_is_outside_every_panel_and_covers_no_point(short_impacts):
    _, fig = short_impacts
    fig.canvas.draw()
    assert all(ax.get_legend() is None for ax in fig.axes)
    (legend,) = fig.legends
    labels = [t.get_text() for t in legend.get_texts()]
    for label in ("upper stop x + g2", "lower stop x − g1", "tip u(0,t)"):
        assert labels.count(label) == 1
    box = legend.get_window_extent()
    for ax in fig.axes:
        assert not box.overlaps(ax.get_window_extent())
        # no plotted point inside the legend's box in data coordinates
        (x0, y0), (x1, y1) = ax.transData.inverted().transform(box.get_points())
        (lo_x, hi_x), (lo_y, hi_y) = ax.get_xlim(), ax.get_ylim()
        for line in ax.get_lines():
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            if x.size != y.size:  # axvline: two points in axes coordinates
                continue
            seen = (x >= lo_x) & (x <= hi_x) & (y >= lo_y) & (y <= hi_y)
            inside = (x >= min(x0, x1)) & (x <= max(x0, x1)) & (y >= min(y0, y1))
            assert not (seen & inside & (y <= max(y0, y1))).any(), line.get_label()


def test_spectrum_titled_steady_only_on_a_steady_window(warm_simulate):
    # viscous, no contact: transients decay at d ω₁²/2 ≈ 18 per unit time (numerics §10)
    steady = warm_simulate(omega=30.0, E=0.01, d=0.01, **NO_CONTACT, T=1.5, dt=1e-4)
    # elastic, from rest near ω₁ = 60.8: the beat's envelope still rises until t ≈ 0.54
    growing = warm_simulate(omega=55.0, E=0.01, d=0.0, **NO_CONTACT, T=0.5, dt=1e-4)
    titles = []
    for ds in (steady, growing):
        fig = run_figure(ds)
        titles.append(fig.axes[1].get_title())
        plt.close(fig)
    before, after = last_periods_rms(steady, 30.0)
    assert abs(after - before) < 1e-3 * after
    assert titles[0].startswith("tip spectrum, steady window t = 0.8")
    before, after = last_periods_rms(growing, 55.0)
    assert after > 1.1 * before
    assert titles[1].startswith("tip spectrum, transient window t = 0.2")
    assert "still growing: tip rms +" in titles[1] and "steady" not in titles[1]


def test_undriven_run_is_on_frequency_and_names_the_drifting_slider(warm_simulate):
    """E = 0 (Figure 5's case): no drive orders, the tip's line at its own ω₁ (60.8, not
    60.8/ω), and a slider gliding at x' = −0.2 is drifting, not steady."""
    ds = warm_simulate(omega=10.0, E=0.0, u0=0.01, xdot0=-0.2, g1=0.3, g2=0.3, d=0.0, T=1.0,
                       dt=1e-4)  # fmt: skip
    assert int(ds.n_impacts) == 0
    fig = run_figure(ds)
    ax = fig.axes[1]
    assert ax.get_xlabel().startswith("angular frequency [1]")
    assert not lines(ax, "odd orders") and not lines(ax, "even orders")
    assert len(ax.get_lines()) == 2  # the trace and the largest line's mark
    trace = spectrum_line(ax)
    top = trace.get_xdata()[int(np.argmax(trace.get_ydata()))]
    bin_width = 2 * math.pi / 0.5
    assert abs(top - 60.82) < bin_width
    assert ax.get_xlim()[1] > 60.82
    assert "slider drifting −0.08 (g1 + g2)" in ax.get_title()
    assert "still" not in ax.get_title()  # the free mode's rms holds
    assert fig.axes[0].get_title() == "tip and stops (no drive: E = 0)"
    plt.close(fig)


def test_figure5_script_is_drawn_on_frequency(warm_simulate):
    ds = warm_simulate(**dict(script_parameters("figure5_stationary_support"), T=0.2))
    fig = run_figure(ds)
    ax = fig.axes[1]
    assert ax.get_xlabel().startswith("angular frequency")
    assert not [line for line in ax.get_lines() if "order" in line.get_label()]
    plt.close(fig)


def test_largest_spectral_line_has_head_room(warm_simulate):
    """Figure 8's largest line (ω₁-ish, at 0.13ω) sat against the spines: the y limit is
    SPECTRUM_HEADROOM above it, the x axis starts left of 0, and a mark names it."""
    ds = warm_simulate(**dict(script_parameters("figure8_high_frequency"), T=0.4))
    fig = run_figure(ds)
    ax = fig.axes[1]
    trace = spectrum_line(ax)
    x, y = trace.get_xdata(), trace.get_ydata()
    largest = int(np.argmax(y))
    assert ax.get_ylim()[1] == pytest.approx(SPECTRUM_HEADROOM * y[largest])
    assert ax.get_ylim()[1] >= 3 * y[largest]
    assert ax.get_xlim()[0] < 0 < x[largest] < ax.get_xlim()[1]
    (mark,) = lines(ax, "largest line")
    assert mark.get_xdata()[0] == x[largest]
    assert ax.get_ylim()[0] < y[largest] < mark.get_ydata()[0] < ax.get_ylim()[1]
    assert f"{y[largest]:.3g}" in mark.get_label()
    plt.close(fig)
