"""The figures' legends as plain artists, laid out like Matplotlib's legend below the panels.

Matplotlib's ``Legend`` packs every entry in offset boxes and measures them at each save:
~7,400 Python calls per entry over the SVG and the PNG (a report's figures have ~35 entries).
Here an entry is one text beside one or two copies of its handle, placed once, at positions
computed from the labels' widths in the font (``text_to_path``): ~4,000 calls.
"""

from __future__ import annotations

from matplotlib.font_manager import FontProperties
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.textpath import text_to_path
from matplotlib.transforms import Affine2D

from .figures import FONTS

__all__ = ["bottom_legend"]

# Matplotlib's legend geometry, in units of the font size
_HANDLE, _TEXT_PAD, _COLUMN_GAP, _PITCH, _PATCH_HEIGHT = 2.0, 0.8, 2.0, 1.75, 0.7


def _handle_artists(handle, x, y, size):
    """Copies of ``handle`` in its slot: x..x + _HANDLE·size points wide, centred on height y."""
    width, middle = _HANDLE * size, x + _HANDLE * size / 2
    if isinstance(handle, Line2D):
        out = []
        if handle.get_linestyle() not in ("None", "none", "", " "):
            line = Line2D([x, x + width], [y, y])
            line.update_from(handle)
            line.set_marker("None")
            out.append(line)
        if handle.get_marker() not in ("None", "none", "", " ", None):
            marker = Line2D([middle], [y])
            marker.update_from(handle)
            marker.set_linestyle("None")
            out.append(marker)
        return out
    patch = Rectangle((x, y - _PATCH_HEIGHT * size / 2), width, _PATCH_HEIGHT * size)
    patch.update_from(handle)
    return [patch]


def bottom_legend(figure, handles, ncols=2, fontsize=8):
    """The ``handles`` (lines and patches with their labels) in ``ncols`` columns (fewer when
    they would not fit the figure's width), filled column by column, centred at the bottom of
    ``figure``."""
    if not handles:
        return
    prop = FontProperties(family=FONTS["font.family"], size=fontsize)  # the texts' fonts
    widths = [text_to_path.get_text_width_height_descent(h.get_label(), prop, ismath=False)[0] for h in handles]
    figure_width = figure.get_figwidth() * 72
    slot = (_HANDLE + _TEXT_PAD) * fontsize
    for count in range(ncols, 0, -1):  # fewer columns when the labels are too wide for the figure
        rows = -(-len(handles) // count)
        columns = [list(range(c * rows, min((c + 1) * rows, len(handles)))) for c in range(count)]
        columns = [column for column in columns if column]
        column_widths = [slot + max(widths[k] for k in column) for column in columns]
        total = sum(column_widths) + _COLUMN_GAP * fontsize * (len(columns) - 1)
        if total <= figure_width:
            break
    points = Affine2D().scale(1 / 72) + figure.dpi_scale_trans
    x = (figure_width - total) / 2
    top = 0.005 * figure.get_figheight() * 72 + 0.4 * fontsize + (rows - 0.5) * _PITCH * fontsize
    for column, width in zip(columns, column_widths):
        for row, k in enumerate(column):
            y = top - row * _PITCH * fontsize
            for artist in _handle_artists(handles[k], x, y, fontsize):
                artist.set_transform(points)
                artist.set_clip_on(False)
                figure.add_artist(artist)
            figure.text(x + slot, y, handles[k].get_label(), transform=points, fontsize=fontsize,
                        ha="left", va="center")
        x += width + _COLUMN_GAP * fontsize
