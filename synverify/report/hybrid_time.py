"""Hybrid arcs on their hybrid time domain (HyEQ convention): each quantity against the flow
time t and against the jump counter j, flows solid and broken at every jump, jumps dashed from
the pre-jump value (open marker) to the post-jump value (filled marker).

One block of rows per reference start, every controller in it in its color (the paper's Fig. 4b
overlays the controllers from one start). The quantities are, for the navigation instance,
‖p − p_d‖ (m), θ (rad) and V; for any other design V and each state coordinate of the nominal
quadruple. Each controller's V is its own quadruple's: it must not increase during flows
(`eqn:dot_V`) and drops by at least that quadruple's δ at every jump (`eqn:V^+`).

Time axis: linear, or logarithmic beyond a small linear part around 0 (matplotlib's symlog, so
that t = 0 and a jump at t = 0 stay visible) when ``--log-time`` is given or, automatically,
when the motion happens in the first seconds: every run has *settled* — V stays within
``SETTLED`` (5 %) of its total decrease from its end value — before ``EARLY`` (5 %) of the
longest run's flow time.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.scale import SymmetricalLogTransform
from matplotlib.ticker import MaxNLocator

from .figures import draw_hyeq, hyeq_against_j, hyeq_against_t
from .plots import bottom_legend, controller_label, coordinate, plain_figure, start_title
from .ticks import auto_ticks, text_ticks

__all__ = ["SETTLED", "EARLY", "settle_time", "log_time_wanted", "run_values", "quantities", "figure_hybrid_time"]

SETTLED = 0.05
"""A run has settled once V − V_end stays below this fraction of max V − V_end."""
EARLY = 0.05
"""The time axis is logarithmic when every run settles before this fraction of the horizon."""
_MAX_COORDINATES = 4


def settle_time(arc, v) -> float:
    """The first flow time after which V − V(end) stays within ``SETTLED`` of its largest
    value along the arc (0 for an arc that does not move V)."""
    v = np.asarray(v, float)
    excess = v - v[-1]
    finite = np.isfinite(excess)
    if not finite.any() or np.nanmax(excess[finite]) <= 0:
        return 0.0
    above = np.flatnonzero(~finite | (excess > SETTLED * np.nanmax(excess[finite])))
    return float(arc.t[min(above[-1] + 1, arc.t.size - 1)]) if above.size else 0.0


def log_time_wanted(values, forced=None):
    """(use a log time axis, its linear threshold) for ``values``, pairs (arc, V along it):
    ``forced`` if given, else the rule above; the threshold is the power of ten below a tenth
    of the latest settle time."""
    horizon = max((float(arc.t[-1]) for arc, _ in values), default=0.0)
    if horizon <= 0:
        return False, 1.0
    settled = max(settle_time(arc, v) for arc, v in values)
    wanted = settled <= EARLY * horizon if forced is None else bool(forced)
    return wanted, 10.0 ** math.floor(math.log10(max(settled / 10, 1e-6 * horizon)))


def run_values(ctx):
    """[(arc, V along it)] of every run, each with its own quadruple's V."""
    return [(run.solution.arc, ctx.quadruple(run.controller).compiled().V(run.solution.arc.x)) for run in ctx.runs]


def quantities(ctx):
    """[(axis label, values(controller, states))]: navigation ‖p − p_d‖, θ and V; otherwise V
    and the nominal state's coordinates (the first four), found by name in each quadruple's."""
    def column(name):
        def values(controller, x):
            return x[:, [str(c) for c in ctx.quadruple(controller).coordinates].index(name)]
        return values

    def V(controller, x):
        return ctx.quadruple(controller).compiled().V(x)

    q = ctx.quadruple("hybrid")
    if ctx.design.name == "navigation":
        p_d = np.asarray(ctx.design.params.destination, float)
        p1, p2 = column("p1"), column("p2")
        return [("‖p − p_d‖ (m)", lambda c, x: np.hypot(p1(c, x) - p_d[0], p2(c, x) - p_d[1])),
                ("θ (rad)", column(str(q.theta[0]))), ("V", V)]
    units = ctx.units
    return [("V", V)] + [(coordinate(str(c)) + (f" ({units[str(c)]})" if str(c) in units else ""), column(str(c)))
                         for c in q.coordinates[:_MAX_COORDINATES]]


_PER_ROW = 2                 # starts side by side in one row of panels
_T, _J, _INNER, _OUTER = 1.0, 0.26, 0.05, 0.15  # widths in x: t panel, j panel, the gaps
_ROW, _HEAD = 1.15, 1.0      # inches: one quantity, a row of starts' titles and axis labels


def _time_axis(logarithmic, threshold, horizon):
    """(t ↦ [0, 1], the ticks in t) of one t panel."""
    if logarithmic:
        transform = SymmetricalLogTransform(10, threshold, 0.6)
        top = float(transform.transform(np.array([horizon]))[0])
        ticks = [0.0] + [threshold * 10.0 ** k for k in range(int(math.log10(horizon / threshold) + 1e-9) + 1)]
        return (lambda t: transform.transform(np.asarray(t, float)) / top), ticks
    return (lambda t: np.asarray(t, float) / horizon), list(MaxNLocator(5).tick_values(0.0, horizon))


def _offsets(i):
    """x of start ``i``'s t panel and j panel in its row."""
    left = i * (_T + _INNER + _J + _OUTER)
    return left, left + _T + _INNER


def _width(z):
    """Line width of the ``z``-th controller: each drawn thinner over the ones before it, so
    that tracking arcs (Props. 1, 2) stay visible on top of each other."""
    return (3.4, 2.2, 0.9)[min(z, 2)]


def _joined(parts):
    """The :func:`hyeq_against_t` / ``_j`` arrays of several arcs as one set: each kind's
    points in sequence, NaN between arcs (a Matplotlib line costs ~1,300 Python calls per
    format; one per kind and controller in a row instead of one per arc and panel)."""
    out = []
    for kind in zip(*parts):  # flows, jumps, pre, post: that kind of every arc
        xs, ys = zip(*kind)
        out.append(tuple(np.concatenate([np.r_[a, np.nan] for a in arrays])[:-1] for arrays in (xs, ys)))
    return out


_LIMITS = (-0.03, _PER_ROW * (_T + _INNER + _J + _OUTER) - _OUTER + 0.01)


def _panels(count):
    """(left, right) in x of the t and j panels of ``count`` starts in a row."""
    return [(left, left + width) for i in range(count) for left, width in zip(_offsets(i), (_T, _J))]


def _frames(ax, count):
    """The frames of ``count`` starts' panels, one artist; the row's x limits."""
    xs, ys = [], []
    for left, right in _panels(count):
        xs += [left, right, right, left, left, np.nan]
        ys += [0, 0, 1, 1, 0, np.nan]
    ax.plot(xs, ys, color="0.15", linewidth=0.8, transform=ax.get_xaxis_transform(), clip_on=False, zorder=5)
    ax.set_frame_on(False)
    ax.set_xlim(*_LIMITS)


def _axis(ax, count, positions, labels):
    """The row's y tick labels, its t and j tick labels (``positions``, ``labels``; None above
    the bottom row) and its grid inside the panels only, one artist (call it once the y limits
    are final: they are shared by the rows of a quantity)."""
    from matplotlib.collections import LineCollection

    low, high = ax.get_ylim()
    ys = auto_ticks((low, high), 4)
    text_ticks(ax, None if labels is None else (positions, labels), ys)
    lines = [[(x, low), (x, high)] for x in positions]
    lines += [[(left, y), (right, y)] for left, right in _panels(count) for y in ys[0]]
    ax.add_collection(LineCollection(lines, colors="#b0b0b0", alpha=0.3, linewidths=0.8, zorder=0.5),
                      autolim=False)


def figure_hybrid_time(ctx):
    """Rows of :data:`_PER_ROW` starts; for each start a t panel and a j panel per quantity,
    every controller in its color (flows solid, jumps dashed, HyEQ). The panels of one row of
    starts share an axes (a Matplotlib axes costs ~50 ms per format; 24 of them made this the
    slowest figure), each controller's arcs of a row one artist per kind."""
    if not ctx.runs:
        return None
    from .figures import CONTROLLER_COLORS

    rows, labels = quantities(ctx), list(ctx.starts)
    m, groups = len(rows), -(-len(labels) // _PER_ROW)
    logarithmic, threshold = log_time_wanted(run_values(ctx), ctx.log_time)
    horizon = max(float(run.solution.arc.t[-1]) for run in ctx.runs) or 1.0
    t_of, t_ticks = _time_axis(logarithmic, threshold, horizon)
    j_high = max(int(run.solution.arc.j[-1]) for run in ctx.runs)
    j_ticks = list(MaxNLocator(4, integer=True).tick_values(0, j_high))
    j_ticks = [j for j in j_ticks if 0 <= j <= j_high]

    def j_of(j):
        return (np.asarray(j, float) + 0.5) / (j_high + 1)

    ratios = ([1.0] * m + [_HEAD / _ROW]) * groups
    height = _ROW * sum(ratios[:-1]) + 1.95
    figure, _ = plain_figure((11.0, height))
    grid = figure.add_gridspec(len(ratios) - 1, 1, height_ratios=ratios[:-1], left=0.085, right=0.985,
                               top=1 - 0.5 / height, bottom=1.45 / height, hspace=0.12)
    t_unit = ctx.units.get("t", "")
    t_label = "flow time t" + (f" ({t_unit})" if t_unit else "") + (
        f", logarithmic beyond {threshold:g}" + (f" {t_unit}" if t_unit else "") if logarithmic else "")
    axes, rows_axes = [], []
    for g in range(groups):
        members = labels[g * _PER_ROW:(g + 1) * _PER_ROW]
        for i, (name, values) in enumerate(rows):
            ax = figure.add_subplot(grid[g * (m + 1) + i, 0], sharey=axes[i] if g else None)
            axes.append(ax)
            positions, tick_labels = [], []
            parts = {}
            for k, label in enumerate(members):
                t0, j0 = _offsets(k)
                positions += [t0 + _T * t_of(t) for t in t_ticks] + [j0 + _J * j_of(j) for j in j_ticks]
                tick_labels += [f"{t:g}" for t in t_ticks] + [str(int(j)) for j in j_ticks]
                for run in (r for r in ctx.runs if r.label == label):
                    arc = run.solution.arc
                    y = values(run.controller, arc.x)
                    for part in (hyeq_against_t(arc, y, t0 + _T * t_of(arc.t)),
                                 hyeq_against_j(arc, y, j0 + _J * j_of(arc.j))):
                        parts.setdefault(run.controller, []).append(part)
            for z, controller in enumerate(ctx.controllers):
                if controller in parts:
                    draw_hyeq(ax, _joined(parts[controller]), color=CONTROLLER_COLORS[controller],
                              connector="--", linewidth=_width(z), markersize=4.5, zorder=2 + z)
            _frames(ax, len(members))
            rows_axes.append((ax, len(members), positions, tick_labels if i == m - 1 else None))
            ax.set_ylabel(name, fontsize=9)
            for k, label in enumerate(members):
                t0, j0 = _offsets(k)
                if i == 0:
                    ax.annotate(start_title(ctx, labels.index(label), label), (t0, 1), xytext=(0, 5),
                                xycoords=("data", "axes fraction"), textcoords="offset points", fontsize=9)
                if i == m - 1:
                    for x, text in ((t0 + _T / 2, t_label), (j0 + _J / 2, "jump counter j")):
                        ax.annotate(text, (x, 0), xytext=(0, -15), xycoords=("data", "axes fraction"),
                                    textcoords="offset points", ha="center", va="top", fontsize=8.5)
    for row in rows_axes:
        _axis(*row)
    handles = [Line2D([], [], color=CONTROLLER_COLORS[name], linewidth=_width(z),
                      label=controller_label(ctx, name)) for z, name in enumerate(ctx.controllers)]
    if any(run.solution.arc.jump_count for run in ctx.runs):
        handles.append(Line2D([], [], color="black", linestyle="--", marker="o", markerfacecolor="white",
                              markersize=5, label="jump: pre-jump (open) → post-jump (filled)"))
    bottom_legend(figure, handles)
    return figure
