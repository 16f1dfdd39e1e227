"""A quadruple's interval forms, compiled once and kept in ``q.cache``, and its region tests."""

from __future__ import annotations

from functools import cached_property

import sympy as sp

from ..model.quadruple import cached_expressions, gradient
from .forms import ARB, BranchGuard, IntervalForm, NotCompilable, reserved_symbol

__all__ = ["IntervalQuadruple", "interval_forms", "require_engine", "eigenvalue_floor", "MAX_DIMENSION"]


MAX_DIMENSION = 6
"""The engine pavings grow like 2^d boxes per halving of every coordinate, and its symbolic
steps (Hessians, the exterior's d·3^(d−1) regions) with the expressions: beyond six
coordinates it does not apply, and the checks say so; their analytic arguments and the search
remain. Ψ's Krawczyk paving, the largest, runs on Dask workers (:mod:`synverify.cluster`)."""

MAX_LIFTED_DIMENSION = 4
"""A construction of Prop. 1/2 (a quadruple with a ``base``) takes its verdicts from its base's
(:mod:`synverify.checks.lifted`): the engine's cross-check of it runs up to four coordinates
(the constructions on a planar base have five and seven, where it would double a verification's
time and decide no verdict)."""


def require_engine(q):
    """Raise NotCompilable when q has more coordinates than the engine paves
    (:data:`MAX_DIMENSION`, :data:`MAX_LIFTED_DIMENSION` for a construction); the
    branch-and-bound entry points call this; single enclosures work in any dimension."""
    limit = MAX_DIMENSION if q.base is None else MAX_LIFTED_DIMENSION
    if len(q.coordinates) > limit:
        raise NotCompilable(f"{len(q.coordinates)} coordinates: the interval engine's pavings handle "
                            f"at most {limit}")


def eigenvalue_floor(hessian, box, d):
    """(ℓ, D) with H ⪰ ℓ·D⁻² for every symmetric matrix H in the interval matrix ``hessian`` (a
    form of d² entries, row by row) over ``box``, D = diag(1/√m_ii) from the midpoint matrix m
    (1 where m_ii ≤ 0): λ_min of the scaled midpoint D·m·D (less a rounding allowance) minus
    ‖D·R·D‖_F of the radius matrix R (Weyl). The scaling makes the bound relative, so one
    stiff direction does not hide the others. ℓ = −inf if an entry is not finite."""
    import numpy as np

    lower, upper = (np.array(b, float).reshape(d, d) for b in hessian.bounds(box))
    if not (np.all(np.isfinite(lower)) and np.all(np.isfinite(upper))):
        return -np.inf, np.ones(d)
    mid, radius = (lower + upper) / 2, (upper - lower) / 2
    mid = (mid + mid.T) / 2
    diagonal = np.diag(mid)
    D = np.where(diagonal > 0, 1 / np.sqrt(np.where(diagonal > 0, diagonal, 1)), 1.0)
    mid, radius = D[:, None] * mid * D[None, :], D[:, None] * radius * D[None, :]
    smallest = np.linalg.eigvalsh(mid)[0] - 1e-12 * (1 + np.abs(mid).max())
    return float(smallest - np.linalg.norm(radius)), D


def interval_forms(q, evaluator=ARB) -> "IntervalQuadruple":
    """The :class:`IntervalQuadruple` of q for ``evaluator`` (compiled on first use, cached)."""
    key = ("interval", evaluator.name)
    if key not in q.cache:
        q.cache[key] = IntervalQuadruple(q, evaluator)
    return q.cache[key]


def critical_flow(q) -> sp.Matrix:
    """F = (f + gκ, ϖ) with its x-part multiplied by a matrix P(x) invertible at every point,
    when that leaves it simpler: the same zeros as F, each unique in a box where the other's is
    (Ψ's zero system before its rows are recombined). P exists when g is square, polynomial in
    the coordinates (x and θ: no coefficient that is undefined somewhere), not constant, with a
    constant determinant ≠ 0 (exact, in sympy; so g and g⁻¹ are defined everywhere and P·F
    exactly where F is; a constant g is the recombination's work,
    :mod:`~synverify.proof.recombine`): g⁻¹ leaves g⁻¹f + κ, and (g gᵀ)⁻¹ leaves g⁻ᵀ(g⁻¹f + κ) —
    −∇ₓV for the usual κ = −gᵀ∇ₓV, where g·gᵀ's products would widen every enclosure of F. The
    candidate with the fewest operations expanded is kept, F itself on a tie; F on a manifold
    (its system has multipliers). Cached in ``q.cache`` and in the persistent cache."""
    if "critical_flow" not in q.cache:
        F = sp.Matrix(q.closed_loop)
        g = None if q.manifold else sp.Matrix(q.g)
        coordinates = set(q.coordinates)
        if g is not None and g.shape == (q.n, q.n) and g.free_symbols and g.free_symbols <= coordinates \
                and all(e.is_polynomial(*q.coordinates) for e in g) \
                and (det := sp.expand(g.det())).is_Number and det != 0:
            F = cached_expressions("critical flow", (F, g, sp.Matrix(q.f), sp.Matrix(q.kappa)),
                                   lambda: _peeled(F, g, det, sp.Matrix(q.f), sp.Matrix(q.kappa)),
                                   sources=(__file__,))
        q.cache["critical_flow"] = F
    return q.cache["critical_flow"]


def _peeled(F, g, det, f, kappa):
    """:func:`critical_flow`'s choice among F, (g⁻¹f + κ, ϖ) and (g⁻ᵀ(g⁻¹f + κ), ϖ)."""
    n = g.shape[0]
    inverse = (g.adjugate() / det).applyfunc(sp.expand)
    own = (inverse * f).applyfunc(sp.expand) + kappa
    candidates = [F[:n, :], own, (inverse.T * own).applyfunc(sp.expand)]
    size = lambda rows: sum(sp.count_ops(sp.expand(e)) for e in rows)
    best = min(range(3), key=lambda k: (size(candidates[k]), k))
    return candidates[best].col_join(F[n:, :])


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
    def multipliers(self):
        """Symbols λ_j, one per equality constraint (the Lagrange-augmented zero system)."""
        return tuple(reserved_symbol(f"lambda{j}") for j in range(len(self.q.manifold)))

    @cached_property
    def critical_expressions(self):
        """(G, 𝒟G, variables) as sympy lists: the zeros of G are the critical points — G is F
        itself, or on a manifold {e = 0} the square system (f + gκ + ∇eᵀλ, ϖ, e) in (x, θ, λ)
        (F tangent to the manifold makes λ = 0 at every zero with F = 0). Parameters are their
        exact decimals and G and 𝒟G are regrouped (:func:`~synverify.proof.factored.regroup`):
        the same functions, enclosed more tightly."""
        from . import factored
        from .factored import exact_parameters, regroup

        if self.evaluator is not ARB:   # sympy expressions: one evaluator computes them for all
            return interval_forms(self.q).critical_expressions
        q = self.q
        G, variables = critical_flow(q), tuple(q.coordinates)
        if q.manifold:
            lam = sp.Matrix(self.multipliers)
            E = sp.Matrix(list(q.manifold))
            x_part = G[: q.n, :] + E.jacobian(sp.Matrix(q.x)).T * lam
            G = x_part.col_join(G[q.n:, :]).col_join(E)
            variables += tuple(self.multipliers)
        values = exact_parameters(q.parameters)

        def regrouped():
            exact = sp.Matrix([regroup(e.xreplace(values), variables) for e in G])
            return tuple(exact), tuple(regroup(e, variables) for e in exact.jacobian(sp.Matrix(variables)))

        G, jac = cached_expressions("critical expressions", (tuple(G), variables, tuple(values.items())),
                                    regrouped, sources=(__file__, factored.__file__))
        return list(G), list(jac), variables

    @cached_property
    def critical_system(self):
        """(G, 𝒟G, variables) of :attr:`critical_expressions` as interval forms."""
        G, jac, variables = self.critical_expressions
        form = lambda exprs: IntervalForm(exprs, variables, {}, self.evaluator)
        return form(G), form(jac), variables

    @cached_property
    def critical_guard(self) -> BranchGuard:
        """Where the critical system is continuous and piecewise C¹ (the premise of Krawczyk
        and the centred form, the mean value inclusion): no switching function of a term it may
        jump across can vanish (:func:`~synverify.proof.factored.jumps`; a Piecewise proved
        continuous, as a smoothstep weight or a barrier that vanishes at its threshold, is
        not one) — of F, and on a manifold of e and of ∇e, which G holds too."""
        from .factored import exact_parameters, jumps

        q, variables = self.q, self.critical_system[2]
        values = exact_parameters(q.parameters)
        gradient_e = list(sp.Matrix(list(q.manifold)).jacobian(sp.Matrix(q.x))) if q.manifold else []
        exprs = [sp.sympify(e).xreplace(values) for e in (*q.closed_loop, *q.manifold, *gradient_e)]
        return BranchGuard(jumps(exprs, variables), variables, {}, self.evaluator)

    def positive_definite_on(self, lo, hi, hessian) -> bool:
        """True if every symmetric matrix in the interval matrix ``hessian`` (a form of d²
        entries, row by row) on [lo, hi] is positive definite (see :func:`eigenvalue_floor`)."""
        return eigenvalue_floor(hessian, self.evaluator.box(lo, hi), len(self.q.coordinates))[0] > 0

    @cached_property
    def constraints(self):
        """h_i (≥ 0 on 𝒳) and e_j (= 0 on 𝒳) in one form."""
        return self.form(list(self.q.domain) + list(self.q.manifold))

    def mu(self, lo, hi):
        """An enclosure of μ_{V,Θ} = V(x, θ) − min_θ̄ V(x, θ̄) (`eqn:mu_V`) on the box [lo, hi]."""
        q, ev = self.q, self.evaluator
        here = self.V(ev.box(lo, hi))[0]
        others = []
        for theta in q.Theta:
            a, b = lo.copy(), hi.copy()
            a[q.n:], b[q.n:] = theta, theta
            others.append(self.V(ev.box(a, b))[0])
        return here - ev.functions["min"](*others)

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
        if self.evaluator.batch:
            return self._where_batch(box)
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

    def _where_batch(self, box):
        """:meth:`where` of each box of a batch (an array of ``in``/``out``/``partial``)."""
        import numpy as np

        from .batch import bounds

        q, k = self.q, len(self.q.domain)
        lo, hi = bounds(self.constraints(box), len(np.atleast_1d(box[0].lo)))
        out = np.any(hi[:, :k] < 0, axis=1) | np.any((lo[:, k:] > 0) | (hi[:, k:] < 0), axis=1)
        partial = bool(q.manifold) | ~np.all(lo[:, :k] >= 0, axis=1)   # NaN (undefined): partial
        return np.where(out, "out", np.where(partial, "partial", "in"))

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
