"""Figures of simulated closed loops (paper §IV, Fig. 4 style), written as PNG, SVG or PDF files.

Every function draws on its own `matplotlib.figure.Figure` with an Agg canvas — no pyplot, no
global state, safe in threads and without a display — saves it to ``path`` in the format its
suffix names (``.png``, ``.svg`` or ``.pdf``, any case; see `FIGURE_FORMATS`) and returns ``path``
as a `pathlib.Path`. Any other suffix raises `~synverify.errors.ParameterError` before anything is
drawn or written.

A *run* is a tuple ``(label, controller, solution)``: a legend label, the controller that
produced it (one of `CONTROLLER_COLORS`; the color is fixed per controller so figures can be
compared) and a `HybridSolution` (or `HybridArc`) whose state starts with the position
``p = x[:, :2]`` and ends with θ ``x[:, -1]``, as every navigation quadruple's does.

Jumps are drawn as in the HyEQ Toolbox: flows are lines broken at every jump, and the pre-jump
(open marker) and post-jump (filled marker) states of a jump are joined by a vertical connector.

Examples
--------
>>> import os, tempfile
>>> from synverify.simulation import HybridArc
>>> arc = HybridArc(t=[0.0, 1.0, 1.0, 2.0], j=[0, 0, 1, 1], x=[[0.0], [1.0], [0.0], [1.0]])
>>> out = plot_hybrid_arc(arc, 0, "s", os.path.join(tempfile.mkdtemp(), "arc.png"))
>>> out.read_bytes()[:8] == b"\\x89PNG\\r\\n\\x1a\\n"
True
"""

from __future__ import annotations

import math
import operator
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.ticker import MaxNLocator

from ..errors import ParameterError
from ..simulation.arcs import HybridArc, HybridSolution

__all__ = [
    "CONTROLLER_COLORS",
    "FIGURE_FORMATS",
    "FONTS",
    "draw_against_j",
    "draw_flows_and_jumps",
    "draw_hyeq",
    "hyeq_against_j",
    "hyeq_against_t",
    "plot_hybrid_arc",
    "plot_lyapunov",
]

CONTROLLER_COLORS = {
    "hybrid": "#1f77b4",        # blue
    "smooth": "#ff7f0e",        # orange
    "nonhybrid": "#9467bd",     # purple
    "backstepping": "#2ca02c",  # green
}
"""Fixed line color of each controller's runs."""

FIGURE_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
"""File suffix (lower case) → the matplotlib format written for it."""

# Backstepping is dashed: its arcs nearly coincide with the smooth controller's it is built on.
_BASE_LINESTYLE = {"hybrid": "-", "smooth": "-", "nonhybrid": "-", "backstepping": "--"}
_LINESTYLES = ("-", "--", "-.", ":")  # the next ones for a second, third, ... run of a controller
_DPI = 100


# ----------------------------------------------------------------------------------------------
# Validation
# ----------------------------------------------------------------------------------------------


def _arc_of(solution, name: str) -> HybridArc:
    if isinstance(solution, HybridSolution):
        return solution.arc
    if isinstance(solution, HybridArc):
        return solution
    raise TypeError(
        f"{name} must be a HybridSolution or a HybridArc, got {type(solution).__name__}; "
        "pass the result of simulate or solve_hybrid."
    )


def _checked_runs(runs, *, min_dim: int) -> list[tuple[str, str, HybridArc]]:
    """Runs as ``(label, controller, arc)``, each arc with at least ``min_dim`` coordinates."""
    if isinstance(runs, (str, bytes, dict)) or not hasattr(runs, "__iter__"):
        raise ValueError(f"runs must be a list of (label, controller, solution) tuples, got {type(runs).__name__}.")
    checked = []
    for i, run in enumerate(runs):
        if not isinstance(run, (tuple, list)) or len(run) != 3:
            raise ValueError(f"runs[{i}] must be a (label, controller, solution) tuple, got {run!r:.80}.")
        label, controller, solution = run
        if controller not in CONTROLLER_COLORS:
            raise ValueError(
                f"runs[{i}]: controller must be one of {sorted(CONTROLLER_COLORS)}, got {controller!r}."
            )
        arc = _arc_of(solution, f"runs[{i}] solution")
        if arc.x.shape[1] < min_dim:
            raise ValueError(
                f"runs[{i}]: the state must have at least {min_dim} coordinates "
                f"(position p first, θ last), got {arc.x.shape[1]}."
            )
        checked.append((str(label), controller, arc))
    if not checked:
        raise ValueError("runs must hold at least one (label, controller, solution) tuple, got none.")
    return checked


def _styles(runs):
    """(color, linestyle) per run: the controller's color, a new dash pattern per repeat."""
    seen: dict[str, int] = {}
    styles = []
    for _, controller, _ in runs:
        k = seen.get(controller, 0)
        seen[controller] = k + 1
        first = _LINESTYLES.index(_BASE_LINESTYLE[controller])
        styles.append((CONTROLLER_COLORS[controller], _LINESTYLES[(first + k) % len(_LINESTYLES)]))
    return styles


# ----------------------------------------------------------------------------------------------
# Drawing helpers
# ----------------------------------------------------------------------------------------------


def _figure(nrows: int, size, *, sharex=False):
    figure = Figure(figsize=size, layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots(nrows, 1, sharex=sharex, squeeze=False)[:, 0]
    return figure, axes


def _checked_path(path) -> tuple[Path, str]:
    """``path`` as a `Path` and the format its suffix names; ParameterError for any other suffix."""
    path = Path(path)
    fmt = FIGURE_FORMATS.get(path.suffix.lower())
    if fmt is None:
        allowed = ", ".join(FIGURE_FORMATS)
        raise ParameterError(str(path), f"a figure file must end in one of {allowed} (the suffix picks the "
                             f"format), not {path.suffix or 'no suffix'!r}")
    return path, fmt


_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None},
             "pdf": {"CreationDate": None, "Creator": None, "Producer": None}}
# zlib level 1: a third of the encoding time of the default 6, files a few per cent larger
_OPTIONS = {"png": {"pil_kwargs": {"compress_level": 1}}, "svg": {}, "pdf": {}}

FONTS = {"font.family": ["DejaVu Sans", "STIXGeneral"]}
"""Text fonts: DejaVu Sans, and STIX (shipped with matplotlib) for the script letters 𝒜, 𝒳 it
lacks — plain text, no mathtext to parse. Active where text artists are created."""


def _save(figure: Figure, target: tuple[Path, str]) -> Path:
    """Write the figure; reproducible bytes: no date or version in the metadata, SVG ids
    derived from a fixed salt instead of a random one."""
    import matplotlib

    path, fmt = target
    with matplotlib.rc_context({"svg.hashsalt": "synverify", **FONTS}):
        figure.savefig(path, format=fmt, dpi=_DPI, metadata=_METADATA[fmt], **_OPTIONS[fmt])
    return path


def _broken_at_jumps(arc: HybridArc, s: np.ndarray, y: np.ndarray):
    """``(s, y)`` with a NaN after every pre-jump sample, so one line shows every flow separately."""
    at = arc.jumps + 1
    return np.insert(s.astype(float), at, np.nan), np.insert(y.astype(float), at, np.nan)


def hyeq_against_t(arc: HybridArc, y, x=None):
    """The HyEQ picture of y along the arc against t (``plotFlows``), as arrays: (flows,
    jumps, pre, post), each an (xs, ys) pair — the flows broken at every jump (NaN), each jump
    a vertical connector from its pre-jump value to its post-jump value (NaN-separated), the
    pre-jump points (drawn open) and the post-jump points (filled). ``x`` replaces t by a
    monotone image of it (default t itself)."""
    y = np.asarray(y, dtype=float)
    x = arc.t if x is None else np.asarray(x, dtype=float)
    pre = arc.jumps
    return (_broken_at_jumps(arc, x, y), _connectors(x[pre], y[pre], x[pre + 1], y[pre + 1]),
            (x[pre], y[pre]), (x[pre + 1], y[pre + 1]))


def hyeq_against_j(arc: HybridArc, y, x=None):
    """The same against the jump counter j (HyEQ ``plotJumps``): each flow segment the vertical
    line its values make at its j, each jump a connector from ``(j, y⁻)`` to ``(j + 1, y⁺)``
    with, as against t, an open marker at the pre-jump value and a filled one at the post-jump
    value (the arc's first and last samples, no jump's, get none). ``x`` replaces j by an image
    of it."""
    y = np.asarray(y, dtype=float)
    x = arc.j if x is None else np.asarray(x, dtype=float)
    pre = arc.jumps
    return (_broken_at_jumps(arc, x, y), _connectors(x[pre], y[pre], x[pre + 1], y[pre + 1]),
            (x[pre], y[pre]), (x[pre + 1], y[pre + 1]))


def _connectors(x0, y0, x1, y1):
    nan = np.full(len(x0), np.nan)
    return np.column_stack([x0, x1, nan]).ravel(), np.column_stack([y0, y1, nan]).ravel()


def draw_hyeq(ax, parts, *, color, linestyle="-", label=None, connector="--", linewidth=None,
              markersize=5.0, zorder=2):
    """Draw :func:`hyeq_against_t` / :func:`hyeq_against_j` arrays: four artists whatever the
    number of jumps (or of arcs, their arrays joined with NaN between them)."""
    (flows, jumps, pre, post) = parts
    ax.plot(*flows, color=color, linestyle=linestyle, label=label, linewidth=linewidth, zorder=zorder)
    if jumps[0].size:
        ax.plot(*jumps, linestyle=connector, color=color, linewidth=1.0, zorder=zorder)
    if pre[0].size:
        ax.plot(*pre, "o", markerfacecolor="white", markeredgecolor=color, markersize=markersize,
                linestyle="none", zorder=zorder + 0.5)
    if post[0].size:
        ax.plot(*post, "o", color=color, markersize=markersize, linestyle="none", zorder=zorder + 0.5)


def draw_flows_and_jumps(ax, arc: HybridArc, y, *, color, linestyle="-", label=None,
                          connector=":", markersize=5.0):
    """y along the arc against t (:func:`hyeq_against_t`); a single sample is a marker."""
    draw_hyeq(ax, hyeq_against_t(arc, y), color=color, linestyle=linestyle, label=label,
              connector=connector, markersize=markersize)
    if arc.t.size == 1:
        ax.plot(arc.t, np.asarray(y, dtype=float), "o", color=color, markersize=markersize)


def draw_against_j(ax, arc: HybridArc, y, *, color, linestyle="-", label=None, linewidth=1.5,
                   markersize=5.0):
    """y along the arc against the jump counter j (:func:`hyeq_against_j`)."""
    draw_hyeq(ax, hyeq_against_j(arc, y), color=color, linestyle=linestyle, label=label,
              linewidth=linewidth, markersize=markersize)


def _jump_legend_handles(connector=":"):
    return [
        Line2D([], [], color="black", linestyle=connector, marker="o", markerfacecolor="white",
               markersize=5, label="jump: pre-jump (open) → post-jump (filled)"),
    ]


def _legend_below(figure: Figure, handles, ncols: int = 2) -> None:
    figure.legend(handles=handles, loc="outside lower center", ncols=ncols, fontsize=8, frameon=False)


def _any_jump(arcs) -> bool:
    return any(arc.jump_count for arc in arcs)


def _finite_or_none(values: np.ndarray):
    values = values[np.isfinite(values)]
    return values if values.size else None


def _time_axis(ax, arcs, log_time: bool) -> None:
    """Label the t axis in seconds; with ``log_time`` make it logarithmic beyond a linear part
    around 0 (symlog: t = 0 and a jump at t = 0 stay visible) reaching the power of ten at or
    below 10⁻⁴ of the longest arc's flow time."""
    label = "t (s)"
    horizon = max((float(np.nanmax(arc.t)) for arc in arcs if arc.t.size), default=0.0)
    if log_time and horizon > 0:
        threshold = 10.0 ** math.floor(math.log10(horizon * 1e-4))
        ax.set_xscale("symlog", linthresh=threshold, linscale=0.6)
        ax.set_xlim(-0.3 * threshold, 1.05 * horizon)  # no negative decades
        label += f", logarithmic beyond {threshold:g} s"
    ax.set_xlabel(label)


def _title_from(solution) -> str:
    if isinstance(solution, HybridSolution):
        return solution.message  # the human sentence, not the enum's name
    return ""


# ----------------------------------------------------------------------------------------------
# Figures
# ----------------------------------------------------------------------------------------------


def plot_lyapunov(runs, V_functions, path, *, log_time=False) -> Path:
    """The Lyapunov function V along each arc against t: non-increasing during flows
    (`eqn:dot_V`) and dropping at every jump (`eqn:V^+`).

    Flows are lines broken at the jumps; at each jump the pre-jump value (open marker) and the
    post-jump value (filled marker) are joined by a vertical dotted segment. The V axis is
    logarithmic when every finite value is positive.

    Parameters
    ----------
    runs : list of (str, str, HybridSolution)
        ``(label, controller, solution)``.
    V_functions : dict
        Controller → callable ``V(Z)`` taking the states ``Z`` of shape ``(N, dim)`` and returning
        ``(N,)`` values, e.g. ``{"hybrid": design.hybrid.compiled().V}``; every run's controller
        must have one.
    path : str or os.PathLike
        Destination file; its suffix picks the format (``.png``, ``.svg`` or ``.pdf``).
    log_time : bool
        A logarithmic t axis beyond a small linear part around 0 (see `_time_axis`).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterError
        If the suffix of ``path`` is not ``.png``, ``.svg`` or ``.pdf`` (checked first).
    ValueError
        If a run is malformed, ``V_functions`` lacks a run's controller, or a V returns an array
        of the wrong shape.
    TypeError
        If a solution is not an arc, ``V_functions`` is not a dict or one of its values is not
        callable.
    """
    target = _checked_path(path)
    runs = _checked_runs(runs, min_dim=1)
    if not isinstance(V_functions, dict):
        raise TypeError(f"V_functions must be a dict controller -> V(Z), got {type(V_functions).__name__}.")
    values = []
    for i, (_, controller, arc) in enumerate(runs):
        if controller not in V_functions:
            raise ValueError(
                f"V_functions has no entry for runs[{i}]'s controller {controller!r}; "
                f"it has {sorted(V_functions)}."
            )
        V = V_functions[controller]
        if not callable(V):
            raise TypeError(f"V_functions[{controller!r}] must be callable Z (N, dim) -> (N,), got {V!r:.80}.")
        v = np.asarray(V(arc.x), dtype=float)
        if v.shape != arc.t.shape:
            raise ValueError(
                f"V_functions[{controller!r}] returned shape {v.shape} for runs[{i}]'s {arc.x.shape} "
                f"states; it must return one value per state, shape {arc.t.shape}."
            )
        values.append(v)

    figure, (ax,) = _figure(1, (8.0, 4.8))
    for (label, _, arc), v, (color, linestyle) in zip(runs, values, _styles(runs)):
        draw_flows_and_jumps(ax, arc, v, color=color, linestyle=linestyle, label=label)
    finite = _finite_or_none(np.concatenate(values))
    if finite is not None and np.all(finite > 0):
        ax.set_yscale("log")
    _time_axis(ax, [arc for _, _, arc in runs], log_time)
    ax.set_ylabel("V")
    ax.set_title("Lyapunov function along each arc")
    ax.grid(True, which="major", alpha=0.3)
    ax.grid(True, which="minor", alpha=0.1)
    handles, _ = ax.get_legend_handles_labels()
    if _any_jump(arc for _, _, arc in runs):
        handles += _jump_legend_handles()
    _legend_below(figure, handles)
    return _save(figure, target)


def plot_hybrid_arc(solution, index, name, path, *, unit="", log_time=False) -> Path:
    """One state coordinate along a hybrid arc, HyEQ-style: against t and against j.

    Top, against t (HyEQ ``plotFlows``): the flows, one line per segment of constant j, and
    every jump as a dashed vertical connector from the pre-jump value (open marker) to the
    post-jump value (filled marker). Bottom, against j (HyEQ ``plotJumps``): each segment is
    the vertical line its samples make at its j, with a point at its start and at its end, and
    each jump a dashed connector from ``(j, x⁻)`` to ``(j + 1, x⁺)``.

    Parameters
    ----------
    solution : HybridSolution or HybridArc
        The arc.
    index : int
        The state coordinate to plot, ``-n <= index < n`` (negative counts from the end, so
        ``-1`` is θ for a navigation quadruple).
    name : str
        Its name, for the axis labels (e.g. ``"θ"``).
    path : str or os.PathLike
        Destination file; its suffix picks the format (``.png``, ``.svg`` or ``.pdf``).
    unit : str
        Its unit for the axis labels (e.g. ``"rad"``), or empty.
    log_time : bool
        A logarithmic t axis beyond a small linear part around 0 (see `_time_axis`).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    ParameterError
        If the suffix of ``path`` is not ``.png``, ``.svg`` or ``.pdf`` (checked first).
    ValueError
        If ``index`` is out of range.
    TypeError
        If ``index`` is not an integer, or ``solution`` is not an arc.
    """
    target = _checked_path(path)
    arc = _arc_of(solution, "solution")
    n = arc.x.shape[1]
    if isinstance(index, bool):
        raise TypeError(f"index must be an integer coordinate index, got {index!r}.")
    try:
        index = operator.index(index)
    except TypeError as error:
        raise TypeError(f"index must be an integer coordinate index, got {index!r}.") from error
    if not -n <= index < n:
        raise ValueError(
            f"index {index} is out of range for a state with {n} coordinates; use 0..{n - 1} "
            f"(or -{n}..-1 from the end)."
        )
    name = str(name)
    y = arc.x[:, index]
    color = CONTROLLER_COLORS["hybrid"]

    figure, (ax_t, ax_j) = _figure(2, (8.0, 6.5))
    label = f"{name} ({unit})" if unit else name
    draw_flows_and_jumps(ax_t, arc, y, color=color, connector="--", label="flow")
    _time_axis(ax_t, [arc], log_time)
    ax_t.set_ylabel(label)
    ax_t.set_title(f"{name} against flow time t")

    draw_against_j(ax_j, arc, y, color=color, linewidth=2.0)
    j_low, j_high = int(arc.j[0]), int(arc.j[-1])
    ax_j.set_xlim(j_low - 0.5, j_high + 0.5)
    ax_j.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax_j.set_xlabel("j")
    ax_j.set_ylabel(label)
    ax_j.set_title(f"{name} against jump counter j")

    for ax in (ax_t, ax_j):
        ax.grid(True, alpha=0.3)
    handles = [Line2D([], [], color=color, label="flow")]
    if arc.jump_count:
        handles += _jump_legend_handles("--")
    ax_t.legend(handles=handles, fontsize=8, loc="best")
    caption = _title_from(solution)
    if caption:
        figure.suptitle(caption if len(caption) <= 110 else caption[:107] + "…", fontsize=9)
    return _save(figure, target)
