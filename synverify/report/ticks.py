"""Light axes for the report's figures: tick labels as plain texts and the grid as one artist.

A Matplotlib tick is five artists (two tick marks, a grid line, two labels) created lazily at
the first save and drawn at every save: ~5,000 Python calls per tick over the SVG and the PNG,
against ~2,400 for a text and ~1,300 for a line — ticks were a third of the report's figure
time. Here an axis keeps no ticks (a ``NullLocator``); its labels are texts beside the spine,
its grid one ``LineCollection``, and its axis label is placed beside those texts (Matplotlib
would otherwise put it against the spine). Call these once the limits are final.
"""

from __future__ import annotations

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.ticker import MaxNLocator, NullLocator
from matplotlib.transforms import ScaledTranslation

__all__ = ["FONTSIZE", "auto_ticks", "text_ticks", "colorbar_ticks", "grid_lines"]

FONTSIZE = 8.5
"""Points: the tick labels' size."""
_PAD = 3.0  # points between the spine and a tick label


def auto_ticks(limits, bins=5):
    """(positions, labels): round values inside ``limits`` (at most ``bins`` + 1, Matplotlib's
    ``MaxNLocator``), labelled with ``g`` and a true minus sign."""
    low, high = sorted(float(v) for v in limits)
    slack = 1e-9 * (high - low)
    values = [v for v in MaxNLocator(bins).tick_values(low, high) if low - slack <= v <= high + slack]
    scale = max(abs(low), abs(high), 1e-300)
    return values, [_label(v, scale) for v in values]


def _label(value, scale):
    return f"{0.0 if abs(value) < 1e-9 * scale else value:.6g}".replace("-", "−")


def _shifted(ax, transform, dx, dy):
    return transform + ScaledTranslation(dx / 72, dy / 72, ax.figure.dpi_scale_trans)


def text_ticks(ax, x=None, y=None, fontsize=FONTSIZE):
    """Tick labels of ``ax`` as texts: ``x``, ``y`` are (positions, labels) or None (no ticks on
    that side); the axis labels move beside the tick labels."""
    ax.xaxis.set_major_locator(NullLocator())
    ax.yaxis.set_major_locator(NullLocator())
    if x is not None:
        below = _shifted(ax, ax.get_xaxis_transform(), 0, -_PAD)
        for position, label in zip(*x):
            ax.text(position, 0, label, transform=below, ha="center", va="top", fontsize=fontsize)
        ax.xaxis.set_label_coords(0.5, 0, transform=_shifted(ax, ax.transAxes, 0, -(_PAD + fontsize + 3)))
    if y is not None:
        left = _shifted(ax, ax.get_yaxis_transform(), -_PAD, 0)
        for position, label in zip(*y):
            ax.text(0, position, label, transform=left, ha="right", va="center", fontsize=fontsize)
        width = 0.6 * fontsize * max((len(label) for label in y[1]), default=0)
        ax.yaxis.set_label_coords(0, 0.5, transform=_shifted(ax, ax.transAxes, -(_PAD + width + 4), 0))


def colorbar_ticks(colorbar, bins=7, fontsize=FONTSIZE):
    """A vertical colorbar's tick labels as texts on its right, its label beside them."""
    ax = colorbar.ax
    positions, labels = auto_ticks(ax.get_ylim(), bins)
    colorbar.set_ticks([])
    right = _shifted(ax, ax.get_yaxis_transform(), _PAD, 0)
    for position, label in zip(positions, labels):
        ax.text(1, position, label, transform=right, ha="left", va="center", fontsize=fontsize)
    width = 0.6 * fontsize * max((len(label) for label in labels), default=0)
    ax.yaxis.set_label_coords(1, 0.5, transform=_shifted(ax, ax.transAxes, _PAD + width + 4, 0))


def grid_lines(ax, xs=(), ys=()):
    """Grid lines at ``xs`` (vertical) and ``ys`` (horizontal) across the current limits."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    lines = [[(x, y0), (x, y1)] for x in xs] + [[(x0, y), (x1, y)] for y in ys]
    if lines:
        ax.add_collection(LineCollection(np.asarray(lines, float), colors="#b0b0b0", alpha=0.3,
                                         linewidths=0.8, zorder=0.5), autolim=False)
