"""Symbolic identities (V̇ ≡ wᵀQw, κ ≡ ς + Υσ): shown ≡ 0, refuted at a point, or undecided.

A symbolic simplifier that fails to reach 0 proves nothing either way, so every identity
ends in one of three outcomes (:class:`Identity`):

- ``holds`` — the residual reduces to 0 by a sound rewriting (addition theorems, opaque
  atoms, the relations sin² + cos² = 1 and t^q = b for t = b^(1/q));
- ``fails`` — at a sampled point the two sides differ, evaluated in 40-digit arithmetic
  (mpmath) independently of the float code, by more than rounding could explain;
- ``unknown`` — neither: the sides agree at every sampled point, but no proof was found.

The outcome of :func:`reduces_to_zero` is a deterministic function of the expression: it is
kept in the persistent cache (:mod:`synverify.cache`); the sampled comparisons are not.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from .compiled import cached_answer, lambdify

__all__ = ["Identity", "check_identity", "reduces_to_zero", "as_written", "zero_at"]


def as_written(value) -> sp.Rational:
    """A float as the exact decimal it prints as (0.1 + 0.2 is 0.30000000000000004, not 3/10)."""
    return sp.Rational(repr(float(value)))


def zero_at(expr, q, point) -> bool:
    """expr = 0 exactly at the point, its coordinates and q's parameters read :func:`as_written`:
    the rationals evaluate as the tree is rebuilt (``xreplace``; ``subs`` takes 100× the time),
    what does not reduce goes to ``simplify``, and what stays unreduced is not shown (False)."""
    values = {s: as_written(v) for s, v in q.parameters.items()}
    values.update({c: as_written(v) for c, v in zip(q.coordinates, point)})
    at = sp.sympify(expr).xreplace(values)
    return bool(at == 0 or sp.simplify(at) == 0)


@dataclasses.dataclass(frozen=True)
class Identity:
    """Outcome of an identity check: ``status`` ∈ {holds, fails, unknown}, how it was reached,
    and for ``fails`` the witness point (coordinate name → value) and the relative residual."""

    status: str
    message: str
    witness: dict | None = None
    residual: float | None = None

    @property
    def holds(self) -> bool:
        return self.status == "holds"


def _opaque(expr):
    """Piecewise atoms → symbols; b^(p/q) → t^p with t standing for b^(1/q), one t per (b, q).

    Returns (expression, relations t^q − b): sound for proving ≡ 0, since every value the
    original takes is a value of the rewritten one with the relations satisfied.
    """
    expr = expr.xreplace({a: sp.Dummy("pw") for a in expr.atoms(sp.Piecewise)})
    roots, replace = {}, {}
    for a in expr.atoms(sp.Pow):
        e = a.exp
        if e.is_Rational and not e.is_Integer:
            t = roots.setdefault((a.base, e.q), sp.Dummy("root"))
            replace[a] = t ** e.p
        elif not e.is_Integer and not e.is_number:
            replace[a] = sp.Dummy("pow")
    expr = expr.xreplace(replace)
    return expr, [t ** q - base for (base, q), t in roots.items() if not base.has(*roots.values())]


def reduces_to_zero(expr) -> bool:
    """Sound zero test: opaque atoms, then reduction modulo sin² + cos² = 1 and t^q = b.

    The answer is cached by the expression's structure (:func:`structure_digest`)."""
    answer = cached_answer("reduces_to_zero", [expr], lambda: "1" if _reduces_to_zero(expr) else "0",
                           ("0", "1"), sources=(__file__,))
    return answer == "1"


def _reduces_to_zero(expr) -> bool:
    expr, root_relations = _opaque(sp.expand_trig(sp.sympify(expr)))
    trig, trig_relations = {}, []
    for angle in {a.args[0] for a in expr.atoms(sp.sin, sp.cos)}:
        s, c = sp.Dummy("s"), sp.Dummy("c")
        trig[sp.sin(angle)], trig[sp.cos(angle)] = s, c
        trig_relations.append(s ** 2 + c ** 2 - 1)
    expr = sp.expand(expr.xreplace(trig))
    if expr == 0:
        return True
    numerator = sp.expand(sp.numer(sp.together(expr)))
    if numerator == 0:
        return True
    relations = [r.xreplace(trig) for r in root_relations] + trig_relations
    if not relations:
        return False
    # lex order with the root symbols first, then the trig ones: each relation's leading term
    # (t^q, s²) is a power of its own symbol, so the relations form a Gröbner basis (coprime
    # leading terms) and the remainder is zero iff the numerator lies in their ideal
    roots = [d for r in root_relations for d in r.atoms(sp.Dummy) if d.name == "root"]
    gens = list(dict.fromkeys(roots + list(trig.values())))
    gens += sorted(numerator.free_symbols - set(gens), key=str)
    try:
        _, remainder = sp.reduced(numerator, relations, *gens, order="lex")
    except (sp.PolynomialError, sp.CoercionFailed):
        return False
    return sp.expand(remainder) == 0


def _mp_values(exprs, q, Z, digits):
    """The expressions at the points, in ``digits``-digit mpmath arithmetic (None where undefined)."""
    import mpmath

    symbols = list(q.coordinates) + list(q.parameters)
    fn = lambdify(symbols, list(exprs), "mpmath", cse=False)
    params = [mpmath.mpf(repr(float(v))) for v in q.parameters.values()]
    out = []
    with mpmath.workdps(digits):
        for z in Z:
            try:
                out.append([mpmath.mpf(v) for v in fn(*(mpmath.mpf(repr(float(c))) for c in z), *params)])
            except (ValueError, ZeroDivisionError, TypeError, OverflowError):
                out.append(None)
    return out


def check_identity(q, label, lhs, rhs, points) -> Identity:
    """Is ``lhs ≡ rhs`` (sympy matrices or scalars over q's coordinates and parameters)?
    ``points(q)`` gives the points of 𝒳, (N, n + r), at which the two sides are compared when
    the identity does not reduce symbolically (the caller's sampler: the model does not search).

    Cached in ``q.cache``, so a checked quadruple is not kept alive by a module-level cache.
    """
    cache = q.cache.setdefault("identities", {})
    if label not in cache:
        cache[label] = _decide(q, label, sp.Matrix([lhs]) if not hasattr(lhs, "shape") else lhs,
                               sp.Matrix([rhs]) if not hasattr(rhs, "shape") else rhs, points)
    return cache[label]


def _decide(q, label, lhs, rhs, points):
    lhs, rhs = list(lhs), list(rhs)
    residual = [sp.sympify(a) - sp.sympify(b) for a, b in zip(lhs, rhs)]
    if all(reduces_to_zero(r) for r in residual):
        return Identity("holds", f"{label}: reduces to 0 symbolically (for every parameter value)")
    Z = points(q)
    if not len(Z):
        return Identity("unknown", f"{label}: not shown symbolically, and no point of 𝒳 to compare at")
    left, right = _mp_values(lhs, q, Z, 40), _mp_values(rhs, q, Z, 40)
    worst, where = 0.0, None
    compared = 0
    for z, a, b in zip(Z, left, right):
        if a is None or b is None:
            continue
        compared += 1
        for u, v in zip(a, b):
            rel = float(abs(u - v) / (1 + abs(u) + abs(v)))
            if rel > worst:
                worst, where = rel, z
    if worst > 1e-25:  # 40-digit arithmetic: agreement to ~1e-35 is expected for a true identity
        hint = ("; a difference at float-rounding level: a coefficient was rounded in floating "
                "point (sympy's Float arithmetic, e.g. 6*0.1 = 0.6000000000000001); written as an "
                "integer or sp.Rational it is exact") if worst < 1e-14 else ""
        return Identity("fails", f"{label}: the two sides differ by {worst:.3g} (relative, 40-digit "
                        f"arithmetic) at a point of 𝒳{hint}", dict(zip(map(str, q.coordinates), map(float, where))),
                        worst)
    return Identity("unknown", f"{label}: not shown ≡ 0 symbolically; the two sides agree to "
                    f"{max(worst, 1e-40):.1e} (40-digit arithmetic) at {compared} sampled points of 𝒳")
