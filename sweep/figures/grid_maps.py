"""The maps over ω against a second axis (m, κ, d or another): one panel per combination
of the other dims, cells coloured by a variable (``_map``), or a curve where the second
axis has one value; points whose status is not ok hatched. It owns the resonance, period,
regime, Lyapunov, noise, impacts and status maps and the pieces they are drawn with: the
mesh panel, the curve panel, the resonance peaks and the regime and centred scales.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm

from kernels import status as status_codes
from sweep.analysis import same_branch
from sweep.figures.common import (
    BELOW,
    CENTRED_CMAP,
    REGIME_COLOURS,
    REGIME_MARKERS,
    SYMBOLS,
    _broken,
    _figure,
    _hatch,
    _label,
    _legend,
    _panels,
    _period_scale,
    _regime_marks,
    _save,
    _scale,
    _second_axis,
    _span,
    _suptitle,
    _with_regime_flags,
    axis_layout,
    edges,
    not_ok,
    select,
    status_note,
    title_of,
)
from sweep.variables import CHAOTIC, INVALID, NEUTRAL, NOT_SETTLED, PERIODIC, REGIMES, UNRESOLVED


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
    (``analysis.same_branch``); ``note``: what else the figure leaves blank;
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
    """What each point is (``sweep.analysis.verdict``): periodic, quasi-periodic or neutral,
    chaotic,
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
