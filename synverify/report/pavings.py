"""The interval engine's boxes (`synverify.proof.paving`): proved, refuted and undecided, as the
checks record them (:func:`~synverify.checks.paving.drawn_boxes`: the largest boxes of each
kind, projected onto the first two coordinates, so boxes at different values of the other
coordinates overlap in the picture)."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.patches import Patch

from .plots import bottom_legend, coordinate, draw_scene, plain_figure, scene_handles

__all__ = ["KINDS", "paving_records", "figure_pavings"]

KINDS = {"proved": "#2ca02c", "undecided": "#ffbf00", "refuted": "#d62728"}
"""Fill color of each kind of box (drawn in this order: refuted on top)."""

_MAX_PANELS = 4


def paving_records(data) -> list:
    """[(quadruple, condition, paving summary)] for every paving a check recorded boxes of, in
    the certificate's order (T: one per component of ∂𝒳)."""
    found = []

    def walk(name, condition, value):
        if isinstance(value, dict):
            if "drawn" in value and "boxes" in value:
                found.append((name, condition, value))
            for item in value.values():
                walk(name, condition, item)
        elif isinstance(value, list):
            for item in value:
                walk(name, condition, item)

    for name, q in data["quadruples"].items():
        for condition, result in q["conditions"].items():
            walk(name, condition, result)
    return found


def _boxes(ax, record):
    for kind, color in KINDS.items():
        boxes = np.asarray(record[kind], float).reshape(-1, 4)
        if not len(boxes):
            continue
        a, b, c, d = boxes.T
        corners = np.stack([np.column_stack(pair) for pair in ((a, b), (c, b), (c, d), (a, d))], axis=1)
        ax.add_collection(PolyCollection(corners, facecolors=color, edgecolors="0.2", linewidths=0.2,
                                         alpha=0.55, rasterized=True, zorder=1.5))  # under 𝒳's lines and Ψ


def figure_pavings(ctx):
    """One panel per recorded paving (at most four): its boxes over the plane of the quadruple,
    with the instance's scene; None when no check ran the engine with boxes to draw."""
    records = paving_records(ctx.data)[:_MAX_PANELS]
    if not records:
        return None
    ncols = min(len(records), 2)
    nrows = -(-len(records) // ncols)
    height = 5.0 * nrows + 1.8
    figure, _ = plain_figure((5.4 * ncols + 0.4, height))
    axes = figure.subplots(nrows, ncols, squeeze=False).ravel()
    figure.subplots_adjust(left=0.1, right=0.97, top=1 - 0.9 / height, bottom=1.8 / height,
                           wspace=0.3, hspace=0.5)
    for ax, (name, condition, summary) in zip(axes, records):
        record, plane = summary["drawn"], ctx.plane(name)
        draw_scene(ax, ctx, plane, ctx.points(name))
        _boxes(ax, record)
        ax.set_xlim(plane.lo[0], plane.hi[0])
        ax.set_ylim(plane.lo[1], plane.hi[1])
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel(coordinate(record["axes"][0]))
        ax.set_ylabel(coordinate(record["axes"][1]))
        counts = ", ".join(f"{summary['boxes'][kind]} {kind}" for kind in KINDS)
        left = sum(record["left_off"].values())
        ax.set_title(f"{name} {condition}: {summary['status']}\n{counts}"
                     + (f" ({left} smallest not drawn)" if left else ""), fontsize=9, y=1.0)
    for ax in axes[len(records):]:
        ax.set_visible(False)
    figure.suptitle("Interval engine boxes, projected onto the plane", fontsize=10)
    name = records[0][0]
    bottom_legend(figure, scene_handles(ctx, ctx.plane(name), ctx.points(name))
                  + [Patch(facecolor=color, alpha=0.55, edgecolor="0.2", label=f"{kind} box")
                     for kind, color in KINDS.items()])
    return figure
