"""What every map of a sweep's file shares: the grid's dims and the selection (``select``),
the axes (cell edges, log or categorical layouts, the second axis), the panels (one per
combination of the dims a map leaves over), the figure, its wrapped title and its saving,
the colour scales used by more than one map (one scale over all panels, the categorical
period colours, the regimes' colours and markers, the grey-centred diverging scale), and
the points whose status is not ok: their mask (``not_ok``), their hatching and legend
patch, and the title's note that counts them by status (``status_note``).

The maps themselves are in ``grid_maps``, ``floquet_map``, ``spectral``,
``curves`` and ``basins``; callers import them from ``sweep.figures.maps``.
"""

from __future__ import annotations

import itertools
import math
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.colors import (  # noqa: E402
    BoundaryNorm,
    LinearSegmentedColormap,
    LogNorm,
    Normalize,
)
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

from kernels import status as status_codes  # noqa: E402
from sweep import params  # noqa: E402
from sweep.variables import (  # noqa: E402
    CHAOTIC,
    INVALID,
    NEUTRAL,
    NOT_SETTLED,
    PERIODIC,
    REGIMES,
    UNRESOLVED,
)

GRID_AXES = params.AXES  # the dims of every sweep file
SYMBOLS = {name: p.symbol for name, p in params.MODEL.items()} | {"direction": "direction"}
# the regime flag's colours (sweep.analysis.verdict): the verdict, not the sign of an exponent
REGIME_COLOURS = {
    PERIODIC: "#377eb8",
    NEUTRAL: "#b0b0b0",
    CHAOTIC: "#e41a1c",
    NOT_SETTLED: "#ff7f00",
    UNRESOLVED: "#984ea3",
    INVALID: "#000000",
}
# and its markers, so that a regime reads without its colour too (over a map's colours, in
# print); invalid points have none: they are hatched
REGIME_MARKERS = {PERIODIC: ".", NEUTRAL: "o", CHAOTIC: "*", NOT_SETTLED: "+", UNRESOLVED: "x"}
MAX_PANELS = 16
# points whose status is not ok: white cells hatched in grey, a pattern no colour scale has
HATCH, HATCH_COLOUR = "////", "0.35"
# A diverging scale whose centre is a mid grey, not white: a Lyapunov exponent or a
# |Floquet multiplier| - 1 near 0 (a torus, a near-neutral slider) is a colour of its own,
# not the white of the paper and of the blank cells (RdBu_r drew λ ≈ 0 white on white). Grey
# is also the neutral regime's colour.
CENTRED_CMAP = LinearSegmentedColormap.from_list(
    "centred", ["#053061", "#2166ac", "#6a9fcf", "#9a9a9a", "#e0866a", "#b2182b", "#67001f"]
)


def grid_dims(ds: xr.Dataset) -> tuple[str, ...]:
    """The file's grid dims (its ``grid_axes`` attribute), ω, m, κ, d first."""
    names = str(ds.attrs.get("grid_axes", " ".join(GRID_AXES))).split()
    return tuple(n for n in names if n in ds.dims)


def _value_text(sub: xr.Dataset, name: str) -> str:
    value = sub[name].values.ravel()[0]
    return f"{SYMBOLS.get(name, name)} = {value if name == 'direction' else f'{float(value):g}'}"


def select(ds: xr.Dataset, sel: dict | None) -> xr.Dataset:
    """``ds`` at the grid values in ``sel``; refuses unknown names and off-grid values."""
    dims = grid_dims(ds)
    for name, value in (sel or {}).items():
        if name not in dims:
            raise ValueError(f"sel: unknown name {name!r}; allowed: {list(dims)}")
        if name == "direction":
            labels = [str(v) for v in ds["direction"].values]
            if value not in labels:
                raise ValueError(f"sel: direction must be one of {labels}, got {value!r}")
            ds = ds.isel({name: [labels.index(value)]})
            continue
        axis = ds[name].values
        try:
            value = float(value)
        except (TypeError, ValueError):
            raise ValueError(f"sel: {name} must be a number, got {value!r}") from None
        i = int(np.argmin(np.abs(axis - value)))
        if not math.isclose(axis[i], value, rel_tol=1e-6, abs_tol=1e-12):
            raise ValueError(
                f"sel: {name} = {value!r} is not on the grid; values: {axis.tolist()!r}"
            )
        ds = ds.isel({name: [i]})
    return ds


def is_log_axis(values: np.ndarray) -> bool:
    """True for a positive axis of ≥ 3 values spaced evenly in log (np.geomspace)."""
    if values.size < 3 or np.any(values <= 0):
        return False
    ratios = values[1:] / values[:-1]
    return bool(np.allclose(ratios, ratios[0], rtol=1e-6) and ratios[0] > 1.5)


def edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around grid values: midpoints, geometric on a log axis."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    if v.size == 1:
        half = 0.1 if log else (0.1 * abs(v[0]) or 0.5)
        e = np.array([v[0] - half, v[0] + half])
    else:
        mid = 0.5 * (v[1:] + v[:-1])
        e = np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])
    return np.exp(e) if log else e


def rail_text(attrs: dict, skip: str = "") -> str:
    """The text ", F_r = …" for each of the rail's and the stops' damping terms a file has
    non-zero but ``skip`` (numerics §14; a figure of the paper's model names none of them)."""
    from sweep.params import RAIL

    return "".join(
        f", {k} = {attrs[k]:g}" for k in RAIL if k != skip and float(attrs.get(k, 0.0)) != 0.0
    )


def title_of(ds: xr.Dataset, extra: str = "", note: str | None = None) -> str:
    """The figure's title: ``extra``, the fixed parameters and numerics, and a note of what
    is hatched (``status_note`` of ``ds`` unless ``note`` is given)."""
    a = ds.attrs
    fixed = ", ".join(f"{k} = {a[k]:g}" for k in ("E", "g1", "g2", "a2") if k in a)
    fixed += rail_text(a)
    note = status_note(ds) if note is None and "status" in ds else note
    numerics = f"({fixed}; Δt ≤ {a.get('dt', float('nan')):g}, {a.get('scheme', '')})"
    return "\n".join(t for t in (extra, numerics, note) if t)


def _label(name: str) -> str:
    return f"{SYMBOLS.get(name, name)} [1]"


def _panels(ds: xr.Dataset, own: tuple[str, ...]):
    """(title, sub-dataset) for each combination of the axes not in ``own``."""
    dims = grid_dims(ds)
    rest = [a for a in dims if a not in own and ds.sizes[a] > 1]
    fixed = [a for a in dims if a not in own and ds.sizes[a] == 1]
    combos = list(itertools.product(*(range(ds.sizes[a]) for a in rest)))
    if len(combos) > MAX_PANELS:
        first = ds[rest[0]].values[0]
        shown = first if rest[0] == "direction" else f"{float(first):g}"
        raise ValueError(
            f"{len(combos)} panels (one per value of {rest}); select values with sel "
            f"(e.g. --sel {rest[0]}={shown})"
        )
    for combo in combos:
        sub = ds.isel(dict(zip(rest, combo, strict=True)))
        text = ", ".join(_value_text(sub, a) for a in rest + fixed)
        for a in fixed:
            sub = sub.isel({a: 0})
        yield text, sub


def _figure(n: int, width: float = 5.2, height: float = 3.8, columns: int = 3):
    cols = min(n, columns)
    rows = -(-n // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(width * cols, height * rows), squeeze=False, constrained_layout=True
    )
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()


# characters of the title's 10-point font per inch of figure width, about
TITLE_CHARACTERS_PER_INCH = 13


def _suptitle(fig, text: str) -> None:
    """The figure's title, each line wrapped to the figure's width: a note that counts the
    hatched points by status is longer than a one-panel figure is wide."""
    width = max(int(fig.get_figwidth() * TITLE_CHARACTERS_PER_INCH), 40)
    wrapped = [textwrap.fill(line, width) for line in text.split("\n")]
    fig.suptitle("\n".join(wrapped), fontsize=10)


def _save(fig, path):
    if path is not None:
        fig.savefig(path, dpi=110)
        plt.close(fig)
    return fig


def _second_axis(ds: xr.Dataset, y: str | None) -> str:
    choices = [a for a in grid_dims(ds) if a not in ("omega", "direction")]
    if y is None:
        longest = [a for a in choices if ds.sizes[a] > 1]
        return longest[0] if longest else "m"
    if y not in choices:
        raise ValueError(f"y must be one of {choices}, got {y!r}")
    return y


def axis_layout(values: np.ndarray) -> tuple[np.ndarray, np.ndarray | None, bool]:
    """(cell edges, category positions or None, log) of a map axis that fits its values:
    logarithmic for positive values spanning a decade or more (or spaced in log), evenly
    spaced categories for a short list spaced unevenly (m = 0.1, 1, 3: no negative masses,
    no empty stretches), the values themselves otherwise."""
    v = np.asarray(values, dtype=float)
    if v.size >= 2 and np.all(v > 0) and (is_log_axis(v) or v[-1] / v[0] >= 10.0):
        return edges(v, True), None, True
    steps = np.diff(v)
    if v.size >= 3 and v.size <= 12 and not np.allclose(steps, steps[0], rtol=1e-6):
        positions = np.arange(v.size, dtype=float)
        return np.arange(v.size + 1) - 0.5, positions, False
    return edges(v, False), None, False


def _scale(norm, values: list[np.ndarray], log: bool = False):
    """One colour scale over all panels' values (``same_scale``), unless ``norm`` is set."""
    if norm is not None:
        return norm
    finite = np.concatenate([v[np.isfinite(v)].ravel() for v in values] or [np.empty(0)])
    if log:
        finite = finite[finite > 0]
    if finite.size == 0:
        return None
    lo, hi = float(finite.min()), float(finite.max())
    if log:
        return LogNorm(vmin=max(hi * 1e-6, lo), vmax=hi)
    return Normalize(vmin=lo, vmax=hi if hi > lo else lo + 1.0)


def _period_scale(ds: xr.Dataset):
    """(norm, cmap, (ticks, names)) of the categorical period colours: n/a, none, 1 … max."""
    vmax = max(int(ds.attrs.get("period_max", 8)), 1)
    bounds = np.arange(-1.5, vmax + 1.5)
    cmap = plt.get_cmap("tab10", len(bounds) - 1)
    ticks = list(range(-1, vmax + 1))
    names = ["n/a", "none"] + [str(t) for t in ticks[2:]]
    return BoundaryNorm(bounds, cmap.N), cmap, (ticks, names)


# --- points whose status is not ok: hatched, counted, never coloured ------------------------
def not_ok(ds: xr.Dataset) -> xr.DataArray:
    """True where a point's status is not ok (any code but ok: the run stopped, was refused
    or its numbers are flagged, kernels.status), on the grid's dims."""
    if "status" in ds:
        return ds["status"] != status_codes.OK
    return ds["regime"] == INVALID


def status_note(ds: xr.Dataset, hatched: bool = True) -> str:
    """How many of the points in ``ds`` a figure hatches (``hatched``; else: shows), and
    why: each status's meaning."""
    codes = ds["status"].values.ravel()
    bad = codes[codes != status_codes.OK]
    if bad.size == 0:
        return f"status ok at all {codes.size} points"
    values, counts = np.unique(bad, return_counts=True)
    why = ", ".join(
        f"{n} {status_codes.MEANINGS.get(int(c), 'unknown').replace('_', ' ')} (status {c})"
        for c, n in zip(values.tolist(), counts.tolist(), strict=True)
    )
    what = "hatched, not drawn: " if hatched else ""
    return f"{what}{bad.size} of {codes.size} points whose status is not ok: {why}"


def _hatch(ax, x_edges: np.ndarray, y_edges: np.ndarray | None, on: np.ndarray):
    """Hatch the cells where ``on`` (rows along y, columns along x); with ``y_edges`` None,
    ``on`` is along x and whole columns of the axes are hatched (a curve, a spectrum)."""
    on = np.atleast_2d(on)
    j, i = np.nonzero(on)
    if not j.size:
        return None
    transform = ax.transData
    if y_edges is None:
        y_edges, transform = (
            np.array([0.0, 1.0]),
            blended_transform_factory(ax.transData, ax.transAxes),
        )
    x0, x1, y0, y1 = x_edges[i], x_edges[i + 1], y_edges[j], y_edges[j + 1]
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    boxes = np.stack([np.stack(c, axis=-1) for c in corners], axis=1)
    cells = PolyCollection(
        boxes, facecolors="white", edgecolors=HATCH_COLOUR, hatch=HATCH, linewidths=0.0,
        transform=transform, zorder=1.5,
    )  # fmt: skip
    cells.set_gid("not ok")
    ax.add_collection(cells, autolim=False)
    return cells


def _hatch_patch(count: int) -> Patch:
    return Patch(
        facecolor="white", edgecolor=HATCH_COLOUR, hatch=HATCH, lw=0.0,
        label=f"status not ok ({count})",
    )  # fmt: skip


# a map's legend goes below its axes, where it covers no cell
BELOW = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.16), "ncols": 3, "frameon": False}


def _legend(ax, hatched: int, **kwargs) -> None:
    """The panel's legend, with the hatching's count when it hatched any."""
    handles, _ = ax.get_legend_handles_labels()
    if hatched:
        handles.append(_hatch_patch(hatched))
    if handles:
        ax.legend(handles=handles, fontsize=7, **{"loc": "upper right", **kwargs})


def _regime_style(code: int, coloured: bool, size: float = 3.5) -> dict:
    """A regime's marker: its colour on a white ground, black over a map's colours."""
    colour = REGIME_COLOURS[code] if coloured else "black"
    marker = REGIME_MARKERS[code]
    face = "none" if marker == "o" else colour
    return {"marker": marker, "color": colour, "mfc": face, "ms": size, "mew": 0.9}


def _with_regime_flags(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with a boolean ``is_<regime>`` for each regime, for the maps' marks."""
    return ds.assign({f"is_{REGIMES[c]}": ds["regime"] == c for c in REGIME_MARKERS})


def _regime_marks(codes, coloured: bool) -> tuple:
    return tuple(
        (f"is_{REGIMES[c]}", _regime_style(c, coloured), REGIMES[c].replace("_", " "))
        for c in codes
    )


def _span(omega: np.ndarray) -> tuple[float, float]:
    """The x range of a figure over ω: all the grid's cells, drawn or hatched."""
    x_edges = edges(omega, False)
    return float(x_edges[0]), float(x_edges[-1])


def _broken(x: np.ndarray, values: np.ndarray, joined: np.ndarray):
    """``x``, ``values`` with a NaN between neighbours not ``joined``: one line, drawn only
    along the runs of joined points; a point joined to neither neighbour is a lone marker."""
    cut = np.flatnonzero(~joined) + 1
    return np.insert(x.astype(float), cut, np.nan), np.insert(values.astype(float), cut, np.nan)
