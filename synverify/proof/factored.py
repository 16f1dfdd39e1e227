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

:func:`regroup` rewrites an expression (identically) for a tighter natural enclosure: a
rotation's sin² + cos² cancels once products are distributed (R(θ)ᵀR(θ) = I, which interval
arithmetic on the unexpanded form does not see), and common factors are then taken out again.
"""

from __future__ import annotations

import bisect
import math
import types
from collections import Counter

import numpy as np
import sympy as sp

from ..model.identity import as_written
from .exterior import _Table
from .forms import ARB, MPMATH_IV, IntervalForm, reserved_symbol

__all__ = ["FactoredForm", "Intersection", "exact_parameters", "jumps", "regroup", "split_piecewise",
           "factored_V", "factored_leaf_failure"]


def exact_parameters(parameters) -> dict:
    """Parameter → the exact rational of the decimal it is written as (what the interval forms
    enclose: ``number(repr(float(value)))``)."""
    return {s: as_written(v) for s, v in parameters.items()}


def _hide(e, atoms, trig):
    """e with each subexpression other than a sum, a product, a positive integer power (and,
    if ``trig``, a sin or cos) replaced by a dummy recorded in ``atoms`` (its arguments kept)."""
    if e.is_Atom:
        return e
    if e.is_Add or e.is_Mul or (e.is_Pow and e.exp.is_Integer and e.exp > 0):
        return e.func(*[_hide(a, atoms, trig) for a in e.args])
    if trig and isinstance(e, (sp.sin, sp.cos)):
        return e
    return atoms.setdefault(e, sp.Dummy(f"a{len(atoms)}"))


def _pythagoras(e):
    """sinⁿ(a) → sinⁿ⁻²(a)(1 − cos²(a)) for n ≥ 2 (then sin² + cos² cancels on expansion)."""
    return e.replace(lambda x: x.is_Pow and isinstance(x.base, sp.sin) and x.exp.is_Integer and x.exp >= 2,
                     lambda x: x.base ** (x.exp - 2) * (1 - sp.cos(x.base.args[0]) ** 2))


def _monomial(m):
    return sp.Mul(*[g ** k for g, k in m])


def _nest(terms):
    """Σ c·m (m a monomial of generators, as sorted (g, k) pairs) with the generator in the
    most terms factored out, recursively; terms sharing no generator are grouped by their
    coefficient's primitive part (c·(1 − cos θ) rather than c − c·cos θ). Factoring never
    widens an interval enclosure: a·(b + c) ⊆ a·b + a·c."""
    counts = Counter(g for m, _ in terms for g, _ in m)
    if counts and max(counts.values()) >= 2:
        g = max(sorted(counts, key=sp.default_sort_key), key=counts.__getitem__)
        inner, outer = [], []
        for m, c in terms:
            if g in dict(m):
                rest = tuple((h, k - (h == g)) for h, k in m if h != g or k > 1)
                inner.append((rest, c))
            else:
                outer.append((m, c))
        return g * _nest(inner) + _nest(outer)
    shared = {}
    for m, c in terms:
        content, primitive = sp.sympify(c).as_content_primitive()
        if primitive.could_extract_minus_sign():
            content, primitive = -content, -primitive
        if primitive.is_number:
            content, primitive = c, sp.Integer(1)
        shared.setdefault(primitive, []).append(content * _monomial(m))
    return sp.Add(*[p * sp.Add(*ms) for p, ms in shared.items()])


def regroup(expr, coordinates):
    """expr rewritten identically for a tighter natural enclosure: products distributed over
    sums with every other subexpression (Piecewise, sqrt, log …) kept whole as one generator,
    as are sin and cos (sin² = 1 − cos² first) and every symbol not in ``coordinates``; each
    generator monomial's coefficient, a polynomial in the coordinates, factored over ℚ; then
    the generators factored out again (:func:`_nest`). Parameters must be numbers already
    (:func:`exact_parameters`): symbolic ones would multiply out."""
    atoms = {}
    e = sp.expand(_pythagoras(sp.expand(_hide(sp.sympify(expr), atoms, True))))
    e = sp.expand(_hide(e, atoms, False))
    coordinates = set(coordinates)
    generators = set(atoms.values()) | (e.free_symbols - coordinates)
    by = {}
    for term in sp.Add.make_args(e):
        m, c = {}, []
        for f in sp.Mul.make_args(term):
            base, k = f.as_base_exp()
            if base in generators:
                m[base] = m.get(base, 0) + int(k)
            else:
                c.append(f)
        key = tuple(sorted(m.items(), key=lambda gk: sp.default_sort_key(gk[0])))
        by[key] = by.get(key, 0) + sp.Mul(*c)
    terms = [(m, sp.factor(c) if c.free_symbols else c) for m, c in by.items() if c != 0]
    return _nest(terms).xreplace({d: a for a, d in atoms.items()})


_S_REAL, _S_ROOT = reserved_symbol("table_s"), reserved_symbol("table_s_root", nonnegative=True)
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


_STEPS = (sp.sign, sp.Heaviside, sp.floor, sp.ceiling, sp.frac)
"""The step functions (as :func:`~synverify.proof.forms.switching_functions` lists them)."""


def _thresholds(f, s):
    """The sorted real s where a condition of the Piecewise f(s) can switch (the roots of each
    relational's lhs − rhs, a polynomial in s), or None unless every root is found exactly."""
    cuts = set()
    for _, condition in f.args:
        for rel in sp.sympify(condition).atoms(sp.core.relational.Relational):
            difference = sp.expand(rel.lhs - rel.rhs)
            if not difference.is_polynomial(s):
                return None
            poly = sp.Poly(difference, s)
            roots = sp.roots(poly) if poly.degree() > 0 else {}
            if sum(roots.values()) != max(poly.degree(), 0) or any(r.is_real is None for r in roots):
                return None
            cuts.update(r for r in roots if r.is_real)
    return sorted(cuts, key=float)


def _branch_at(f, s, point):
    """The branch expression f selects at s = point (exact), or None if undecided."""
    for expr, condition in f.args:
        truth = sp.sympify(condition).xreplace({s: point})
        if truth is sp.true:
            return expr
        if truth is not sp.false:
            return None
    return None


def continuous_in_one_argument(f, s) -> bool:
    """True when the Piecewise f(s) is proved continuous: at every threshold c the branches
    selected just left of c, at c and just right of c take one exact value at c (each branch
    is elementary, :data:`_CONTINUOUS`, so continuous where it is defined). Between thresholds
    no condition switches (each is a polynomial in s, of constant sign between its roots)."""
    if not all(_elementary(a) for a, _ in f.args):
        return False
    cuts = _thresholds(f, s)
    if cuts is None:
        return False
    probes = [cuts[0] - 1] + [(a + b) / 2 for a, b in zip(cuts, cuts[1:])] + [cuts[-1] + 1] if cuts else []
    for k, c in enumerate(cuts):
        branches = [_branch_at(f, s, x) for x in (probes[k], c, probes[k + 1])]
        if any(b is None for b in branches):
            return False
        at = _exact_floats(sp.sympify(c))  # exact before any arithmetic: Float + Rational rounds
        values = [_exact_floats(sp.sympify(b)).xreplace({s: at}) for b in branches]
        if not all(v.is_finite for v in values) or not all(_zero(v - values[0]) for v in values[1:]):
            return False
    return True


_CONTINUOUS = (sp.exp, sp.log, sp.sin, sp.cos, sp.tan, sp.atan, sp.tanh, sp.sinh, sp.cosh, sp.Abs,
               sp.Max, sp.Min)
"""Functions continuous wherever they are defined (a branch made of these, sums, products and
powers is continuous at every point where it has a finite value)."""


def _elementary(e) -> bool:
    return all(isinstance(x, _CONTINUOUS) for x in sp.preorder_traversal(sp.sympify(e))
               if isinstance(x, sp.Function))


def _exact_floats(expr):
    """Each Float as the exact rational of its binary value (sympy's arithmetic on Floats rounds:
    Float(0.1) − 1/10 came out 0, hiding a jump of 5.6·10⁻¹⁸)."""
    return expr.xreplace({f: sp.Rational(f) for f in expr.atoms(sp.Float)})


def _zero(number) -> bool:
    """The exact number is 0: it simplifies to 0 and its 50-digit value is 0."""
    return sp.simplify(number) == 0 and abs(sp.N(number, 50)) < sp.Float("1e-40", 50)


def jumps(exprs, coordinates) -> list:
    """The subexpressions of ``exprs`` across which they may jump: every step function (sign,
    Heaviside …) and every Piecewise not proved continuous — one of a single argument g
    (:func:`split_piecewise`) whose every part is continuous in g is continuous in the
    coordinates (Σ uₖ fₖ(g), each factor continuous), so it is left out. Parameters must be
    exact numbers (:func:`exact_parameters`). Where none of the returned functions switches, the
    expressions are continuous and piecewise C¹: the mean value inclusion
    F(x) ∈ F(c) + 𝒟F(X)(x − c) holds with 𝒟F(X) the hull of the branches' derivatives."""
    out = []
    for expr in exprs:
        expr = sp.sympify(expr)
        out += list(expr.atoms(*_STEPS))
        for pw in sorted(expr.atoms(sp.Piecewise), key=sp.default_sort_key):
            found = split_piecewise(pw, coordinates)
            if found is None or not all(continuous_in_one_argument(f, found[1]) for _, f in found[2]
                                        if isinstance(f, sp.Piecewise)):
                out.append(pw)
    return list(dict.fromkeys(out))


_EVERYWHERE = (sp.exp, sp.sin, sp.cos, sp.atan, sp.tanh, sp.Abs, sp.Max, sp.Min)
"""Functions defined and continuous on all of ℝ."""


def _continuous_piecewise(pw, coordinates) -> bool:
    """A Piecewise whose conditions and branches are all functions of one g = lhs − rhs of its
    first condition (rewritten by sympy's algebraic substitution g → s: −g is −s, g + 3 is
    s + 3) proved continuous in s
    (:func:`continuous_in_one_argument`)."""
    relations = [r for _, c in pw.args for r in sp.sympify(c).atoms(sp.core.relational.Relational)]
    if not relations:
        return False
    g, s = relations[0].lhs - relations[0].rhs, _S_REAL
    f = sp.Piecewise(*[(sp.sympify(e).subs(g, s), sp.sympify(c).subs(g, s)) for e, c in pw.args])
    return not f.free_symbols & set(coordinates) and continuous_in_one_argument(f, s)


def jumps_of(expr, coordinates, parameters) -> list:
    """:func:`jumps` of ``expr`` (read with the parameters' exact values), less the Piecewise
    proved continuous once its branches are written in the conditions' argument
    (:func:`_continuous_piecewise`)."""
    expr = sp.sympify(expr).xreplace(exact_parameters(parameters))
    return [e for e in jumps([expr], coordinates)
            if not (isinstance(e, sp.Piecewise) and _continuous_piecewise(e, coordinates))]


def discontinuities(expr, coordinates, parameters) -> list:
    """The subexpressions of ``expr`` (read with the parameters' exact values) where it may be
    undefined or jump somewhere on all of ℝⁿ, by its structure: a power other than a
    nonnegative integer one of a base not known > 0 (a fractional one of a base known ≥ 0, as
    √(a² + b²), is continuous), a log of an argument not known > 0, any other function
    but those of :data:`_EVERYWHERE`, and :func:`jumps_of`. Empty: expr is continuous on ℝⁿ."""
    out = jumps_of(expr, coordinates, parameters)
    expr = sp.sympify(expr).xreplace(exact_parameters(parameters))
    moving = set(coordinates)
    for node in sp.preorder_traversal(expr):
        if node.is_Atom or not node.free_symbols & moving or isinstance(node, (sp.Add, sp.Mul, sp.Piecewise)):
            continue
        if node.is_Pow:
            base, power = node.args
            if (power.is_Integer and power >= 0) or base.is_positive or (
                    power.is_Rational and power > 0 and base.is_nonnegative):
                continue
        elif isinstance(node, sp.log) and node.args[0].is_positive:
            continue
        elif isinstance(node, _EVERYWHERE) or isinstance(node, (sp.Relational, sp.logic.boolalg.Boolean)):
            continue
        out.append(node)
    return list(dict.fromkeys(out))


def not_closed(q) -> str | None:
    """Why the sublevel sets {V ≤ c} of q may not be closed, or None: the engine arguments for
    C1 show them bounded and take them closed, which needs 𝒳 closed (each hᵢ and eⱼ continuous
    on all of ℝⁿ, :func:`discontinuities`) and V without a jump (:func:`jumps_of`). By
    structure: a design it names may still be fine, but no engine argument says so."""
    for h in list(q.domain) + list(q.manifold):
        found = discontinuities(h, q.x, q.parameters)
        if found:
            return (f"𝒳 is not shown closed: its constraint {h} may be undefined or jump at {found[0]} "
                    "(a constraint continuous on all of ℝⁿ makes 𝒳 closed)")
    found = jumps_of(q.V, q.coordinates, q.parameters)
    if found:
        return f"V may jump at {found[0]}, so a sublevel set {{V ≤ c}} may not be closed"
    return None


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
        self._table_evaluator = ARB if evaluator.batch else evaluator   # a table's cells are floats
        self._box = self._table_evaluator.box(lo, hi)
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
        self._lookups = [_Lookup(table) for *_, table in self.tables]
        arguments = list(dict.fromkeys(g for _, g, _, _ in self.tables))
        self._argument_of = [arguments.index(g) for _, g, _, _ in self.tables]
        self._arguments = IntervalForm(arguments, variables, {}, evaluator)
        self._fallbacks = IntervalForm(fallbacks, variables, {}, evaluator)

    def _table(self, f, s, g, coordinates):
        """(y, table) for f over g's range on the search box, or None (not finite there)."""
        ev = self._table_evaluator
        g_range = IntervalForm([g], coordinates, {}, ev)(self._box)[0]
        a, b = ev.lower(g_range), ev.upper(g_range)
        if not (np.isfinite(a) and np.isfinite(b)):
            return None
        pad = 1e-9 * (1 + abs(a) + abs(b))   # the float bounds may round inward
        line = types.SimpleNamespace(coordinates=(s,), search_box=(np.array([a - pad]), np.array([b + pad])))
        table = _Table.build(f, line, ev)
        return None if table is None else (reserved_symbol(f"table_y{len(self.tables)}"), table)

    def describe(self) -> list:
        """The tables (JSON-ready): each argument g, its function f, cells and f's range."""
        return [{"argument": str(g), "function": str(f), "cells": len(t.low), "range": list(t.range)}
                for _, g, f, t in self.tables]

    def __call__(self, box):
        if not self.tables:
            return self._form(box)
        ev = self.evaluator
        if ev.batch:
            return self._form(list(box) + self._table_values_batch(box))
        bounds = [(math.nextafter(ev.lower(g), -math.inf), math.nextafter(ev.upper(g), math.inf))
                  for g in self._arguments(box)]  # rounded outward
        ys = [lookup.enclose(ev, *bounds[k]) if lookup.within(*bounds[k]) else None
              for lookup, k in zip(self._lookups, self._argument_of)]
        if None in ys:  # a box beyond a table: that Piecewise's own enclosure
            ys = [own if y is None else y for y, own in zip(ys, self._fallbacks(box))]
        return self._form(list(box) + ys)


    def _table_values_batch(self, box):
        """The tables' enclosures over each box of a batch (the Piecewise's own enclosure on a
        box whose argument leaves the table's range)."""
        from .batch import bounds, interval

        n = len(np.atleast_1d(box[0].lo))
        g_lo, g_hi = bounds(self._arguments(box), n)
        g_lo, g_hi = np.nextafter(g_lo, -np.inf), np.nextafter(g_hi, np.inf)   # rounded outward
        own = None
        ys = []
        for index, ((*_, table), k) in enumerate(zip(self.tables, self._argument_of)):
            a, b = g_lo[:, k], g_hi[:, k]
            within = (table.edges[0] <= a) & (b <= table.edges[-1])   # False for NaN
            y_lo, y_hi = table.enclose_many(a, b)
            if not within.all():
                own = bounds(self._fallbacks(box), n) if own is None else own
                y_lo, y_hi = np.where(within, y_lo, own[0][:, index]), np.where(within, y_hi, own[1][:, index])
            ys.append(interval(y_lo, y_hi))
        return ys


class _Lookup:
    """A table's cells for fast queries: f's enclosure where g's is [a, b] is the hull of the
    cells meeting it (:meth:`~synverify.proof.exterior._Table.enclose`), found by bisection
    and the table's sparse table of cell minima and maxima (:attr:`~synverify.proof.exterior._Table.levels`)
    as Python lists: each query O(1), no numpy call."""

    def __init__(self, table):
        self.edges = table.edges.tolist()
        self.inner_right, self.inner_left = self.edges[1:], self.edges[:-1]
        low, high = table.levels
        self.low, self.high = low.tolist(), high.tolist()

    def within(self, a, b) -> bool:
        return self.edges[0] <= a and b <= self.edges[-1]   # False for NaN

    def enclose(self, ev, a, b):
        """The hull of the cells meeting [a, b] (a ≤ b inside the table's range)."""
        first = bisect.bisect_left(self.inner_right, a)
        last = bisect.bisect_right(self.inner_left, b) - 1
        first, last = min(first, len(self.low[0]) - 1), max(last, 0)
        if first > last:
            first, last = last, first
        level = (last - first + 1).bit_length() - 1
        other = last - (1 << level) + 1
        return ev.interval(min(self.low[level][first], self.low[level][other]),
                           max(self.high[level][first], self.high[level][other]))


class Intersection:
    """Several enclosures of the same expressions as one form: each expression's enclosure is
    the intersection of the finite ones (each contains the true range, so does their meet).
    On a point box only the first form is evaluated (the natural form selects one branch
    there, exactly; a table's cell is wider)."""

    def __init__(self, *forms, evaluator=ARB):
        self.forms, self.evaluator = forms, evaluator

    def __call__(self, box):
        ev = self.evaluator
        if ev.batch:
            return self._meet_batch(box)
        if all(ev.lower(v) == ev.upper(v) for v in box):
            return self.forms[0](box)
        return [_meet_finite(ev, values) for values in zip(*(form(box) for form in self.forms))]


    def _meet_batch(self, box):
        """:meth:`__call__` over each box of a batch: per box and expression, the intersection of
        the finite enclosures (the first form's where none is)."""
        from .batch import bounds, interval

        if all(np.array_equal(v.lo, v.hi) for v in box):
            return self.forms[0](box)
        n = len(np.atleast_1d(box[0].lo))
        values = [bounds(form(box), n) for form in self.forms]
        lo, hi = np.full_like(values[0][0], -np.inf), np.full_like(values[0][1], np.inf)
        for v_lo, v_hi in values:
            finite = np.isfinite(v_lo) & np.isfinite(v_hi)
            lo, hi = np.where(finite, np.maximum(lo, v_lo), lo), np.where(finite, np.minimum(hi, v_hi), hi)
        none = np.isinf(lo)   # no form finite there
        lo, hi = np.where(none, values[0][0], lo), np.where(none, values[0][1], hi)
        return [interval(lo[:, k], hi[:, k]) for k in range(lo.shape[1])]


def _finite(ev, v) -> bool:
    if ev is ARB:
        return v.is_finite()
    a, b = ev.lower(v), ev.upper(v)
    return a == a and b == b and abs(a) != float("inf") and abs(b) != float("inf")


def _meet_finite(ev, values):
    """The intersection of the finite enclosures among ``values`` (the first if none is)."""
    finite = [v for v in values if _finite(ev, v)]
    return _meet(ev, finite) if finite else values[0]


def _meet(ev, values):
    """The intersection of enclosures, from their exact endpoints (no rounding to floats)."""
    if ev is ARB:
        out = values[0]
        for v in values[1:]:
            out = out.intersection(v)
        return out
    from mpmath import iv

    return iv.mpf([max(v.a for v in values), min(v.b for v in values)])


def factored_V(q, evaluator=ARB):
    """V's :class:`~synverify.proof.factored.FactoredForm` (its Piecewise functions of one
    distance through certified tables), or None when V has none (cached in ``q.cache``)."""
    key = ("factored_V", evaluator.name)
    if key not in q.cache:
        form = FactoredForm(q, [q.V], evaluator=evaluator)
        q.cache[key] = form if form.tables else None
    return q.cache[key]


def factored_leaf_failure(q, lo, hi, strict=True, evaluator=MPMATH_IV):
    """Why a leaf ``F`` of C2's paving does not hold in ``evaluator`` ('' when it does): V's
    factored form rebuilt in it (its tables too) must be > 0 (≥ 0 unless strict) on the leaf —
    ``synverify recheck``'s second evaluator for the leaves the natural form does not prove."""
    form = factored_V(q, evaluator)
    if form is None:
        return "V has no Piecewise of one argument: a leaf F cannot have been proved"
    lower = evaluator.lower(form(evaluator.box(lo, hi))[0])
    holds = lower > 0 or (not strict and lower >= 0)
    return "" if holds else f"the factored enclosure's lower bound is {lower:.6g} ({evaluator.name.split()[0]})"
