"""The Floquet map: the leading multiplier μ of the periodic points, per period, |μ| on a
scale centred on the unit circle and |arg μ| beside it, as maps over ω against a second
axis (``grid_maps``'s mesh panels) or as curves.
"""

from __future__ import annotations

import numpy as np
from matplotlib.colors import Normalize, TwoSlopeNorm

from sweep.figures.common import (
    BELOW,
    CENTRED_CMAP,
    SYMBOLS,
    _figure,
    _hatch,
    _label,
    _legend,
    _panels,
    _save,
    _second_axis,
    _span,
    _suptitle,
    edges,
    not_ok,
    select,
    status_note,
    title_of,
)
from sweep.figures.grid_maps import _mesh_panel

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
