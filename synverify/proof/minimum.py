"""C2 around 𝒜: each point a of 𝒜 a strict local minimum of V, by exact stationarity and an
interval Hessian; and the points so near 𝒜 that V underflows, never a witness of V ≤ 0."""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..model.domain import box_scale
from ..model.identity import zero_at
from .engine import interval_forms
from .forms import ARB

__all__ = ["lagrangian", "stationary_lagrangian", "manifold_lagrangian", "hessian_form", "local_minimum_box",
           "near_desired_of"]


def _multipliers(q, a):
    """Exact λ with ∇V(a) = Σ λ_j ∇e_j(a) (least squares, then rationals): on the manifold
    V = L := V − Σ λ_j e_j, and a is a critical point of L. Empty without a manifold."""
    if not q.manifold:
        return []
    cq = q.compiled()
    grad = cq.grad_V(a[None])[0, : q.n]
    normals = cq.grad_e(a[None])[0]                       # (k, n)
    lam, *_ = np.linalg.lstsq(normals.T, grad, rcond=None)
    return [sp.nsimplify(float(v), rational=True, tolerance=1e-12) for v in lam]


def lagrangian(q, lam):
    """V − Σλ_j e_j for the exact multipliers λ (rationals): V itself on the manifold."""
    return sp.sympify(q.V) - sum((l * e for l, e in zip(lam, q.manifold)), sp.Integer(0))


def stationary_lagrangian(q, a):
    """L = V − Σλ_j e_j (λ = 0 without a manifold; L = V on it) with L(a) = 0 and ∇L(a) = 0
    exactly (sympy, rational values), or None."""
    L = lagrangian(q, _multipliers(q, a))
    grad = [sp.diff(L, c) for c in q.coordinates]
    if not (zero_at(L, q, a) and all(zero_at(g, q, a) for g in grad)):
        return None
    return L


def manifold_lagrangian(q):
    """(L, λ): one exact λ ≠ 0 for which L = V − Σλ_j e_j is stationary at every point of 𝒜,
    so that V > 0 on 𝒳 ∖ 𝒜 may be proved as L > 0 (L = V wherever e = 0) on boxes that also
    reach off the manifold, where V itself may be negative; None without a manifold or where
    the points of 𝒜 ask for different multipliers."""
    if not q.manifold:
        return None
    desired = q.compiled().desired
    found = {tuple(_multipliers(q, a)) for a in desired}
    if len(found) != 1:
        return None
    lam = list(found.pop())
    if not any(lam) or any(stationary_lagrangian(q, a) is None for a in desired):
        return None
    return lagrangian(q, lam), lam


def hessian_form(q, L, evaluator=ARB):
    """L's Hessian as an interval form of ``evaluator`` (d² entries, row by row)."""
    return interval_forms(q, evaluator).form(list(sp.hessian(L, sp.Matrix(q.coordinates))))


def local_minimum_box(q, a, scale):
    """A box around the point a of 𝒜 on which V > 0 except at a (on the manifold, if any), or
    None: L of :func:`stationary_lagrangian` and its interval Hessian positive definite on the
    box, so L(z) = ½(z − a)ᵀH(ξ)(z − a) > 0 there (Taylor)."""
    L = stationary_lagrangian(q, a)
    if L is None:
        return None
    iq = interval_forms(q)
    hessian = hessian_form(q, L)
    radius = 0.1 * scale
    for _ in range(24):
        if iq.positive_definite_on(a - radius, a + radius, hessian):
            return a - radius, a + radius
        radius /= 2
    return None


def near_desired_of(q):
    """Points within 10⁻⁷ × the box scale of 𝒜, where V underflows: never a witness of V ≤ 0."""
    cq, scale = q.compiled(), box_scale(q)
    return lambda Z: cq.distance_to_desired(Z) < 1e-7 * scale
