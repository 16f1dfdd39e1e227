"""Beyond the search box: the unbounded rest of 𝒳 × ℝʳ as finitely many compact boxes.

A point outside the box B = [lo, hi] (centre c, half-widths h, exact binary fractions with
c ± h = hi, lo) has a set S of coordinates outside their slab, and among them a *lead*
coordinate ℓ farthest out (|z_ℓ − c_ℓ| ≥ |z_j − c_j|); with t = 1/|z_ℓ − c_ℓ| and signs σ,

    z_ℓ = c_ℓ + σ_ℓ / t,            t ∈ [0, 1/max_{j∈S} h_j]
    z_j = c_j + σ_j (h_j + v_j (1/t − h_j)),   v_j ∈ [0, 1]   (j ∈ S, j ≠ ℓ)
    z_j ∈ [lo_j, hi_j]                                     (j ∉ S)

so every such region is a compact box in (t, v, z_{∖S}), and the regions together cover the
complement of B (periodic coordinates are never outside: one period is their box).

On each region an expression E is made finite at t = 0 in four sound steps:

1. *resolution*: a Piecewise whose conditions are decided on the whole region (mpmath.iv, which
   carries the infinite endpoints of z there, on ≤ 64 sub-boxes; points outside 𝒳 count either
   way) is replaced by its branch — a barrier active only near an obstacle inside the box is off;
2. *dropping* (lower bounds only): an additive term the evaluators cannot carry to t = 0 (an
   undecided Piecewise, a non-trigonometric function of an unbounded argument) that sympy proves
   ≥ 0 branch by branch is left out, E ≥ E_rest — the result records which and why;
3. *compactification*: with w_j = t(z_j − c_j), tᵏ·E is rewritten without negative powers of t —
   expansion, sin²ⁿ = (1 − cos²)ⁿ (so sin² + cos² cancels), Bʳ = t^{−mr}(t^m·B)ʳ for t > 0;
4. sin/cos of an unbounded argument (a coordinate of S inside) is enclosed by [−1, 1], and a
   Piecewise factor f(g(z_{∖S})) multiplying a non-constant factor (a smoothstep weight of a
   distance) by a certified 1-D table of f over g's range (:class:`_Table`).

tᵏ·E_rest is then evaluated in (t, w, z_{∖S}), by default in arb; a region whose expression
still needs infinite endpoints (an undecided Piecewise condition, exp of −w²/t² …) falls back
to crival with unbounded division (1/[0, b] = [1/b, ∞]: t's 0 is the point at infinity),
many boxes per call. mpmath.iv, which carries infinite endpoints itself, re-runs the whole
argument (``synverify recheck``).

Lower bounds (:func:`exterior_positive`) have second forms for the boxes the first leaves
undecided: tᵏ·E with tᵏ carried into E's structure instead of multiplied out (t²(1 + (a/t)²)
as t² + a², t⁴(y − x²/4)² as (t²y − w²/4)²: an enclosure of a square stays ≥ 0 where its
expansion's does not); and, on a box at t = 0 whose face t = 0 the first form does not decide,
the same at lower powers t^{k−1}·E, …, t·E, with the negative powers of t they leave (unbounded
division: w²/t encloses as [w²_lo/t_hi, ∞]). One power per region cannot decide V = W(x − θ) +
θ²/20 with |W| growing like |s|: t²V → 0 where x is far and θ at the box, while tV stays ≥ 1
there and grows like 1/t where θ is far. A box any form proves has E > 0; the region's
recorded power is the least one used (≥ 1 where growth is asked).
"""

from __future__ import annotations

import dataclasses
import functools
import heapq
import itertools
import math
import time
from fractions import Fraction

import numpy as np
import sympy as sp

from .. import cache
from ..model.compiled import expression_key, structure_digest
from ..model.quadruple import cached_expressions
from ..progress import advance  # the boxes done, shown on a terminal only
from . import forms as forms_module
from .batch import CRIVAL, CRIVAL_UNBOUNDED, bounds, interval
from .forms import ARB, MPMATH_IV, IntervalForm, gauss_tail, reserved_symbol, switching_functions
from .paving import PavingBudget, Queue

__all__ = ["Region", "regions", "Compactified", "compactify", "ExteriorResult", "exterior_positive",
           "exterior_nonzero"]


@dataclasses.dataclass(frozen=True)
class Region:
    """One piece of the complement of the box: the coordinates outside it, the lead, signs."""

    outside: tuple   # indices of S
    lead: int
    signs: tuple     # σ_j for j in ``outside``, ±1

    def describe(self, names) -> str:
        parts = [f"{names[j]} {'>' if s > 0 else '<'} box" for j, s in zip(self.outside, self.signs)]
        return ", ".join(parts) + f" (lead {names[self.lead]})"


def regions(q) -> list:
    """Every region of the complement of q's search box (periodic coordinates stay inside)."""
    free = [j for j in range(q.n + q.r) if not q.periodic_mask[j]]
    out = []
    for size in range(1, len(free) + 1):
        for S in itertools.combinations(free, size):
            for lead in S:
                for signs in itertools.product((-1, 1), repeat=size):
                    out.append(Region(S, lead, signs))
    return out


_T = sp.Symbol("t_inv", positive=True)
_TRIG = (sp.sin, sp.cos)


def _negative_t_power(expr) -> bool:
    """True if some term of the expanded expression has t to a negative power outside
    function arguments (the rewrite is then not finite at t = 0): t⁻ⁿ itself, or a power of a
    base that has one. A negative power of a finite base is let through: where that base may
    vanish its enclosure is not finite, which proves nothing (sound)."""
    for term in sp.Add.make_args(expr):
        for factor in sp.Mul.make_args(term):
            if not (factor.is_Pow and factor.base.has(_T)):
                continue
            if factor.base == _T:
                if factor.exp.is_negative:
                    return True
            elif _negative_t_power(_expand(factor.base)):
                return True
    return False


@functools.lru_cache(maxsize=4096)
def _expand(expr):
    """Products and powers multiplied out outside function arguments and roots only (memoized:
    a compactification asks for the same terms at every power k and region set):
    exp(−(s − 2)²) stays whole, since exp(−s²)·exp(4s) would be 0·∞ far out, and so does
    √(t² + (a − b)²), whose expanded base's enclosure can fall below 0."""
    roots = [p for p in expr.atoms(sp.Pow) if not p.exp.is_Integer]
    functions = {f: sp.Dummy("f") for f in [*expr.atoms(sp.Function), *roots]}
    expanded = sp.expand(expr.xreplace(functions), power_exp=False, power_base=False, log=False)
    return expanded.xreplace({d: f for f, d in functions.items()})


def _trig_squares(expr):
    """sin²ⁿ⁺ᵉ(a) as (1 − cos²(a))ⁿ·sinᵉ(a), multiplied out (an identity): sin² + cos² then
    cancels, which interval arithmetic cannot see (½w²sin²θ + ½w²cos²θ over a θ-interval)."""
    rule = lambda e: e.is_Pow and isinstance(e.base, sp.sin) and e.exp.is_Integer and e.exp >= 2
    return _expand(_expand(expr).replace(rule, lambda e: (1 - sp.cos(e.base.args[0]) ** 2) ** (e.exp // 2)
                                         * sp.sin(e.base.args[0]) ** (e.exp % 2)))


_LIFT_MAX = 8
"""The largest power of t :func:`_lifted` tries on one base."""


def _lifted(expr, m, finite=True):
    """tᵐ·expr carried into the expression's own structure — t²(1 + (a/t)²) as t² + a²,
    t²·(b/t − c)² as (b − tc)², not multiplied out (an enclosure of a square stays ≥ 0 where its
    expansion's does not) — and multiplied out where the structure does not take it (a power
    of t stays outside); None if a negative power of t is left and ``finite``."""
    if not expr.has(_T):
        return _T ** m * expr
    if expr.is_Add:
        parts = [_lifted(term, m, finite) for term in expr.args]
        return None if any(p is None for p in parts) else sp.Add(*parts)
    if expr.is_Pow and expr.exp.is_Integer and expr.exp > 0 and expr.base != _T:
        # bⁿ·tᵐ = (t^d·b)ⁿ·t^{m − nd} with the least d that makes t^d·b finite (t^{m − nd} a
        # negative power outside, if not ``finite``)
        n = int(expr.exp)
        d, inner = next(((d, p) for d in range(_LIFT_MAX + 1) if (p := _lifted(expr.base, d)) is not None),
                        (None, None))
        if inner is not None and (n * d <= m or not finite):
            return inner ** n * _T ** (m - n * d)
    if expr.is_Mul:
        parts, left = [f for f in expr.args if not f.has(_T)], m
        for f in (f for f in expr.args if f.has(_T)):
            part = next(((d, p) for d in range(left + 1) if (p := _lifted(f, d)) is not None), None)
            if part is None and not finite:
                part = (left, _lifted(f, left, finite))
            if part is None:
                break
            parts.append(part[1])
            left -= part[0]
        else:
            return sp.Mul(*parts) * _T ** left
    scaled = _expand(_T ** m * expr)
    return None if finite and _negative_t_power(scaled) else scaled


def _powers(expr, m_max=8):
    """Every Bʳ (r not a positive integer) whose base grows like a negative power of t as
    t^{−mr}·(t^m·B)ʳ with the least m (a multiple of r's denominator) that makes t^m·B finite
    at t = 0: an identity for t > 0 (principal branch, t^m > 0). t^m·B keeps B's structure
    (:func:`_lifted`) unless B has sin or cos (whose squares cancel only multiplied out)."""
    def rewrite(e):
        base = _trig_squares(e.base)
        if not _negative_t_power(base):
            return e
        for m in range(e.exp.q, m_max * e.exp.q + 1, e.exp.q):
            scaled = _trig_squares(_T ** m * base)
            if not _negative_t_power(scaled):
                kept = None if e.base.has(*_TRIG) else _lifted(e.base, m)
                return _T ** (-m * e.exp) * sp.Pow(scaled if kept is None else kept, e.exp, evaluate=False)
        return e
    rule = lambda e: (e.is_Pow and e.exp.is_Rational and not (e.exp.is_Integer and e.exp > 0)
                      and e.base.has(_T) and e.base != _T)
    return expr.replace(rule, rewrite)


def _decay(arg):
    """a with exp(arg) = exp(−a/t²), a ≥ 0 and finite at t = 0, or None: arg = Σ cᵢ·Bᵢ² (every
    cᵢ < 0: exp(−|y − p|²) too) gives a = Σ −cᵢ·(t·Bᵢ)², a sum of squares. Any other exponent
    is left as it is: −t²·arg may be < 0 (eˣ as x → +∞), where gauss_tail has no finite
    enclosure and the natural one decides."""
    parts = []
    for term in sp.Add.make_args(arg):
        c, rest = term.as_coeff_Mul()   # rest = B² as B², or as a product of even powers (w²/t²)
        factors = sp.Mul.make_args(rest)
        if not (c < 0 and all(f.is_Pow and f.exp.is_Integer and f.exp.is_even for f in factors)):
            return None
        scaled = _expand(_T * sp.Mul(*[f.base ** (f.exp // 2) for f in factors]))
        if _negative_t_power(scaled):
            return None
        parts.append(-c * scaled ** 2)
    return sp.Add(*parts)


def _gaussians(expr):
    """Each term tᵖ·exp(arg)·R with one exp of an unbounded argument that decays like
    exp(−a/t²) written R·gauss_tail(−p, t, a) (:class:`~synverify.proof.forms.gauss_tail`, an
    identity for t > 0): s³·exp(−(s − 2)²) with s = w/t is t⁻³w³·exp(−(w − 2t)²/t²), whose
    natural enclosure is 0·∞ at t = 0 though it tends to 0; gauss_tail's encloses it. Only the
    terms with such an exp are multiplied out to find them."""
    decays = lambda e: any(_unbounded(f.args[0]) for f in e.atoms(sp.exp))
    terms = [part for term in sp.Add.make_args(expr)
             for part in (sp.Add.make_args(_expand(term)) if decays(term) else (term,))]
    out = []
    for term in terms:
        factors = sp.Mul.make_args(term)
        decaying = [f for f in factors if isinstance(f, sp.exp) and _unbounded(f.args[0])]
        a = _decay(decaying[0].args[0]) if len(decaying) == 1 else None
        p = sum(f.exp if f.is_Pow else 1 for f in factors if f == _T or (f.is_Pow and f.base == _T))
        if a is None or not sp.sympify(p).is_Integer:  # gauss_tail's m is an integer
            out.append(term)
            continue
        rest = [f for f in factors if f is not decaying[0] and f != _T and not (f.is_Pow and f.base == _T)]
        out.append(sp.Mul(*rest) * gauss_tail(-p, _T, a))
    return sp.Add(*out)


def _regular(expr, k, finite=True, structured=False):
    """tᵏ·expr rewritten without negative powers of t, or None; with ``finite`` False the
    rewriting as it comes, negative powers and all. Multiplied out, or with ``structured`` tᵏ
    carried into the structure (:func:`_lifted`) of expr's terms without sin or cos (whose
    squares cancel only multiplied out: those terms are multiplied out)."""
    terms = sp.Add.make_args(expr) if structured else (expr,)
    plain = sp.Add(*[term for term in terms if structured and not term.has(*_TRIG)])
    scaled = _gaussians(_trig_squares(_powers(_T ** k * (expr - plain)))) if expr != plain else sp.Integer(0)
    if plain != 0:   # gauss_tail only where a negative power of t multiplies
        lifted = _lifted(_powers(plain), k, finite)
        if lifted is None:
            return None
        scaled += sp.Add(*[_gaussians(term) if _negative_t_power(term) else term for term in sp.Add.make_args(lifted)])
    return None if finite and _negative_t_power(scaled) else scaled


@dataclasses.dataclass
class Compactified:
    """tᵏ·E for one set S, in the symbols w_j = t(z_j − c_j) (j ∈ S), t and the other z_j."""

    k: int
    expr: object           # Piecewise branches rewritten; their conditions too (z_j = c_j + w_j/t)
    w: dict                # j -> w_j symbol


def _frame(q):
    """The box's centre and half-widths as exact fractions with c ± h = hi, lo exactly."""
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    centre = [(Fraction(a) + Fraction(b)) / 2 for a, b in zip(lo, hi)]
    half = [(Fraction(b) - Fraction(a)) / 2 for a, b in zip(lo, hi)]
    return centre, half


def _reserved(name):
    """A symbol of the exterior's own (w_j, u_i, y_i, s): :func:`~synverify.proof.forms.reserved_symbol`."""
    return reserved_symbol(f"exterior_{name}")


def _w_symbol(j):
    """One w_j symbol per coordinate index (so equal expressions compile to one form)."""
    return _reserved(f"w{j}")


def compactify(expr, q, S, k_max=6, parameters=None, whole=frozenset(), at=None, structured=False):
    """:func:`_compactify` through the persistent cache (a function of the expression, the
    coordinates, S, the box's centre, the parameters' values and the options alone)."""
    centre, _ = _frame(q)
    values = parameters if parameters is not None else q.parameters
    inputs = (sp.sympify(expr), tuple(q.coordinates), tuple(sp.Integer(j) for j in S),
              tuple(sp.Rational(c.numerator, c.denominator) for c in centre), sp.Integer(k_max),
              tuple(sorted(((p, sp.sympify(v)) for p, v in values.items()), key=sp.default_sort_key)),
              tuple(sorted(whole, key=sp.default_sort_key)), sp.sympify(at), sp.sympify(structured))

    def computed():
        found = _compactify(expr, q, S, k_max, parameters, whole, at, structured)
        return () if found is None else (sp.Integer(found.k), found.expr)
    stored = cached_expressions("compactified", inputs, computed, sources=(__file__, forms_module.__file__))
    return Compactified(int(stored[0]), stored[1], {j: _w_symbol(j) for j in S}) if stored else None


def _compactify(expr, q, S, k_max=6, parameters=None, whole=frozenset(), at=None, structured=False):
    """The smallest k ≤ k_max with tᵏ·E finite at t = 0 on region set S (or k = ``at``, with
    the negative powers of t that are left, for lower bounds; ``structured``: tᵏ carried into
    E's structure, not multiplied out; both for :meth:`_Exterior.second_form`). The additive terms
    free of S's coordinates stay whole (tᵏ·term: they are bounded where z_{∖S} is, and
    multiplying a barrier out would lose its structure); the Piecewise-free others are
    rewritten together (so sin² + cos² cancels across terms), each Piecewise term branch by
    branch (a branch that cannot be made finite is kept as it is: its enclosure is then wide,
    which is sound) — unless its Piecewise factors are free of S's coordinates: then, as for a
    term with a symbol of ``whole`` (a bounded factor), its factors free of them multiply the
    rewriting of the others, or tᵏ times the others as written where they are finite at t = 0
    already (a trigonometric polynomial keeps its (z − c) factors: multiplied out, c·sin θ is
    subtracted from z·sin θ over a box, and the dependency costs). Returns a :class:`Compactified`, or None when the Piecewise-free
    part or some last branch cannot be made finite."""
    centre, _ = _frame(q)
    coords = q.coordinates
    w = {j: _w_symbol(j) for j in S}
    into = {coords[j]: sp.Rational(centre[j].numerator, centre[j].denominator) + w[j] / _T for j in S}
    expr = _with_values(expr, parameters if parameters is not None else q.parameters)
    moving = {coords[j] for j in S}
    terms = sp.Add.make_args(expr)
    fixed = sp.Add(*[e for e in terms if not e.free_symbols & moving])
    smooth, scaled, pieces = [], [], []   # scaled: (factors with S, those without: Piecewise, bounded)
    for e in terms:
        if not e.free_symbols & moving:
            continue
        if not e.has(sp.Piecewise) and not e.free_symbols & whole:
            smooth.append(e)
            continue
        factors = sp.Mul.make_args(e)
        free = sp.Mul(*[f for f in factors if not f.free_symbols & moving])
        dependent = sp.Mul(*[f for f in factors if f.free_symbols & moving])
        if dependent.has(sp.Piecewise):
            folded = sp.piecewise_fold(e)
            (pieces if isinstance(folded, sp.Piecewise) else smooth).append(folded)
        else:
            scaled.append((dependent.xreplace(into), free))
    smooth = sp.Add(*smooth).xreplace(into)
    finite = at is None
    for k in range(k_max + 1) if finite else (at,):
        main = _regular(smooth, k, finite, structured)
        if main is None or any(_regular(pw.args[-1][0].xreplace(into), k, finite, structured) is None
                               for pw in pieces):
            continue
        rewritten = [(_T ** k * d if not _negative_t_power(_expand(d)) else _regular(d, k, finite, structured), f)
                     for d, f in scaled]
        if any(r is None for r, _ in rewritten):
            continue
        main += sp.Add(*[r * f for r, f in rewritten])
        for pw in pieces:
            branches = []
            for branch, cond in pw.args:
                moved = branch.xreplace(into)
                regular = _regular(moved, k, finite, structured)
                branches.append((regular if regular is not None else _T ** k * moved, cond.xreplace(into)))
            main += sp.Piecewise(*branches)
        return Compactified(k, main + _T ** k * fixed, w)
    return None


def _with_values(expr, parameters):
    """expr with the parameters' values substituted (no traversal when it has none of them:
    subs walks a long Piecewise even then)."""
    expr = sp.sympify(expr)
    return expr.subs(parameters) if expr.free_symbols & set(parameters) else expr


def _unbounded(arg) -> bool:
    """Whether a function's argument may be unbounded near t = 0."""
    return arg.has(_T) and _negative_t_power(_expand(arg))


def _needs_infinity(expr) -> bool:
    """Whether the evaluation must carry infinite endpoints: a Piecewise with a condition on a
    coordinate outside the box, or a function other than sin/cos of an unbounded argument
    (arb cannot; mpmath.iv can)."""
    if any(cond.has(_T) for pw in expr.atoms(sp.Piecewise) for _, cond in pw.args):
        return True
    return any(not isinstance(f, (*_TRIG, sp.Piecewise)) and any(_unbounded(a) for a in f.args)
               for f in expr.atoms(sp.Function))


def _scalar_argument(pw, coordinates):
    """(g, f) with pw = f(g(z)) for one scalar subexpression g (a distance …) and f a function
    of one variable s (a sympy Piecewise in s), or None."""
    s = _reserved("s")
    for g in sp.preorder_traversal(pw):
        if not isinstance(g, sp.Expr) or g.is_number or isinstance(g, sp.Piecewise):
            continue
        f = pw.xreplace({g: s})
        if not f.free_symbols & set(coordinates):
            return g, (s, f)
    return None


class _Table:
    """A certified 1-D table of a Piecewise factor F = f(g(z)) over the search box: the range
    [e₀, e_N] ⊇ g(box) cut into cells [eᵢ, eᵢ₊₁] (the widest enclosure of f halved first, ≤
    CELLS cells), each with an enclosure of f over it. On a box, F is in the hull of the cells
    meeting g's enclosure there: nearly the exact range of F, where F's own enclosure takes the
    hull of its branches' enclosures (a smoothstep's polynomial branch is wide over a box
    straddling a step, however small)."""

    CELLS = 1024

    def __init__(self, g, edges, low, high):
        self.g, self.edges, self.low, self.high = g, edges, low, high

    @classmethod
    def build(cls, pw, q, evaluator):
        """The table of pw over q's search box, or None (pw not f(g), or f not finite on a cell).
        Its cells are kept in the persistent cache (synverify.cache): a deterministic function of
        f, g's range and the code."""
        found = _scalar_argument(pw, q.coordinates)
        if found is None:
            return None
        g, (s, f) = found
        ev = evaluator
        lo, hi = (np.asarray(b, float) for b in q.search_box)
        g_range = IntervalForm([g], q.coordinates, {}, ev)(ev.box(lo, hi))[0]
        a, b = ev.lower(g_range), ev.upper(g_range)
        if not (np.isfinite(a) and np.isfinite(b)):
            return None
        key = expression_key("exterior table", ev.name, forms_module.ARITHMETIC, str(cls.CELLS),
                             repr((float(a), float(b))), structure_digest([f, s]),
                             sources=(__file__, forms_module.__file__))
        stored = cache.get(key)
        if stored is not None and len(stored) % 24 == 8:
            cells = np.frombuffer(stored, dtype="<f8")
            n = len(cells) // 3
            edges, low, high = cells[:n + 1].copy(), cells[n + 1:2 * n + 1].copy(), cells[2 * n + 1:].copy()
            if (n and np.all(np.isfinite(cells)) and edges[0] == a and edges[-1] == b
                    and np.all(np.diff(edges) > 0) and np.all(low <= high)):   # else not a table of f on [a, b]
                return cls(g, edges, low, high)
        table = cls._cells(f, s, g, a, b, ev)
        if table is not None:
            cache.put(key, np.concatenate([table.edges, table.low, table.high]).astype("<f8").tobytes())
        return table

    @classmethod
    def _cells(cls, f, s, g, a, b, ev):
        """The table of f(s) on [a, b] (the build's work), or None."""
        form = IntervalForm([f], [s], {}, ev)

        def cell(a, b):
            value = form([ev.interval(a, b)])[0]
            low, high = ev.lower(value), ev.upper(value)
            width = high - low
            return (-width if np.isfinite(width) else -np.inf), a, b, low, high

        heap = [cell(a, b)]
        while len(heap) < cls.CELLS:
            widest = heap[0]
            span = max(c[4] for c in heap) - min(c[3] for c in heap)
            if np.isfinite(widest[0]) and -widest[0] <= 1e-3 * span:
                break
            _, a, b, _, _ = heapq.heappop(heap)
            mid = 0.5 * (a + b)
            if not a < mid < b:
                return None
            heapq.heappush(heap, cell(a, mid))
            heapq.heappush(heap, cell(mid, b))
        cells = sorted(heap, key=lambda c: c[1])
        low, high = np.array([c[3] for c in cells]), np.array([c[4] for c in cells])
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            return None
        return cls(g, np.array([c[1] for c in cells] + [cells[-1][2]]), low, high)

    @property
    def range(self):
        """The hull of the cells: F's values on the whole box lie in it."""
        return float(self.low.min()), float(self.high.max())

    @functools.cached_property
    def levels(self):
        """(low, high): the sparse table of cell minima and maxima — row ℓ, entry i is the min
        (max) over cells i … i + 2^ℓ − 1 (rows padded with ±inf beyond the cells they cover)."""
        low, high, levels = self.low, self.high, [(self.low, self.high)]
        width = 1
        while 2 * width <= len(self.low):
            low, high = np.minimum(low[:-width], low[width:]), np.maximum(high[:-width], high[width:])
            levels.append((np.pad(low, (0, len(self.low) - len(low)), constant_values=np.inf),
                           np.pad(high, (0, len(self.high) - len(high)), constant_values=-np.inf)))
            width *= 2
        return np.array([lv[0] for lv in levels]), np.array([lv[1] for lv in levels])

    def enclose_many(self, a, b):
        """(low, high) arrays: F's enclosure where g's is [a_k, b_k] for each k (a NaN end: the
        whole range), as :meth:`enclose` — the hull of the cells meeting it, by bisection and
        the sparse table :attr:`levels`."""
        undefined = ~(a <= b)
        a, b = np.where(undefined, self.edges[0], a), np.where(undefined, self.edges[-1], b)
        first = np.searchsorted(self.edges[1:], a, side="left")
        last = np.searchsorted(self.edges[:-1], b, side="right") - 1
        first, last = np.minimum(first, len(self.low) - 1), np.maximum(last, 0)
        first, last = np.minimum(first, last), np.maximum(first, last)
        level = np.frexp((last - first + 1).astype(float))[1] - 1   # ⌊log₂ count⌋, exactly
        other = last - (1 << level) + 1
        low, high = self.levels
        return (np.minimum(low[level, first], low[level, other]),
                np.maximum(high[level, first], high[level, other]))

    def enclose(self, ev, value):
        """F's enclosure where g's is ``value`` (the cells meeting it; every g of the box is
        in [e₀, e_N], so the clipped interval is enough)."""
        a, b = ev.lower(value), ev.upper(value)
        if not (a <= b):  # NaN: g undefined there, F still in its range
            a, b = self.edges[0], self.edges[-1]
        first = int(np.searchsorted(self.edges[1:], a, side="left"))
        last = int(np.searchsorted(self.edges[:-1], b, side="right")) - 1
        first, last = min(first, len(self.low) - 1), max(last, 0)
        if first > last:
            first, last = last, first
        return ev.interval(float(self.low[first:last + 1].min()), float(self.high[first:last + 1].max()))


class _Form:
    """tᵏ·E on a set S as an interval form in (t, w_S, z_{∖S}, u, y): each sin/cos of an
    unbounded argument is a symbol u, enclosed by [−1, 1] on a box that reaches t = 0 and by the
    function itself on the others; each bounded factor y = F(z_{∖S}) (``factors``: y → its
    :class:`_Table`) by the table's cells that g's enclosure on the box meets.
    Where the natural enclosure does not decide, the mean-value form f(m) + ∇f(X)·(X − m) over
    the product box of these (independent) symbols is used too."""

    def __init__(self, q, comp: Compactified, S, evaluator, factors=None):
        expr = comp.expr
        trig = sorted((f for f in expr.atoms(*_TRIG) if _unbounded(f.args[0])), key=sp.default_sort_key)
        self.bounded = {_reserved(f"u{i}"): f for i, f in enumerate(trig)}
        expr = expr.xreplace({f: u for u, f in self.bounded.items()})
        infinite = _needs_infinity(expr) or _negative_t_power(expr)
        self.evaluator = _unbounded_twin(evaluator) if infinite else evaluator
        rest = [c for j, c in enumerate(q.coordinates) if j not in S]
        symbols = [_T] + [comp.w[j] for j in S] + rest
        self.factors = [(y, table) for y, table in (factors or {}).items() if y in expr.free_symbols]
        variables = symbols + list(self.bounded) + [y for y, _ in self.factors]
        self.form = IntervalForm([expr], variables, {}, self.evaluator)
        self.trig = IntervalForm(trig, symbols, {}, self.evaluator) if trig else None
        self.arguments = (IntervalForm([table.g for _, table in self.factors], symbols, {}, self.evaluator)
                          if self.factors else None)
        self._expr, self._variables = expr, variables
        # the mean value theorem needs one branch, and a gradient finite on the box
        self.smooth = not switching_functions([expr]) and not _negative_t_power(expr)

    @functools.cached_property
    def gradient(self):
        """∇ of tᵏ·E in all the form's variables, compiled when a box first needs it."""
        return IntervalForm([self._expr], self._variables, {}, self.evaluator, gradient=True)

    def bounds(self, chart, a, b):
        """(lower, upper) float bounds of tᵏ·E on the region box [a, b] (numpy); NaN if undefined."""
        ev = self.evaluator
        slots = chart.slots(ev, a, b)
        own = list(slots)
        if self.trig is not None:
            slots += self.trig(own) if a[chart.region.lead] > 0 else [ev.interval(-1, 1)] * len(self.bounded)
        if self.arguments is not None:
            slots += [table.enclose(ev, g) for g, (_, table) in zip(self.arguments(own), self.factors)]
        value = self.form(slots)[0]
        low, high = ev.lower(value), ev.upper(value)
        if not self.smooth or (low > 0 or high < 0):
            return low, high
        mid = [ev.lower(v) + 0.5 * (ev.upper(v) - ev.lower(v)) for v in slots]
        if not np.all(np.isfinite(mid)):
            return low, high
        centre = [ev.interval(m, m) for m in mid]
        value = self.form(centre)[0]
        for g, v, m in zip(self.gradient(slots), slots, centre):
            value = value + g * (v - m)
        return max(low, ev.lower(value)) if np.isfinite(low) else ev.lower(value), \
            min(high, ev.upper(value)) if np.isfinite(high) else ev.upper(value)


    def bounds_of(self, chart, A, B):
        """(lower, upper) arrays of tᵏ·E on every box (rows of A, B): in one call of a batch
        evaluator, else box by box."""
        if self.evaluator.batch:
            return self.bounds_batch(chart, A, B)
        low, high = np.array([self.bounds(chart, a, b) for a, b in zip(A, B)], float).reshape(-1, 2).T
        return low, high

    def bounds_batch(self, chart, A, B):
        """:meth:`bounds` of every box (rows of A, B) at once (a batch evaluator): (lower, upper)
        arrays, NaN where undefined."""
        ev, n, lead = self.evaluator, len(A), chart.region.lead
        slots = chart.slots(ev, A, B)
        own = list(slots)
        if self.trig is not None:   # [−1, 1] on a box reaching t = 0
            t_lo, t_hi = bounds(self.trig(own), n)
            far = (A[:, lead] <= 0)[:, None]
            t_lo, t_hi = np.where(far, -1.0, t_lo), np.where(far, 1.0, t_hi)
            slots += [interval(t_lo[:, k], t_hi[:, k]) for k in range(t_lo.shape[1])]
        if self.arguments is not None:
            g_lo, g_hi = bounds(self.arguments(own), n)
            slots += [interval(*table.enclose_many(g_lo[:, k], g_hi[:, k])) for k, (_, table) in enumerate(self.factors)]
        low, high = (v[:, 0] for v in bounds(self.form(slots), n))
        with np.errstate(invalid="ignore"):
            open_rows = np.flatnonzero(~((low > 0) | (high < 0))) if self.smooth else np.arange(0)
        if not len(open_rows):
            return low, high
        all_lo, all_hi = bounds(slots, n)
        mid = all_lo[open_rows] + 0.5 * (all_hi[open_rows] - all_lo[open_rows])
        finite = np.all(np.isfinite(mid), axis=1)
        rows, mid = open_rows[finite], mid[finite]
        if not len(rows):
            return low, high
        box = [interval(all_lo[rows, k], all_hi[rows, k]) for k in range(all_lo.shape[1])]
        centre = [interval(m, m) for m in mid.T]
        value = self.form(centre)[0]
        for g, v, m in zip(self.gradient(box), box, centre):
            value = value + g * (v - m)
        m_lo, m_hi = (v[:, 0] for v in bounds([value], len(rows)))
        low[rows] = np.where(np.isfinite(low[rows]), np.fmax(low[rows], m_lo), m_lo)
        high[rows] = np.where(np.isfinite(high[rows]), np.fmin(high[rows], m_hi), m_hi)
        return low, high


def _unbounded_twin(evaluator):
    """The evaluator for an expression that must carry infinite endpoints, which arb cannot:
    crival with unbounded division for the verification's arb (many boxes per call); mpmath.iv
    for the re-check's crival (the arithmetic the verification did not use there); mpmath.iv
    carries them itself."""
    return {ARB.name: CRIVAL_UNBOUNDED, CRIVAL.name: MPMATH_IV}.get(evaluator.name, evaluator)


def _exact(ev, fraction):
    return ev.functions["_q"](fraction.numerator, fraction.denominator)


class _Chart:
    """One region: its box in (t, v, z), the intervals of w and z over a sub-box, and the
    region-wide decisions (which Piecewise branch, whether the whole region lies in 𝒳)."""

    SUBBOXES = 64

    def __init__(self, ext, region: Region):
        self.ext, self.region = ext, region
        self.sign = dict(zip(region.outside, region.signs))
        lo, hi = (np.array(b, float) for b in ext.q.search_box)
        t_max = np.nextafter(float(1 / max(ext.half[j] for j in region.outside)), np.inf)
        for j in region.outside:
            lo[j], hi[j] = 0.0, (t_max if j == region.lead else 1.0)
        self.box = lo, hi
        self.inside = not ext.constraints or self._decide(self._where) == "in"

    def slots(self, ev, a, b):
        """Intervals of (t, w_S, z_{∖S}) over the sub-box [a, b] (of a batch evaluator: over each
        box, rows of a and b): w_ℓ = σ, w_j = σ(v + t·h(1 − v))."""
        t = ev.interval(a[..., self.region.lead], b[..., self.region.lead])
        out = [t]
        for j in self.region.outside:
            if j == self.region.lead:
                out.append(ev.number(float(self.sign[j])))
            else:
                v = ev.interval(a[..., j], b[..., j])
                out.append(self.sign[j] * (v + t * self.ext.exact(ev, j)[1] * (1 - v)))
        d = a.shape[-1]
        return out + [ev.interval(a[..., j], b[..., j]) for j in range(d) if j not in self.region.outside]

    def z(self, a, b, ev=MPMATH_IV):
        """Intervals of z over the sub-box (infinite endpoints where t reaches 0): mpmath.iv's, or
        a batch evaluator's over each box (rows of a and b)."""
        r = self.region
        t = ev.interval(a[..., r.lead], b[..., r.lead])
        out = []
        for j in range(a.shape[-1]):
            c, h = self.ext.exact(ev, j)
            if j == r.lead:
                out.append(c + self.sign[j] / t)
            elif j in self.sign:
                out.append(c + self.sign[j] * (h + ev.interval(a[..., j], b[..., j]) * (1 / t - h)))
            else:
                out.append(ev.interval(a[..., j], b[..., j]))
        return out

    def where(self, a, b):
        return "in" if self.inside else self._where(a, b)

    def _where(self, a, b):
        """"in" / "out" / "partial": the sub-box against 𝒳's constraints — those free of S's
        coordinates in the chosen evaluator over the box, the others in mpmath.iv over z."""
        state = "in"
        for form, ev, inequality, far in self.ext.constraint_forms(self.region.outside):
            if far:
                box = self.z(a, b, ev)
            else:
                box = [ev.number(0.0) if j in self.sign else ev.interval(a[j], b[j]) for j in range(len(a))]
            for value, inequality_j in zip(form(box), inequality):
                low, high = ev.lower(value), ev.upper(value)
                if inequality_j:
                    if high < 0:
                        return "out"
                    if not low >= 0:
                        state = "partial"
                else:
                    if low > 0 or high < 0:
                        return "out"
                    state = "partial"
        return state

    def _decide(self, test):
        """The common answer of ``test(a, b)`` on sub-boxes covering the region (halved up to
        SUBBOXES times; "out" of 𝒳 agrees with anything), or None if they disagree or stay None."""
        lo, hi = self.box
        scale = np.where(hi > lo, hi - lo, 1.0)
        queue, answers, halvings = [(lo, hi)], set(), 0
        while queue:
            a, b = queue.pop()
            answer = test(a, b)
            if answer not in (None, "partial"):
                answers.add(answer)
                continue
            if halvings >= self.SUBBOXES:
                return None
            halvings += 1
            k = int(np.argmax((b - a) / scale))
            mid = 0.5 * (a[k] + b[k])
            left, right = b.copy(), a.copy()
            left[k], right[k] = mid, mid
            queue += [(a, left), (right, b)]
        answers.discard("out")
        return answers.pop() if len(answers) == 1 else None

    def condition(self, cond):
        """True / False if the Piecewise condition is decided on the whole region ∩ 𝒳, else None.
        A condition free of S's coordinates, where no constraint has them either, sees the same
        sub-boxes of z_{∖S} on every region of the set S: decided once for them all."""
        form = self.ext.condition_form(cond)
        moving = {self.ext.q.coordinates[j] for j in self.region.outside}
        shared = not (cond.free_symbols | {s for h, _ in self.ext.constraints for s in h.free_symbols}) & moving
        key = (cond, self.region.outside)
        if shared and key in self.ext.decided:
            return self.ext.decided[key]

        def test(a, b):
            if not self.inside and self._where(a, b) == "out":
                return "out"
            value = form(self.z(a, b))[0]
            low, high = MPMATH_IV.lower(value), MPMATH_IV.upper(value)
            return True if low == high == 1 else False if low == high == 0 else None

        decided = self.ext.decision(cond, self.region, lambda: self._decide(test))
        if shared:
            self.ext.decided[key] = decided
        return decided

    def resolve(self, expr):
        """Every Piecewise of ``expr`` replaced by the branch the region decides (else kept)."""
        def pick(pw):
            for index, (branch, cond) in enumerate(pw.args):
                decided = True if cond in (sp.true, True) else self.condition(cond)
                if decided is True:
                    return branch
                if decided is None:
                    return sp.Piecewise(*pw.args[index:])
            return pw
        return expr.replace(lambda e: isinstance(e, sp.Piecewise), pick)

    def points(self, Y):
        """Region coordinates (t, v, z) back to z (t > 0), in floats (witness candidates)."""
        Y = np.atleast_2d(Y)
        Z = Y.copy()
        r, centre, half = self.region, self.ext.centre, self.ext.half
        with np.errstate(all="ignore"):
            t = Y[:, r.lead]
            Z[:, r.lead] = float(centre[r.lead]) + self.sign[r.lead] / t
            for j in r.outside:
                if j != r.lead:
                    Z[:, j] = float(centre[j]) + self.sign[j] * (float(half[j]) + Y[:, j] * (1 / t - float(half[j])))
        return Z


class _SecondForms:
    """The second forms of tᵏ·E on one region, for the boxes its first form leaves (each
    compiled when a box first needs it, :meth:`_Exterior.second_form`): tᵏ·E carried into E's
    structure at the top power, tried on every box left; and, where tᵏ·E tends to 0 at t = 0 (a
    slow term vanishing beside a fast one), the lower powers down to ``bottom`` with the
    negative powers of t they leave, tried on the boxes left that touch t = 0 where the first
    form does not decide the box's face t = 0 either (splitting cannot help it there). Every
    one is tᵏ'·E for t > 0, so a box it decides has E's sign."""

    def __init__(self, ext, chart, expr, first, top, bottom):
        self.ext, self.chart, self.expr, self.first = ext, chart, expr, first
        self.powers = range(top, bottom - 1, -1)

    def form(self, j, build=True):
        S = self.chart.region.outside
        return self.ext.second_form(self.expr, S, j) if build else self.ext.second_form_built(self.expr, S, j)

    def batch(self) -> bool:
        """Whether a form built so far judges many boxes per call."""
        return any((f := self.form(j, build=False)) is not None and f.evaluator.batch for j in self.powers)

    def decide(self, A, B, rows, decided, stuck_faces=True):
        """{row: (low, high, power)} for the boxes ``rows`` (of A, B) that a second form decides
        (``decided(low, high)``, arrays -> mask); ``stuck_faces`` False tries the lower powers on
        every row as the top one."""
        out, left, stuck = {}, np.ones(len(rows), bool), None
        for j in self.powers:
            use = left.copy()
            if j < self.powers[0] and stuck_faces:
                stuck = self._stuck(A, B, rows, decided) if stuck is None else stuck
                use &= stuck
            if not use.any() or self.form(j) is None:
                continue
            low, high = self.form(j).bounds_of(self.chart, A[rows[use]], B[rows[use]])
            ok = decided(low, high)
            out.update({r: (lo, hi, j) for r, lo, hi in zip(rows[use][ok], low[ok], high[ok])})
            left[np.flatnonzero(use)[ok]] = False
        return out

    def _stuck(self, A, B, rows, decided):
        """Mask of the ``rows`` whose box touches t = 0 and whose face t = 0 the first form
        does not decide."""
        lead = self.chart.region.lead
        stuck = A[rows, lead] <= 0
        if stuck.any():
            face = B[rows[stuck]].copy()
            face[:, lead] = 0.0
            stuck[stuck] = ~decided(*self.first.bounds_of(self.chart, A[rows[stuck]], face))
        return stuck


@functools.lru_cache(maxsize=4096)
def _nonnegative(term) -> bool:
    """sympy proves the term ≥ 0 for real coordinates: every Piecewise branch, structurally
    (remembered: the regions of one set S ask it of the same terms)."""
    folded = sp.piecewise_fold(term)
    branches = [b for b, _ in folded.args] if isinstance(folded, sp.Piecewise) else [folded]
    real = {s: sp.Dummy(str(s), real=True) for s in term.free_symbols}
    return all(sp.sympify(b).xreplace(real).is_nonnegative is True for b in branches)


class _Exterior:
    """What every region of one design shares: the frame, the constraint form, compiled
    condition forms, compactifications and forms (cached by set S and expression)."""

    def __init__(self, q, evaluator):
        # a batch evaluator (the re-check's crival) evaluates the regions' forms, many boxes per
        # call; the box-by-box work (tables, floors, 𝒳's constraints on a box) runs in mpmath.iv
        self.q, self.batch = q, evaluator if evaluator.batch else None
        self.evaluator = MPMATH_IV if evaluator.batch else evaluator
        self.centre, self.half = _frame(q)
        self.constraints = [(_with_values(h, q.parameters), index < len(q.domain))
                            for index, h in enumerate(list(q.domain) + list(q.manifold))]
        self._constraint_forms, self._exact = {}, {}
        self._conditions, self._forms, self._floors = {}, {}, {}
        self._tables, self._symbols, self._factors = {}, {}, {}   # F -> table, F -> y, y -> table
        self.decided = {}   # (condition, S) -> region-wide decision shared by S's regions
        self._where, self._digests = None, {}   # the persistent cache's key parts

    def exact(self, ev, j):
        """(c_j, h_j) as the evaluator's enclosures of the exact fractions."""
        key = (ev.name, j)
        if key not in self._exact:
            self._exact[key] = (_exact(ev, self.centre[j]), _exact(ev, self.half[j]))
        return self._exact[key]

    def decision(self, cond, region, decide):
        """``decide()`` (True / False / None: the condition on the whole region ∩ 𝒳, a
        deterministic function of the condition, the region, the box, 𝒳, the evaluator that
        judges 𝒳's constraints and the code) through the persistent cache: a re-run in the other
        evaluator decides afresh."""
        if self._where is None:
            box = ",".join(float(v).hex() for bound in self.q.search_box for v in bound)
            self._where = f"{box} {_Chart.SUBBOXES} {structure_digest([h for h, _ in self.constraints])}"
        if cond not in self._digests:
            self._digests[cond] = structure_digest([cond])
        key = expression_key("exterior condition", self.evaluator.name, forms_module.ARITHMETIC, self._where,
                             str((region.outside, region.lead, region.signs)),
                             self._digests[cond], sources=(__file__, forms_module.__file__))
        stored = cache.get(key)
        answers = {"True": True, "False": False, "None": None}
        if stored is not None and stored.decode() in answers:
            return answers[stored.decode()]
        decided = decide()
        cache.put(key, str(decided).encode())
        return decided

    def constraint_forms(self, S):
        """[(form, evaluator, is-inequality per expression, far)]: the constraints free of S's
        coordinates (evaluated over the box, chosen evaluator), then the others (``far``: mpmath.iv
        over z, whose infinite endpoints it carries)."""
        if S not in self._constraint_forms:
            moving = {self.q.coordinates[j] for j in S}
            parts = []
            for far, ev in ((False, self.evaluator), (True, MPMATH_IV)):
                chosen = [(h, kind) for h, kind in self.constraints if bool(h.free_symbols & moving) == far]
                if chosen:
                    parts.append((IntervalForm([h for h, _ in chosen], self.q.coordinates, {}, ev), ev,
                                  [kind for _, kind in chosen], far))
            self._constraint_forms[S] = parts
        return self._constraint_forms[S]

    def condition_form(self, cond):
        if cond not in self._conditions:
            self._conditions[cond] = IntervalForm([sp.Piecewise((1, cond), (0, True))],
                                                  self.q.coordinates, {}, MPMATH_IV)
        return self._conditions[cond]

    def form(self, expr, S):
        """(Compactified, _Form) of tᵏ·expr on S, or (None, None) if not compactifiable."""
        key = (S, expr)
        if key not in self._forms:
            comp = compactify(expr, self.q, S, parameters={}, whole=frozenset(self._factors))
            self._forms[key] = (comp, None if comp is None else
                                _Form(self.q, comp, S, self.batch or self.evaluator, self._factors))
        return self._forms[key]

    def compactified(self, expr, S):
        """The Compactified of tᵏ·expr on S with the least finite k (no form), or None."""
        key = (S, expr, "compactified")
        if key not in self._forms:
            self._forms[key] = compactify(expr, self.q, S, parameters={}, whole=frozenset(self._factors))
        return self._forms[key]

    def second_form(self, expr, S, k):
        """tᵏ·expr on S with tᵏ carried into expr's structure (:func:`_lifted`), and with the
        negative powers of t that are left when k is below the least finite power (evaluated
        with unbounded division; a term ≥ 0 that grows faster than tᵏ then encloses as
        [a/t, ∞] near t = 0): a _Form for lower bounds only, or None."""
        key = (S, expr, k, "structured")
        if key not in self._forms:
            comp = compactify(expr, self.q, S, parameters={}, whole=frozenset(self._factors), at=k, structured=True)
            self._forms[key] = None if comp is None else _Form(self.q, comp, S, self.batch or self.evaluator,
                                                               self._factors)
        return self._forms[key]

    def second_form_built(self, expr, S, k):
        """The :meth:`second_form` if a box has needed it already, else None."""
        return self._forms.get((S, expr, k, "structured"))

    def bound_factors(self, term, moving):
        """The term with each Piecewise factor F = f(g) free of the coordinates ``moving``
        (outside the box) that multiplies a non-constant factor — a smoothstep weight of a
        distance times a trigonometric polynomial — as a symbol y enclosed through F's
        :class:`_Table`. Returns (term, {F: table} used)."""
        factors = sp.Mul.make_args(term)
        used = {}
        for f in factors:
            if (not isinstance(f, sp.Piecewise) or f.free_symbols & moving
                    or sp.Mul(*[g for g in factors if g is not f]).is_number):
                continue
            if f not in self._tables:
                self._tables[f] = _Table.build(f, self.q, self.evaluator)
                if self._tables[f] is not None:
                    self._symbols[f] = _reserved(f"y{len(self._symbols)}")
                    self._factors[self._symbols[f]] = self._tables[f]
            if self._tables[f] is not None:
                used[f] = self._tables[f]
        return term.xreplace({f: self._symbols[f] for f in used}), used

    FLOOR_BOXES = 2000

    def floor(self, term):
        """A certified lower bound of a term over the box ∩ 𝒳 (constraints on the term's own
        coordinates only: a superset), by best-first splitting of the box with the lowest lower
        bound (≤ FLOOR_BOXES boxes, the chosen evaluator); −inf if some box stays undefined."""
        if term in self._floors:
            return self._floors[term]
        coords = self.q.coordinates
        F = [j for j, c in enumerate(coords) if c in term.free_symbols]
        symbols = [coords[j] for j in F]
        ev = self.evaluator
        form = IntervalForm([term], symbols, {}, ev)
        own = [sp.sympify(h).subs(self.q.parameters) for h in self.q.domain]
        own = [h for h in own if h.free_symbols <= set(symbols)]
        where = IntervalForm(own, symbols, {}, ev) if own else None
        lo, hi = (np.asarray(b, float)[F] for b in self.q.search_box)
        scale = np.where(hi > lo, hi - lo, 1.0)

        def lower(a, b):
            box = ev.box(a, b)
            if where is not None and any(ev.upper(v) < 0 for v in where(box)):
                return None  # outside 𝒳
            value = ev.lower(form(box)[0])
            return value if np.isfinite(value) else -np.inf

        heap, counter, best = [], 0, np.inf
        first = lower(lo, hi)
        if first is not None:
            heap.append((first, 0, lo, hi))
        for _ in range(self.FLOOR_BOXES):
            if not heap or heap[0][0] >= best - 1e-6 * (1 + abs(best)):
                break
            _, _, a, b = heapq.heappop(heap)
            best = min(best, ev.upper(form(ev.box((a + b) / 2, (a + b) / 2))[0]) if lower(
                (a + b) / 2, (a + b) / 2) is not None else best)
            k = int(np.argmax((b - a) / scale))
            mid = 0.5 * (a[k] + b[k])
            left, right = b.copy(), a.copy()
            left[k], right[k] = mid, mid
            for box in ((a, left), (right, b)):
                value = lower(*box)
                if value is not None:
                    counter += 1
                    heapq.heappush(heap, (value, counter, *box))
        self._floors[term] = heap[0][0] if heap else np.inf
        return self._floors[term]

    def carried(self, term, S) -> bool:
        """Whether the evaluators can carry the term to t = 0 on S as it is."""
        moved = term.xreplace({self.q.coordinates[j]: _w_symbol(j) / _T for j in S})
        return not _needs_infinity(moved)


@dataclasses.dataclass
class ExteriorResult:
    """What the exterior argument established, region by region."""

    status: str                    # proved / refuted / undecided / not compactifiable
    k: dict = dataclasses.field(default_factory=dict)
    proved_regions: int = 0
    regions: int = 0
    undecided: list = dataclasses.field(default_factory=list)   # region descriptions
    witness: np.ndarray | None = None
    lower_bound: float = np.inf     # min over regions of the lower bound of tᵏ·E (positivity)
    boxes: int = 0
    seconds: float = 0.0
    stopped: str = ""               # why regions were left undecided: the box budget or the safety stop
    evaluator: str = ARB.name
    fallback: int = 0               # regions needing infinite endpoints, evaluated in the twin
    resolved: int = 0               # regions on which every Piecewise was decided region-wide
    dropped: dict = dataclasses.field(default_factory=dict)     # term -> regions it was left out on
    floored: dict = dataclasses.field(default_factory=dict)     # term -> [lower bound, regions]
    bounded: dict = dataclasses.field(default_factory=dict)     # factor -> [g, cells, range, regions]

    @classmethod
    def joined(cls, results) -> "ExteriorResult":
        """One argument from the parts' (each over its part's coordinates, as for F ≠ 0 outside a
        product box, where some part's coordinates leave its box): proved when every part's is,
        else undecided; regions, boxes and times add up."""
        status = "proved" if all(r.status == "proved" for r in results) else "undecided"
        return cls(status, {k: v for r in results for k, v in r.k.items()},
                   sum(r.proved_regions for r in results), sum(r.regions for r in results),
                   [u for r in results for u in r.undecided], None, min(r.lower_bound for r in results),
                   sum(r.boxes for r in results), sum(r.seconds for r in results),
                   "; ".join(dict.fromkeys(r.stopped for r in results if r.stopped)),
                   " and ".join(dict.fromkeys(r.evaluator for r in results)), sum(r.fallback for r in results),
                   sum(r.resolved for r in results))

    def summary(self) -> dict:
        twin = "mpmath.iv" if self.evaluator.startswith("crival") else "crival, unbounded division,"
        evaluator = self.evaluator + (f" ({twin} on {self.fallback} regions needing infinite endpoints)"
                                      if self.fallback else "")
        return {"status": self.status, "scaling_powers": self.k, "regions": self.regions,
                "regions_proved": self.proved_regions, "undecided_regions": self.undecided[:10],
                "boxes_evaluated": self.boxes, "seconds": round(self.seconds, 3),
                **({"stopped": self.stopped} if self.stopped else {}), "evaluator": evaluator,
                "piecewise_resolved": f"{self.resolved} regions: every Piecewise condition decided on "
                                      "the whole region (mpmath.iv, its branch substituted)",
                "dropped_terms": [{"term": term, "regions": n, "why": "≥ 0 branch by branch (sympy), "
                                   "so left out of the first form's lower bound (the second forms "
                                   "keep it)"} for term, n in self.dropped.items()],
                "floored_terms": [{"term": term, "lower_bound": low, "regions": n, "why": "free of the "
                                   "coordinates outside the box there: bounded below on the box ∩ 𝒳 by "
                                   "paving, replaced by that bound"} for term, (low, n) in self.floored.items()],
                "bounded_factors": [{"factor": f, "argument": g, "cells": cells, "range": list(span),
                                     "regions": n, "why": "a Piecewise factor f(g) free of the "
                                     "coordinates outside the box there: enclosed on each box by the "
                                     "cells of its certified table of f that g's enclosure meets"}
                                    for f, (g, cells, span, n) in self.bounded.items()],
                "method": "compactification z_S = c_S + w/t of each region outside the search box"}


class _Paving:
    """Splitting of one box until ``test(lo, hi, depth)`` says "done" for each box; ``test``
    returns ("done" | "split" | witness point, key), the key ordering the halves in the best-first
    turns of a :class:`~synverify.proof.paving.Queue`, the shallowest box taking the others.
    Resumable: :meth:`run` goes on from the boxes the last run left."""

    def __init__(self, test, lo, hi, max_depth, batch=1):
        self.test, self.max_depth, self.batch = test, max_depth, batch
        self.scale = np.where(hi > lo, hi - lo, 1.0)
        self.queue, self.capped = Queue(), False
        self.queue.push(-np.inf, 0, (lo, hi, 0))

    def run(self, max_boxes, deadline):
        """At most ``max_boxes`` more boxes, and none after the safety stop's ``deadline`` (a
        ``time.perf_counter`` value): (complete, boxes, witness-or-None). ``test(A, B, depths)``
        judges the boxes of a batch (rows of A, B) at once."""
        boxes = 0
        while self.queue:
            if boxes >= max_boxes or time.perf_counter() > deadline:
                return False, boxes, None
            taken = self.queue.batch(min(self.batch, max_boxes - boxes))
            boxes += len(taken)
            advance(len(taken))
            A, B = np.array([t[0] for t in taken]), np.array([t[1] for t in taken])
            for (a, b, depth), (verdict, key) in zip(taken, self.test(A, B, [t[2] for t in taken])):
                if isinstance(verdict, np.ndarray):
                    return False, boxes, verdict
                if verdict != "done":
                    self._split(a, b, depth, key)
        return not self.capped, boxes, None

    def _split(self, a, b, depth, key):
        """Halve the box along its widest side (relative to the region's box), or leave it
        undecided at the depth limit."""
        if depth >= self.max_depth * len(a):
            self.capped = True  # left undecided; keep looking for a witness elsewhere
            return
        k = int(np.argmax((b - a) / self.scale))
        mid = 0.5 * (a[k] + b[k])
        left_hi, right_lo = b.copy(), a.copy()
        left_hi[k], right_lo[k] = mid, mid
        key = key if np.isfinite(key) else -np.inf
        self.queue.push(key, depth + 1, (a, left_hi, depth + 1))
        self.queue.push(key, depth + 1, (right_lo, b, depth + 1))


WIDE_BATCH = 256
"""Boxes a batch evaluator judges per call in one region (regions are small: a few thousand boxes)."""
NARROW_BATCH = 64
"""Boxes a box-by-box evaluator (arb) judges per call: the call's own work (𝒳's states, the
masks, the witness candidates) shared by many boxes; a complete region's tree is the same for
any batch (every box of it is judged), so only a stop may fall elsewhere. Paper's Ψ exterior,
42 602 boxes: 15.2 s one by one, 5.4–8.0 s by 64."""


FIRST_PASS = 2000
"""Boxes each region may use before every other region has had its turn."""


def _each_region(all_regions, budget, result, prepare):
    """``prepare(region)`` gives a string (why the region is undecided before any box) or a
    resumable ``solve(max_boxes, deadline) -> (complete, boxes, witness)``. A first pass gives
    every region at most FIRST_PASS boxes; then the undecided ones go on, pass after pass, each
    with a fair share of what is left of the box budget (what a region leaves unused goes to the
    others in the next pass), until no region can use more; stops at a witness, or at the
    budget's wall-clock safety stop (``result.stopped`` says which stop left regions undecided)."""
    start = time.perf_counter()
    deadline = math.inf if budget.seconds is None else start + budget.seconds
    result.regions = len(all_regions)
    solvers, pending = {}, []
    for region in all_regions:
        solvers[region] = prepare(region)
        (result.undecided if isinstance(solvers[region], str) else pending).append(
            solvers[region] if isinstance(solvers[region], str) else region)
    cap, working = FIRST_PASS, True
    while pending and working and result.boxes < budget.max_boxes and time.perf_counter() < deadline:
        undecided, working = [], False
        for index, region in enumerate(pending):
            left = len(pending) - index
            boxes = max(1, (budget.max_boxes - result.boxes) // left)
            complete, used, witness = solvers[region](boxes if cap is None else min(cap, boxes), deadline)
            result.boxes += used
            working |= used > 0 and not complete
            if witness is not None:
                result.status, result.witness = "refuted", witness
                result.seconds = time.perf_counter() - start
                return
            if complete:
                result.proved_regions += 1
            else:
                undecided.append(region)
        pending, cap = undecided, None
    result.undecided += pending
    result.stopped = budget.stop(result.boxes, start) if pending else ""
    result.status = "proved" if result.proved_regions == result.regions else "undecided"
    result.seconds = time.perf_counter() - start


def _bounded_terms(ext, result, expr, moving) -> list:
    """The terms of ``expr`` with each bounded Piecewise factor free of the ``moving``
    coordinates replaced by a symbol its certified table encloses (:meth:`_Exterior.bound_factors`;
    an identity on the region: two-sided, so for positivity and for non-vanishing alike),
    counted in ``result``."""
    out = []
    for term in sp.Add.make_args(expr):
        term, used = ext.bound_factors(term, moving)
        for f, table in used.items():
            result.bounded.setdefault(str(f), [str(table.g), len(table.low), table.range, 0])[3] += 1
        out.append(term)
    return out


def exterior_positive(q, expr, margin, budget=PavingBudget(), k_min=1, evaluator=ARB):
    """Prove tᵏ·E > 0 on every region outside the search box (so E > 0 there, and E ≥ α·t⁻ᵏ
    grows like ‖z‖ᵏ when k ≥ 1), or find a far point where the float ``margin`` ≤ 0.

    ``k_min`` = 1 asks for growth (C1); 0 for positivity alone. ``evaluator``: :data:`ARB`, or
    :data:`MPMATH_IV` for the independent re-run."""
    ext = _Exterior(q, evaluator)
    result = ExteriorResult("undecided", evaluator=evaluator.name)
    names = [str(c) for c in q.coordinates]
    expr = _with_values(expr, q.parameters)
    cq = q.compiled()

    def prepare(region):
        chart = _Chart(ext, region)
        resolved = chart.resolve(expr)
        result.resolved += not resolved.has(sp.Piecewise) and expr.has(sp.Piecewise)
        kept, dropped, moving = [], [], {q.coordinates[j] for j in region.outside}
        for term in _bounded_terms(ext, result, resolved, moving):
            if term.has(sp.Piecewise) and not term.free_symbols & moving:
                low = ext.floor(term)
                if np.isfinite(low):
                    result.floored.setdefault(str(term), [low, 0])[1] += 1
                    kept.append(sp.Rational(Fraction(low)) if low < 0 else sp.Integer(0))
                    continue
            if not ext.carried(term, region.outside) and _nonnegative(term):
                result.dropped[str(term)] = result.dropped.get(str(term), 0) + 1
                dropped.append(term)
            else:
                kept.append(term)
        comp, form = ext.form(sp.Add(*kept), region.outside)
        whole = sp.Add(*kept, *dropped)
        top = -1 if comp is None else comp.k
        if dropped:   # the whole E may need a higher power than E_rest
            top = max(top, getattr(ext.compactified(whole, region.outside), "k", -1))
        if comp is None or top < k_min:
            return region.describe(names) + (": not compactifiable" if comp is None
                                             else f": no growth (k = {top})")
        key = ",".join(names[j] for j in region.outside)
        result.fallback += form.evaluator is not evaluator
        lowest, k_used = [np.inf], [top]
        # the first form proves a box only after the second forms where its power is below
        # the growth the rest of E shows (E_rest without its dropped terms, k = 0 < 1)
        last = comp.k < max(k_min, 1) <= top
        # the second forms keep the dropped terms (unbounded division carries them: a term ≥ 0
        # encloses as [a, ∞]) and stop at t·E (growth kept)
        second = _SecondForms(ext, chart, whole, form, top, max(k_min, 1))

        def solve(max_boxes, deadline):
            complete, boxes, witness = paving.run(max_boxes, deadline)
            if complete and np.isfinite(lowest[0]):  # a region 𝒳 misses (every box "out") sets no power
                result.k[key] = min(result.k.get(key, k_used[0]), k_used[0])
                result.lower_bound = min(result.lower_bound, lowest[0])
            return complete, boxes, witness

        def test(A, B, depths):
            """Per box: done (outside 𝒳, or tᵏ·E > 0 proved), a witness z (the box's midpoint,
            a candidate once per round of halvings or where tᵏ·E ≤ 0 is certain, in 𝒳 with
            margin ≤ 0), or split; the key is the lower bound (best first)."""
            n, d = A.shape
            state = [chart.where(a, b) for a, b in zip(A, B)]
            inside = np.flatnonzero(np.asarray(state) != "out")
            low, high = np.full(n, np.nan), np.full(n, np.nan)
            if len(inside):
                low[inside], high[inside] = form.bounds_of(chart, A[inside], B[inside])
            with np.errstate(invalid="ignore"):
                first = (low > 0) & (comp.k >= k_min)
                proved = first & (not last)
                if proved.any():
                    k_used[0] = min(k_used[0], comp.k)
                turn = inside[np.asarray(depths)[inside] % d == 0]   # once per round of halvings
                for r, (lo, _, j) in second.decide(A, B, turn[~proved[turn]], lambda lo, hi: lo > 0,
                                                   stuck_faces=not last).items():
                    proved[r], low[r], k_used[0] = True, lo, min(k_used[0], j)
                if second.batch():   # from the first second form in crival on: many boxes per call
                    paving.batch = WIDE_BATCH
                if last and (first & ~proved).any():
                    k_used[0] = min(k_used[0], comp.k)
                    proved |= first
                candidate = ~proved & ((np.asarray(depths) % d == 0) | (high <= 0))
            if proved[inside].any():
                lowest[0] = min(lowest[0], float(low[inside][proved[inside]].min()))
            mid = (A + B) / 2
            values = np.full(n, np.nan)
            rows = inside[candidate[inside] & (mid[inside, region.lead] > 0)]
            if len(rows):
                Z = chart.points(mid[rows])
                ok = cq.in_domain(Z)
                with np.errstate(all="ignore"):
                    values[rows[ok]] = margin(Z[ok])
                witnesses = dict(zip(rows, Z))
            out = []
            for k in range(n):
                if state[k] == "out":
                    out.append(("done", 0.0))
                elif proved[k]:
                    out.append(("done", low[k]))
                elif np.isfinite(values[k]) and values[k] <= 0:
                    out.append((witnesses[k], low[k]))
                else:
                    out.append(("split", low[k]))
            return out

        paving = _Paving(test, *chart.box, budget.max_depth, WIDE_BATCH if form.evaluator.batch else NARROW_BATCH)
        return solve

    _each_region(regions(q), budget, result, prepare)
    result.undecided = [r.describe(names) if isinstance(r, Region) else r for r in result.undecided]
    return result


def exterior_nonzero(q, exprs, budget=PavingBudget(), coordinates=None, evaluator=ARB):
    """Prove that on every region outside the search box some expression of ``exprs`` is
    non-zero: on each box some t^{k_i}·E_i has an enclosure without 0. With ``coordinates``
    (expressions that depend on those coordinates only, e.g. h(x)), the regions are those where
    only they leave the box: the statement is then "E ≠ 0 wherever these coordinates do"."""
    ext = _Exterior(q, evaluator)
    result = ExteriorResult("undecided", evaluator=evaluator.name)
    names = [str(c) for c in q.coordinates]
    wanted = None if coordinates is None else {q.coordinates.index(c) for c in coordinates}
    if wanted is not None and any(sp.sympify(e).free_symbols & (set(q.coordinates) - set(coordinates))
                                  for e in exprs):
        wanted = None
    exprs = [_with_values(e, q.parameters) for e in exprs]

    def prepare(region):
        chart = _Chart(ext, region)
        resolved = [chart.resolve(e) for e in exprs]
        result.resolved += any(e.has(sp.Piecewise) for e in exprs) and not any(
            e.has(sp.Piecewise) for e in resolved)
        moving = {q.coordinates[j] for j in region.outside}
        bounded = [sp.Add(*_bounded_terms(ext, result, e, moving)) for e in resolved]
        forms = [ext.form(e, region.outside)[1] for e in bounded]
        if any(f is None for f in forms):
            return region.describe(names) + ": not compactifiable"
        result.fallback += any(f.evaluator is not evaluator for f in forms)

        def test(A, B, depths):
            """Per box: done where outside 𝒳 or some tᵏ·Eᵢ ≠ 0 is proved, else split (the
            largest first)."""
            done = np.array([chart.where(a, b) == "out" for a, b in zip(A, B)], bool)
            for form in forms:
                rows = np.flatnonzero(~done)
                if not len(rows):
                    break
                low, high = form.bounds_of(chart, A[rows], B[rows])
                with np.errstate(invalid="ignore"):
                    done[rows[(low > 0) | (high < 0)]] = True
            keys = -np.prod(B - A, axis=1)
            return [("done", 0.0) if d else ("split", float(k)) for d, k in zip(done, keys)]

        batch = any(form.evaluator.batch for form in forms)
        return _Paving(test, *chart.box, budget.max_depth, WIDE_BATCH if batch else NARROW_BATCH).run

    _each_region([r for r in regions(q) if wanted is None or set(r.outside) <= wanted], budget, result,
                 prepare)
    result.undecided = [r.describe(names) if isinstance(r, Region) else r for r in result.undecided]
    return result
