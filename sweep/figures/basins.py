"""The figures over initial states and impacts: the basin map (which attractor each
initial state lands on, or its period or tip amplitude) and the impact map of one run
(each impact's velocity against the drive phase).
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from sweep.analysis import INITIAL_STATE_AXES, basin_variables  # noqa: E402
from sweep.figures.common import (  # noqa: E402
    BELOW,
    SYMBOLS,
    _figure,
    _hatch,
    _hatch_patch,
    _label,
    _legend,
    _panels,
    _period_scale,
    _save,
    _suptitle,
    edges,
    grid_dims,
    not_ok,
    select,
    title_of,
)
from sweep.variables import REGIMES  # noqa: E402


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
    on (``variable`` "attractor": the file's ``attractor_label``, or ``sweep.analysis.basins`` on a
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
