"""The certified start region of the constructions whose T fails (:mod:`synverify.checks.region`).

Drawn in the plane of the base's first two state coordinates at θ₀ = 0 on the lift η₀ = σ(x₀, 0)
(and u₀ = κ̄), where the construction's V equals the base's V(x, 0): the region {V < c*}
(every start there stays in 𝒳), beside the sublevel set that keeps 𝒳 by itself (navigation:
{V ≤ ϱφ(ε)}, clearance ≥ ε), the boundary ∂𝒳, the reference starts and the boundary point
where the level is attained.
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .plots import bottom_legend, coordinate, plain_figure, plane_ticks

__all__ = ["certified_levels", "figure_certified_region", "caption"]

_GRID = 241


def certified_levels(ctx) -> dict:
    """{quadruple: its certified level entry} for the verified constructions that have one."""
    out = {}
    for name in ctx.verified:
        T = ctx.data["quadruples"][name]["conditions"].get("T") or {}
        level = T.get("certified_level") or {}
        if level.get("level_upper") is not None:
            out[name] = level
    return out


def _starts(ctx):
    """[(number, (x₁, x₂))]: the reference starts of the nominal quadruple, numbered as in every
    figure (a construction's own starts are off the lift this plane shows)."""
    return [(k + 1, np.asarray(by_controller["hybrid"][:2], float))
            for k, by_controller in enumerate(ctx.starts.values()) if "hybrid" in by_controller]


def figure_certified_region(ctx):
    """One panel per construction with a certified level; None when there is none or the base
    has fewer than two state coordinates."""
    levels = certified_levels(ctx)
    base = ctx.quadruple("hybrid")
    if not levels or base.n < 2:
        return None
    cq = base.compiled()
    lo, hi = (np.asarray(b, float) for b in base.search_box)
    x1, x2 = np.linspace(lo[0], hi[0], _GRID), np.linspace(lo[1], hi[1], _GRID)
    X1, X2 = np.meshgrid(x1, x2)
    Z = np.zeros((X1.size, base.n + base.r))
    Z[:, 0], Z[:, 1] = X1.ravel(), X2.ravel()
    with np.errstate(all="ignore"):
        V = cq.V(Z).reshape(X1.shape)
        inside = cq.in_domain(Z).reshape(X1.shape)
        h = cq.h(Z).min(axis=1).reshape(X1.shape) if base.domain else np.ones_like(V)
    V = np.where(inside, V, np.nan)
    kept = _sublevel_keeping(ctx)
    starts = _starts(ctx)
    figure, _ = plain_figure((max(4.6 * len(levels), 7.0), 5.4))
    unit = ctx.length_unit.strip()
    for k, (name, level) in enumerate(levels.items()):
        ax = figure.add_axes([0.09 + k / len(levels), 0.27, 0.8 / len(levels), 0.65])
        proved = level["status"] == "proved"
        c = level["level_lower"] if proved else level["level_upper"]
        ax.contourf(X1, X2, np.where(V < c, 1.0, np.nan), levels=[0.5, 1.5],
                    colors=["#9ecae1" if proved else "#fdd0a2"])
        ax.contour(X1, X2, V, levels=[c], colors=["#08519c" if proved else "#d94801"], linewidths=1.2)
        if kept is not None:
            ax.contourf(X1, X2, np.where(V <= kept, 1.0, np.nan), levels=[0.5, 1.5], colors=["#31a354"])
        ax.contourf(X1, X2, np.where(h < 0, 1.0, np.nan), levels=[0.5, 1.5], colors=["#969696"])
        ax.contour(X1, X2, h, levels=[0.0], colors=["k"], linewidths=0.8)
        for number, p in starts:
            ax.plot(*p, "o", color="white", markersize=6, markeredgecolor="k", zorder=5)
            ax.annotate(str(number), p, xytext=(4, 3), textcoords="offset points", fontsize=8, zorder=5)
        witness = level.get("witness") or {}
        names = [str(s) for s in base.x[:2]]
        if all(n in witness for n in names):
            ax.plot(witness[names[0]], witness[names[1]], "x", color="#d62728", markersize=9, mew=2.2,
                    zorder=6)  # above a start drawn at the same point
        ax.set_aspect("equal")
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_xlabel(coordinate(names[0]) + (f" ({unit})" if unit else ""))
        ax.set_ylabel(coordinate(names[1]) + (f" ({unit})" if unit else ""))
        bound = f"c* ≥ {c:.7g}" if proved else f"c* ≤ {c:.7g} (lower bound not proved)"
        ax.set_title(f"{name}: {bound}", fontsize=9, y=1.0)
    statuses = {level["status"] for level in levels.values()}
    handles = ([Patch(color="#9ecae1", label="{V < c*}: certified to stay in 𝒳")] if "proved" in statuses else [])
    handles += ([Patch(color="#fdd0a2", label="{V < c* upper bound}: not certified")]
                if statuses - {"proved"} else [])
    handles += [Line2D([], [], color="#d62728", marker="x", linestyle="none", label="where c* is attained (on ∂𝒳)"),
                Patch(color="#969696", label="outside 𝒳")]
    if kept is not None:
        handles.insert(1, Patch(color="#31a354", label="{V ≤ ϱφ(ε)}: kept by the sublevel set alone"))
    if starts:
        handles.append(Line2D([], [], color="white", marker="o", markeredgecolor="k", linestyle="none",
                              label="reference starts, numbered as in the trajectories"))
    plane_ticks(figure.axes, len(levels))
    bottom_legend(figure, handles, ncols=2 if len(levels) == 1 else 3)
    return figure


def _sublevel_keeping(ctx):
    """The level below which V alone keeps 𝒳 (:meth:`~synverify.design.Design.clearance_level`;
    navigation: ϱφ(ε)), or None."""
    return ctx.design.clearance_level()


def caption(ctx) -> str:
    levels = certified_levels(ctx)
    base = ctx.quadruple("hybrid")
    parts = []
    for name, level in levels.items():
        if level["status"] == "proved":
            parts.append(f"{name}: c* ∈ [{level['level_lower']:.10g}, {level['level_upper']:.10g}]")
        else:
            parts.append(f"{name}: c* ≤ {level['level_upper']:.10g} (lower bound not proved at this budget)")
    return ("Where the tangent-cone hypothesis T fails, the sublevel sets still keep solutions in 𝒳: "
            "every start with V(z₀) < c* does (C3, C4 and the normal speed pointing into 𝒳 on "
            "∂𝒳 ∩ {V < c*}). Drawn over "
            f"({', '.join(coordinate(str(s)) for s in base.x[:2])}) at θ₀ = 0 on the lift η₀ = σ(x₀, 0) "
            "(u₀ = κ̄), where the construction's V is the base's; the cross marks the boundary point "
            "(projected) where c* is attained: a state there with η (u) just beyond it points out of 𝒳. "
            + "; ".join(parts) + ".")
