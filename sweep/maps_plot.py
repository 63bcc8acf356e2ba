"""Pictures of a sweep's maps (a Dataset written by ``sweep.run``).

Each function takes the Dataset, an optional selection ``sel`` ({axis: value}, values on
the grid; ``direction``: "up" or "down") and an optional output path; it returns the
Figure. Panels are drawn for every combination of the grid's dims (``grid_axes``: ω, m,
κ, d, any other axes, ``direction``) left over after the selection and the plot's own axes.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.colors import (  # noqa: E402
    BoundaryNorm,
    ListedColormap,
    LogNorm,
    Normalize,
    TwoSlopeNorm,
)

from kernels import status as status_codes  # noqa: E402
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
INITIAL_STATE_AXES = ("u0", "v0", "x0", "xdot0")
# the regime flag's colours (sweep.verdict): the verdict, not the sign of an exponent
REGIME_COLOURS = {
    PERIODIC: "#377eb8",
    NEUTRAL: "#b0b0b0",
    CHAOTIC: "#e41a1c",
    NOT_SETTLED: "#ff7f00",
    UNRESOLVED: "#984ea3",
    INVALID: "#000000",
}
MAX_PANELS = 16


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


def title_of(ds: xr.Dataset, extra: str = "") -> str:
    a = ds.attrs
    fixed = ", ".join(f"{k} = {a[k]:g}" for k in ("E", "g1", "g2", "a2") if k in a)
    return f"{extra}\n({fixed}; Δt ≤ {a.get('dt', float('nan')):g}, {a.get('scheme', '')})"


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


def _figure(n: int, width: float = 5.2, height: float = 3.8):
    cols = min(n, 3)
    rows = -(-n // cols)
    fig, axes = plt.subplots(
        rows, cols, figsize=(width * cols, height * rows), squeeze=False, constrained_layout=True
    )
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()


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
):
    """One panel per combination of the other dims: ``variable`` over ω against ``y``.
    ``marks``: (flag variable, marker, colour, label) drawn over the cells where it is set."""
    ds = select(ds, sel)
    y = _second_axis(ds, y)
    panels = list(_panels(ds, ("omega", y)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    if same_scale and categorical is None:
        norm = _scale(norm, [sub[variable].values.astype(float) for _, sub in panels])
    for ax, (text, sub) in zip(axes, panels, strict=False):
        yv = np.atleast_1d(sub[y].values)
        z = sub[variable].transpose(y, "omega").values.astype(float)
        if yv.size == 1:  # one value: a curve over ω, not a band of made-up width
            ax.plot(omega, z[0], "-o", ms=3, lw=1.2, color="C0")
            for flag, marker, colour, name in marks:
                on = sub[flag].transpose(y, "omega").values[0].astype(bool)
                ax.plot(omega[on], np.zeros(on.sum()), marker, color=colour, ms=6, label=name)
            if any(sub[flag].values.any() for flag, *_ in marks):
                ax.legend(loc="best", fontsize=7)
            ax.set(
                xlabel=_label("omega"),
                ylabel=label or f"{variable} [1]",
                title=f"{text}, {SYMBOLS.get(y, y)} = {float(yv[0]):g}",
            )
            if peaks and "resonance_omega" in sub:
                found = np.atleast_1d(sub["resonance_omega"].values.squeeze())
                found = found[np.isfinite(found)]
                at = np.interp(found, omega, z[0])
                ax.plot(found, at, "x", color="red", ms=6, mew=1.5, label="resonance peaks")
                if found.size:
                    ax.legend(loc="upper right", fontsize=7)
            continue
        y_edges, categories, log_y = axis_layout(yv)
        rows = categories if categories is not None else yv
        mesh = ax.pcolormesh(
            edges(omega, False),
            y_edges,
            np.ma.masked_invalid(z),
            shading="flat",
            norm=norm,
            cmap=cmap,
        )
        if categorical is not None:
            cbar = fig.colorbar(mesh, ax=ax, ticks=categorical[0])
            cbar.ax.set_yticklabels(categorical[1], fontsize=7)
        else:
            fig.colorbar(mesh, ax=ax, label=label or f"{variable} [1]")
        if log_y:
            ax.set_yscale("log")
        if categories is not None:
            ax.set_yticks(categories, [f"{v:g}" for v in yv])
        marked = False
        for flag, marker, colour, name in marks:
            on = sub[flag].transpose(y, "omega").values.astype(bool)
            j, i = np.nonzero(on)
            if j.size:
                ax.plot(omega[i], np.asarray(rows)[j], marker, color=colour, ms=3.5, mew=0.9,
                        label=name)  # fmt: skip
                marked = True
        if marked:
            ax.legend(loc="upper right", fontsize=7)
        if peaks and "resonance_omega" in sub:
            res = sub["resonance_omega"].transpose(y, "peak").values
            for j, yy in enumerate(rows):
                found = res[j][np.isfinite(res[j])]
                ax.plot(
                    found,
                    np.full(found.size, yy),
                    "x",
                    color="red",
                    ms=6,
                    mew=1.5,
                    label="resonance peaks" if j == 0 else None,
                )
            if np.isfinite(res).any():
                ax.legend(loc="upper right", fontsize=7)
        ax.set(xlabel=_label("omega"), ylabel=_label(y), title=text)
    fig.suptitle(title_of(ds, title or variable), fontsize=10)
    return _save(fig, path)


def resonance_map(ds, y=None, sel=None, path=None, same_scale=False):
    """tip_amplitude over ω against m, κ or d, resonance peaks marked."""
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
    norm, cmap, categorical = _period_scale(ds)
    return _map(
        ds,
        "period",
        y,
        sel,
        path,
        norm=norm,
        cmap=cmap,
        categorical=categorical,
        title="period (drive periods; none: not settled: quasi-periodic, chaotic or drifting)",
    )


def _centred_norm(values: np.ndarray) -> TwoSlopeNorm:
    """A diverging scale centred on 0 (chaos red, contraction blue), whatever the signs."""
    finite = values[np.isfinite(values)]
    low = min(float(finite.min()) if finite.size else -1.0, -1e-12)
    high = max(float(finite.max()) if finite.size else 1.0, 1e-12)
    return TwoSlopeNorm(vcenter=0.0, vmin=low, vmax=high)


def _leading_exponent(ds: xr.Dataset) -> xr.Dataset:
    if "lyapunov" not in ds:
        raise ValueError(
            "this sweep has no Lyapunov exponents (it ran with lyapunov_count = 0); rerun it "
            "with numerics lyapunov_count >= 1"
        )
    return ds.assign(leading_lyapunov=ds.lyapunov.isel(exponent=0, drop=True))


def _regime_scale():
    """(norm, cmap, (ticks, names)) of the categorical regime colours."""
    codes = sorted(REGIMES)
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
    not settled, numerically unresolved, invalid."""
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
    centred on 0, drawn where the regime is periodic, neutral or chaotic; points not
    settled, numerically unresolved or invalid are left blank and marked, so that no colour
    is read as a verdict the refinement or the status does not support (``regime_map``)."""
    ds = _leading_exponent(select(ds, sel))
    _require_regime(ds)
    judged = ds.regime.isin([PERIODIC, NEUTRAL, CHAOTIC])
    ds = ds.assign(
        leading_lyapunov=ds.leading_lyapunov.where(judged),
        chaotic=ds.regime == CHAOTIC,
        not_settled=ds.regime == NOT_SETTLED,
        unresolved=ds.regime == UNRESOLVED,
        invalid=ds.regime == INVALID,
    )
    marks = (
        ("chaotic", ".", "black", "chaotic (regime)"),
        ("not_settled", "+", REGIME_COLOURS[NOT_SETTLED], "not settled"),
        ("unresolved", "x", REGIME_COLOURS[UNRESOLVED], "numerically unresolved"),
        ("invalid", "x", REGIME_COLOURS[INVALID], "invalid (status)"),
    )
    return _map(
        ds,
        "leading_lyapunov",
        y,
        None,
        path,
        norm=_centred_norm(ds.leading_lyapunov.values),
        cmap="RdBu_r",
        label="leading Lyapunov exponent [per unit time]",
        title="Lyapunov map: leading exponent (the verdict: marks, regime map)",
        marks=marks,
    )


def floquet_map(ds, y=None, sel=None, path=None):
    """The leading |Floquet multiplier| of the periodic points over ω against another axis
    (numerics floquet = true): → 1 near a bifurcation; white where not periodic."""
    if "floquet_modulus" not in ds:
        raise ValueError(
            "this sweep has no Floquet multipliers (it ran with floquet = false); rerun it with "
            "numerics floquet = true"
        )
    return _map(
        ds,
        "floquet_modulus",
        y,
        sel,
        path,
        cmap="viridis",
        label="leading |Floquet multiplier| [1]",
        title="Floquet map: leading multiplier of the periodic orbits",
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
    )


def spectral_map(ds, sel=None, path=None, same_scale=False):
    """|spectrum| over ω and frequency/ω (log colours), the lines f = kω and f = kω/2 drawn.

    On the frequency/ω axis the drive harmonics are horizontal lines at whole orders,
    subharmonics at half orders, a fixed natural frequency f₀ is the curve f₀/ω, and
    broadband noise fills a column.
    """
    ds = select(ds, sel)
    panels = list(_panels(ds, ("omega",)))
    fig, axes = _figure(len(panels), width=5.6, height=4.4)
    omega = ds["omega"].values
    order = ds["order"].values
    top = float(order[-1])
    shared = _scale(None, [sub["spectrum"].values for _, sub in panels], log=True)
    for ax, (text, sub) in zip(axes, panels, strict=False):
        spec = sub["spectrum"].transpose("order", "omega").values
        positive = spec[np.isfinite(spec) & (spec > 0)]
        if positive.size:
            vmax = float(positive.max())
            norm = LogNorm(vmin=max(vmax * 1e-6, float(positive.min())), vmax=vmax)
            if same_scale and shared is not None:  # panels comparable with each other
                norm = shared
            data = np.ma.masked_invalid(np.where(spec > 0, spec, np.nan))
            mesh = ax.pcolormesh(
                edges(omega, False),
                edges(order, False),
                data,
                shading="flat",
                norm=norm,
                cmap="inferno",
            )
            fig.colorbar(mesh, ax=ax, label="|FFT(tip)| [1]")
        for k in range(1, int(top) + 1):
            ax.axhline(k, color="white", lw=0.5, alpha=0.3)
            ax.axhline(k - 0.5, color="cyan", lw=0.4, alpha=0.2, ls="--")
        ax.set(xlabel=_label("omega"), ylabel="frequency / ω [1]", title=text, ylim=(0, top))
    fig.suptitle(title_of(ds, "spectral map (solid: f = kω, dashed: f = (k-1/2)ω)"), fontsize=10)
    return _save(fig, path)


def orbit_diagram(ds, sel=None, path=None):
    """Stroboscopic tip samples against ω: one dot per drive period (bifurcation diagram),
    coloured by the point's regime (``sweep.verdict``; a file without one: black where the
    transient settled, grey crosses where not), so the orbit and period figures agree and a
    dot's colour is a verdict, not the sign of an exponent."""
    ds = select(ds, sel)
    panels = list(_panels(ds, ("omega",)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    for ax, (text, sub) in zip(axes, panels, strict=False):
        strobe = sub["strobe_tip"].transpose("omega", "strobe").values
        count = strobe.shape[1]
        om = np.repeat(omega, count)
        tips = strobe.ravel()
        if "regime" in sub:
            regime = np.repeat(sub["regime"].transpose("omega").values, count)
            for code in sorted(REGIMES):
                on = regime == code
                if on.any():
                    ax.plot(
                        om[on], tips[on], "x" if code == NOT_SETTLED else ".",
                        color=REGIME_COLOURS[code], ms=2.5 if code == NOT_SETTLED else 1.6,
                        mew=0.5, alpha=0.7, label=REGIMES[code].replace("_", " "),
                    )  # fmt: skip
            ax.legend(loc="best", fontsize=7, markerscale=3)
        else:
            settled = np.repeat(sub["steady"].transpose("omega").values == 1, count)
            ax.plot(om[settled], tips[settled], ".", color="k", ms=1.2, alpha=0.5)
            if not settled.all():
                ax.plot(
                    om[~settled], tips[~settled], "x", color="0.5", ms=2.5, mew=0.5,
                    alpha=0.6, label="not settled (period none)",
                )  # fmt: skip
                ax.legend(loc="best", fontsize=7, markerscale=2)
        ax.set(xlabel=_label("omega"), ylabel="tip u(0, t_start + nT) [1]", title=text)
    fig.suptitle(title_of(ds, "orbit diagram: stroboscopic tip samples, by regime"), fontsize=10)
    return _save(fig, path)


def response_curves(ds, by=None, sel=None, path=None):
    """tip_amplitude against ω, one line per value of ``by`` (any axis but ω); in a
    continuation sweep both directions on one axis, up (▲, solid) and down (▼, dashed), so
    that a hysteresis window and its jumps show as two branches."""
    ds = select(ds, sel)
    by = _second_axis(ds, by)
    directions = [str(v) for v in ds["direction"].values] if "direction" in ds.dims else [None]
    panels = list(_panels(ds, ("omega", by, "direction")))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    styles = {None: ("-", "o"), "up": ("-", "^"), "down": ("--", "v")}
    for ax, (text, sub) in zip(axes, panels, strict=False):
        for j, value in enumerate(sub[by].values):
            colour = f"C{j % 10}"
            for direction in directions:
                amp = sub["tip_amplitude"].isel({by: j})
                if direction is not None:
                    amp = amp.isel(direction=directions.index(direction))
                line, marker = styles[direction]
                label = f"{SYMBOLS.get(by, by)} = {value:g}" + (
                    f", {direction}" if direction else ""
                )
                ax.plot(
                    omega, amp.values, line, marker=marker, ms=3, lw=1.2, color=colour, label=label
                )
        ax.set(xlabel=_label("omega"), ylabel="tip amplitude [1]", title=text)
        ax.legend(fontsize=7)
    what = "up/down continuation" if directions != [None] else "frequency-response curves"
    fig.suptitle(title_of(ds, what), fontsize=10)
    return _save(fig, path)


def basin_map(ds, sel=None, path=None, variable="period"):
    """``variable`` (period or tip_amplitude) over two initial-state axes (u0, v0, x0,
    xdot0): which attractor each start lands on."""
    ds = select(ds, sel)
    axes_found = [a for a in grid_dims(ds) if a in INITIAL_STATE_AXES and ds.sizes[a] > 1]
    if len(axes_found) < 2:
        raise ValueError(
            "a basin map needs two initial-state axes (u0, v0, x0, xdot0) with several values "
            f"each; this sweep has {axes_found or 'none'}"
        )
    if variable not in ("period", "tip_amplitude"):
        raise ValueError(f"variable must be 'period' or 'tip_amplitude', got {variable!r}")
    xa, ya = axes_found[:2]
    panels = list(_panels(ds, (xa, ya)))
    fig, axes = _figure(len(panels))
    if variable == "period":
        norm, cmap, categorical = _period_scale(ds)
    else:
        cmap, norm = "magma", None
    for ax, (text, sub) in zip(axes, panels, strict=False):
        xv, yv = sub[xa].values, sub[ya].values
        z = sub[variable].transpose(ya, xa).values.astype(float)
        mesh = ax.pcolormesh(
            edges(xv, False),
            edges(yv, False),
            np.ma.masked_invalid(z),
            shading="flat",
            norm=norm,
            cmap=cmap,
        )
        if variable == "period":
            cbar = fig.colorbar(mesh, ax=ax, ticks=categorical[0])
            cbar.ax.set_yticklabels(categorical[1], fontsize=7)
        else:
            fig.colorbar(mesh, ax=ax, label="tip amplitude [1]")
        ax.set(xlabel=_label(xa), ylabel=_label(ya), title=text)
    fig.suptitle(title_of(ds, f"basin map: {variable} by initial state"), fontsize=10)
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
