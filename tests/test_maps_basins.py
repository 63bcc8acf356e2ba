"""Basins: the attractor each initial state lands on (``sweep.analysis.basins``), stored in the
sweep's
file with the basin fractions, logged, and drawn a colour per attractor."""

import logging

import matplotlib.pyplot as plt
import numpy as np
import pytest
import xarray as xr
from matplotlib.colors import to_rgb

import sweep
from sweep.analysis import basins
from sweep.analysis.basins import BASIN_VARIABLES
from sweep.figures import maps as maps_plot
from sweep.variables.flags import CHAOTIC, PERIODIC
from tests.test_maps_rendering import canvas, pixel_at


@pytest.fixture(autouse=True)
def close_figures():
    """Each test's figures closed after it: pyplot keeps them all otherwise."""
    yield
    plt.close("all")


def period_one(amplitude, phase_tip, n=None):
    """Feature rows (FEATURES) of period-1 orbits: one stroboscopic tip (min = max)."""
    amplitude = np.asarray(amplitude, dtype=float)
    tip = np.broadcast_to(phase_tip, amplitude.shape)
    return np.stack([amplitude, tip, tip, np.zeros_like(amplitude)], axis=-1)


def test_two_coexisting_period_one_orbits_are_two_attractors():
    """Amplitudes 0.0418 and 0.0740, each start off by what is left of its transient
    (1e-5 relative): two attractors, the larger basin first; a start not ok is on none."""
    rng = np.random.default_rng(0)
    upper = rng.random(40) < 0.3
    amplitude = np.where(upper, 0.0740, 0.0418) * (1 + 1e-5 * rng.standard_normal(40))
    features = period_one(amplitude, np.where(upper, -0.07, 0.03))[None]
    ok = np.ones((1, 40), dtype=bool)
    ok[0, 5] = False
    found = basins.attractors(features, np.ones((1, 40), int), np.full((1, 40), PERIODIC), ok)
    labels = found.label[0]
    assert labels[5] == 0
    lower = ~upper & ok[0]
    assert (labels[lower] == 1).all() and (labels[upper & ok[0]] == 2).all()
    assert found.fraction[0].tolist() == [lower.sum() / 40, (upper & ok[0]).sum() / 40]
    np.testing.assert_allclose(found.tip_amplitude[0], [0.0418, 0.0740], rtol=1e-4)
    assert found.period[0].tolist() == [1, 1] and found.regime[0].tolist() == [PERIODIC] * 2
    # the tolerance is what separates them: twice the orbit's size merges the two (their
    # tips at phase 0 are 0.10 apart, 1.35 times the larger orbit's amplitude)
    merged = basins.attractors(features, np.ones((1, 40), int), np.full((1, 40), 0), ok, 2.0)
    assert set(merged.label[0]) == {0, 1}


def test_anti_phase_orbits_of_one_size_are_two_attractors():
    """The same amplitude, at drive phase 0 one orbit's tip at +0.05, the other's at -0.05."""
    features = period_one(np.full(10, 0.05), np.repeat([0.05, -0.05], 5))[None]
    found = basins.attractors(features, np.ones((1, 10), int), np.zeros((1, 10), int),
                              np.ones((1, 10), bool))  # fmt: skip
    assert sorted(found.label[0].tolist()) == [1] * 5 + [2] * 5
    assert found.label[0][0] != found.label[0][-1]


def test_a_chaotic_cloud_is_one_attractor_and_its_period_none():
    """Amplitudes spread over 0.10 … 0.14 in steps far below the tolerance: one attractor;
    starts with a period and starts without on one orbit are described by the period."""
    amplitude = np.linspace(0.10, 0.14, 81)
    strobe_min, strobe_max = -amplitude, amplitude * 0.5
    features = np.stack([amplitude, strobe_min, strobe_max, np.zeros(81)], axis=-1)[None]
    period = np.zeros((1, 81), int)
    period[0, :3] = 1
    found = basins.attractors(features, period, np.full((1, 81), CHAOTIC), np.ones((1, 81), bool))
    assert set(found.label[0]) == {1} and found.fraction[0].tolist() == [1.0]
    assert found.period[0].tolist() == [1] and found.regime[0].tolist() == [CHAOTIC]


@pytest.fixture(scope="module")
def basin(tmp_path_factory):
    """At ω = 80 in the README's hysteresis case, starts in the first mode shape land on
    the upper orbit (0.16328) or the lower (0.053094), as tests/test_continuation.py checks."""
    grid = {"omega": [80.0], "u0": [-0.08, 0.0, 0.08], "v0": [-10.0, 0.0, 10.0]}
    fixed = {"E": 0.02, "kappa": 3e3, "d": 2.5e-3, "m": 1e4}
    numerics = {"transient_periods": 40, "record_periods": 20}
    store = tmp_path_factory.mktemp("basin") / "basin.nc"
    logger = logging.getLogger("sweep")
    records = []
    handler = logging.Handler()
    handler.emit = records.append
    logger.addHandler(handler)
    level = logger.level
    logger.setLevel(logging.INFO)
    try:
        ds = sweep.run(grid, fixed, numerics, store=store, progress=False).load()
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
    return store, ds, [r.getMessage() for r in records]


def test_the_sweep_stores_each_starts_attractor_and_the_fractions(basin):
    store, ds, log = basin
    amp = ds.tip_amplitude.squeeze(("omega", "m", "kappa", "d")).values
    labels = ds.attractor_label.squeeze(("omega", "m", "kappa", "d")).values
    high, low = np.isclose(amp, 0.16328, rtol=1e-3), np.isclose(amp, 0.053094, rtol=1e-3)
    assert (high | low).all() and high.any() and low.any()
    big = 1 if low.sum() >= high.sum() else 2  # attractor 1: the larger basin
    assert (labels[low] == big).all() and (labels[high] == 3 - big).all()
    fraction = ds.basin_fraction.squeeze(("omega", "m", "kappa", "d")).values
    assert fraction.tolist() == sorted([low.sum() / 9, high.sum() / 9], reverse=True)
    amplitude = ds.attractor_tip_amplitude.squeeze(("omega", "m", "kappa", "d")).values
    np.testing.assert_allclose(sorted(amplitude), [0.053094, 0.16328], rtol=1e-3)
    for name, v in BASIN_VARIABLES.items():
        assert ds[name].attrs["units"] == v.units and ds[name].attrs["long_name"] == v.long_name
    assert ds.attractor_label.attrs["basin_tolerance"] == basins.BASIN_TOLERANCE
    assert ds.basin_fraction.dims == ("omega", "m", "kappa", "d", "attractor")
    with xr.open_dataset(store) as again:  # in the file, not only the returned Dataset
        assert again.attractor_label.dims == ("omega", "m", "kappa", "d", "u0", "v0")
        assert np.array_equal(again.attractor_label.values, ds.attractor_label.values)
    (line,) = [m for m in log if m.startswith("basin at")]
    assert "omega = 80" in line
    for k, f in enumerate(fraction, start=1):
        assert f"attractor {k} {100 * f:.1f} %" in line


def test_a_sweep_without_initial_state_axes_has_no_basins(tmp_path):
    ds = sweep.run({"omega": [30.0]}, {}, {"transient_periods": 2, "record_periods": 4},
                   store=tmp_path / "one.nc", progress=False)  # fmt: skip
    assert "attractor_label" not in ds and "basin_fraction" not in ds
    assert not basins.basin_variables(ds).data_vars


def test_the_basin_map_colours_each_attractor_and_lists_its_fraction(basin):
    _, ds, _ = basin
    fig = maps_plot.basin_map(ds)
    ax = fig.axes[0]
    labels = ds.attractor_label.squeeze(("omega", "m", "kappa", "d")).transpose("v0", "u0")
    mesh = ax.collections[0]
    np.testing.assert_array_equal(np.asarray(mesh.get_array()).reshape(3, 3), labels.values)
    texts = [t.get_text() for t in ax.get_legend().get_texts()]
    fraction = ds.basin_fraction.values.ravel()
    assert [t.split(":")[0] for t in texts] == ["1", "2"]
    for text, f in zip(texts, fraction, strict=True):
        assert f"{100 * f:.1f} %" in text
    rgb = canvas(fig)
    colours = {}
    for (j, i), label in np.ndenumerate(labels.values):
        got = pixel_at(fig, ax, rgb, float(labels.u0[i]), float(labels.v0[j]))[0]
        colours.setdefault(int(label), set()).add(tuple(got))
    assert all(len(c) == 1 for c in colours.values())  # one colour an attractor
    assert colours[1] != colours[2]
    patches = ax.get_legend().get_patches()
    for k in (1, 2):
        expected = np.round(255 * np.array(to_rgb(patches[k - 1].get_facecolor())))
        assert np.abs(np.array(next(iter(colours[k]))) - expected).max() <= 2


def test_the_basin_map_hatches_starts_not_ok_and_labels_old_files(basin):
    """A file written before the labels (none stored) is clustered when drawn; a start not
    ok is hatched, counted, on no attractor."""
    _, ds, _ = basin
    old = ds.drop_vars([*BASIN_VARIABLES, "attractor"])
    old["status"][dict(u0=0, v0=0)] = 3
    fig = maps_plot.basin_map(old)
    ax = fig.axes[0]
    hatched = [c for c in ax.collections if c.get_gid() == "not ok"]
    assert len(hatched) == 1 and len(hatched[0].get_paths()) == 1
    shown = np.ma.getmaskarray(ax.collections[0].get_array()).reshape(3, 3)
    assert shown[0, 0] and shown.sum() == 1
    assert "status not ok (1)" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert "hatched, not drawn: 1 of 9 points" in " ".join(fig._suptitle.get_text().split())
