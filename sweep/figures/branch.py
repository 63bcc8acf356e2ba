"""The figure of a branch of periodic orbits (``sweep.continue_orbit``'s file): tip amplitude
against the branch's axis, stable parts solid and unstable ones dashed, the located
bifurcations marked and named, and, given a sweep file of the same parameters, its points
(up ▲ and down ▼ in a continuation sweep) on top."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from sweep import params  # noqa: E402
from sweep.figures.common import rail_text  # noqa: E402
from sweep.spec import spec_from_json  # noqa: E402
from sweep.variables import BIFURCATIONS  # noqa: E402

MARKERS = {
    "fold": "s",
    "period_doubling": "D",
    "neimark_sacker": "*",
    "grazing": "o",
    "branch_point": "P",
}


def is_branch_file(ds: xr.Dataset) -> bool:
    return "bifurcation" in ds and "axis" in ds.attrs and "point" in ds.dims


def branch_figure(ds: xr.Dataset, path, sweep: xr.Dataset | None = None) -> None:
    """Draw the branch ``ds`` into ``path``; ``sweep``: a sweep file whose points along the
    same axis, at the branch's other parameters, are drawn on top (ValueError if it has no
    such points)."""
    axis = ds.attrs["axis"]
    lam, amp = ds[axis].values, ds["tip_amplitude"].values
    stable = ds["stable"].values == 1
    fig, ax = plt.subplots(figsize=(7.5, 4.5), constrained_layout=True)
    for part, style, label in ((stable, "-", "stable"), (~stable, "--", "unstable")):
        # each run of consecutive points of one part as one line (a dash pattern restarts
        # with every line: two-point pieces would all look solid)
        for first, last in _runs(part):
            ax.plot(lam[first : last + 1], amp[first : last + 1], style, color="C0", lw=1.6)
        ax.plot([], [], style, color="C0", lw=1.6, label=f"{label} (period {ds.attrs['period']})")
    flags = ds["bifurcation"].values
    marked = np.flatnonzero(flags)
    order = {i: n for n, i in enumerate(marked[np.argsort(lam[marked], kind="stable")])}
    for code, name in enumerate(BIFURCATIONS):
        where = np.nonzero(flags == code)[0] if code else []
        if len(where):
            ax.plot(
                lam[where],
                amp[where],
                MARKERS[name],
                color="C3",
                ms=7,
                ls="none",
                label=name.replace("_", " "),
            )
            for i in where:  # above and below in turn, in λ order: close points stay apart
                ax.annotate(
                    f"{lam[i]:.6g}",
                    (lam[i], amp[i]),
                    textcoords="offset points",
                    xytext=(5, 6 if order[i] % 2 == 0 else -12),
                    fontsize=7,
                    color="C3",
                )
    if sweep is not None:
        _sweep_points(ax, ds, sweep, axis)
    ax.set_xlabel(f"{params.MODEL[axis].symbol} ({axis})")
    ax.set_ylabel("tip amplitude")
    fixed = ", ".join(
        f"{params.MODEL[n].symbol} = {ds.attrs[n]:g}"
        for n in ("E", "m", "kappa", "d", "g1", "g2")
        if n != axis
    ) + rail_text(ds.attrs, skip=axis)
    ax.set_title(f"branch of periodic orbits: {fixed}", fontsize=9)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _sweep_points(ax, ds: xr.Dataset, sweep: xr.Dataset, axis: str) -> None:
    """The sweep's tip amplitudes along ``axis`` at the branch's other parameters."""
    if axis not in sweep.dims:
        raise ValueError(f"the sweep file has no axis {axis!r} to draw along the branch")
    sub = sweep
    fixed = spec_from_json(sweep.attrs["spec"]).fixed if "spec" in sweep.attrs else {}
    model = params.model_of_attrs(ds.attrs)
    for name in params.MODEL_NAMES:
        if name == axis:
            continue
        want = model[name]
        if name in sub.dims:
            values = sub[name].values
            if not np.isclose(values, want, rtol=1e-9, atol=0).any():
                raise ValueError(
                    f"the sweep file has no {name} = {want:g} (it has "
                    f"{values.tolist()}): not the branch's parameters"
                )
            sub = sub.sel({name: values[np.isclose(values, want, rtol=1e-9, atol=0)][0]})
        elif name in fixed and not np.isclose(float(fixed[name]), want, rtol=1e-9):
            raise ValueError(
                f"the sweep file's {name} = {float(fixed[name]):g}, the "
                f"branch's {want:g}: not the branch's parameters"
            )
    x = sub[axis].values
    if "direction" in sub.dims:
        for label, marker in (("up", "^"), ("down", "v")):
            y = sub["tip_amplitude"].sel(direction=label).values
            ax.plot(
                x,
                y,
                marker,
                color="C1" if label == "up" else "C2",
                ms=4,
                ls="none",
                label=f"sweep, {label}",
            )
    else:
        ax.plot(x, sub["tip_amplitude"].values, "x", color="C1", ms=4, ls="none", label="sweep")


def _runs(mask: np.ndarray):
    """(first, last) of each run of True in ``mask``, extended by one point into the next
    run so that the two parts meet."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(int), [0]))))
    for first, end in zip(edges[::2], edges[1::2], strict=True):
        yield first, min(end, mask.size - 1)
