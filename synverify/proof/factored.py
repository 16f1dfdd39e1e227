"""Piecewise functions of one scalar argument enclosed through certified 1-D tables.

A design's weights and barriers are Piecewise functions of a distance: β(g(z)) with a smoothstep
polynomial between two thresholds. Its natural enclosure on a box straddling a threshold takes
the hull of the branches, each evaluated over the *whole* box — the polynomial branch far
beyond the interval where it is selected (±10⁴ for the two-obstacles V on a box of width 1),
and its derivatives (in the closed loop and its Jacobian) likewise.

:class:`FactoredForm` rewrites every such Piecewise P of the expressions as Σₖ uₖ(z)·fₖ(g(z)):
the uₖ are the products of the subexpressions free of g (the coordinate factors a chain rule
leaves), each fₖ a Piecewise in one variable s with P's conditions, and P = Σₖ uₖ fₖ(g)
identically (expansion after g → s, and g's radicand → s² where g is a square root). Each
fₖ(g) is then a symbol yₖ enclosed by the cells of a certified table of fₖ over g's range on the
search box (:class:`~synverify.proof.exterior._Table`) that g's enclosure on the box meets — its
range nearly exactly. A box reaching beyond the table's range (an ε-inflated Krawczyk box) takes
the Piecewise's own enclosure instead, so the form is an enclosure on every box. Where no
Piecewise factors (or its table is not finite: a barrier's log below its pole), it stays as is.
"""

from __future__ import annotations

import types

import numpy as np
import sympy as sp

from .exterior import _Table
from .forms import ARB, IntervalForm

__all__ = ["FactoredForm", "Intersection", "exact_parameters", "split_piecewise"]


def exact_parameters(parameters) -> dict:
    """Parameter → the exact rational of the decimal it is written as (what the interval forms
    enclose: ``number(repr(float(value)))``)."""
    return {s: sp.Rational(repr(float(v))) for s, v in parameters.items()}


_S_REAL, _S_ROOT = sp.Dummy("s", real=True), sp.Dummy("s", nonnegative=True)
"""The variable of every f (one per kind, so equal functions of one g share one table)."""


def _argument(pw, coordinates):
    """(g, s, substitution) for the Piecewise pw: g a subexpression of its first condition such
    that every condition is a function of g alone, or None."""
    conditions = [c for _, c in pw.args if c not in (sp.true, True)]
    if not conditions:
        return None
    coordinates = set(coordinates)
    seed = sp.Add(*[r.lhs - r.rhs for r in conditions[0].atoms(sp.core.relational.Relational)])
    for g in sp.preorder_traversal(seed):
        if not isinstance(g, sp.Expr) or g.is_number or not g.free_symbols & coordinates:
            continue
        s = _S_ROOT if _is_sqrt(g) else _S_REAL
        into = {g: s, **({g.base: s ** 2} if _is_sqrt(g) else {})}
        if all(not c.xreplace(into).free_symbols & coordinates for c in conditions):
            return g, s, into
    return None


def _is_sqrt(g) -> bool:
    return g.is_Pow and g.exp == sp.Rational(1, 2)


def split_piecewise(pw, coordinates):
    """(g, s, [(u, f)]) with pw = Σ u·f(g) identically (f a Piecewise in s alone, u free of s),
    or None when pw's conditions are not a function of one subexpression g."""
    found = _argument(pw, coordinates)
    if found is None:
        return None
    g, s, into = found
    coordinates = set(coordinates)
    atoms = {}

    def hide(e):
        """Maximal subexpressions of the coordinates alone (uₖ's factors: (p₁ − c)² …) and of s
        alone (f's pieces) as atoms, so that expansion only distributes products over sums."""
        has_s, has_z = s in e.free_symbols, bool(e.free_symbols & coordinates)
        if has_s != has_z:
            return atoms.setdefault(e, sp.Dummy(f"a{len(atoms)}"))
        return e.func(*[hide(a) for a in e.args]) if has_s and e.args else e

    groups, branches = {}, []
    for k, (expr, cond) in enumerate(pw.args):
        branches.append(cond.xreplace(into))
        expanded = sp.expand(hide(sp.sympify(expr).xreplace(into)), log=False, power_base=False,
                             power_exp=False)
        coordinate_atoms = {d for e, d in atoms.items() if e.free_symbols & coordinates}
        for term in sp.Add.make_args(expanded):
            factors = sp.Mul.make_args(term)
            u = sp.Mul(*[f for f in factors if f.free_symbols & coordinate_atoms])
            c = sp.Mul(*[f for f in factors if not f.free_symbols & coordinate_atoms])
            groups.setdefault(u, {})
            groups[u][k] = groups[u].get(k, 0) + c
    back = {d: e for e, d in atoms.items()}
    parts = [(u.xreplace(back), sp.Piecewise(*[(sp.sympify(by.get(k, 0)).xreplace(back), cond)
                                                for k, cond in enumerate(branches)]))
             for u, by in groups.items()]
    if any(s in u.free_symbols for u, _ in parts):
        return None   # a function of g and the coordinates together (log(g·z) …): no split
    return g, s, parts


class FactoredForm:
    """Interval enclosures of ``exprs`` over boxes of ``variables`` (q's coordinates first) with
    each Piecewise of one scalar argument through certified tables (see the module).

    Parameters substituted as their exact decimals; tables over g's range on q's search box, in
    ``evaluator``. ``tables`` lists (y, g, f, table)."""

    def __init__(self, q, exprs, variables=None, evaluator=ARB):
        self.evaluator = evaluator
        variables = list(q.coordinates if variables is None else variables)
        values = exact_parameters(q.parameters)
        exprs = [sp.sympify(e).xreplace(values) for e in exprs]
        lo, hi = (np.asarray(b, float) for b in q.search_box)
        self._box = evaluator.box(lo, hi)
        self.tables, fallbacks, replace, built = [], [], {}, {}
        for expr in exprs:
            for pw in sorted(expr.atoms(sp.Piecewise), key=sp.default_sort_key):
                found = None if pw in replace else split_piecewise(pw, q.coordinates)
                if found is None:
                    continue
                g, s, parts = found
                for _, f in parts:
                    if f.is_number:
                        built[f, g] = (f, None)   # a constant part (the zero branches' sum)
                    elif (f, g) not in built:
                        built[f, g] = self._table(f, s, g, q.coordinates)
                        if built[f, g] is not None:
                            self.tables.append((built[f, g][0], g, f, built[f, g][1]))
                            fallbacks.append(f.xreplace({s: g}))
                if any(built[f, g] is None for _, f in parts):
                    continue  # a part without a table: pw stays whole (its natural enclosure)
                total = sp.Add(*[u * built[f, g][0] for u, f in parts])
                replace[pw] = total
        self.exprs = [e.xreplace(replace) for e in exprs]
        used = set().union(*(e.free_symbols for e in self.exprs))
        keep = [k for k, (y, *_) in enumerate(self.tables) if y in used]
        self.tables, fallbacks = [self.tables[k] for k in keep], [fallbacks[k] for k in keep]
        self._form = IntervalForm(self.exprs, variables + [y for y, *_ in self.tables], {}, evaluator)
        self._arguments = (IntervalForm([g for _, g, _, _ in self.tables] + fallbacks, variables, {}, evaluator)
                           if self.tables else None)

    def _table(self, f, s, g, coordinates):
        """(y, table) for f over g's range on the search box, or None (not finite there)."""
        ev = self.evaluator
        g_range = IntervalForm([g], coordinates, {}, ev)(self._box)[0]
        a, b = ev.lower(g_range), ev.upper(g_range)
        if not (np.isfinite(a) and np.isfinite(b)):
            return None
        pad = 1e-9 * (1 + abs(a) + abs(b))   # the float bounds may round inward
        line = types.SimpleNamespace(coordinates=(s,), search_box=(np.array([a - pad]), np.array([b + pad])))
        table = _Table.build(f, line, ev)
        return None if table is None else (sp.Dummy(f"y{len(self.tables)}", real=True), table)

    def describe(self) -> list:
        """The tables (JSON-ready): each argument g, its function f, cells and f's range."""
        return [{"argument": str(g), "function": str(f), "cells": len(t.low), "range": list(t.range)}
                for _, g, f, t in self.tables]

    def __call__(self, box):
        if not self.tables:
            return self._form(box)
        ev, n = self.evaluator, len(self.tables)
        values = self._arguments(box)
        ys = [table.enclose(ev, g) if _within(ev, g, table.edges[0], table.edges[-1]) else own
              for (*_, table), g, own in zip(self.tables, values[:n], values[n:])]
        return self._form(list(box) + ys)


def _within(ev, v, lo, hi) -> bool:
    """The interval v lies in [lo, hi] (exact endpoints; False where v is not finite)."""
    if ev is ARB:
        return bool(v.is_finite() and v.lower() >= lo and v.upper() <= hi)
    return bool(v.a >= lo and v.b <= hi)


class Intersection:
    """Several enclosures of the same expressions as one form: each expression's enclosure is
    the intersection of the finite ones (each contains the true range, so does their meet)."""

    def __init__(self, *forms, evaluator=ARB):
        self.forms, self.evaluator = forms, evaluator

    def __call__(self, box):
        ev = self.evaluator
        out = []
        for values in zip(*(form(box) for form in self.forms)):
            finite = [v for v in values if _finite(ev, v)]
            out.append(_meet(ev, finite) if finite else values[0])
        return out


def _finite(ev, v) -> bool:
    a, b = ev.lower(v), ev.upper(v)
    return a == a and b == b and abs(a) != float("inf") and abs(b) != float("inf")


def _meet(ev, values):
    """The intersection of enclosures, from their exact endpoints (no rounding to floats)."""
    if ev is ARB:
        out = values[0]
        for v in values[1:]:
            out = out.intersection(v)
        return out
    from mpmath import iv

    return iv.mpf([max(v.a for v in values), min(v.b for v in values)])
