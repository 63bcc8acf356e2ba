"""Points whose status is not ok are hatched in every map, never drawn like valid points, and
each figure counts them by status; ``sweep plot FILE`` draws every map the file holds.

Read back from the drawing: a mesh's masked cells, the hatched cells' outlines, the rendered
pixels, a line's data, the files the command wrote."""

import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.image import imread

import sweep
from kernels import status
from sweep.analysis.resonance import on_branch, resonance_maps, same_branch
from sweep.cli.commands import main
from sweep.figures import maps as maps_plot
from sweep.spec.defaults import DEFAULT_FIXED, DEFAULT_GRID, DEFAULT_NUMERICS
from sweep.variables.flags import INVALID
from tests.test_maps_rendering import canvas, data_axes, floquet_dataset, pixel_at

MAPS_OVER_M = ("resonance", "period", "noise", "lyapunov", "regime", "impacts")


pytestmark = pytest.mark.usefixtures("close_figures")


@pytest.fixture(scope="module")
def maps(small_maps):
    return small_maps


@pytest.fixture(scope="module")
def flagged(maps):
    """The sweep's maps with a second point not ok, of another status: ω = 30, m = 0.1,
    κ = 1e5 marked contact_under_resolved (its numbers kept, as the sweep keeps them)."""
    ds = maps[1].copy(deep=True)
    at = dict(omega=0, m=0, kappa=1, d=0)
    ds["status"][at] = status.UNDER_RESOLVED
    ds["regime"][at] = INVALID
    assert int((ds.status == status.DEEP_PENETRATION).sum()) >= 1  # the sweep's own
    return ds


def expected_note(ds) -> list[str]:
    codes = ds.status.values.ravel()
    bad = codes[codes != 0]
    parts = [f"hatched, not drawn: {bad.size} of {codes.size} points whose status is not ok:"]
    for code in np.unique(bad):
        meaning = status.MEANINGS[int(code)].replace("_", " ")
        parts.append(f"{int((bad == code).sum())} {meaning} (status {code})")
    return parts


def title(fig) -> str:
    return " ".join(fig._suptitle.get_text().split())  # the lines unwrapped


def hatched_cells(ax) -> list:
    """The bounding boxes (x0, x1, y0, y1) of the hatched cells of ``ax``."""
    cells = [c for c in ax.collections if c.get_gid() == "not ok" and isinstance(c, PolyCollection)]
    boxes = []
    for collection in cells:
        assert collection.get_hatch() == maps_plot.HATCH
        for path in collection.get_paths():
            (x0, y0), (x1, y1) = path.vertices.min(axis=0), path.vertices.max(axis=0)
            boxes.append((x0, x1, y0, y1))
    return boxes


def is_hatch_grey(rgb) -> bool:
    """White, or the hatching's grey (antialiased): no map's colour, not black."""
    return bool(np.ptp(rgb) <= 3 and rgb.min() >= 60)


@pytest.mark.parametrize("kind", MAPS_OVER_M)
def test_maps_over_omega_and_m_hatch_each_point_not_ok(flagged, kind):
    ds = flagged
    fig = maps_plot.PLOTS[kind](ds, y="m")
    assert all(part in title(fig) for part in expected_note(ds))
    rgb = canvas(fig)
    for ax in data_axes(fig):
        kappa = float(ax.get_title().split(", ")[0].split("= ")[1])
        sub = ds.sel(kappa=kappa).isel(d=0)
        bad = (sub.status != 0).transpose("m", "omega").values
        mesh = ax.collections[0]
        assert np.ma.getmaskarray(mesh.get_array()).reshape(bad.shape)[bad].all()
        boxes = hatched_cells(ax)
        assert len(boxes) == bad.sum()
        for j, i in zip(*np.nonzero(bad), strict=True):
            omega, m = float(sub.omega[i]), float(sub.m[j])
            assert any(x0 < omega < x1 and y0 < m < y1 for x0, x1, y0, y1 in boxes)
            assert is_hatch_grey(pixel_at(fig, ax, rgb, omega, m)[0])
        labels = [t.get_text() for t in ax.get_legend().get_texts()] if bad.any() else []
        assert (f"status not ok ({bad.sum()})" in labels) == bool(bad.any())


def test_the_spectral_map_hatches_the_columns_not_ok(flagged):
    fig = maps_plot.spectral_map(flagged)
    assert all(part in title(fig) for part in expected_note(flagged))
    rgb = canvas(fig)
    seen = 0
    for ax in data_axes(fig):
        m, kappa = (float(v.split("= ")[1]) for v in ax.get_title().split(", ")[:2])
        sub = flagged.sel(m=m, kappa=kappa).isel(d=0)
        bad = sub.status.values != 0
        assert len(hatched_cells(ax)) == bad.sum()
        for omega in sub.omega.values[bad]:
            for order in (1.0, 2.5):  # a drive harmonic and between: no spectrum colour
                assert is_hatch_grey(pixel_at(fig, ax, rgb, float(omega), order)[0])
            seen += 1
        pooled = ax.images[0].get_array()  # the image as last drawn: NaN in those columns
        columns = ax.images[0].pixels()[0]
        edges = np.linspace(*ax.get_xlim(), columns + 1)
        for omega in sub.omega.values[bad]:
            inside = (edges[:-1] > omega - 5) & (edges[1:] < omega + 5)
            assert np.ma.getmaskarray(pooled)[:, inside].all()
    assert seen == 2


def test_the_orbit_diagram_draws_no_sample_of_a_point_not_ok(flagged):
    fig = maps_plot.orbit_diagram(flagged)
    assert all(part in title(fig) for part in expected_note(flagged))
    for ax in data_axes(fig):
        m, kappa = (float(v.split("= ")[1]) for v in ax.get_title().split(", ")[:2])
        sub = flagged.sel(m=m, kappa=kappa).isel(d=0)
        bad = sub.omega.values[sub.status.values != 0]
        drawn = np.concatenate([line.get_xdata() for line in ax.get_lines()])
        assert not np.isin(drawn, bad).any()
        assert np.isin(sub.omega.values[sub.status.values == 0], drawn).all()
        assert len(hatched_cells(ax)) == bad.size


def test_response_curves_leave_out_points_not_ok_and_mark_them(flagged):
    fig = maps_plot.response_curves(flagged)
    assert all(part in title(fig) for part in expected_note(flagged))
    for ax in data_axes(fig):
        kappa = float(ax.get_title().split(", ")[0].split("= ")[1])
        marked = [c for c in ax.collections if c.get_gid() == "not ok"]
        crosses = np.concatenate([c.get_offsets()[:, 0] for c in marked] or [np.empty(0)])
        expected = []
        for line in ax.get_lines():
            m = float(line.get_label().split("= ")[1])
            sub = flagged.sel(m=m, kappa=kappa).isel(d=0)
            bad = sub.omega.values[sub.status.values != 0]
            x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
            assert np.isnan(y[np.isin(x, bad)]).all()  # a gap, not a point
            expected.extend(bad.tolist())
        assert sorted(crosses.tolist()) == sorted(expected)


def test_the_status_map_draws_every_point_and_counts_those_not_ok(flagged):
    fig = maps_plot.status_map(flagged, y="m")
    text = title(fig)
    assert "hatched" not in text and "2 of 24 points whose status is not ok" in text
    for ax in data_axes(fig):
        assert not hatched_cells(ax)
        assert not np.ma.getmaskarray(ax.collections[0].get_array()).any()


def test_the_floquet_map_hatches_points_not_ok():
    ds = floquet_dataset()  # ω = 30, d = 0.004 not ok (status 5)
    fig = maps_plot.floquet_map(ds, y="d")
    assert "hatched, not drawn: 1 of 6 points" in title(fig)
    assert "1 contact under resolved (status 5)" in title(fig)
    for ax in data_axes(fig):
        (box,) = hatched_cells(ax)
        assert box[0] < 30.0 < box[1] and box[2] < 0.004 < box[3]


# --- the default sweep's grid: κ = 1e4 goes deeper into the stops than their gaps ----------------
@pytest.fixture(scope="module")
def default_lines(tmp_path_factory):
    """Two lines of the default sweep's grid at its numerics (m = 0.1, d = 0.01): κ = 1e4,
    where 7 of its 47 points penetrate beyond a stop's gap, and κ = 1e5."""
    grid = {**DEFAULT_GRID, "m": [0.1], "kappa": [1e4, 1e5], "d": [0.01]}
    store = tmp_path_factory.mktemp("default") / "lines.nc"
    return sweep.run(grid, DEFAULT_FIXED, DEFAULT_NUMERICS, store=store, progress=False).load()


def test_the_default_grid_shows_its_points_not_ok(default_lines):
    ds = default_lines
    bad = ds.status.values != 0
    assert bad.sum() > 0 and set(ds.status.values[bad]) == {status.DEEP_PENETRATION}
    assert not bad[:, :, 1].any()  # all at κ = 1e4
    fig = maps_plot.resonance_map(ds)  # ω against κ
    assert all(part in title(fig) for part in expected_note(ds))
    (ax,) = data_axes(fig)
    shown = np.ma.getmaskarray(ax.collections[0].get_array()).reshape(2, -1)
    assert np.array_equal(shown[0] & bad[:, 0, 0, 0], bad[:, 0, 0, 0]) and not shown[1].any()
    assert len(hatched_cells(ax)) == bad.sum()
    for kind in ("spectral", "orbit", "response", "period", "lyapunov", "regime"):
        fig = maps_plot.PLOTS[kind](ds)
        assert all(part in title(fig) for part in expected_note(ds)), kind
        assert sum(len(hatched_cells(ax)) for ax in data_axes(fig)) > 0 or kind == "response"


def test_the_files_peaks_are_smooth_maxima_of_one_branch(default_lines):
    """The sweep seeks its peaks on branches (the period and regime maps): at κ = 1e5 the
    tip amplitude alone has a maximum on the chaotic top of the resonance (ω ≈ 47.5, as the
    default sweep's file had), which the file does not call a peak."""
    ds = default_lines
    omega = ds.omega.values
    amplitude = ds.tip_amplitude.values
    alone, _ = resonance_maps(amplitude, omega, ds.sizes["peak"])
    extra = 0
    for k in range(ds.sizes["kappa"]):
        curve = amplitude[:, 0, k, 0]
        period, regime = ds.period.values[:, 0, k, 0], ds.regime.values[:, 0, k, 0]
        joined = same_branch(curve, period, regime)
        found = ds.resonance_omega.values[0, k, 0]
        for w in found[np.isfinite(found)]:
            i = int(np.argmin(np.abs(omega - w)))
            assert on_branch(curve, period, regime)[i] and joined[i - 1] and joined[i]
        for w in alone[0, k, 0][np.isfinite(alone[0, k, 0])]:
            i = int(np.argmin(np.abs(omega - w)))
            if not (joined[i - 1] and joined[i]):
                assert w not in found
                extra += 1
    assert extra >= 1


# --- sweep plot FILE: every map the file holds, the others named ---------------------------------
def written_maps(store, out, capsys):
    """The figures ``sweep plot store --out out`` wrote, and the lines of what it skipped."""
    code = main(["plot", str(store), "--out", str(out)])
    lines = capsys.readouterr().out.splitlines()
    assert code == 0
    names = sorted(p.name for p in out.iterdir())
    for name in names:  # each a drawing, not an empty canvas
        image = imread(out / name)
        assert len(np.unique(image.reshape(-1, image.shape[-1]), axis=0)) > 50, name
    return names, [line for line in lines if line.startswith("skipped")]


def test_plot_draws_every_map_the_file_holds_and_names_the_others(maps, capsys, tmp_path):
    store, _ = maps
    names, skipped = written_maps(store, tmp_path, capsys)
    drawn = sorted(set(maps_plot.PLOTS) - {"floquet", "basin"})
    assert names == [f"maps_{kind}.png" for kind in drawn]
    assert skipped == [
        "skipped the floquet map: it ran with floquet = false",
        "skipped the basin map: it has 0 of the two initial-state axes a basin map needs",
    ]


def test_plot_of_a_basin_sweep_with_floquet_draws_all_twelve(tmp_path, capsys):
    grid = {"omega": [80.0], "u0": [-0.08, 0.08], "v0": [-10.0, 10.0]}
    fixed = {"E": 0.02, "kappa": 3e3, "d": 2.5e-3, "m": 1e4}
    numerics = {"transient_periods": 10, "record_periods": 10, "floquet": True}
    store = tmp_path / "all.nc"
    sweep.run(grid, fixed, numerics, store=store, progress=False).close()
    out = tmp_path / "figures"
    names, skipped = written_maps(store, out, capsys)
    assert names == [f"all_{kind}.png" for kind in sorted(maps_plot.PLOTS)] and skipped == []
