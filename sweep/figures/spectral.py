"""The spectral map: |spectrum| over ω and frequency/ω, each bin at its own colour
whatever the figure's size (``max_pool`` onto the pixels drawn, ``MaxPooledImage``), the
drive's whole and half orders as ticks outside the axes.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.image import AxesImage
from matplotlib.ticker import FuncFormatter, MultipleLocator

from sweep.figures.common import (
    _figure,
    _hatch,
    _label,
    _panels,
    _save,
    _scale,
    _suptitle,
    edges,
    not_ok,
    select,
    title_of,
)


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
