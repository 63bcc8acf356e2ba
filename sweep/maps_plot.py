"""Pictures of a sweep's maps (a Dataset written by ``sweep.run``).

Each function takes the Dataset, an optional selection ``sel`` ({axis: value}, values on
the grid) and an optional output path; it returns the Figure. Panels are drawn for every
combination of the grid axes left over after the selection and the plot's own axes.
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
from matplotlib.colors import BoundaryNorm, ListedColormap, LogNorm  # noqa: E402

from kernels import status as status_codes  # noqa: E402

GRID_AXES = ("omega", "m", "kappa", "d")
SYMBOLS = {"omega": "ω", "m": "m", "kappa": "κ", "d": "d"}
MAX_PANELS = 16


def select(ds: xr.Dataset, sel: dict | None) -> xr.Dataset:
    """``ds`` at the grid values in ``sel``; refuses unknown names and off-grid values."""
    for name, value in (sel or {}).items():
        if name not in GRID_AXES:
            raise ValueError(f"sel: unknown name {name!r}; allowed: {list(GRID_AXES)}")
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
    return f"{extra}  ({fixed}; Δt ≤ {a.get('dt', float('nan')):g}, {a.get('scheme', '')})"


def _label(name: str) -> str:
    return f"{SYMBOLS[name]} [1]"


def _panels(ds: xr.Dataset, own: tuple[str, ...]):
    """(title, sub-dataset) for each combination of the axes not in ``own``."""
    rest = [a for a in GRID_AXES if a not in own and ds.sizes[a] > 1]
    fixed = [a for a in GRID_AXES if a not in own and ds.sizes[a] == 1]
    combos = list(itertools.product(*(range(ds.sizes[a]) for a in rest)))
    if len(combos) > MAX_PANELS:
        raise ValueError(
            f"{len(combos)} panels (one per value of {rest}); select values with sel "
            f"(e.g. --sel {rest[0]}={float(ds[rest[0]][0]):g})"
        )
    for combo in combos:
        sub = ds.isel(dict(zip(rest, combo, strict=True)))
        names = rest + fixed
        text = ", ".join(f"{SYMBOLS[a]} = {float(sub[a].values.ravel()[0]):g}" for a in names)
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
    if y is None:
        longest = [a for a in ("m", "kappa", "d") if ds.sizes[a] > 1]
        return longest[0] if longest else "m"
    if y not in ("m", "kappa", "d"):
        raise ValueError(f"y must be one of ['m', 'kappa', 'd'], got {y!r}")
    return y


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
):
    ds = select(ds, sel)
    y = _second_axis(ds, y)
    panels = list(_panels(ds, ("omega", y)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    for ax, (text, sub) in zip(axes, panels, strict=False):
        yv = sub[y].values
        log_y = is_log_axis(yv)
        z = sub[variable].transpose(y, "omega").values.astype(float)
        mesh = ax.pcolormesh(
            edges(omega, False),
            edges(yv, log_y),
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
        if peaks and "resonance_omega" in sub:
            res = sub["resonance_omega"].transpose(y, "peak").values
            for j, yy in enumerate(yv):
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


def resonance_map(ds, y=None, sel=None, path=None):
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
    )


def period_map(ds, y=None, sel=None, path=None):
    vmax = max(int(ds.attrs.get("period_max", 8)), 1)
    bounds = np.arange(-1.5, vmax + 1.5)
    cmap = plt.get_cmap("tab10", len(bounds) - 1)
    ticks = list(range(-1, vmax + 1))
    names = ["n/a", "none"] + [str(t) for t in ticks[2:]]
    return _map(
        ds,
        "period",
        y,
        sel,
        path,
        norm=BoundaryNorm(bounds, cmap.N),
        cmap=cmap,
        categorical=(ticks, names),
        title="period (drive periods; none: quasi-periodic or chaotic)",
    )


def noise_map(ds, y=None, sel=None, path=None):
    return _map(
        ds,
        "noise_fraction",
        y,
        sel,
        path,
        cmap="cividis",
        label="broadband fraction [1]",
        title="noise fraction",
    )


def impacts_map(ds, y=None, sel=None, path=None):
    return _map(
        ds,
        "impacts_per_period",
        y,
        sel,
        path,
        cmap="viridis",
        label="impacts per period [1]",
        title="impacts per drive period",
    )


def status_map(ds, y=None, sel=None, path=None):
    codes = sorted(status_codes.MEANINGS)
    colours = ["#4daf4a", "#e41a1c", "#984ea3", "#ff7f00", "#000000", "#377eb8"][: len(codes)]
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


def spectral_map(ds, sel=None, path=None):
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
    for ax, (text, sub) in zip(axes, panels, strict=False):
        spec = sub["spectrum"].transpose("order", "omega").values
        positive = spec[np.isfinite(spec) & (spec > 0)]
        if positive.size:
            vmax = float(positive.max())
            norm = LogNorm(vmin=max(vmax * 1e-6, float(positive.min())), vmax=vmax)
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
    """Stroboscopic tip samples against ω: one dot per drive period (bifurcation diagram)."""
    ds = select(ds, sel)
    panels = list(_panels(ds, ("omega",)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    for ax, (text, sub) in zip(axes, panels, strict=False):
        strobe = sub["strobe_tip"].transpose("omega", "strobe").values
        om = np.repeat(omega, strobe.shape[1])
        ax.plot(om, strobe.ravel(), ",", color="k", alpha=0.7)
        ax.plot(om, strobe.ravel(), ".", color="k", ms=1.2, alpha=0.5)
        ax.set(xlabel=_label("omega"), ylabel="tip u(0, t_start + nT) [1]", title=text)
    fig.suptitle(title_of(ds, "orbit diagram: stroboscopic tip samples"), fontsize=10)
    return _save(fig, path)


def response_curves(ds, by=None, sel=None, path=None):
    """tip_amplitude against ω, one line per value of ``by`` (m, κ or d)."""
    ds = select(ds, sel)
    by = _second_axis(ds, by)
    panels = list(_panels(ds, ("omega", by)))
    fig, axes = _figure(len(panels))
    omega = ds["omega"].values
    for ax, (text, sub) in zip(axes, panels, strict=False):
        for j, value in enumerate(sub[by].values):
            amp = sub["tip_amplitude"].isel({by: j}).values
            ax.plot(omega, amp, lw=1.2, label=f"{SYMBOLS[by]} = {value:g}")
        ax.set(xlabel=_label("omega"), ylabel="tip amplitude [1]", title=text)
        ax.legend(fontsize=7)
    fig.suptitle(title_of(ds, "frequency-response curves"), fontsize=10)
    return _save(fig, path)


PLOTS = {
    "resonance": resonance_map,
    "spectral": spectral_map,
    "orbit": orbit_diagram,
    "period": period_map,
    "noise": noise_map,
    "impacts": impacts_map,
    "status": status_map,
    "response": response_curves,
}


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
    for kind in kinds:
        if kind not in PLOTS:
            raise ValueError(f"unknown plot {kind!r}; allowed: {sorted(PLOTS)}")
        path = out_dir / f"{store.stem}_{kind}.{fmt}"
        sub = select(ds, sel)
        if kind in ("spectral", "orbit"):  # one panel per m, the rest at one value
            sub = _first_values(sub, keep=("omega", "m"))
        PLOTS[kind](sub, path=path)
        written.append(path)
    return written


def _first_values(ds: xr.Dataset, keep: tuple[str, ...]) -> xr.Dataset:
    """Keep the panel count readable: the first value of the other axes, the last of κ."""
    for a in GRID_AXES:
        if a not in keep and ds.sizes[a] > 1:
            ds = ds.isel({a: [-1 if a == "kappa" else 0]})
    return ds
