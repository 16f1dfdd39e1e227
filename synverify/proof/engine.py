"""A quadruple's interval forms, compiled once and kept in ``q.cache``, and its region tests."""

from __future__ import annotations

from functools import cached_property

import sympy as sp

from ..model.quadruple import gradient
from .forms import ARB, IntervalForm

__all__ = ["IntervalQuadruple", "interval_forms"]


def interval_forms(q, evaluator=ARB) -> "IntervalQuadruple":
    """The :class:`IntervalQuadruple` of q for ``evaluator`` (compiled on first use, cached)."""
    key = ("interval", evaluator.name)
    if key not in q.cache:
        q.cache[key] = IntervalQuadruple(q, evaluator)
    return q.cache[key]


class IntervalQuadruple:
    """Interval forms of V, V̇, F, 𝒟F, the constraints and the normal speeds of q."""

    def __init__(self, q, evaluator=ARB):
        self.q = q
        self.evaluator = evaluator

    def form(self, exprs) -> IntervalForm:
        return IntervalForm(list(exprs), self.q.coordinates, self.q.parameters, self.evaluator)

    @cached_property
    def V(self):
        return self.form([self.q.V])

    @cached_property
    def V_dot(self):
        return self.form([self.q.V_dot])

    @cached_property
    def minus_V_dot(self):
        return self.form([-self.q.V_dot])

    @cached_property
    def F(self):
        return self.form(list(self.q.closed_loop))

    @cached_property
    def jac_F(self):
        F = self.q.closed_loop
        return self.form(list(F.jacobian(sp.Matrix(self.q.coordinates))))

    @cached_property
    def constraints(self):
        """h_i (≥ 0 on 𝒳) and e_j (= 0 on 𝒳) in one form."""
        return self.form(list(self.q.domain) + list(self.q.manifold))

    def normal_speed(self, index):
        """⟨∇h_i, f + gκ⟩ for domain constraint i (≥ 0 on ∂𝒳 is the tangent-cone condition)."""
        key = f"normal_speed_{index}"
        if key not in self.__dict__:
            q = self.q
            grad = gradient(q.domain[index], q.x)
            self.__dict__[key] = self.form([(grad.T * (q.f + q.g * q.kappa))[0, 0]])
        return self.__dict__[key]

    def where(self, box) -> str:
        """Whether the box (intervals over (x, θ)) lies in 𝒳: ``in``, ``out`` or ``partial``."""
        q = self.q
        if not q.domain and not q.manifold:
            return "in"
        values = self.constraints(box)
        lower, upper = self.evaluator.lower, self.evaluator.upper
        k = len(q.domain)
        state = "in"
        for v in values[:k]:
            lo, hi = lower(v), upper(v)
            if hi < 0:
                return "out"
            if not lo >= 0:  # NaN (undefined) counts as partial
                state = "partial"
        for v in values[k:]:
            lo, hi = lower(v), upper(v)
            if lo > 0 or hi < 0:
                return "out"
            state = "partial"
        return state

    def on_boundary(self, index):
        """``where`` for the component {h_i = 0} ∩ 𝒳 of ∂𝒳."""
        def where(box):
            values = self.constraints(box)
            lower, upper = self.evaluator.lower, self.evaluator.upper
            v = values[index]
            if lower(v) > 0 or upper(v) < 0:
                return "out"
            region = self.where(box)
            return "out" if region == "out" else "partial"
        return where
