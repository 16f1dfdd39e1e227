"""Search backends, each declaring what it handles, as cvxpy's solvers declare their cones.

A backend states the expression classes it can search (:data:`EXPRESSION_CLASSES`), whether
what it returns is sound (a proof rather than evidence), and a ``run(problem, starts)`` that
returns candidate points with the effort spent. :func:`~synverify.search.worst.worst_case`
samples first and hands the best samples to every backend that :func:`applicable` returns
for the quadruple, so adding a backend (intervals, SOS) touches no check.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np
import sympy as sp

from .hypothesis_search import hypothesis_minimum
from .optimize import refine_minimum

__all__ = ["EXPRESSION_CLASSES", "Backend", "Problem", "BACKENDS", "expression_class", "applicable"]

EXPRESSION_CLASSES = ("polynomial", "analytic", "piecewise")
"""polynomial in the coordinates; analytic (smooth elementary functions); piecewise (Piecewise,
Abs, Min, Max: non-smooth)."""


@dataclasses.dataclass(frozen=True)
class Problem:
    """One minimization: ``margin(Z) -> (N,)`` over 𝒳 (and ``keep``), with its settings."""

    margin: Callable
    cq: object
    budget: object
    seed: int
    label: str
    fixed: object = None
    box: object = None
    keep: Callable | None = None


@dataclasses.dataclass(frozen=True)
class Backend:
    """A search method: its name, the expression classes it handles, whether it is sound."""

    name: str
    handles: frozenset
    sound: bool
    run: Callable  # run(problem, starts) -> (points (K, d), effort dict)


def _local(problem, starts):
    z, _, evaluations = refine_minimum(problem.margin, starts, problem.cq, fixed=problem.fixed,
                                       keep=problem.keep)
    return np.atleast_2d(z), {"optimizer_starts": len(starts), "optimizer_evaluations": evaluations}


def _hypothesis(problem, starts):
    z, _, examples = hypothesis_minimum(problem.margin, problem.cq, problem.budget.examples,
                                        problem.seed, problem.label, box=problem.box, keep=problem.keep)
    points = np.zeros((0, starts.shape[1])) if z is None else np.atleast_2d(z)
    return points, {"hypothesis_examples": examples}


ALL = frozenset(EXPRESSION_CLASSES)
BACKENDS = (
    Backend("compass search + Nelder–Mead (scipy)", ALL, False, _local),
    Backend("hypothesis target()", ALL, False, _hypothesis),
)


def expression_class(q) -> str:
    """The class of q's V and closed-loop flow (cached on the quadruple)."""
    if "expression_class" not in q.cache:
        exprs = [sp.sympify(q.V)] + list(q.closed_loop)
        if any(e.has(sp.Piecewise, sp.Abs, sp.Min, sp.Max) for e in exprs):
            kind = "piecewise"
        elif all(e.subs(q.parameters).is_polynomial(*q.coordinates) for e in exprs):
            kind = "polynomial"
        else:
            kind = "analytic"
        q.cache["expression_class"] = kind
    return q.cache["expression_class"]


def applicable(q) -> list:
    """The backends of :data:`BACKENDS` that handle q's expression class, in order."""
    kind = expression_class(q)
    return [b for b in BACKENDS if kind in b.handles]
