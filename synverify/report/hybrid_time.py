"""Hybrid arcs on their hybrid time domain (HyEQ convention): each quantity against the flow
time t and against the jump counter j, flows solid and broken at every jump, jumps dashed from
the pre-jump value (open marker) to the post-jump value (filled marker).

The quantities are, for the navigation instance, ‖p − p_d‖ (m), θ (rad) and V; for any other
design V and each state coordinate. V must not increase during flows (`eqn:dot_V`) and drops by
at least δ at every jump (`eqn:V^+`).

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
from matplotlib.ticker import FuncFormatter

from .figures import draw_against_j, draw_flows_and_jumps
from .plots import START_COLORS, bottom_legend, coordinate, plain_figure, start_label

__all__ = ["SETTLED", "EARLY", "settle_time", "log_time_wanted", "quantities", "figure_hybrid_time"]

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


def log_time_wanted(runs, V, forced=None):
    """(use a log time axis, its linear threshold): ``forced`` if given, else the rule above;
    the threshold is the power of ten below a tenth of the latest settle time."""
    horizon = max((float(s.arc.t[-1]) for _, s in runs), default=0.0)
    if horizon <= 0:
        return False, 1.0
    settled = max(settle_time(s.arc, V(s.arc.x)) for _, s in runs)
    wanted = settled <= EARLY * horizon if forced is None else bool(forced)
    return wanted, 10.0 ** math.floor(math.log10(max(settled / 10, 1e-6 * horizon)))


def quantities(ctx):
    """[(axis label, values along an arc)]: navigation ‖p − p_d‖, θ and V; otherwise V and the
    state coordinates (the first four)."""
    q = ctx.quadruple("hybrid")
    V = q.compiled().V
    if ctx.design.name == "navigation":
        p_d = np.asarray(ctx.design.params.destination, float)
        return [("‖p − p_d‖ (m)", lambda x: np.linalg.norm(x[:, :2] - p_d, axis=1)),
                ("θ (rad)", lambda x: x[:, -1]), ("V", V)]
    units = ctx.units
    coordinates = [(coordinate(str(c)) + (f" ({units[str(c)]})" if str(c) in units else ""),
                    lambda x, k=k: x[:, k]) for k, c in enumerate(q.coordinates[:_MAX_COORDINATES])]
    return [("V", V)] + coordinates


def figure_hybrid_time(ctx):
    """Every quantity against t (left) and against j (right), one color per start."""
    if not ctx.runs:
        return None
    rows = quantities(ctx)
    logarithmic, threshold = log_time_wanted(ctx.runs, ctx.quadruple("hybrid").compiled().V, ctx.log_time)
    height = 2.3 * len(rows) + 1.7
    figure, _ = plain_figure((11.0, height))
    axes = figure.subplots(len(rows), 2, squeeze=False, sharex="col", sharey="row")  # labels outside only
    figure.subplots_adjust(left=0.09, right=0.98, top=1 - 0.55 / height, bottom=1.55 / height,
                           wspace=0.06, hspace=0.12)
    handles = []
    for k, (label, solution) in enumerate(ctx.runs):
        arc, color = solution.arc, START_COLORS[k % len(START_COLORS)]
        for (name, values), (ax_t, ax_j) in zip(rows, axes):
            y = values(arc.x)
            draw_flows_and_jumps(ax_t, arc, y, color=color, connector="--")
            draw_against_j(ax_j, arc, y, color=color)
        handles.append(Line2D([], [], color=color, label=start_label(label, solution)))
    t_unit = ctx.units.get("t", "")
    for (name, _), (ax_t, ax_j) in zip(rows, axes):
        ax_t.set_ylabel(name)
        for ax in (ax_t, ax_j):
            ax.grid(True, alpha=0.3)
    xlabel = "flow time t" + (f" ({t_unit})" if t_unit else "")
    if logarithmic:
        axes[0, 0].set_xscale("symlog", linthresh=threshold, linscale=0.6)
        axes[0, 0].xaxis.set_major_formatter(FuncFormatter(lambda value, _: f"{value:g}"))  # no mathtext
        xlabel += f", logarithmic beyond {threshold:g}" + (f" {t_unit}" if t_unit else "")
    axes[-1, 0].set_xlabel(xlabel)
    axes[0, 0].set_xlim(left=0.0)
    axes[-1, 1].set_xlabel("jump counter j")
    axes[-1, 1].xaxis.get_major_locator().set_params(integer=True)
    axes[0, 0].set_title("against flow time t", fontsize=10)
    axes[0, 1].set_title("against jumps j", fontsize=10)
    if any(s.arc.jump_count for _, s in ctx.runs):
        handles.append(Line2D([], [], color="black", linestyle="--", marker="o", markerfacecolor="white",
                              markersize=5, label="jump: pre-jump (open) → post-jump (filled)"))
    bottom_legend(figure, handles)
    return figure
