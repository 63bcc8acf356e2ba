"""The figures of curves over ω: the orbit diagram (stroboscopic tip samples, by
regime) and the response curves (tip amplitude, lines along branches only; a
continuation's up and down directions on one axis).
"""

from __future__ import annotations

import numpy as np
from matplotlib.transforms import blended_transform_factory

from sweep.analysis import JUMP_RATIO, direction_jumps, same_branch
from sweep.figures.common import (
    REGIME_MARKERS,
    SYMBOLS,
    _broken,
    _figure,
    _hatch,
    _label,
    _legend,
    _panels,
    _regime_style,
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
from sweep.variables import CHAOTIC, NEUTRAL, NOT_SETTLED, PERIODIC, REGIMES, UNRESOLVED

# --- the orbit diagram ------------------------------------------------------------------------
ORBIT_SIZES = {PERIODIC: 2.0, NEUTRAL: 2.5, CHAOTIC: 3.0, NOT_SETTLED: 3.0, UNRESOLVED: 3.0}


def orbit_diagram(ds, sel=None, path=None):
    """Stroboscopic tip samples against ω: one dot per drive period (bifurcation diagram),
    a colour and a marker per regime (``sweep.analysis.verdict``; a file without one: black where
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
    branch only (``analysis.same_branch``: the same period, periodic or neutral, no jump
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
