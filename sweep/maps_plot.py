"""Pictures of a sweep's maps (a Dataset written by ``sweep.run``).

Each function takes the Dataset, an optional selection ``sel`` ({axis: value}, values on
the grid; ``direction``: "up" or "down") and an optional output path; it returns the
Figure. Panels are drawn for every combination of the grid's dims (``grid_axes``: ω, m,
κ, d, any other axes, ``direction``) left over after the selection and the plot's own axes.

Every map draws a point whose ``status`` is not ok hatched and never in a colour or at a
value a valid point could have, and says in its title how many it hatched and why (their
status meanings): 114 of the default sweep's 564 points (all at κ = 1e4) went deeper into a
stop than its gap.
"""

from __future__ import annotations

import itertools
import math
import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.colors import (  # noqa: E402
    BoundaryNorm,
    LinearSegmentedColormap,
    ListedColormap,
    LogNorm,
    Normalize,
    TwoSlopeNorm,
)
from matplotlib.image import AxesImage  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FuncFormatter, MultipleLocator  # noqa: E402
from matplotlib.transforms import blended_transform_factory  # noqa: E402

from kernels import status as status_codes  # noqa: E402
from sweep.basins import INITIAL_STATE_AXES, basin_variables  # noqa: E402
from sweep.reductions import JUMP_RATIO, direction_jumps, same_branch  # noqa: E402
from sweep.verdict import (  # noqa: E402
    CHAOTIC,
    INVALID,
    NEUTRAL,
    NOT_SETTLED,
    PERIODIC,
    REGIMES,
    UNRESOLVED,
)

GRID_AXES = ("omega", "m", "kappa", "d")  # the dims of every sweep file
SYMBOLS = {
    "omega": "ω",
    "m": "m",
    "kappa": "κ",
    "d": "d",
    "E": "E",
    "g1": "g₁",
    "g2": "g₂",
    "x0": "x₀",
    "xdot0": "ẋ₀",
    "a2": "a²",
    "u0": "u₀",
    "v0": "v₀",
    "direction": "direction",
}
# the regime flag's colours (sweep.verdict): the verdict, not the sign of an exponent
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


def title_of(ds: xr.Dataset, extra: str = "", note: str | None = None) -> str:
    """The figure's title: ``extra``, the fixed parameters and numerics, and a note of what
    is hatched (``status_note`` of ``ds`` unless ``note`` is given)."""
    a = ds.attrs
    fixed = ", ".join(f"{k} = {a[k]:g}" for k in ("E", "g1", "g2", "a2") if k in a)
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


# --- maps over ω against a second axis ---------------------------------------------------------
def _mesh_panel(fig, ax, omega, yv, y, z, bad, *, norm, cmap, label, categorical):
    """``z`` (rows along ``y``, columns along ω) as cells, masked and hatched where ``bad``;
    returns the rows' positions on the y axis and the colour bar."""
    y_edges, categories, log_y = axis_layout(yv)
    x_edges = edges(omega, False)
    data = np.ma.masked_invalid(np.where(bad, np.nan, z))
    mesh = ax.pcolormesh(x_edges, y_edges, data, shading="flat", norm=norm, cmap=cmap)
    if categorical is not None:
        cbar = fig.colorbar(mesh, ax=ax, ticks=categorical[0])
        cbar.ax.set_yticklabels(categorical[1], fontsize=7)
    else:
        cbar = fig.colorbar(mesh, ax=ax, label=label)
    if log_y:
        ax.set_yscale("log")
    if categories is not None:
        ax.set_yticks(categories, [f"{v:g}" for v in yv])
    _hatch(ax, x_edges, y_edges, bad)
    ax.set(xlabel=_label("omega"), ylabel=_label(y))
    return (categories if categories is not None else yv), cbar


def _flag(sub: xr.Dataset, name: str, y: str) -> np.ndarray:
    return sub[name].transpose(y, "omega").values.astype(bool)


def _curve_panel(ax, sub, omega, z, bad, y, *, categorical, branches, marks, label):
    """One value of ``y``: ``z`` over ω, a curve (not a band of made-up width), hatched
    columns where ``bad``. Categories are markers only (a period is not a level between
    two others); with ``branches`` the line joins neighbours on one branch only."""
    covered = np.zeros(z.size, dtype=bool)
    for flag, _, _ in marks:
        covered |= _flag(sub, flag, y)[0]
    if categorical is not None:
        rest = ~covered & np.isfinite(z)
        ax.plot(omega[rest], z[rest], "o", ms=3, color="C0")
        ax.set_yticks(categorical[0], categorical[1])
    elif branches:
        period = sub["period"].values.ravel() if "period" in sub else None
        regime = sub["regime"].values.ravel() if "regime" in sub else None
        ax.plot(*_broken(omega, z, same_branch(z, period, regime)), "-o", ms=3, lw=1.2)
    else:
        ax.plot(omega, z, "-o", ms=3, lw=1.2, color="C0")  # NaN: gaps
    for flag, style, name in marks:
        on = _flag(sub, flag, y)[0] & ~bad
        if on.any():  # at the value where there is one, else on the axis
            ax.plot(omega[on], np.where(np.isfinite(z), z, 0.0)[on], ls="none", label=name,
                    **style)  # fmt: skip
    _hatch(ax, edges(omega, False), None, bad)
    ax.set(xlabel=_label("omega"), ylabel=label, xlim=_span(omega))


def _peaks(ax, sub, omega, rows, z, bad, curve: bool) -> None:
    """The file's resonance peaks (``resonance_omega``), red crosses; none at a point whose
    status is not ok (a file written before the peaks were sought on branches only)."""
    res = np.atleast_2d(sub["resonance_omega"].transpose(..., "peak").values)
    for j, found in enumerate(res):
        found = found[np.isfinite(found)]
        found = found[~bad[j][np.argmin(np.abs(omega[:, None] - found), axis=0)]]
        at = np.interp(found, omega, z[j]) if curve else np.full(found.size, rows[j])
        ax.plot(found, at, "x", color="red", ms=6, mew=1.5,
                label="resonance peaks" if j == 0 and found.size else None)  # fmt: skip


def _map(
    ds,
    variable,
    y,
    sel,
    path,
    *,
    norm=None,
    cmap="viridis",
    label=None,
    peaks=False,
    title=None,
    categorical=None,
    same_scale=False,
    marks=(),
    curve_marks=None,
    branches=False,
    note="",
    hatch_not_ok=True,
):
    """One panel per combination of the other dims: ``variable`` over ω against ``y``; points
    whose status is not ok hatched, never coloured. ``marks``: (flag variable, line style,
    label) drawn where the flag is set (``curve_marks`` instead on a curve, one value of
    ``y``); ``branches``: a curve's line joins neighbours on one branch only
    (``reductions.same_branch``); ``note``: what else the figure leaves blank;
    ``hatch_not_ok`` False: the status map, whose colours are the status."""
    ds = select(ds, sel)
    y = _second_axis(ds, y)
    panels = list(_panels(ds, ("omega", y)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    if same_scale and categorical is None:
        shown = [sub[variable].where(~not_ok(sub)).values.astype(float) for _, sub in panels]
        norm = _scale(norm, shown)
    label = label or f"{variable} [1]"
    for ax, (text, sub) in zip(axes, panels, strict=False):
        yv = np.atleast_1d(sub[y].values)
        z = sub[variable].transpose(y, "omega").values.astype(float)
        bad = not_ok(sub).transpose(y, "omega").values & hatch_not_ok
        z[bad] = np.nan
        if yv.size == 1:
            _curve_panel(
                ax, sub, omega, z[0], bad[0], y, categorical=categorical, branches=branches,
                marks=marks if curve_marks is None else curve_marks, label=label,
            )  # fmt: skip
            rows = None
            ax.set(title=f"{text}, {SYMBOLS.get(y, y)} = {float(yv[0]):g}")
        else:
            rows, _ = _mesh_panel(
                fig, ax, omega, yv, y, z, bad, norm=norm, cmap=cmap, label=label,
                categorical=categorical,
            )  # fmt: skip
            for flag, style, name in marks:
                j, i = np.nonzero(_flag(sub, flag, y) & ~bad)
                if j.size:
                    ax.plot(omega[i], np.asarray(rows)[j], ls="none", label=name, **style)
            ax.set(title=text)
        if peaks and "resonance_omega" in sub:
            _peaks(ax, sub, omega, rows, z, bad, curve=rows is None)
        _legend(ax, int(bad.sum()), **({} if rows is None else BELOW))
    lines = "\n".join(t for t in (status_note(ds, hatched=hatch_not_ok), note) if t)
    _suptitle(fig, title_of(ds, title or variable, note=lines))
    return _save(fig, path)


def resonance_map(ds, y=None, sel=None, path=None, same_scale=False):
    """tip_amplitude over ω against m, κ or d, resonance peaks marked; on a curve the line
    joins neighbours on one branch only (a jump or chaotic scatter is points)."""
    return _map(
        ds,
        "tip_amplitude",
        y,
        sel,
        path,
        peaks=True,
        cmap="magma",
        label="tip amplitude [1]",
        title="resonance map: tip amplitude",
        same_scale=same_scale,
        branches=True,
    )


def _period_scale(ds: xr.Dataset):
    """(norm, cmap, (ticks, names)) of the categorical period colours: n/a, none, 1 … max."""
    vmax = max(int(ds.attrs.get("period_max", 8)), 1)
    bounds = np.arange(-1.5, vmax + 1.5)
    cmap = plt.get_cmap("tab10", len(bounds) - 1)
    ticks = list(range(-1, vmax + 1))
    names = ["n/a", "none"] + [str(t) for t in ticks[2:]]
    return BoundaryNorm(bounds, cmap.N), cmap, (ticks, names)


def period_map(ds, y=None, sel=None, path=None):
    """The period over ω against another axis, marked by regime where the point is not
    plainly periodic (quasi-periodic or neutral ○, chaotic ✱, not settled +, numerically
    unresolved ×: the four a period of none, or a doubtful n, hides); on a curve, markers
    in the regime's colour at the period (none: 0), never joined by lines."""
    norm, cmap, categorical = _period_scale(ds)
    if "regime" in ds:
        ds = _with_regime_flags(ds)
        marks = _regime_marks((NEUTRAL, CHAOTIC, NOT_SETTLED, UNRESOLVED), coloured=False)
        curve_marks = _regime_marks(sorted(REGIME_MARKERS), coloured=True)
    else:
        marks, curve_marks = (), None
    return _map(
        ds,
        "period",
        y,
        sel,
        path,
        norm=norm,
        cmap=cmap,
        categorical=categorical,
        marks=marks,
        curve_marks=curve_marks,
        title="period (drive periods; none: not settled), marked by regime",
    )


def _leading_exponent(ds: xr.Dataset) -> xr.Dataset:
    if "lyapunov" not in ds:
        raise ValueError(
            "this sweep has no Lyapunov exponents (it ran with lyapunov_count = 0); rerun it "
            "with numerics lyapunov_count >= 1"
        )
    return ds.assign(leading_lyapunov=ds.lyapunov.isel(exponent=0, drop=True))


def _centred_norm(values: np.ndarray) -> TwoSlopeNorm:
    """A diverging scale centred on 0 (chaos red, contraction blue), whatever the signs."""
    finite = values[np.isfinite(values)]
    low = min(float(finite.min()) if finite.size else -1.0, -1e-12)
    high = max(float(finite.max()) if finite.size else 1.0, 1e-12)
    return TwoSlopeNorm(vcenter=0.0, vmin=low, vmax=high)


def _regime_scale():
    """(norm, cmap, (ticks, names)) of the categorical regime colours; invalid points are
    hatched, not a colour of their own."""
    codes = [c for c in sorted(REGIMES) if c != INVALID]
    cmap = ListedColormap([REGIME_COLOURS[c] for c in codes])
    names = [REGIMES[c].replace("_", " ") for c in codes]
    return BoundaryNorm(np.arange(-0.5, len(codes) + 0.5), cmap.N), cmap, (codes, names)


def _require_regime(ds: xr.Dataset) -> None:
    if "regime" not in ds:
        raise ValueError(
            "this sweep file has no regime variable (it was written before spec format 4, when "
            "exponents were read by their sign alone); rerun its sweep"
        )


def regime_map(ds, y=None, sel=None, path=None):
    """What each point is (``sweep.verdict``): periodic, quasi-periodic or neutral, chaotic,
    not settled, numerically unresolved; invalid points (status not ok) hatched."""
    _require_regime(ds)
    norm, cmap, categorical = _regime_scale()
    return _map(
        ds,
        "regime",
        y,
        sel,
        path,
        norm=norm,
        cmap=cmap,
        categorical=categorical,
        title="regime (chaotic: not settled, impacts, leading exponent > 3 errors)",
    )


def lyapunov_map(ds, y=None, sel=None, path=None):
    """The leading Lyapunov exponent over ω against another axis, on a diverging scale
    centred on 0 whose centre is grey (λ ≈ 0 is a colour, not the white of a blank cell),
    drawn where the regime is periodic, neutral or chaotic; points not settled or
    numerically unresolved are left blank and marked, invalid ones hatched, so that no
    colour is read as a verdict the refinement or the status does not support."""
    ds = _leading_exponent(select(ds, sel))
    _require_regime(ds)
    judged = ds.regime.isin([PERIODIC, NEUTRAL, CHAOTIC])
    ds = _with_regime_flags(ds.assign(leading_lyapunov=ds.leading_lyapunov.where(judged)))
    counts = {c: int((ds.regime == c).sum()) for c in (NOT_SETTLED, UNRESOLVED)}
    blank = [f"{n} {REGIMES[c].replace('_', ' ')}" for c, n in counts.items() if n]
    note = f"blank, marked: {', '.join(blank)}" if blank else ""
    return _map(
        ds,
        "leading_lyapunov",
        y,
        None,
        path,
        norm=_centred_norm(ds.leading_lyapunov.where(~not_ok(ds)).values),
        cmap=CENTRED_CMAP,
        label="leading Lyapunov exponent [per unit time]",
        title="Lyapunov map: leading exponent (the verdict: marks, regime map)",
        marks=_regime_marks((CHAOTIC, NOT_SETTLED, UNRESOLVED), coloured=False),
        note=note,
    )


def noise_map(ds, y=None, sel=None, path=None, same_scale=False):
    return _map(
        ds,
        "noise_fraction",
        y,
        sel,
        path,
        cmap="cividis",
        label="broadband fraction [1]",
        title="noise fraction",
        same_scale=same_scale,
    )


def impacts_map(ds, y=None, sel=None, path=None, same_scale=False):
    return _map(
        ds,
        "impacts_per_period",
        y,
        sel,
        path,
        cmap="viridis",
        label="impacts per period [1]",
        title="impacts per drive period",
        same_scale=same_scale,
    )


def status_map(ds, y=None, sel=None, path=None):
    """The status itself: every point in its status's colour (the one map that draws the
    points the others hatch)."""
    codes = sorted(status_codes.MEANINGS)
    # one colour a status code: a seventh code (out of float64's range) had none, and every
    # status map failed with "7 color bins ... ncolors = 6"
    colours = ["#4daf4a", "#e41a1c", "#984ea3", "#ff7f00", "#000000", "#377eb8", "#a65628"]
    colours = (colours * (len(codes) // len(colours) + 1))[: len(codes)]
    bounds = np.arange(min(codes) - 0.5, max(codes) + 1.5)
    cmap = ListedColormap(colours)
    names = [status_codes.MEANINGS[c].replace("_", " ") for c in codes]
    return _map(
        ds,
        "status",
        y,
        sel,
        path,
        norm=BoundaryNorm(bounds, cmap.N),
        cmap=cmap,
        categorical=(codes, names),
        title="status of each grid point",
        hatch_not_ok=False,  # its own colours are what not ok means
    )


# --- Floquet multipliers, per period ----------------------------------------------------------
ARGUMENT_TICKS = ([0.0, np.pi / 2, np.pi], ["0 (fold)", "π/2", "π (flip)"])


def floquet_map(ds, y=None, sel=None, path=None):
    """The leading Floquet multiplier μ of the periodic points (numerics floquet = true),
    per period n: |μ| on a diverging scale centred on the unit circle |μ| = 1 (grey there,
    blue inside: stable, red outside), and beside it the argument |arg μ| (0: a fold, π: a
    period doubling, between: a Neimark-Sacker pair; ± is one conjugate pair). Over ω
    against another axis a pair of panels per n; on a curve (one value of the axis) one
    pair, a colour per n and the line |μ| = 1. Blank where not periodic at that n, hatched
    where the status is not ok."""
    if "floquet_modulus" not in ds:
        raise ValueError(
            "this sweep has no Floquet multipliers (it ran with floquet = false); rerun it with "
            "numerics floquet = true"
        )
    ds = select(ds, sel)
    y = _second_axis(ds, y)
    bad_all = not_ok(ds)
    modulus = ds["floquet_modulus"].where(~bad_all)
    period = ds["period"].where(np.isfinite(modulus))
    periods = sorted(int(n) for n in np.unique(period.values) if np.isfinite(n) and n >= 1)
    panels = list(_panels(ds, ("omega", y)))
    curve = ds.sizes[y] == 1
    groups = [None] if curve or not periods else periods
    columns = 2 if "floquet_argument" in ds else 1
    fig, axes = _figure(len(panels) * len(groups) * columns, columns=columns)
    axes = iter(axes)
    omega = ds["omega"].values
    norm = _unit_circle_norm(modulus.values)
    for text, sub in panels:
        bad = not_ok(sub).transpose(y, "omega").values
        mod = sub["floquet_modulus"].transpose(y, "omega").values.astype(float)
        arg = np.abs(sub["floquet_argument"].transpose(y, "omega").values) if columns == 2 else None
        per = sub["period"].transpose(y, "omega").values
        for n in groups:
            ax_mod = next(axes)
            ax_arg = next(axes) if columns == 2 else None
            if curve:
                argument = None if arg is None else arg[0]
                _floquet_curves(ax_mod, ax_arg, omega, mod[0], argument, per[0], bad[0], periods)
                where = f"{text}, {SYMBOLS.get(y, y)} = {float(sub[y].values.ravel()[0]):g}"
            else:
                at = (per == n) & ~bad
                yv = np.atleast_1d(sub[y].values)
                _, cbar = _mesh_panel(
                    fig, ax_mod, omega, yv, y, np.where(at, mod, np.nan), bad, norm=norm,
                    cmap=CENTRED_CMAP, label="|μ| [1]", categorical=None,
                )  # fmt: skip
                cbar.ax.axhline(1.0, color="black", lw=1.2)  # the unit circle on the scale
                if ax_arg is not None:
                    _, cbar = _mesh_panel(
                        fig, ax_arg, omega, yv, y, np.where(at, arg, np.nan), bad,
                        norm=Normalize(0.0, np.pi), cmap="viridis", label="|arg μ| [rad]",
                        categorical=None,
                    )  # fmt: skip
                    cbar.set_ticks(ARGUMENT_TICKS[0], labels=ARGUMENT_TICKS[1])
                where = f"{text}, period {n}" if n is not None else text
            ax_mod.set(title=f"{where}: |μ|")
            _legend(ax_mod, int(bad.sum()), **({} if curve else BELOW))
            if ax_arg is not None:
                ax_arg.set(title=f"{where}: |arg μ|")
    found = int(np.isfinite(modulus).sum())
    note = (
        f"periodic points with a multiplier: {found}, at periods {periods or 'none'}; blank: "
        f"{int((~bad_all).sum()) - found} not periodic, or Newton did not converge"
    )
    title = "Floquet map: leading multiplier μ of the periodic orbits, per period"
    _suptitle(fig, title_of(ds, title, note=f"{status_note(ds)}\n{note}"))
    return _save(fig, path)


def _unit_circle_norm(modulus: np.ndarray) -> TwoSlopeNorm:
    """A diverging scale centred on |μ| = 1 reaching as far out as in (0.8 and 1.25 alike,
    a ratio from the unit circle), so that both halves of the colour bar mean something."""
    finite = modulus[np.isfinite(modulus) & (modulus > 0)]
    low, high = (float(finite.min()), float(finite.max())) if finite.size else (0.5, 2.0)
    reach = max(high, 1.0 / low, 1.0 + 1e-3)
    return TwoSlopeNorm(vcenter=1.0, vmin=1.0 / reach, vmax=reach)


def _floquet_curves(ax_mod, ax_arg, omega, mod, arg, per, bad, periods) -> None:
    """|μ| and |arg μ| over ω, a colour per period, the unit circle a dashed line."""
    for k, n in enumerate(periods):
        on = (per == n) & np.isfinite(mod) & ~bad
        style = {"ls": "none", "marker": "o", "ms": 4, "color": f"C{k % 10}"}
        ax_mod.plot(omega[on], mod[on], label=f"period {n}", **style)
        if ax_arg is not None:
            ax_arg.plot(omega[on], arg[on], label=f"period {n}", **style)
    ax_mod.axhline(1.0, color="0.3", ls="--", lw=0.8, label="|μ| = 1")
    ax_mod.set(xlabel=_label("omega"), ylabel="|μ| [1]", xlim=_span(omega))
    _hatch(ax_mod, edges(omega, False), None, bad)
    if ax_arg is not None:
        ax_arg.set(xlabel=_label("omega"), ylabel="|arg μ| [rad]", ylim=(-0.2, np.pi + 0.2),
                   xlim=_span(omega))  # fmt: skip
        ax_arg.set_yticks(*ARGUMENT_TICKS)
        _hatch(ax_arg, edges(omega, False), None, bad)


# --- the spectral map: each bin at its own colour, whatever the figure's size ----------------
def max_pool(values: np.ndarray, cells: np.ndarray, pixels: np.ndarray, axis: int = 0):
    """``values`` on the cells between the edges ``cells`` (along ``axis``) onto those
    between ``pixels``: each the largest of the cells it overlaps (NaN where none, or all
    NaN). Where many cells fall into one pixel none is lost; where one spans many, each
    pixel has its value."""
    values = np.moveaxis(np.asarray(values, dtype=float), axis, 0)
    n = values.shape[0]
    lo = np.clip(np.searchsorted(cells, pixels[:-1], side="right") - 1, 0, n)
    hi = np.clip(np.searchsorted(cells, pixels[1:], side="left"), 0, n)
    padded = np.concatenate([values, np.full((1, *values.shape[1:]), np.nan)])
    # reduceat over [lo, hi) at the even places; the odd ones (hi, next lo) are discarded
    out = np.fmax.reduceat(padded, np.stack([lo, hi], axis=1).ravel(), axis=0)[::2]
    out[lo >= hi] = np.nan
    return np.moveaxis(out, 0, axis)


class MaxPooledImage(AxesImage):
    """Cells (x edges, y edges, ``values[y, x]``) drawn as an image of the pixels the axes
    have at each draw, for the figure's size and the dpi it is drawn at, each pixel the
    largest of the cells it overlaps (``max_pool``): a spectral line one bin wide keeps
    its colour however many bins share a pixel row, where a pcolormesh shows whichever bin
    covers the pixel's centre (or, with antialiasing, a blend)."""

    def __init__(self, ax, x_edges, y_edges, values, **kwargs):
        super().__init__(ax, origin="lower", interpolation="nearest", **kwargs)
        self.cells = tuple(np.asarray(v, dtype=float) for v in (x_edges, y_edges, values))
        self.set_data(np.ma.masked_invalid(self.cells[2]))
        self.set_extent((x_edges[0], x_edges[-1], y_edges[0], y_edges[-1]))

    def pixels(self) -> tuple[int, int]:
        """(columns, rows) of the axes in whole pixels, rounded down: each image pixel
        then spans at least one of the canvas's, so that drawing drops none."""
        box = self.axes.bbox
        return max(int(box.width), 1), max(int(box.height), 1)

    def draw(self, renderer):
        x_edges, y_edges, values = self.cells
        columns, rows = self.pixels()
        (x0, x1), (y0, y1) = sorted(self.axes.get_xlim()), sorted(self.axes.get_ylim())
        pooled = max_pool(values, y_edges, np.linspace(y0, y1, rows + 1), axis=0)
        pooled = max_pool(pooled, x_edges, np.linspace(x0, x1, columns + 1), axis=1)
        self.set_data(np.ma.masked_invalid(pooled))
        self.set_extent((x0, x1, y0, y1))
        super().draw(renderer)


def _order_ticks(ax, top: float) -> None:
    """The drive's harmonics f = kω (long ticks) and half orders f = (k - 1/2)ω (short),
    outside the axes on both sides: guides that never cover a bin."""
    step = max(1, math.ceil(top / 8))
    ax.yaxis.set_major_locator(MultipleLocator(1.0))
    ax.yaxis.set_minor_locator(MultipleLocator(0.5))
    ax.yaxis.set_major_formatter(
        FuncFormatter(lambda v, _: f"{v:g}" if round(v) % step == 0 else "")
    )
    ax.tick_params(axis="y", which="both", direction="out", left=True, right=True)
    ax.tick_params(axis="y", which="major", length=6)
    ax.tick_params(axis="y", which="minor", length=3)


def spectral_map(ds, sel=None, path=None, same_scale=False):
    """|spectrum| over ω and frequency/ω (log colours), max-pooled onto the pixels drawn
    (``MaxPooledImage``); the whole orders f = kω and the half orders marked by ticks
    outside the axes.

    On the frequency/ω axis the drive harmonics are horizontal lines at whole orders,
    subharmonics at half orders, a fixed natural frequency f₀ is the curve f₀/ω, and
    broadband noise fills a column. Columns whose status is not ok are hatched.
    """
    ds = select(ds, sel)
    panels = list(_panels(ds, ("omega",)))
    fig, axes = _figure(len(panels), width=5.6, height=4.4)
    omega = ds["omega"].values
    order = ds["order"].values
    top = float(order[-1])
    x_edges, y_edges = edges(omega, False), edges(order, False)

    def shown(sub):
        spec = sub["spectrum"].transpose("order", "omega").values.astype(float)
        spec[:, not_ok(sub).transpose("omega").values] = np.nan
        return np.where(spec > 0, spec, np.nan)

    shared = _scale(None, [shown(sub) for _, sub in panels], log=True)
    for ax, (text, sub) in zip(axes, panels, strict=False):
        spec = shown(sub)
        positive = spec[np.isfinite(spec)]
        ax.set(xlim=(x_edges[0], x_edges[-1]), ylim=(0, top))
        if positive.size:
            vmax = float(positive.max())
            norm = LogNorm(vmin=max(vmax * 1e-6, float(positive.min())), vmax=vmax)
            if same_scale and shared is not None:  # panels comparable with each other
                norm = shared
            image = MaxPooledImage(ax, x_edges, y_edges, spec, norm=norm, cmap="inferno")
            ax.add_image(image)
            fig.colorbar(image, ax=ax, label="|FFT(tip)| [1]")
        _order_ticks(ax, top)
        _hatch(ax, x_edges, None, not_ok(sub).transpose("omega").values)
        ax.set(xlabel=_label("omega"), ylabel="frequency / ω [1]", title=text)
    what = "spectral map, each pixel the largest bin in it (ticks: long f = kω, short f = (k-1/2)ω)"
    _suptitle(fig, title_of(ds, what))
    return _save(fig, path)


# --- the orbit diagram ------------------------------------------------------------------------
ORBIT_SIZES = {PERIODIC: 2.0, NEUTRAL: 2.5, CHAOTIC: 3.0, NOT_SETTLED: 3.0, UNRESOLVED: 3.0}


def orbit_diagram(ds, sel=None, path=None):
    """Stroboscopic tip samples against ω: one dot per drive period (bifurcation diagram),
    a colour and a marker per regime (``sweep.verdict``; a file without one: black where
    the transient settled, grey crosses where not), so the orbit and period figures agree
    and a dot's colour is a verdict, not the sign of an exponent. Points whose status is
    not ok are not drawn: their columns are hatched."""
    ds = select(ds, sel)
    panels = list(_panels(ds, ("omega",)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    for ax, (text, sub) in zip(axes, panels, strict=False):
        strobe = sub["strobe_tip"].transpose("omega", "strobe").values
        count = strobe.shape[1]
        bad = not_ok(sub).transpose("omega").values
        om, tips, shown = np.repeat(omega, count), strobe.ravel(), ~np.repeat(bad, count)
        if "regime" in sub:
            regime = np.repeat(sub["regime"].transpose("omega").values, count)
            for code in sorted(REGIME_MARKERS):
                on = (regime == code) & shown
                if on.any():
                    style = _regime_style(code, coloured=True, size=ORBIT_SIZES[code])
                    ax.plot(om[on], tips[on], ls="none", alpha=0.7,
                            label=REGIMES[code].replace("_", " "), **style)  # fmt: skip
        else:
            settled = np.repeat(sub["steady"].transpose("omega").values == 1, count)
            ax.plot(om[settled & shown], tips[settled & shown], ".", color="k", ms=1.2, alpha=0.5)
            if (~settled & shown).any():
                ax.plot(
                    om[~settled & shown], tips[~settled & shown], "x", color="0.5", ms=2.5,
                    mew=0.5, alpha=0.6, label="not settled (period none)",
                )  # fmt: skip
        _hatch(ax, edges(omega, False), None, bad)
        _legend(ax, int(bad.sum()), loc="best", markerscale=2)
        ax.set(xlabel=_label("omega"), ylabel="tip u(0, t_start + nT) [1]", title=text,
               xlim=_span(omega))  # fmt: skip
    _suptitle(fig, title_of(ds, "orbit diagram: stroboscopic tip samples, by regime"))
    return _save(fig, path)


# --- response curves: lines along branches only -----------------------------------------------
RUG_STEP = 0.03  # the height, in axes fractions, between two curves' rows of crosses


def response_curves(ds, by=None, sel=None, path=None):
    """tip_amplitude against ω, one curve per value of ``by`` (any axis but ω); in a
    continuation sweep both directions on one axis, up (▲, solid) and down (▼, dashed), so
    that a hysteresis window shows as two branches. A curve's line joins neighbours on one
    branch only (``reductions.same_branch``: the same period, periodic or neutral, no jump
    by more than JUMP_RATIO; in a continuation, not where it leaves the other direction's
    branch, ``direction_jumps``): its jumps and its chaotic or unsettled scatter are points.
    Points whose status is not ok are not drawn: crosses on the ω axis mark them."""
    ds = select(ds, sel)
    by = _second_axis(ds, by)
    directions = [str(v) for v in ds["direction"].values] if "direction" in ds.dims else [None]
    panels = list(_panels(ds, ("omega", by, "direction")))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    styles = {None: ("-", "o"), "up": ("-", "^"), "down": ("--", "v")}
    for ax, (text, sub) in zip(axes, panels, strict=False):
        rug = blended_transform_factory(ax.transData, ax.transAxes)
        marked = []
        for j, value in enumerate(sub[by].values):
            colour = f"C{j % 10}"
            one = sub.isel({by: j})
            curves = {}
            for direction in directions:
                part = one if direction is None else one.isel(direction=directions.index(direction))
                bad = not_ok(part).values
                curves[direction] = (np.where(bad, np.nan, part["tip_amplitude"].values), bad, part)
            jumps = {d: np.zeros(omega.size - 1, dtype=bool) for d in directions}
            if set(directions) == {"up", "down"}:
                jumps["up"], jumps["down"] = direction_jumps(curves["up"][0], curves["down"][0])
            for direction, (amp, bad, part) in curves.items():
                period = part["period"].values if "period" in part else None
                regime = part["regime"].values if "regime" in part else None
                joined = same_branch(amp, period, regime) & ~jumps[direction]
                line, marker = styles[direction]
                label = f"{SYMBOLS.get(by, by)} = {value:g}" + (
                    f", {direction}" if direction else ""
                )
                ax.plot(*_broken(omega, amp, joined), line, marker=marker, ms=3, lw=1.2,
                        color=colour, label=label)  # fmt: skip
                if bad.any():  # a row of crosses per curve along the ω axis
                    height = 0.02 + RUG_STEP * len(marked)
                    ax.scatter(
                        omega[bad], np.full(bad.sum(), height), marker="x", s=18, color=colour,
                        transform=rug, gid="not ok",
                        label=None if marked else "status not ok: not drawn",
                    )  # fmt: skip
                    marked.append(label)
        ax.set(xlabel=_label("omega"), ylabel="tip amplitude [1]", title=text, xlim=_span(omega))
        ax.legend(fontsize=7)
    what = "up/down continuation" if directions != [None] else "frequency-response curves"
    rule = (
        f"lines join neighbours on one branch (same period, periodic or neutral, within a "
        f"factor {JUMP_RATIO:g}{'; not where the directions part' if directions != [None] else ''})"
        ": jumps and scatter are points"
    )
    _suptitle(fig, title_of(ds, what, note=f"{status_note(ds)}\n{rule}"))
    return _save(fig, path)


# --- basins: the attractor each initial state lands on ----------------------------------------
def _attractor_legend(sub: xr.Dataset, colours) -> list:
    """A patch per attractor of the panel's basin: its fraction, period, size, regime."""
    handles = []
    for k, fraction in enumerate(np.atleast_1d(sub["basin_fraction"].values)):
        if not np.isfinite(fraction):
            continue
        period = int(sub["attractor_period"].values[k])
        regime = REGIMES.get(int(sub["attractor_regime"].values[k]), "?").replace("_", " ")
        amplitude = float(sub["attractor_tip_amplitude"].values[k])
        text = (
            f"{k + 1}: {100 * fraction:.1f} %, period {period if period >= 1 else 'none'}, "
            f"{amplitude:.4g}, {regime}"
        )
        handles.append(Patch(facecolor=colours[k], label=text))
    return handles


def basin_map(ds, sel=None, path=None, variable="attractor"):
    """Over two initial-state axes (u0, v0, x0, xdot0): which attractor each start lands
    on (``variable`` "attractor": the file's ``attractor_label``, or ``sweep.basins`` on a
    file written before it, a colour per attractor and its basin fraction, period, size
    and regime in the legend), or its ``period`` or ``tip_amplitude``. Starts whose
    status is not ok are hatched."""
    ds = select(ds, sel)
    axes_found = [a for a in grid_dims(ds) if a in INITIAL_STATE_AXES and ds.sizes[a] > 1]
    if len(axes_found) < 2:
        raise ValueError(
            "a basin map needs two initial-state axes (u0, v0, x0, xdot0) with several values "
            f"each; this sweep has {axes_found or 'none'}"
        )
    if variable not in ("attractor", "period", "tip_amplitude"):
        raise ValueError(
            f"variable must be 'attractor', 'period' or 'tip_amplitude', got {variable!r}"
        )
    if variable == "attractor" and "attractor_label" not in ds:
        ds = ds.merge(basin_variables(ds))
    xa, ya = axes_found[:2]
    panels = list(_panels(ds, (xa, ya)))
    fig, axes = _figure(len(panels), height=4.6 if variable == "attractor" else 3.8)
    if variable == "period":
        norm, cmap, categorical = _period_scale(ds)
    elif variable == "attractor":
        count = ds.sizes["attractor"]
        colours = [plt.get_cmap("tab10" if count <= 10 else "tab20")(k % 20) for k in range(count)]
        cmap, norm = ListedColormap(colours), BoundaryNorm(np.arange(0.5, count + 1.5), count)
    else:
        cmap, norm = "magma", None
    for ax, (text, sub) in zip(axes, panels, strict=False):
        xv, yv = sub[xa].values, sub[ya].values
        name = "attractor_label" if variable == "attractor" else variable
        z = sub[name].transpose(ya, xa).values.astype(float)
        bad = not_ok(sub).transpose(ya, xa).values
        if variable == "attractor":
            z[z < 1] = np.nan  # on no attractor
        z[bad] = np.nan
        x_edges, y_edges = edges(xv, False), edges(yv, False)
        mesh = ax.pcolormesh(
            x_edges, y_edges, np.ma.masked_invalid(z), shading="flat", norm=norm, cmap=cmap
        )
        _hatch(ax, x_edges, y_edges, bad)
        if variable == "period":
            cbar = fig.colorbar(mesh, ax=ax, ticks=categorical[0])
            cbar.ax.set_yticklabels(categorical[1], fontsize=7)
        elif variable == "tip_amplitude":
            fig.colorbar(mesh, ax=ax, label="tip amplitude [1]")
        if variable == "attractor":  # beside the map, not over it
            handles = _attractor_legend(sub, colours)
            if bad.any():
                handles.append(_hatch_patch(int(bad.sum())))
            ax.legend(handles=handles, fontsize=7, title_fontsize=7,
                      title="attractor: share of the starts, period, tip amplitude, regime",
                      **{**BELOW, "ncols": 1})  # fmt: skip
        else:
            _legend(ax, int(bad.sum()))
        ax.set(xlabel=_label(xa), ylabel=_label(ya), title=text)
    what = f"basin map: {'the attractor' if variable == 'attractor' else variable} by initial state"
    _suptitle(fig, title_of(ds, what))
    return _save(fig, path)


def impact_map(run: xr.Dataset, path=None):
    """The impact map of one run (``sweep.simulate``, or a sweep point by ``sweep.point``):
    each impact's velocity |u_t − ẋ| against the drive phase ωt mod 2π at its onset, the
    two stops in two colours. Only the steady part is drawn: a sweep point's window
    (``window_start``), or a run's second half. A period-n orbit with k impacts a period
    shows at most n·k points; chatter, a cloud along the phase axis."""
    if "impact_time" not in run:
        raise ValueError(
            "the impact map needs a run's impact events (impact_time): rerun it with this "
            "version's sweep.simulate or sweep.point"
        )
    t = run["impact_time"].values
    end = float(run["time"].values[-1])
    start = float(run.attrs.get("window_start", 0.5 * (float(run["time"].values[0]) + end)))
    keep = t >= start
    fig, (ax,) = _figure(1, width=6.0, height=4.4)
    stops = run["impact_stop"].values[keep]
    phase, speed = run["impact_phase"].values[keep], run["impact_velocity"].values[keep]
    for code, label, colour in ((1, "upper stop x + g2", "C3"), (-1, "lower stop x − g1", "C0")):
        hit = stops == code
        ax.plot(phase[hit], speed[hit], ".", ms=4, color=colour, label=f"{label} ({hit.sum()})")
    ax.set(
        xlim=(0.0, 2.0 * np.pi),
        xticks=np.linspace(0.0, 2.0 * np.pi, 5),
        xticklabels=["0", "π/2", "π", "3π/2", "2π"],
        xlabel="drive phase ωt mod 2π at impact [rad]",
        ylabel="impact velocity |u_t(0) − x'| [1]",
        title=f"{keep.sum()} impacts in t = {start:.4g} … {end:.4g}",
    )
    ax.legend(loc="best", fontsize=8)
    a = run.attrs
    text = ", ".join(f"{SYMBOLS.get(n, n)} = {a[n]:g}" for n in ("omega", "m", "kappa", "d"))
    fig.suptitle(f"E = {a['E']:g}, {text}\nimpact map", fontsize=10)
    return _save(fig, path)


PLOTS = {
    "resonance": resonance_map,
    "spectral": spectral_map,
    "orbit": orbit_diagram,
    "period": period_map,
    "noise": noise_map,
    "lyapunov": lyapunov_map,
    "regime": regime_map,
    "floquet": floquet_map,
    "impacts": impacts_map,
    "status": status_map,
    "response": response_curves,
    "basin": basin_map,
}


def unavailable(ds: xr.Dataset, kind: str) -> str | None:
    """Why the sweep file ``ds`` has no ``kind`` map (None if it has): the command line's
    default, every map, skips these with a note instead of stopping at the first (a sweep
    without Floquet multipliers exited 2 after drawing seven maps)."""
    if kind == "floquet" and "floquet_modulus" not in ds:
        return "it ran with floquet = false"
    if kind in ("regime", "lyapunov") and "regime" not in ds:
        return "it has no regime variable"
    if kind == "basin":
        found = [a for a in grid_dims(ds) if a in INITIAL_STATE_AXES and ds.sizes[a] > 1]
        if len(found) < 2:
            return f"it has {len(found)} of the two initial-state axes a basin map needs"
    return None


def default_figures(
    ds: xr.Dataset,
    store: str | Path,
    kinds=("resonance", "spectral"),
    out_dir: str | Path | None = None,
    fmt: str = "png",
    sel=None,
) -> list[Path]:
    """Write the named figures as ``<store stem>_<kind>.<fmt>`` next to the store."""
    store = Path(store)
    out_dir = Path(out_dir) if out_dir is not None else store.parent
    written = []
    if "regime" in ds and "regime" not in kinds:
        kinds = (*kinds, "regime")  # what each point is, beside the resonance and spectral maps
    if "lyapunov" in ds and "regime" in ds and "lyapunov" not in kinds:
        kinds = (*kinds, "lyapunov")
    if "direction" in ds.dims and "response" not in kinds:
        kinds = (*kinds, "response")  # a continuation: its up/down curves
    for kind in kinds:
        if kind not in PLOTS:
            raise ValueError(f"unknown plot {kind!r}; allowed: {sorted(PLOTS)}")
        path = out_dir / f"{store.stem}_{kind}.{fmt}"
        sub = select(ds, sel)
        if kind in ("spectral", "orbit"):  # one panel per m, the rest at one value
            sub = _first_values(sub, keep=("omega", "m"))
        elif len(list(_combinations(sub))) > MAX_PANELS:  # the rest at one value
            sub = _first_values(sub, keep=("omega", "m", "kappa", "d", "direction"))
        PLOTS[kind](sub, path=path)
        written.append(path)
    return written


def _first_values(ds: xr.Dataset, keep: tuple[str, ...]) -> xr.Dataset:
    """Keep the panel count readable: the first value of the other axes, the last of κ."""
    for a in grid_dims(ds):
        if a not in keep and ds.sizes[a] > 1:
            ds = ds.isel({a: [-1 if a == "kappa" else 0]})
    return ds


def _combinations(ds: xr.Dataset):
    """The panels a map of ω against its second axis would draw."""
    dims = [a for a in grid_dims(ds) if a not in ("omega", _second_axis(ds, None))]
    return itertools.product(*(range(ds.sizes[a]) for a in dims))
