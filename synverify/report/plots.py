"""Figures of a certificate report, for any design: V's level sets and μ_{V,Θ} over a plane of
the nominal quadruple's search box, the hybrid closed loop's trajectories from the confirmation
starts, and V along them.

The plane is the first two state coordinates (the other coordinates, θ among them, at 0) when
x has two or more; for a scalar state it is (x, θ₁). Every figure is computed on a grid with the
quadruple's vectorized evaluators (one call per grid) and saved, like the figures of
:mod:`synverify.report.figures`, in the format its path's suffix names.

The navigation instance adds its obstacle, ε-margin and barrier rings
(:func:`~synverify.report.figures.draw_obstacle`) and the paper's units (p in m, θ in rad,
t in s).
"""

from __future__ import annotations

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from .figures import _checked_path, _draw_flows_and_jumps, _save, draw_obstacle

__all__ = ["UNITS", "START_COLORS", "Plane", "critical_points", "plot_level_sets", "plot_mu_map",
           "plot_trajectories", "plot_lyapunov_runs"]

UNITS = {"navigation": {"p1": "m", "p2": "m", "theta": "rad", "t": "s"},
         "circle": {"theta": "rad"}}
"""Units of the coordinates (and of t) where the instance states them (the paper's §IV-C: m)."""

START_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                "#bcbd22", "#7f7f7f", "#aec7e8", "#ffbb78", "#98df8a", "#c5b0d5", "#c49c94")
"""One color per confirmation start, the same in every figure (red is for undesired points)."""

_GRID = 181  # points per side of the maps
_MAP_AXES, _COLORBAR = [0.1, 0.2, 0.7, 0.74], [0.84, 0.27, 0.03, 0.6]
_GREEK = {"theta": "θ", "theta1": "θ1", "theta2": "θ2", "eta1": "η1", "eta2": "η2"}
_LINESTYLES = ("-", "--", "-.", ":")


def _plain(size, rect=None):
    """A Figure with an Agg canvas and a fixed layout; ``rect`` the axes' [left, bottom, w, h]."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size)
    FigureCanvasAgg(figure)
    return figure, (figure.add_axes(rect) if rect is not None else None)


def _legend(figure, handles, ncols=2):
    figure.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.005), ncols=ncols,
                  fontsize=8, frameon=False)


def _fixed(value):
    """A coordinate for a label: rounding-level values (|v| < 1e-12) print as 0."""
    return f"{0.0 if abs(value) < 1e-12 else value + 0.0:.4g}"


def _targets(paths):
    """One path or several (the same figure in several formats), each checked before drawing."""
    if isinstance(paths, (list, tuple)):
        return [_checked_path(p) for p in paths]
    return [_checked_path(paths)]


def _save_all(figure, targets):
    """Save to every target; the layout is computed for the first and then kept."""
    out = [_save(figure, target) for target in targets]
    return out if len(out) > 1 else out[0]


class Plane:
    """The two coordinates a quadruple's maps are drawn over, a grid of them and its values."""

    def __init__(self, q, units=None):
        self.q = q
        self.units = units or {}
        names = [str(c) for c in q.coordinates]
        self.axes = (0, 1) if q.n >= 2 else (0, q.n)
        self.names = [names[k] for k in self.axes]
        fixed = [names[k] for k in range(len(names)) if k not in self.axes]
        self.slice = ", ".join(f"{_math(name)} = 0" for name in fixed)
        self.plain_slice = ", ".join(f"{_GREEK.get(name, name)} = 0" for name in fixed)
        lo, hi = (np.asarray(b, float) for b in q.search_box)
        self.lo, self.hi = lo[list(self.axes)], hi[list(self.axes)]
        u = np.linspace(self.lo[0], self.hi[0], _GRID)
        v = np.linspace(self.lo[1], self.hi[1], _GRID)
        self.U, self.W = np.meshgrid(u, v)
        Z = np.zeros((self.U.size, q.n + q.r))
        Z[:, self.axes[0]], Z[:, self.axes[1]] = self.U.ravel(), self.W.ravel()
        self.Z = Z
        cq = q.compiled()
        inside = np.ones(len(Z), bool)
        if q.domain:
            h = cq.h(Z)
            inside = np.all(np.isfinite(h) & (h >= 0), axis=1)
            self.h = h.min(axis=1).reshape(self.U.shape)
        else:
            self.h = None
        self.e = cq.e(Z)[:, 0].reshape(self.U.shape) if q.manifold else None
        self.inside = inside.reshape(self.U.shape)

    def label(self, k):
        name = self.names[k]
        unit = self.units.get(name)
        return f"{_math(name)}" + (f" ({unit})" if unit else "")

    def grid(self, values):
        """Values at the grid points as a masked (outside 𝒳 or not finite) 2-D array."""
        values = np.asarray(values, float).reshape(self.U.shape)
        return np.ma.masked_where(~self.inside | ~np.isfinite(values), values)

    def frame(self, ax, title):
        ax.set_xlim(self.lo[0], self.hi[0])
        ax.set_ylim(self.lo[1], self.hi[1])
        if self.q.n >= 2:
            ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(self.label(0))
        ax.set_ylabel(self.label(1))
        ax.set_title(title + (f" (slice {self.slice})" if self.slice else ""), fontsize=10)


def _math(name):
    """A coordinate name as matplotlib mathtext: theta → θ, p1 → p₁."""
    import re

    m = re.fullmatch(r"([A-Za-z]+?)(\d*)", name)
    if not m:
        return name
    base, index = m.groups()
    greek = {"theta": r"\theta", "eta": r"\eta", "phi": r"\phi", "psi": r"\psi"}
    base = greek.get(base, base)
    return f"${base}_{{{index}}}$" if index else f"${base}$"


def critical_points(q, critical_set: dict) -> list:
    """The Ψ points of a certificate's ``critical_set`` as ``{z, desired, V, mu, kind}``, with
    the kind read from V's Hessian (central differences of ∇V): minimum, saddle, maximum or
    degenerate; on a manifold the ambient Hessian says nothing, so only desired/undesired."""
    names = [str(c) for c in q.coordinates]
    points = []
    for entry in critical_set.get("critical_points", []):
        z = np.array([float(entry["point"][name]) for name in names])
        kind = r"desired ($\mathcal{A}$)" if entry["desired"] else "undesired"
        shape = None if q.manifold else _hessian_kind(q, z)
        points.append({"z": z, "desired": bool(entry["desired"]), "V": entry.get("V"),
                       "mu": entry.get("mu"), "kind": kind if shape is None else f"{kind}, {shape} of V"})
    return points


def _hessian_kind(q, z):
    d = len(z)
    step = 1e-5 * (1.0 + np.abs(z))
    Z = np.repeat(z[None], 2 * d, axis=0)
    for k in range(d):
        Z[2 * k, k] += step[k]
        Z[2 * k + 1, k] -= step[k]
    G = q.compiled().grad_V(Z).reshape(2 * d, d)
    if not np.all(np.isfinite(G)):
        return None
    H = np.stack([(G[2 * k] - G[2 * k + 1]) / (2 * step[k]) for k in range(d)])
    eig = np.linalg.eigvalsh((H + H.T) / 2)
    tol = 1e-6 * max(1.0, np.abs(eig).max())
    if np.all(eig > tol):
        return "minimum"
    if np.all(eig < -tol):
        return "maximum"
    if eig.min() < -tol and eig.max() > tol:
        return "saddle"
    return "degenerate"


def _draw_scene(ax, design, plane, points, units):
    """The instance's set 𝒳 and the critical points, with legend labels."""
    unit = f" {units['p1']}" if "p1" in units else ""
    if design.name == "navigation":
        draw_obstacle(ax, design.params, unit)
    elif plane.h is not None:
        ax.contourf(plane.U, plane.W, np.where(plane.inside, 0.0, 1.0), levels=[0.5, 1.5],
                    colors=["0.6"], zorder=1)
        ax.contour(plane.U, plane.W, plane.h, levels=[0.0], colors="0.25", linewidths=1.0,
                   linestyles="--", zorder=1)
    if plane.e is not None:
        ax.contour(plane.U, plane.W, plane.e, levels=[0.0], colors="black", linewidths=1.4, zorder=2)
    for point in points:
        u, v = point["z"][list(plane.axes)]
        if point["desired"]:
            ax.plot(u, v, "*", color="gold", markeredgecolor="black", markersize=15, zorder=6,
                    linestyle="none")
        else:
            ax.plot(u, v, marker=(6, 2, 0), color="red", markersize=13, markeredgewidth=2.0,
                    zorder=6, linestyle="none")


def _scene_handles(design, plane, points, units):
    unit = f" {units['p1']}" if "p1" in units else ""
    handles = []
    if design.name == "navigation":
        p = design.params
        handles += [Patch(facecolor="0.55", edgecolor="0.25", label=f"obstacle ($r_o$ = {p.obstacle_radius:g}{unit})"),
                    Line2D([], [], color="0.25", linestyle="--",
                           label=rf"$\partial\mathcal{{X}}$: $r_o + \varepsilon$ = {p.obstacle_radius + p.epsilon:g}{unit}"),
                    Line2D([], [], color="0.4", linestyle=":",
                           label=f"barrier active: $r_o + r_s$ = {p.obstacle_radius + p.r_s:g}{unit}")]
    elif plane.h is not None:
        handles += [Patch(facecolor="0.6", label=r"outside $\mathcal{X}$"),
                    Line2D([], [], color="0.25", linestyle="--", label=r"$\partial\mathcal{X}$")]
    if plane.e is not None:
        handles.append(Line2D([], [], color="black", linewidth=1.4, label=r"$\mathcal{X}$ (the manifold $e = 0$)"))
    for point in points:
        u, v = point["z"][list(plane.axes)]
        where = f"({_fixed(u)}, {_fixed(v)})"
        if point["desired"]:
            handles.append(Line2D([], [], marker="*", color="gold", markeredgecolor="black", markersize=12,
                                  linestyle="none", label=f"{point['kind']} at {where}"))
        else:
            handles.append(Line2D([], [], marker=(6, 2, 0), color="red", markersize=11, markeredgewidth=2.0,
                                  linestyle="none", label=f"critical point: {point['kind']} at {where}"))
    return handles


def plot_level_sets(design, q, points, path, units=None):
    """Level sets of V over the plane (filled, with a colorbar); the level of every undesired
    critical point drawn red and dashed."""
    targets = _targets(path)
    units = units or {}
    plane = Plane(q, units)
    V = plane.grid(q.compiled().V(plane.Z))
    figure, ax = _plain((7.2, 7.0), _MAP_AXES)
    finite = V.compressed()
    if finite.size:
        levels = np.unique(np.quantile(finite, np.linspace(0.0, 0.97, 16)))
        if levels.size >= 2:
            filled = ax.contourf(plane.U, plane.W, V, levels=levels, cmap="viridis", alpha=0.85,
                                 extend="max", zorder=0)
            ax.contour(plane.U, plane.W, V, levels=levels, colors="white", linewidths=0.4, zorder=0)
            figure.colorbar(filled, cax=figure.add_axes(_COLORBAR), format="%.3g",
                            label="V" + (f" ({plane.slice})" if plane.slice else ""))
    handles = []
    for point in points:
        if not point["desired"] and point["V"] is not None and finite.size and finite.min() < point["V"] < finite.max():
            ax.contour(plane.U, plane.W, V, levels=[point["V"]], colors="red", linewidths=1.4,
                       linestyles="--", zorder=3)
            handles = [Line2D([], [], color="red", linestyle="--",
                              label=f"level of the undesired critical point: V = {point['V']:.4g}")]
    _draw_scene(ax, design, plane, points, units)
    plane.frame(ax, "Level sets of V")
    _legend(figure, _scene_handles(design, plane, points, units) + handles)
    return _save_all(figure, targets)


def plot_mu_map(design, q, points, path, units=None):
    """μ_{V,Θ}(z) = V(z) − min_{θ̄∈Θ} V(x, θ̄) over the plane, with the jump set D = {μ ≥ δ}
    shaded and hatched and its boundary μ = δ drawn."""
    targets = _targets(path)
    units = units or {}
    plane = Plane(q, units)
    mu = plane.grid(q.compiled().mu(plane.Z))
    figure, ax = _plain((7.2, 7.0), _MAP_AXES)
    finite = mu.compressed()
    handles = []
    if finite.size:
        low, high = np.quantile(finite, [0.01, 0.99])
        low, high = min(low, q.delta * 0.5 - 1e-12), max(high, q.delta * 1.5)
        levels = np.linspace(low, high, 21)
        filled = ax.contourf(plane.U, plane.W, np.ma.clip(mu, low, high), levels=levels, cmap="Blues_r",
                             alpha=0.9, zorder=0)
        figure.colorbar(filled, cax=figure.add_axes(_COLORBAR), format="%.3g",
                        label=r"$\mu_{V,\Theta}$" + (f" ({plane.slice})" if plane.slice else ""))
        if finite.max() >= q.delta:
            ax.contourf(plane.U, plane.W, mu, levels=[q.delta, max(finite.max(), q.delta) + 1.0],
                        colors=["#d62728"], alpha=0.35, hatches=["//"], zorder=1)
            ax.contour(plane.U, plane.W, mu, levels=[q.delta], colors="#d62728", linewidths=1.2, zorder=2)
            handles.append(Patch(facecolor="#d62728", alpha=0.35, hatch="//",
                                 label=rf"jump set $D$: $\mu \geq \delta$ = {q.delta:g}"))
        else:
            handles.append(Patch(facecolor="none", edgecolor="none",
                                 label=rf"$D$ = {{μ ≥ δ = {q.delta:g}}} does not meet this slice"))
    _draw_scene(ax, design, plane, points, units)
    plane.frame(ax, r"$\mu_{V,\Theta}$ and the jump set $D$")
    _legend(figure, _scene_handles(design, plane, points, units) + handles)
    return _save_all(figure, targets)


def _title(label):
    return label.replace("_", " ")


def plot_trajectories(design, q, runs, points, path, units=None):
    """One panel per start: the hybrid closed loop's path in the plane from that start (open
    circle), flows broken at jumps, each jump a dotted segment from its pre-jump point to its
    post-jump point with a cross at the pre-jump point. ``runs``: [(label, solution)]."""
    targets = _targets(path)
    units = units or {}
    plane = Plane(q, units)
    count = max(1, len(runs))
    ncols = min(count, 3)
    nrows = -(-count // ncols)
    keep = [point["z"][list(plane.axes)] for point in points]  # the panels show these and the paths
    if design.name == "navigation":
        p = design.params
        reach = p.obstacle_radius + p.r_s
        keep += [np.asarray(p.obstacle_center) - reach, np.asarray(p.obstacle_center) + reach]
    lows, highs = list(keep) or [plane.lo], list(keep) or [plane.hi]
    for _, solution in runs:
        xy = solution.arc.x[:, list(plane.axes)]
        xy = xy[np.isfinite(xy).all(axis=1)]
        if xy.size:
            lows.append(xy.min(axis=0))
            highs.append(xy.max(axis=0))
    low, high = np.min(lows, axis=0), np.max(highs, axis=0)
    if q.n >= 2:  # a square box around it all: equal aspect without matplotlib moving the limits
        centre, half = (low + high) / 2, max(float(np.max(high - low)) / 2, 1e-3)
        low, high = centre - half, centre + half
    pad = 0.08 * np.maximum(high - low, 1e-3)
    height = 4.4 * nrows + 1.9
    figure, _ = _plain((4.4 * ncols + 0.4, height))
    axes = figure.subplots(nrows, ncols, squeeze=False).ravel()
    figure.subplots_adjust(left=0.07, right=0.98, top=1 - 0.75 / height, bottom=1.75 / height,
                           wspace=0.3, hspace=0.45)
    for k, ax in enumerate(axes):
        if k >= len(runs):
            ax.set_visible(False)
            continue
        label, solution = runs[k]
        arc, color = solution.arc, START_COLORS[k % len(START_COLORS)]
        _draw_scene(ax, design, plane, points, units)
        xy = arc.x[:, list(plane.axes)]
        at = arc.jumps + 1
        ax.plot(np.insert(xy[:, 0], at, np.nan), np.insert(xy[:, 1], at, np.nan), color=color,
                linewidth=1.6, zorder=4)
        ax.plot(*xy[0], "o", markerfacecolor="none", markeredgecolor=color, markeredgewidth=1.8,
                markersize=9, zorder=7)  # above a critical point it starts next to
        if arc.jump_count:
            pre = arc.jumps
            for a, b in zip(xy[pre], xy[pre + 1]):
                ax.plot([a[0], b[0]], [a[1], b[1]], ":", color=color, linewidth=1.2, zorder=4)
            ax.plot(xy[pre, 0], xy[pre, 1], "x", color=color, markersize=8, markeredgewidth=1.8, zorder=7)
        ax.set_xlim(low[0] - pad[0], high[0] + pad[0])
        ax.set_ylim(low[1] - pad[1], high[1] + pad[1])
        if q.n >= 2:
            ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(plane.label(0))
        ax.set_ylabel(plane.label(1))
        ax.grid(True, alpha=0.3)
        jumps = arc.jump_count
        ax.set_title(f"from {_title(label)}\n{jumps} jump{'s' if jumps != 1 else ''}, "
                     f"{solution.termination_cause.name.lower().replace('_', ' ')}", fontsize=9)
    handles = _scene_handles(design, plane, points, units)
    handles += [Line2D([], [], marker="o", markerfacecolor="white", markeredgecolor="black",
                       linestyle="none", markersize=8, label="start"),
                Line2D([], [], marker="x", color="black", linestyle=":", markersize=8,
                       label="jump: × before it, dotted to the state after it")]
    figure.suptitle("Hybrid closed loop from each confirmation start", fontsize=11)
    _legend(figure, handles)
    return _save_all(figure, targets)


def plot_lyapunov_runs(q, runs, path, units=None):
    """V against t along each run (one color per start, as in :func:`plot_trajectories`),
    flows broken at jumps, each jump from its pre-jump value (open) to its post-jump value
    (filled); logarithmic when every value is positive."""
    targets = _targets(path)
    units = units or {}
    figure, ax = _plain((8.0, 5.2), [0.1, 0.3, 0.86, 0.63])
    V = q.compiled().V
    values = []
    for k, (label, solution) in enumerate(runs):
        arc = solution.arc
        v = np.asarray(V(arc.x), float)
        values.append(v)
        jumps = arc.jump_count
        _draw_flows_and_jumps(ax, arc, v, color=START_COLORS[k % len(START_COLORS)],
                              linestyle=_LINESTYLES[k % len(_LINESTYLES)], label=f"from {_title(label)} ({jumps} jump{'s' if jumps != 1 else ''})")
    finite = np.concatenate(values) if values else np.array([])
    finite = finite[np.isfinite(finite)]
    if finite.size and np.all(finite > 0):
        ax.set_yscale("log")
    horizon = max((float(s.arc.t[-1]) for _, s in runs), default=1.0)
    if horizon > 10:  # the transient (and a jump at t = 0) in linear scale, the decay in log scale
        ax.set_xscale("symlog", linthresh=1.0, linscale=0.8)
        ax.set_xlim(0.0, horizon)
    ax.set_xlabel("t" + (f" ({units['t']})" if "t" in units else ""))
    ax.set_ylabel("V")
    ax.set_title("V along each run: non-increasing in flows, lower by ≥ δ after each jump", fontsize=10)
    ax.grid(True, which="major", alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    if any(s.arc.jump_count for _, s in runs):
        handles.append(Line2D([], [], color="black", linestyle=":", marker="o", markerfacecolor="white",
                              markersize=5, label="jump: before (open) → after (filled)"))
    _legend(figure, handles)
    return _save_all(figure, targets)
