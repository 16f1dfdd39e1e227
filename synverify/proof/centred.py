"""The mean-value (centred) form of one smooth expression g: g(m) + ∇g(X)·(X − m) over a box X
whose midpoint is m. Where ∇g is small on X (next to a minimum) its width shrinks like the box's
square, while the natural enclosure, which takes every occurrence of a variable as independent,
keeps a width proportional to the box: it decides boxes the natural enclosure leaves open."""

from __future__ import annotations

import numpy as np
import sympy as sp

from .batch import bounds, interval
from .forms import IntervalForm, NotCompilable, switching_functions

__all__ = ["MeanValueForm", "centred_leaf_failure"]


class MeanValueForm:
    """``form(box) -> [enclosure of g]`` by the mean value theorem, in ``evaluator`` (a batch
    evaluator's box: one row per box). g must be one branch (no Piecewise, sign, Abs …): the
    theorem needs g differentiable on the whole box. NaN where g or ∇g is undefined on the box."""

    def __init__(self, expr, symbols, parameters, evaluator):
        if switching_functions([expr]) or sp.sympify(expr).has(sp.Abs, sp.Max, sp.Min):
            raise NotCompilable("the mean value form needs a differentiable expression")
        self.evaluator = evaluator
        self.value = IntervalForm([expr], symbols, parameters, evaluator)
        self.gradient = IntervalForm([expr], symbols, parameters, evaluator, gradient=True)

    def __call__(self, box):
        return [self._batch(box) if self.evaluator.batch else self._one(box)]

    def _one(self, box):
        ev = self.evaluator
        mid = [ev.lower(v) + 0.5 * (ev.upper(v) - ev.lower(v)) for v in box]
        centre = [ev.interval(m, m) for m in mid]
        value = self.value(centre)[0]
        for g, v, m in zip(self.gradient(box), box, centre):
            value = value + g * (v - m)
        return value

    def _batch(self, box):
        n = max(np.size(getattr(v, "lo", 0)) for v in box)   # rows (constants broadcast)
        lo, hi = bounds(box, n)
        mid = lo + 0.5 * (hi - lo)
        centre = [interval(mid[:, k], mid[:, k]) for k in range(mid.shape[1])]
        value = self.value(centre)[0]
        for g, v, m in zip(self.gradient(box), box, centre):
            value = value + g * (v - m)
        return value


def centred_leaf_failure(expr, q, evaluator):
    """``failure(lo, hi)``: why a leaf ``F`` of a paving for expr > 0 that the mean value form
    proved does not hold in ``evaluator`` ('' when it does), for ``synverify recheck``; every
    such leaf fails when expr has no mean value form (it cannot have been proved by one)."""
    try:
        form = MeanValueForm(expr, q.coordinates, q.parameters, evaluator)
    except NotCompilable as error:
        why = f"no second enclosure proves a leaf F here ({error})"
        return lambda lo, hi: why

    def failure(lo, hi):
        lower = evaluator.lower(form(evaluator.box(lo, hi))[0])
        return "" if lower > 0 else f"the mean value form's lower bound is {lower:.6g} ({evaluator.name})"
    return failure
