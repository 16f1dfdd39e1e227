"""What the definition of 𝒳 = {h ≥ 0} tells about the region a check must cover.

Searches sample the box and go far out along rays; when 𝒳's x-part is bounded, going far is
only needed in the coordinates that 𝒳 leaves free (θ, and η, u of the constructions).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

__all__ = ["bounded_x_box", "unbounded_mask", "free_dependence", "short_of_a_period", "domain_axes", "box_scale"]


def _ellipsoid_box(h, x):
    """A box containing {h ≥ 0} when h is a quadratic with negative definite Hessian (else None).

    h = c + bᵀx + ½xᵀHx with H ≺ 0 has its maximum h* at x₀ = −H⁻¹b, and {h ≥ 0} is the
    ellipsoid (x − x₀)ᵀ(−H)(x − x₀) ≤ 2h*, whose half-widths are √(2h*·[(−H)⁻¹]_ii).
    """
    try:
        poly = sp.Poly(h, *x)
    except sp.PolynomialError:
        return None
    if poly.total_degree() != 2 or any(not c.is_number for c in poly.coeffs()):
        return None
    H = np.array(sp.hessian(h, x), dtype=float)
    b = np.array([float(sp.diff(h, v).subs({s: 0 for s in x})) for v in x])
    if np.linalg.eigvalsh(H).max() >= 0:
        return None
    x0 = -np.linalg.solve(H, b)
    top = float(h.subs(dict(zip(x, x0))))
    if top < 0:
        return np.zeros((2, len(x)))  # empty set: any box contains it
    half = np.sqrt(2 * top * np.diag(np.linalg.inv(-H))) * (1 + 1e-9) + 1e-12
    return np.array([x0 - half, x0 + half])


def bounded_x_box(q):
    """A box (2, n) containing the x-part of 𝒳, or None if no constraint shows it bounded.

    Only constraints with parameter values bound are examined (symbols → q.parameters); an
    equality e = 0 bounds x when {e ≥ 0} or {−e ≥ 0} does. Computed once per quadruple (kept
    in ``q.cache``; each call gets its own copy).
    """
    if "bounded_x_box" not in q.cache:
        q.cache["bounded_x_box"] = _bounded_x_box(q)
    box = q.cache["bounded_x_box"]
    return None if box is None else box.copy()


def _bounded_x_box(q):
    constraints = list(q.domain) + [s * e for e in q.manifold for s in (1, -1)]
    boxes = [_ellipsoid_box(sp.sympify(h).subs(q.parameters), q.x) for h in constraints]
    boxes = [b for b in boxes if b is not None]
    if not boxes:
        return None
    return np.array([np.max([b[0] for b in boxes], axis=0), np.min([b[1] for b in boxes], axis=0)])


def unbounded_mask(q):
    """Coordinates of (x, θ) along which 𝒳 × ℝʳ is unbounded: all but the periodic ones, and
    but x when 𝒳's x-part is bounded."""
    mask = ~q.periodic_mask
    if bounded_x_box(q) is not None:
        mask[: q.n] = False
    return mask


DEPENDENCES = ("none", "periodic", "affine", "other")


def free_dependence(expr, free):
    """How ``expr`` depends on the symbols ``free``: ``none``, ``periodic`` (only through
    sin/cos of integer multiples of each, so one period 2π covers ℝ), ``affine`` (degree ≤ 1
    jointly), or ``other``. Cached by the expression's structure (a warm run skips the Poly and
    simplify work)."""
    from .compiled import cached_answer

    expr = sp.sympify(expr)
    return cached_answer("free_dependence", [expr, *free], lambda: _free_dependence(expr, free),
                         DEPENDENCES, sources=(__file__,))


def _free_dependence(expr, free):
    if not expr.free_symbols & set(free):
        return "none"
    trig = [a for a in expr.atoms(sp.sin, sp.cos) if a.args[0].free_symbols & set(free)]
    if trig and all(_integer_multiple(a.args[0], free) for a in trig):
        stripped = expr.xreplace({a: sp.Dummy() for a in trig})
        if not stripped.free_symbols & set(free):
            return "periodic"
    try:
        if sp.Poly(expr, *free).total_degree() <= 1:
            return "affine"
    except sp.PolynomialError:
        pass
    return "other"


def _integer_multiple(arg, free):
    """arg = k·s for one free symbol s and a non-zero integer k."""
    symbols = arg.free_symbols & set(free)
    if len(symbols) != 1 or arg.free_symbols - symbols:
        return False
    (s,) = symbols
    k = sp.simplify(arg / s)
    return k.is_Integer and k != 0


def short_of_a_period(q, index):
    """The coordinates that 𝒳 leaves free and the normal speed on component ``index`` of ∂𝒳
    depends on, along which the search box is narrower than one period 2π: a paving of the box
    covers all of ℝ along a periodically entering coordinate only when it spans a period."""
    from .quadruple import gradient

    speed = (gradient(q.domain[index], q.x).T * q.closed_loop[: q.n, :])[0, 0]
    lo, hi = q.search_box
    constrained = set().union(*(sp.sympify(h).free_symbols for h in q.domain))
    return [str(c) for k, c in enumerate(q.coordinates)
            if c in sp.sympify(speed).free_symbols and c not in constrained and hi[k] - lo[k] < 2 * np.pi]


def domain_axes(q, variables=None):
    """Which of ``variables`` (default q's coordinates) the constraints of 𝒳 depend on."""
    used = set().union(*(sp.sympify(e).free_symbols for e in (*q.domain, *q.manifold)))
    return np.array([v in used for v in (q.coordinates if variables is None else variables)])


def box_scale(q) -> float:
    """Half the diagonal of the search box: the length scale of "far away"."""
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    return float(np.linalg.norm(hi - lo) / 2)
