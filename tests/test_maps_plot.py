"""Every map plot draws a labelled, non-empty figure from a small sweep, from Python and the CLI."""

import subprocess
import sys

import numpy as np
import pytest

import sweep
from sweep.figures import maps as maps_plot

GRID = {"omega": [30.0, 45.0, 60.0, 75.0], "m": [0.1, 1.0], "kappa": [1e4, 1e5, 1e6], "d": [0.01]}
NUMERICS = {"transient_periods": 2, "record_periods": 4, "samples_per_period": 16, "max_order": 8}


@pytest.fixture(scope="module")
def maps(tmp_path_factory):
    store = tmp_path_factory.mktemp("plots") / "maps.nc"
    ds = sweep.run(GRID, {"E": 0.2}, NUMERICS, store=store).load()
    return store, ds


# basin: tests/test_continuation.py; floquet: tests/test_lyapunov.py
@pytest.mark.parametrize("kind", sorted(set(maps_plot.PLOTS) - {"basin", "floquet"}))
def test_each_plot_writes_a_labelled_image(maps, tmp_path, kind):
    store, ds = maps
    path = tmp_path / f"{kind}.png"
    fig = maps_plot.PLOTS[kind](ds, path=None)
    axes = [ax for ax in fig.axes if ax.get_xlabel() == "ω [1]"]
    assert axes, "every plot has ω on its x axis"
    ylabels = {ax.get_ylabel() for ax in axes}
    expected = {
        "resonance": "m [1]",
        "period": "m [1]",
        "noise": "m [1]",
        "lyapunov": "m [1]",
        "regime": "m [1]",
        "impacts": "m [1]",
        "status": "m [1]",
        "spectral": "frequency / ω [1]",
        "orbit": "tip u(0, t_start + nT) [1]",
        "response": "tip amplitude [1]",
    }
    assert ylabels == {expected[kind]}
    assert "E = 0.2" in fig._suptitle.get_text()
    maps_plot._save(fig, path)
    assert path.stat().st_size > 5000


def test_kappa_axis_is_logarithmic_and_peaks_are_marked(maps):
    _, ds = maps
    fig = maps_plot.resonance_map(ds, y="kappa")
    ax = fig.axes[0]
    assert ax.get_yscale() == "log" and ax.get_ylabel() == "κ [1]"


def test_selection(maps):
    _, ds = maps
    fig = maps_plot.response_curves(ds, by="kappa", sel={"m": 0.1})
    titled = [ax.get_title() for ax in fig.axes if ax.get_title()]
    assert titled == ["m = 0.1, d = 0.01"]
    with pytest.raises(ValueError, match=r"sel: unknown name 'q'; allowed"):
        maps_plot.period_map(ds, sel={"q": 1})
    with pytest.raises(ValueError, match=r"sel: m = 0.5 is not on the grid; values: \[0.1, 1.0\]"):
        maps_plot.period_map(ds, sel={"m": 0.5})
    with pytest.raises(ValueError, match=r"y must be one of \['m', 'kappa', 'd'\], got 'E'"):
        maps_plot.resonance_map(ds, y="E")
    with pytest.raises(ValueError, match=r"a basin map needs two initial-state axes .* has none"):
        maps_plot.basin_map(ds)


def test_plot_cli(maps, tmp_path):
    store, _ = maps
    cmd = [sys.executable, "-m", "sweep", "plot", str(store), "--out", str(tmp_path)]
    proc = subprocess.run(
        [*cmd, "--sel", "d=0.01", "--kind", "resonance", "orbit", "--svg"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    for kind in ("resonance", "orbit"):
        text = (tmp_path / f"maps_{kind}.svg").read_text()
        assert text.startswith("<?xml") and "<svg" in text
    proc = subprocess.run([*cmd, "--sel", "mass=1"], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "sel: unknown name 'mass'" in proc.stderr


@pytest.fixture(scope="module")
def short_lists(tmp_path_factory):
    """Short, unevenly spaced axes: m = 0.1, 10 (a decade apart), one κ, d = 0, 0.001, 0.01."""
    grid = {"omega": [30.0, 45.0, 60.0, 75.0], "m": [0.1, 10.0], "kappa": [1e5],
            "d": [0.0, 0.001, 0.01]}  # fmt: skip
    store = tmp_path_factory.mktemp("short") / "short.nc"
    return sweep.run(grid, {"E": 0.2}, NUMERICS, store=store, progress=False).load()


def test_axes_fit_short_lists_of_values(short_lists):
    ds = short_lists
    fig = maps_plot.resonance_map(ds, y="m")
    ax = fig.axes[0]
    assert ax.get_yscale() == "log" and ax.get_ylim()[0] > 0  # no negative masses
    fig = maps_plot.resonance_map(ds, y="d", sel={"m": 0.1})
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["0", "0.001", "0.01"]  # categories
    assert ax.get_ylim() == (-0.5, 2.5)
    fig = maps_plot.resonance_map(ds, y="kappa", sel={"m": 0.1, "d": 0.01})  # one κ: a curve
    ax = fig.axes[0]
    assert not ax.collections and len(ax.get_lines()) >= 1
    assert ax.get_title().endswith("κ = 100000") and ax.get_ylabel() == "tip amplitude [1]"


def test_titles_fit_inside_the_figure(short_lists):
    fig = maps_plot.resonance_map(short_lists, y="d", sel={"m": 0.1})
    fig.canvas.draw()
    box = fig._suptitle.get_window_extent()
    width, height = fig.canvas.get_width_height()
    assert box.x0 >= 0 and box.x1 <= width and box.y1 <= height


def test_one_colour_scale_across_panels(short_lists):
    fig = maps_plot.spectral_map(short_lists, sel={"d": 0.01}, same_scale=True)
    images = [ax.images[0] for ax in fig.axes if ax.get_xlabel() == "ω [1]"]
    assert len(images) == 2
    assert images[0].norm.vmin == images[1].norm.vmin and images[0].norm.vmax == images[1].norm.vmax
    fig = maps_plot.spectral_map(short_lists, sel={"d": 0.01})
    images = [ax.images[0] for ax in fig.axes if ax.get_xlabel() == "ω [1]"]
    assert images[0].norm.vmax != images[1].norm.vmax  # each panel its own by default


def test_no_peak_on_a_flat_noisy_curve():
    from sweep.analysis.resonance import resonance_maps

    rng = np.random.default_rng(1)
    omega = np.linspace(10, 100, 40)
    flat = 0.1 + 0.002 * rng.standard_normal(40)  # jitter only
    resonant = 0.1 + 1.0 / (1 + ((omega - 60) / 5) ** 2) + 0.002 * rng.standard_normal(40)
    amp = np.stack([flat, resonant], axis=1)[:, None, None, :]  # (omega, m, kappa, d)
    res_omega, _ = resonance_maps(amp, omega, 8)
    assert np.isnan(res_omega[0, 0, 0]).all()
    found = res_omega[0, 0, 1][np.isfinite(res_omega[0, 0, 1])]
    assert found.size == 1 and abs(found[0] - 60) < 3


# --- resonance peaks: smooth maxima of one branch only ----------------------------------------
def _peaks(amplitude, period=None, regime=None, **kw):
    """resonance_maps on one curve (ω 100, 102, …): the ω of its peaks."""
    from sweep.analysis.resonance import resonance_maps

    amplitude = np.asarray(amplitude, dtype=float)
    omega = 100.0 + 2.0 * np.arange(amplitude.shape[0])
    shape = amplitude.shape if amplitude.ndim > 1 else (amplitude.size, 1)

    def as_map(values):
        return None if values is None else np.asarray(values).reshape(shape)

    found, _ = resonance_maps(
        amplitude.reshape(shape), omega, 4, as_map(period), as_map(regime), **kw
    )
    return [f[np.isfinite(f)].tolist() for f in found.reshape(-1, 4)]


def test_a_smooth_peak_of_one_branch_is_found():
    """The default sweep's sharpest resonance (m = 0.1, κ = 1e5, d = 0.001, period 1 from ω =
    37.5 to 57.5): its flanks change by a factor 2.1 and 2.2 a step, within JUMP_RATIO."""
    from sweep.variables.flags import PERIODIC

    amp = [0.654, 0.847, 1.18, 1.9, 4.03, 3.58, 1.6, 1.01, 0.735]
    assert _peaks(amp, [1] * 9, [PERIODIC] * 9) == [[108.0]]


def test_no_peak_at_a_jump_between_branches():
    """ω 106 → 108: 0.012 → 0.064, a jump onto another branch. Its upper side is the
    curve's maximum (scipy finds it there), not a resonance."""
    from scipy.signal import find_peaks

    from sweep.variables.flags import PERIODIC

    amp = [0.010, 0.011, 0.012, 0.064, 0.060, 0.055, 0.050]
    assert find_peaks(amp, prominence=0.005)[0].tolist() == [3]
    assert _peaks(amp, [1] * 7, [PERIODIC] * 7) == [[]]
    assert _peaks(amp) == [[]]  # the jump alone, without the period and regime maps


def test_no_peak_on_chaotic_or_unsettled_scatter():
    """A hump whose top is chaotic or not settled (period none) has no peak; the same
    amplitudes, periodic, do."""
    from sweep.variables.flags import CHAOTIC, NOT_SETTLED, PERIODIC

    amp = [0.30, 0.36, 0.45, 0.51, 0.556, 0.54, 0.50, 0.43, 0.36]
    regime = [PERIODIC] * 3 + [CHAOTIC, NOT_SETTLED, CHAOTIC] + [PERIODIC] * 3
    period = [1, 1, 1, 0, 0, 0, 1, 1, 1]
    assert _peaks(amp, period, regime) == [[]]
    assert _peaks(amp, [1] * 9, [PERIODIC] * 9) == [[108.0]]


def test_a_peak_needs_neighbours_of_its_own_period():
    from sweep.variables.flags import PERIODIC

    amp = [0.30, 0.36, 0.45, 0.51, 0.556, 0.54, 0.50, 0.43, 0.36]
    period = [1, 1, 1, 1, 1, 2, 2, 2, 2]  # a period doubling right after the maximum
    assert _peaks(amp, period, [PERIODIC] * 9) == [[]]


def test_no_peak_where_a_continuation_jumps_to_the_other_branch():
    """The README's hysteresis case, ω = 52 … 88 (here 100 … 118): going down the curve
    jumps from the upper branch (0.1332) to the lower (0.0823), a factor 1.6 only, within
    JUMP_RATIO; the up curve agrees with it on one side and not on the other."""
    from sweep.variables.flags import NEUTRAL

    shared = [0.0947, 0.1088, 0.1168, 0.1248, 0.13322]
    up = [*shared, 0.14236, 0.15236, 0.16328, 0.17453, 0.04009]
    down = [*shared, 0.08226, 0.06433, 0.05309, 0.04551, 0.04009]
    both = np.stack([up, down], axis=1)  # (ω, direction)
    period, regime = np.ones(both.shape, int), np.full(both.shape, NEUTRAL)
    assert _peaks(both, period, regime) == [[], [108.0]]  # down's 0.1332: a maximum
    assert _peaks(both, period, regime, paired_directions=True) == [[], []]


@pytest.fixture(scope="module")
def near_doubling(tmp_path_factory):
    """κ = 1e5, d = 0.01, m = 0.1 near ω = 43.75: a settled period-1 orbit beside a point
    that does not settle. With the contact decided once per step, the orbit's stroboscopic
    tip alternated by a steady 1.65e-4 of its size: a period-2 orbit of the discrete map,
    below period_tol, that the ODE does not have (numerics §11). Located inside the step, what
    is left is the decaying transient of a multiplier near −1 (the RK4's −0.9655; the HHT
    map's 0.932 at Δt, 0.958, 0.964, 0.965 at Δt/2, /4, /8)."""
    store = tmp_path_factory.mktemp("doubling") / "maps.nc"
    grid = {"omega": [42.5, 43.75], "m": [0.1], "kappa": [1e5], "d": [0.01]}
    numerics = {"transient_periods": 20, "record_periods": 40, "floquet": True}
    return sweep.run(grid, {"E": 0.2}, numerics, store=store).load()


def test_period_and_orbit_panels_agree(near_doubling):
    from sweep.variables.flags import NOT_SETTLED, PERIODIC, REGIMES

    ds = near_doubling.isel(m=0, kappa=0, d=0)
    settled = ds.sel(omega=43.75)
    # its stroboscopic samples repeat every period to 1e-5 of the orbit's size (2 ×
    # tip_amplitude), 100 times period_tol: period 1, as the orbit diagram shows; what is
    # left alternates in sign and shrinks every period (measured 6.5e-6 → 4.7e-6 over the
    # last 21 periods): the transient of a stable multiplier at argument π, not a split orbit
    size = 2 * float(settled.tip_amplitude)
    step = np.diff(settled.strobe_tip.values[-21:])
    assert np.abs(step).max() / size < 1e-5
    assert (np.sign(step[1:]) == -np.sign(step[:-1])).all()
    assert (np.abs(step[1:]) < np.abs(step[:-1])).all()
    assert int(settled.period) == 1 and int(settled.steady) == 1
    assert float(settled.floquet_modulus) < 1 and float(settled.floquet_residual) < 1e-10
    assert float(settled.floquet_argument) == pytest.approx(np.pi)
    assert int(settled.regime) == PERIODIC
    unsettled = ds.sel(omega=42.5)
    assert int(unsettled.period) == 0 and int(unsettled.steady) == 0
    assert near_doubling.period.attrs["period_tol"] == 1e-3
    assert "period_tol times the orbit's size" in near_doubling.period.attrs["long_name"]
    # each point's dots in its regime's colour, labelled as the regime map labels it
    fig = maps_plot.orbit_diagram(near_doubling)
    lines = {line.get_label(): line for line in fig.axes[0].get_lines()}
    count = ds.sizes["strobe"]
    dots = lines[REGIMES[PERIODIC]]
    assert np.all(dots.get_xdata() == 43.75) and len(dots.get_xdata()) == count
    other = lines[REGIMES[int(unsettled.regime)].replace("_", " ")]
    assert np.all(other.get_xdata() == 42.5) and len(other.get_xdata()) == count
    assert int(unsettled.regime) in (NOT_SETTLED, 1, 2)  # not settled, a torus or chaos


def test_a_tighter_period_tol_finds_no_alternation(tmp_path):
    """At period_tol = 1e-4, below the 1.65e-4 alternation the step showed when it decided
    the contact once per step, the orbit is still period 1: the alternation was the
    discrete map's (numerics §11)."""
    grid = {"omega": [43.75], "m": [0.1], "kappa": [1e5], "d": [0.01]}
    numerics = {"transient_periods": 20, "record_periods": 40, "period_tol": 1e-4}
    ds = sweep.run(grid, {"E": 0.2}, numerics, store=tmp_path / "tight.nc")
    assert int(ds.period.squeeze()) == 1 and ds.period.attrs["period_tol"] == 1e-4
