"""What the maps draw, read back from the drawing: the rendered pixels (the Agg canvas), the
cells of a mesh, the data of a line. The spectral map's bins at any figure size, the
regimes of the orbit and period figures, the colour of λ ≈ 0, response curves broken at
jumps, the Floquet map per period."""

import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import to_rgb

from sweep.figures import maps as maps_plot
from sweep.variables.flags import CHAOTIC, NEUTRAL, NOT_SETTLED, PERIODIC, REGIMES

ATTRS = {"E": 0.2, "dt": 1e-4, "scheme": "monolithic", "period_max": 8}


pytestmark = pytest.mark.usefixtures("close_figures")


@pytest.fixture(scope="module")
def maps(small_maps):
    return small_maps[1]


def synthetic(omega, extra=None, **variables) -> xr.Dataset:
    """A sweep-like Dataset over ω (m, κ, d one value each, and ``extra`` {dim: values}
    after them) holding ``variables``: arrays over ω (and the extra dims), status ok
    unless given."""
    omega = np.asarray(omega, dtype=float)
    extra = extra or {}
    dims = ("omega", "m", "kappa", "d", *extra)
    shape = (omega.size, 1, 1, 1, *(len(v) for v in extra.values()))
    data = {}
    for name, values in variables.items():
        values = np.asarray(values)
        data[name] = (dims, values.reshape(shape))
    if "status" not in data:
        data["status"] = (dims, np.zeros(shape, dtype=np.int8))
    coords = {"omega": omega, "m": [1.0], "kappa": [1e5], "d": [0.01], **extra}
    return xr.Dataset(data, coords=coords, attrs={**ATTRS, "grid_axes": " ".join(dims)})


def data_axes(fig):
    return [ax for ax in fig.axes if ax.get_xlabel() == "ω [1]"]


def canvas(fig) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(int)


def pixel_at(fig, ax, rgb, x, y, around: int = 0) -> np.ndarray:
    """The canvas's pixels at data point (x, y) of ``ax``, ``around`` rows above and below."""
    px, py = ax.transData.transform((x, y))
    row, column = int(rgb.shape[0] - py), int(px)
    return rgb[row - around : row + around + 1, column]


# --- the spectral map: every bin visible at its own colour -------------------------------------
def test_max_pool_keeps_the_largest_cell_and_invents_none():
    cells = np.arange(5.0)  # cells [0, 1), [1, 2), [2, 3), [3, 4)
    values = np.array([1.0, 5.0, 2.0, 7.0])
    assert maps_plot.max_pool(values, cells, np.array([0.0, 2.0, 4.0])).tolist() == [5.0, 7.0]
    fine = maps_plot.max_pool(values, cells, np.array([0.0, 0.5, 1.0, 1.5]))
    assert fine.tolist() == [1.0, 1.0, 5.0]  # a cell over two pixels: both
    outside = maps_plot.max_pool(values, cells, np.array([-2.0, -1.0, 0.5, 4.5, 5.0]))
    assert np.isnan(outside[0]) and outside[1] == 1.0 and outside[2] == 7.0 and np.isnan(outside[3])
    table = np.array([[1.0, np.nan], [3.0, np.nan], [2.0, 4.0]])  # along axis 0, NaN ignored
    pooled = maps_plot.max_pool(table, np.arange(4.0), np.array([0.0, 3.0]))
    assert pooled.tolist() == [[3.0, 4.0]]


def spectrum_dataset(record_periods: int = 200, top: int = 16) -> xr.Dataset:
    """3201 bins of width 1/200 (16 orders): many to a pixel row at any usual size. A floor
    of 1e-5, the fundamental one bin at 1.0, the third harmonic one bin at 1e-2."""
    order = np.arange(top * record_periods + 1) / record_periods
    omega = np.array([10.0, 20.0, 30.0, 40.0])
    spectrum = np.full((omega.size, order.size), 1e-5)
    spectrum[:, record_periods] = 1.0
    spectrum[:, 3 * record_periods] = 1e-2
    ds = synthetic(omega, {"order": order}, spectrum=spectrum)
    ds.attrs["grid_axes"] = "omega m kappa d"  # order is the spectrum's own dim
    return ds.assign(status=ds.status.isel(order=0, drop=True))


@pytest.mark.parametrize("size,dpi", [((3.0, 2.4), 100), ((5.6, 4.4), 100), ((8.0, 6.0), 150)])
def test_the_strongest_bin_shows_at_its_colour_at_any_size(size, dpi):
    """At 18, 7 and 3 bins a pixel row, the fundamental's row has the fundamental's colour
    (the top of the scale), the third harmonic's row its own: a pcolormesh drew one of the
    bins in a row, whichever covered the pixel's centre, and white lines lay over them."""
    fig = maps_plot.spectral_map(spectrum_dataset())
    fig.set_size_inches(*size)
    fig.set_dpi(dpi)
    (ax,) = data_axes(fig)
    rgb = canvas(fig)
    image = ax.images[0]
    columns, rows = image.pixels()
    assert rows == int(ax.bbox.height) and 3201 / rows > 2  # several bins a pixel row
    for order, value in ((1.0, 1.0), (3.0, 1e-2)):
        expected = np.round(255 * np.array(image.cmap(image.norm(value))[:3]))
        for omega in (10.0, 30.0):
            near = pixel_at(fig, ax, rgb, omega, order, around=1)
            assert np.abs(near - expected).max(axis=1).min() <= 2, (order, omega, near, expected)
    # and the floor between the lines is the floor's colour, not the lines'
    floor = np.round(255 * np.array(image.cmap(image.norm(1e-5))[:3]))
    assert np.abs(pixel_at(fig, ax, rgb, 20.0, 2.0)[0] - floor).max() <= 2


def test_the_order_guides_are_ticks_outside_the_data():
    fig = maps_plot.spectral_map(spectrum_dataset(record_periods=40))
    (ax,) = data_axes(fig)
    assert not ax.get_lines()  # nothing drawn over the bins
    major, minor = ax.yaxis.get_majorticklocs(), ax.yaxis.get_minorticklocs()
    assert np.array_equal(major[(major >= 0) & (major <= 16)], np.arange(17.0))  # whole orders
    assert np.array_equal(minor[(minor > 0) & (minor < 3)], [0.5, 1.5, 2.5])  # half orders
    assert all(t.tick1line.get_visible() and t.tick2line.get_visible()
               for t in ax.yaxis.get_major_ticks()[:3])  # fmt: skip


# --- regimes in the orbit and period figures -------------------------------------------------
def test_orbit_diagram_draws_each_regime_in_its_colour_and_marker(maps):
    fig = maps_plot.orbit_diagram(maps)
    count = maps.sizes["strobe"]
    seen = set()
    for ax in data_axes(fig):
        m, kappa = (float(v.split("= ")[1]) for v in ax.get_title().split(", ")[:2])
        sub = maps.sel(m=m, kappa=kappa).isel(d=0)
        lines = {line.get_label(): line for line in ax.get_lines()}
        for code in sorted(maps_plot.REGIME_MARKERS):
            at = sub.omega.values[(sub.regime.values == code) & (sub.status.values == 0)]
            name = REGIMES[code].replace("_", " ")
            if not at.size:
                assert name not in lines
                continue
            line = lines[name]
            assert sorted(set(line.get_xdata())) == sorted(at)
            assert len(line.get_xdata()) == at.size * count
            assert line.get_marker() == maps_plot.REGIME_MARKERS[code]
            assert to_rgb(line.get_color()) == to_rgb(maps_plot.REGIME_COLOURS[code])
            seen.add(code)
    assert {PERIODIC, NEUTRAL, CHAOTIC, NOT_SETTLED} <= seen  # the fixture has these four
    markers = [maps_plot.REGIME_MARKERS[c] for c in seen]
    assert len(set(markers)) == len(markers)


def test_period_map_marks_each_regime_on_its_cells(maps):
    fig = maps_plot.period_map(maps, y="m")
    for ax in data_axes(fig):
        kappa = float(ax.get_title().split(", ")[0].split("= ")[1])
        sub = maps.sel(kappa=kappa).isel(d=0)  # m = 0.1, 1: a log axis, rows at the values
        lines = {line.get_label(): line for line in ax.get_lines()}
        for code in (NEUTRAL, CHAOTIC, NOT_SETTLED):
            on = (sub.regime == code) & (sub.status == 0)
            expected = {(float(w), float(m)) for w, m in zip(
                sub.omega.broadcast_like(on).values[on.values],
                sub.m.broadcast_like(on).values[on.values], strict=True)}  # fmt: skip
            name = REGIMES[code].replace("_", " ")
            got = set(zip(*lines[name].get_data(), strict=True)) if name in lines else set()
            assert got == expected


def test_a_period_curve_is_markers_and_none_is_not_zero_joined(maps):
    """One m, one κ: the period over ω. No line joins two points; a point without a period
    sits on the 'none' row, in its regime's colour."""
    fig = maps_plot.period_map(maps, sel={"m": 1.0, "kappa": 1e4})
    (ax,) = data_axes(fig)
    sub = maps.sel(m=1.0, kappa=1e4).isel(d=0)
    assert all(line.get_linestyle() == "None" for line in ax.get_lines())
    assert "none" in [t.get_text() for t in ax.get_yticklabels()]
    drawn = {}
    for line in ax.get_lines():
        for x, y in zip(*line.get_data(), strict=True):
            drawn[float(x)] = (float(y), line.get_label())
    columns = (sub.omega.values, sub.period.values, sub.regime.values, sub.status.values)
    for omega, period, regime, code in zip(*columns, strict=True):
        if code != 0:
            assert omega not in drawn  # hatched instead
            continue
        assert drawn[omega] == (float(period), REGIMES[int(regime)].replace("_", " "))


def test_a_near_zero_exponent_is_a_colour_not_the_background(maps):
    """λ = 0 exactly at one periodic cell: drawn in the grey centre of the scale, well away
    from the white of the axes and of a blank cell (RdBu_r drew it white)."""
    ds = maps.copy(deep=True)
    sub = ds.sel(kappa=1e5).isel(d=0)
    judged = np.argwhere((sub.regime.values == PERIODIC) & (sub.status.values == 0))
    i, j = judged[0]
    ds["lyapunov"][dict(omega=i, m=j, kappa=1, d=0, exponent=0)] = 0.0
    fig = maps_plot.lyapunov_map(ds, y="m", sel={"kappa": 1e5})
    (ax,) = data_axes(fig)
    rgb = canvas(fig)
    got = pixel_at(fig, ax, rgb, float(ds.omega[i]), float(ds.m[j]))[0]
    mesh = ax.collections[0]
    expected = np.round(255 * np.array(mesh.cmap(mesh.norm(0.0))[:3]))
    assert np.abs(got - expected).max() <= 2
    background = 255 * np.array(to_rgb(ax.get_facecolor()))
    assert np.abs(got - background).min() > 80  # every channel far from white


# --- response curves: lines along branches, points at jumps ----------------------------------
def runs_of(line) -> list[list[float]]:
    """A line's y data cut at its NaNs: the pieces drawn joined."""
    y = np.asarray(line.get_ydata(), dtype=float)
    pieces, current = [], []
    for v in y:
        if np.isnan(v):
            pieces.append(current)
            current = []
        else:
            current.append(round(float(v), 6))
    return [p for p in [*pieces, current] if p]


def test_response_curve_breaks_at_a_jump_and_at_scatter():
    """ω 100 … 114: 0.012 → 0.064 is a jump (a factor 5.3 > JUMP_RATIO), the chaotic point at
    112 is scatter: a marker each, no sloped segment to or from them."""
    amp = [0.010, 0.011, 0.012, 0.064, 0.066, 0.068, 0.030, 0.069]
    ds = synthetic(
        100 + 2 * np.arange(8), tip_amplitude=amp, period=[1, 1, 1, 1, 1, 1, 0, 1],
        regime=[PERIODIC] * 6 + [CHAOTIC, PERIODIC],
    )  # fmt: skip
    fig = maps_plot.response_curves(ds)
    (line,) = data_axes(fig)[0].get_lines()
    assert runs_of(line) == [[0.010, 0.011, 0.012], [0.064, 0.066, 0.068], [0.030], [0.069]]
    assert line.get_marker() == "o"  # every point is drawn


def test_continuation_curves_break_where_they_leave_the_other_branch():
    """The README's hysteresis numbers: down jumps between ω = 68 and 72 (0.1332 → 0.0823, a
    factor 1.6), up between 84 and 88; each curve's other steps are on one branch."""
    omega = [64.0, 68.0, 72.0, 76.0, 80.0, 84.0, 88.0]
    up = [0.1248, 0.13322, 0.14236, 0.15236, 0.16328, 0.17453, 0.04009]
    down = [0.1248, 0.13322, 0.08226, 0.06433, 0.05309, 0.04551, 0.04009]
    amplitude = np.stack([up, down], axis=1)
    ds = synthetic(
        omega, {"direction": ["up", "down"]}, tip_amplitude=amplitude,
        period=np.ones((7, 2), int), regime=np.full((7, 2), NEUTRAL),
    )  # fmt: skip
    fig = maps_plot.response_curves(ds)
    lines = {line.get_label(): line for line in data_axes(fig)[0].get_lines()}
    assert runs_of(lines["m = 1, up"]) == [up[:6], up[6:]]
    assert runs_of(lines["m = 1, down"]) == [down[:2], down[2:]]


# --- the Floquet map: per period, the unit circle, the argument -----------------------------
def floquet_dataset() -> xr.Dataset:
    """Over ω = 30, 45, 60 and d = 0.002, 0.004: periods 1 and 2 (and none, without a
    multiplier), one multiplier outside the unit circle (1.02), one point not ok."""
    dims = ("omega", "m", "kappa", "d")

    def grid(values, dtype=float):
        return dims, np.asarray(values, dtype=dtype)[:, None, None, :]

    variables = {
        "floquet_modulus": grid([[0.87, 0.76], [0.91, 1.02], [np.nan, 0.83]]),
        "floquet_argument": grid([[0.8, -0.8], [np.pi, 2.6], [np.nan, -2.7]]),
        "period": grid([[1, 1], [1, 2], [0, 2]], int),
        "status": grid([[0, 5], [0, 0], [0, 0]], np.int8),
    }
    coords = {"omega": [30.0, 45.0, 60.0], "m": [1.0], "kappa": [1e5], "d": [0.002, 0.004]}
    return xr.Dataset(variables, coords=coords, attrs={**ATTRS, "grid_axes": " ".join(dims)})


def test_floquet_map_has_a_pair_of_panels_per_period():
    ds = floquet_dataset()
    fig = maps_plot.floquet_map(ds, y="d")
    axes = data_axes(fig)
    assert [ax.get_title().split(", ")[-1] for ax in axes] == [
        "period 1: |μ|", "period 1: |arg μ|", "period 2: |μ|", "period 2: |arg μ|",
    ]  # fmt: skip
    one = ds.isel(m=0, kappa=0).transpose("d", "omega")
    modulus, period = one.floquet_modulus.values, one.period.values
    argument, bad = np.abs(one.floquet_argument.values), one.status.values != 0
    for k, n in enumerate((1, 2)):
        for ax, values in ((axes[2 * k], modulus), (axes[2 * k + 1], argument)):
            shown = np.ma.filled(ax.collections[0].get_array().astype(float), np.nan)
            expected = np.where((period == n) & ~bad, values, np.nan)
            np.testing.assert_array_equal(shown.reshape(expected.shape), expected)
        norm = axes[2 * k].collections[0].norm
        assert norm.vcenter == 1.0  # the unit circle is the scale's centre
        assert norm.vmin == pytest.approx(0.83) and norm.vmax == pytest.approx(1 / 0.83)
    # |μ| = 1.02, just outside the unit circle, and 0.91 inside: opposite sides of the centre
    rgb = canvas(fig)
    outside = pixel_at(fig, axes[2], rgb, 45.0, 0.004)[0]
    inside = pixel_at(fig, axes[0], rgb, 45.0, 0.002)[0]
    assert outside[0] > outside[2] + 20 and inside[2] > inside[0] + 20  # red out, blue in


def test_floquet_curve_draws_the_unit_circle_and_a_colour_per_period():
    ds = floquet_dataset().isel(d=[1])
    ds["status"][:] = 0
    fig = maps_plot.floquet_map(ds)
    modulus_axes, argument_axes = data_axes(fig)
    lines = {line.get_label(): line for line in modulus_axes.get_lines()}
    assert list(lines["|μ| = 1"].get_ydata()) == [1.0, 1.0]
    assert list(lines["period 1"].get_xdata()) == [30.0]
    assert list(lines["period 2"].get_xdata()) == [45.0, 60.0]
    np.testing.assert_allclose(lines["period 2"].get_ydata(), [1.02, 0.83])
    assert to_rgb(lines["period 1"].get_color()) != to_rgb(lines["period 2"].get_color())
    arguments = {line.get_label(): line for line in argument_axes.get_lines()}
    np.testing.assert_allclose(arguments["period 2"].get_ydata(), [2.6, 2.7])  # |arg μ|
