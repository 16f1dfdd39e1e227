"""The driver that every check uses: sampling, then every applicable backend, then re-evaluation."""

from __future__ import annotations

import dataclasses

import numpy as np

from ..model.domain import box_scale
from .backends import Problem, applicable
from .sampling import FAR, domain_points, radial_points

__all__ = ["WorstCase", "worst_case", "box_scale", "describe_box"]


def describe_box(q) -> str:
    lo, hi = q.search_box
    return "box " + " × ".join(f"{name}∈[{a:.4g}, {b:.4g}]" for name, a, b in zip(q.coordinates, lo, hi))


@dataclasses.dataclass(frozen=True)
class WorstCase:
    """The smallest margin found, where, the effort spent and the region covered (points are
    in 𝒳, values finite).

    ``non_finite`` is a point of 𝒳 where the margin was NaN/±∞ (None if there was none): the
    condition is not defined there, so no check may call such a search a pass. ``uncovered``
    says what part of the claimed region the search did not reach (None: it reached all).
    """

    point: np.ndarray | None
    value: float
    effort: dict
    region: str = ""
    non_finite: np.ndarray | None = None
    uncovered: str | None = None


def worst_case(margin, cq, budget, seed, label, *, extra=None, radial=True, fixed=None, box=None,
               keep=None):
    """Minimize ``margin(Z) -> (N,)`` over 𝒳 × ℝʳ with every backend; NaN points are discarded.

    Parameters
    ----------
    margin : callable
        Vectorized; the condition holds where it is ≥ 0.
    extra : array, optional
        More candidate points (e.g. near 𝒜, on ∂𝒳).
    radial : bool
        Also sample beyond the box, out to ``FAR`` × its scale (see :func:`radial_points`).
    fixed : bool mask, optional
        Coordinates the local optimizer must not move.
    keep : callable, optional
        ``keep(Z) -> bool mask``: the claimed region within 𝒳 (e.g. outside a ball around 𝒜);
        points outside it are neither searched nor counted.
    """
    q = cq.q
    scale = box_scale(q)
    Z = domain_points(cq, budget.samples, seed, box=box)
    region = describe_box(q) if box is None else "given box"
    if radial:
        Z = np.vstack([Z, radial_points(cq, budget.radial, seed + 1, scale, FAR * scale)])
        region += f", plus {budget.radial} radial points out to radius {FAR * scale:.3g}"
    if extra is not None and len(extra):
        extra = cq.project(extra)
        Z = np.vstack([Z, extra[cq.in_domain(extra)]])
    if keep is not None:
        Z = Z[keep(Z)]
    values = margin(Z)
    finite = np.isfinite(values)
    non_finite = Z[~finite][0] if (~finite).any() else None
    Z, values = Z[finite], values[finite]
    effort = {"samples": int(finite.sum()), "non_finite_in_domain": int((~finite).sum())}
    uncovered = None if radial else "nothing outside the box was searched"
    if not len(Z):
        return WorstCase(None, np.nan, effort, region, non_finite, uncovered)
    order = np.argsort(values)[: budget.starts]
    problem = Problem(margin, cq, budget, seed, label, fixed=fixed, box=box, keep=keep)
    candidates = [Z[order[:1]]]
    for backend in applicable(q):
        points, used = backend.run(problem, Z[order])
        candidates.append(points)
        effort.update(used)
    effort["backends"] = ["quasi-random sampling"] + [b.name for b in applicable(q)]
    candidates = np.vstack(candidates)
    ok = cq.in_domain(candidates) & (True if keep is None else keep(candidates))
    again = np.where(ok, margin(candidates), np.inf)
    again[~np.isfinite(again)] = np.inf
    best = int(np.argmin(again))
    return WorstCase(candidates[best], float(again[best]), effort, region, non_finite, uncovered)
