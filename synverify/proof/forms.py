"""Interval forms: sympy expressions compiled once into functions of intervals.

Two evaluators share one translation of the expression tree, so a claim proved by one can be
re-checked by the other (``synverify recheck``):

- :data:`ARB` — python-flint's arb balls (every operation rounds outward), used by the engine;
- :data:`MPMATH_IV` — mpmath's endpoint intervals (``mpmath.iv``), slower and independent;
  atan, tanh, sinh and cosh, which ``mpmath.iv`` lacks, from their monotonicity.

The translation makes the enclosures tight and sound where plain operator overloading is not:
integer powers from the endpoints (arb's ``**`` gives NaN on a ball around 0, and x·x of
[−1, 2] is [−2, 4] in any interval arithmetic), rationals as exact quotients (never a Python
float 1/3), Piecewise as the branch its condition certainly selects — or the union of both
where the condition is undecided on the box — and log/sqrt/fractional powers undefined (NaN,
or the whole line for mpmath) where their argument may leave their domain. An enclosure that
is not finite proves nothing; callers split the box or say *undecided*.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import math

import flint
import mpmath
import numpy as np
import sympy as sp
from flint import arb

from ..model.compiled import expression_key, lambdify_by_key, structure_digest

__all__ = ["Evaluator", "ARB", "MPMATH_IV", "IntervalForm", "compile_form", "to_arb", "enclose",
           "IntervalUndecided", "NotCompilable", "switching_functions", "BranchGuard", "gauss_tail"]


class IntervalUndecided(ArithmeticError):
    """An enclosure is too wide (or undefined) to decide what was asked."""


class NotCompilable(TypeError):
    """The expression has a construct the interval evaluators do not implement (an
    unevaluated derivative, an equality condition …): the engine does not apply to it."""


class _ipow(sp.Function):
    """x**n for an integer n, evaluated from the endpoints."""


class _q(sp.Function):
    """The exact rational p/q."""


class gauss_tail(sp.Function):
    """gauss_tail(m, t, a) = t⁻ᵐ·exp(−a/t²) for an integer m and t > 0 (only t > 0 is
    claimed: t = 0 is the compactified exterior's point at infinity). Where t reaches 0 the
    natural enclosure is 0·∞; for a > 0 the function tends to 0 there and, on t ∈ (0, t₁],

        0 < t⁻ᵐ·e^{−a/t²} ≤ t₁⁻ᵐ·e^{−a/t₁²}   if m ≤ 0 or m·t₁² ≤ 2a (increasing in t up to
                                               t² = 2a/m: d/dt log = −m/t + 2a/t³),
        0 < t⁻ᵐ·e^{−a/t²} ≤ (m/(2e·a))^{m/2}     if m > 0 (max over t, at t² = 2a/m),

    both decreasing in a, so the evaluators take them at a's enclosure (:func:`_tail`)."""

    def fdiff(self, argindex=1):
        m, t, a = self.args
        if argindex == 2:   # −m t⁻ᵐ⁻¹ e + 2a t⁻ᵐ⁻³ e
            return -m * gauss_tail(m + 1, t, a) + 2 * a * gauss_tail(m + 3, t, a)
        if argindex == 3:
            return -gauss_tail(m + 2, t, a)
        raise sp.ArgumentIndexError(self, argindex)


class _pw(sp.Function):
    """_pw(condition, a, b): a where the condition holds, b where it does not.

    Printed lazily: the condition is evaluated first, then a unless it is certainly false and
    b unless it is certainly true (``None`` in their place), so a decided condition skips the
    other branch's work; each condition has its own name, as a branch may hold another _pw."""

    def _pythoncode(self, printer):  # the printer lambdify uses with a dict of functions
        condition, a, b = (printer._print(arg) for arg in self.args)
        # named by what it prints: a _pw nested in a or b prints less, so it never shares the name
        c = "_pw_condition_" + hashlib.sha256("\0".join((condition, a, b)).encode()).hexdigest()[:12]
        return f"_pw(({c} := {condition}), (({a}) if {c} != 0 else None), (({b}) if {c} != 1 else None))"


class _when(sp.Function):
    """_when(c, side, e): a subexpression needed only in one branch of Piecewise with the
    condition c — side 0 the branch taken unless c is certainly false, 1 unless it is certainly
    true — computed only then (None otherwise, where that branch is skipped too)."""

    def _pythoncode(self, printer):
        condition, side, expr = self.args
        skip = 0 if side == 0 else 1
        return f"(({printer._print(expr)}) if {printer._print(condition)} != {skip} else None)"


def _branch_guards(replacements, reduced):
    """{symbol: (condition, side)} for the common subexpressions of ``sp.cse`` needed only in
    one branch of Piecewise whose condition is an earlier subexpression computed everywhere;
    the others are computed everywhere. A reverse pass: a subexpression's uses are known when
    it is reached, those inside a guarded one counting as that one's branch."""
    index = {symbol: i for i, (symbol, _) in enumerate(replacements)}
    never = set()
    while True:
        uses = {symbol: set() for symbol in index}
        guards = {}

        def visit(expr, context):
            if expr in uses:
                uses[expr].add(context)
            elif isinstance(expr, _pw) and expr.args[0] in index:
                condition, a, b = expr.args
                visit(condition, context)
                visit(a, (condition, 0))
                visit(b, (condition, 1))
            else:
                for arg in expr.args:
                    visit(arg, context)

        for expr in reduced:
            visit(expr, None)
        for symbol, expr in reversed(replacements):
            (context,) = uses[symbol] if len(uses[symbol]) == 1 else (None,)
            if context is not None and symbol not in never and index[context[0]] < index[symbol]:
                guards[symbol] = context
            visit(expr, guards.get(symbol))
        conditional = {symbol for symbol, (condition, _) in guards.items() if condition in guards}
        if not conditional:
            return guards
        never |= conditional  # a guard's condition must itself be computed everywhere


def _lazy_cse(exprs):
    """``sp.cse`` for the generated code, with :func:`_branch_guards`' subexpressions computed
    only where their branch is: a decided Piecewise condition skips the other branch's shared
    work too (lambdify's ``cse`` argument)."""
    replacements, reduced = sp.cse(exprs, list=False)
    guards = _branch_guards(replacements, reduced)
    return [(symbol, _when(*guards[symbol], expr) if symbol in guards else expr)
            for symbol, expr in replacements], reduced


class _sign(sp.Function):
    """_sign(d, strict): whether d ≥ 0 (d > 0 if strict) on the box: True, False or undecided."""


class _nonneg(sp.Function):
    """An argument sympy proves ≥ 0 (a sum of squares …): its enclosure is clipped at 0, so
    rounding below 0 does not make sqrt or log undefined."""


class _and(sp.Function):
    pass


class _or(sp.Function):
    pass


def _relational(rel):
    """A sympy relational or boolean as the translated tri-state test."""
    if rel in (sp.true, True):
        return sp.Integer(1)
    if rel in (sp.false, False):
        return sp.Integer(0)
    if isinstance(rel, sp.And):
        return _and(*[_relational(a) for a in rel.args])
    if isinstance(rel, sp.Or):
        return _or(*[_relational(a) for a in rel.args])
    if isinstance(rel, (sp.GreaterThan, sp.StrictGreaterThan)):
        return _sign(_translate(rel.lhs - rel.rhs), int(isinstance(rel, sp.StrictGreaterThan)))
    if isinstance(rel, (sp.LessThan, sp.StrictLessThan)):
        return _sign(_translate(rel.rhs - rel.lhs), int(isinstance(rel, sp.StrictLessThan)))
    raise TypeError(f"condition {rel} is not supported by the interval engine")


def _as_piecewise(step):
    """sign(d) and Heaviside(d) as the Piecewise they are, so that an undecided sign of d gives
    the hull of the values (lambdify prints them as float tests, copysign(1, d), which read a
    ball's midpoint: sign([−0.1, 0.2]) would be 1)."""
    d = step.args[0]
    if isinstance(step, sp.sign):
        return sp.Piecewise((1, d > 0), (-1, d < 0), (0, True))
    at_zero = step.args[1] if len(step.args) > 1 else sp.Rational(1, 2)
    return sp.Piecewise((1, d > 0), (0, d < 0), (at_zero, True))


def _translate(expr):
    """The expression with every construct the evaluators treat specially made explicit."""
    if isinstance(expr, _Rename):
        return _translate(expr.expr).xreplace(expr.back)
    expr = sp.sympify(expr)
    if expr.is_Rational and not expr.is_Integer:
        return _q(expr.p, expr.q)
    if expr.is_Float:  # lambdify would print 15 digits: its exact binary value instead
        exact = sp.Rational(expr)
        return exact if exact.is_Integer else _q(exact.p, exact.q)
    if not expr.args:
        return expr
    if isinstance(expr, (sp.sign, sp.Heaviside)):
        return _translate(_as_piecewise(expr))
    if isinstance(expr, (sp.floor, sp.ceiling, sp.frac)):
        raise TypeError(f"{expr.func.__name__} has no enclosure in the interval engine")
    if isinstance(expr, sp.Piecewise):
        (branch, cond), rest = expr.args[0], expr.args[1:]
        if cond in (sp.true, True) or not rest:
            return _translate(branch)
        return _pw(_relational(cond), _translate(branch), _translate(sp.Piecewise(*rest)))
    if isinstance(expr, (sp.log,)) and expr.args[0].is_nonnegative:
        return sp.log(_nonneg(_translate(expr.args[0])))
    if expr.is_Pow:
        base, exponent = _translate(expr.base), expr.exp
        if not exponent.is_Integer and expr.base.is_nonnegative:
            base = _nonneg(base)
        if exponent.is_Integer:
            return _ipow(base, exponent)
        if exponent.is_Rational and exponent.q == 2:
            return _ipow(sp.Function("sqrt")(base), exponent.p)
        return sp.Function("exp")(_translate(exponent) * sp.Function("log")(base))
    return expr.func(*[_translate(a) for a in expr.args])


@dataclasses.dataclass(frozen=True, eq=False)
class Evaluator:
    """One interval arithmetic: how to make intervals and the functions the translation calls."""

    name: str
    interval: object        # interval(lo, hi) -> an interval containing [lo, hi]
    number: object          # number(text or float) -> an interval containing it
    lower: object           # lower(v) -> float, a lower bound (NaN if v is not finite)
    upper: object
    functions: dict
    batch: bool = False     # intervals are arrays, one per box (synverify.proof.batch)

    def box(self, lo, hi):
        """The intervals of a box [lo, hi]; of a batch evaluator, of boxes (rows of lo, hi)."""
        if self.batch:
            lo, hi = np.atleast_2d(lo).T, np.atleast_2d(hi).T
        return [self.interval(a, b) for a, b in zip(lo, hi)]


# ---- arb ------------------------------------------------------------------------------------

_ZERO, _ONE = arb(0), arb(1)
_E = _ONE.exp()


_TINY = 2.2250738585072014e-308   # the smallest normal double


def _float_below(f: float, exact) -> float:
    """``f`` = float(exact) moved one step down if it rounded above ``exact``. At 53-bit
    precision (python-flint's and mpmath's default) only an underflow (|f| < the smallest normal
    double) or an overflow rounds, so only those are compared."""
    if abs(f) < _TINY or math.isinf(f):
        if f > exact:
            return math.nextafter(f, -math.inf)
    return f


def _float_above(f: float, exact) -> float:
    if abs(f) < _TINY or math.isinf(f):
        if f < exact:
            return math.nextafter(f, math.inf)
    return f


def _arb_lower(v):
    if not v.is_finite():
        return math.nan
    low = v.lower()
    return _float_below(float(low), low)


def _arb_upper(v):
    if not v.is_finite():
        return math.nan
    high = v.upper()
    return _float_above(float(high), high)


def _arb_abs(v):
    if not v.is_finite():
        return v
    if v >= _ZERO:
        return v
    if v <= _ZERO:
        return -v
    return _ZERO.union(v.abs_upper()).nonnegative_part()


def _arb_ipow(v, n):
    v = v if type(v) is arb else arb(v)  # an int or float constant of the expression
    if n == 2:
        return _arb_square(v)
    if n == 1:
        return v
    if n < 0:
        return 1 / _arb_ipow(v, -n)
    if n == 0:
        return _ONE
    if not v.is_finite():
        return arb.nan()
    n = int(n)
    if n % 2 == 0:
        v = _arb_abs(v)
    low, high = v.lower(), v.upper()
    result = _arb_power_of_point(low, n).union(_arb_power_of_point(high, n))
    return result.nonnegative_part() if n % 2 == 0 else result


def _arb_square(v):
    """v² from the bounds of |v|: [l², u²] with l = min |v| (0 if v contains 0), u = max |v|;
    the squares most forms are made of, so the one power with its own short path."""
    if not v.is_finite():
        return arb.nan()
    low, high = v.abs_lower(), v.abs_upper()
    out = (_ONE * (low * low)).union(_ONE * (high * high))  # × 1 rounds as the general power does
    return out if out >= _ZERO else out.nonnegative_part()  # the union's rounding may dip below 0


def _arb_power_of_point(v, n):
    result, square = _ONE, v
    while n:
        if n & 1:
            result = result * square
        square = square * square
        n >>= 1
    return result


def _arb_sign(d, strict):
    if not d.is_finite():
        return None
    if d > _ZERO or (not strict and d >= _ZERO):
        return True
    if d < _ZERO or (strict and d <= _ZERO):
        return False
    return None


def _arb_pw(condition, a, b):
    if condition is True or condition == 1:
        return a
    if condition is False or condition == 0:
        return b
    a, b = arb(a), arb(b)
    return a.union(b) if a.is_finite() and b.is_finite() else arb.nan()


def _tri_and(*parts):
    parts = [p if p is None else bool(p) for p in parts]
    if any(p is False for p in parts):
        return False
    return None if any(p is None for p in parts) else True


def _tri_or(*parts):
    parts = [p if p is None else bool(p) for p in parts]
    if any(p is True for p in parts):
        return True
    return None if any(p is None for p in parts) else False


def _arb_minmax(pick):
    def fn(*args):
        args = [a if isinstance(a, arb) else arb(a) for a in args]  # Max(N, 0) passes the integer 0
        out = args[0]
        for a in args[1:]:
            out = pick(out, a)
        return out
    return fn


def _arb_interval(lo, hi):
    """A ball containing [lo, hi]: mid m = (lo + hi)/2 and radius r ≥ max(hi − m, m − lo) in
    floating point (each difference rounded to nearest, so one ulp up bounds it), which arb
    rounds up again; the union of the endpoints where that fails (an infinite or NaN one)."""
    lo, hi = float(lo), float(hi)
    if lo == hi:
        return arb(lo)
    mid = 0.5 * (lo + hi)
    rad = math.nextafter(max(hi - mid, mid - lo), math.inf)
    if lo <= mid <= hi and rad < math.inf:
        return arb(mid, rad)
    return arb(lo).union(arb(hi))


def _arb_unary(method):
    """method(v) on a ball; a Python number (a constant the translation left as an int or
    float) is made an exact ball first."""
    def fn(v):
        return method(v if type(v) is arb else arb(v))
    return fn


def _arb_sqrt(v):
    v = v if type(v) is arb else arb(v)  # an int or float constant of the expression
    return v.sqrt() if v.is_finite() and v >= _ZERO else arb.nan()


def _arb_log(v):
    v = v if type(v) is arb else arb(v)  # an int or float constant of the expression
    return v.log() if v.is_finite() and v > _ZERO else arb.nan()


def _arb_nonneg(v):
    v = v if type(v) is arb else arb(v)  # an int or float constant of the expression
    return v.nonnegative_part() if v.is_finite() else v


@functools.lru_cache(maxsize=4096)
def _arb_q(p, q):
    """The ball of the exact rational p/q (cached: the generated code asks for it per call)."""
    return arb(p) / arb(q)


def _tail(m, t, a, ev, ipow, square, sqrt, exp, e, hull0, unbounded):
    """gauss_tail(m, t, a) (:class:`gauss_tail`) over the intervals t, a (t's points ≤ 0 are not
    the function's), composed of one evaluator's operations: the natural enclosure where t > 0
    on all of t, else [0, the least of the bounds that apply at t₁ = t's upper end]."""
    m = int(m)
    t_low, a_low = ev.lower(t), ev.lower(a)
    power = lambda v: ipow(1 / v, m) if m > 0 else ipow(v, -m)  # t⁻ᵐ, no division by a tᵐ near 0
    if t_low > 0:
        return power(t) * exp(-a / square(t))
    if not (t_low <= 0 < ev.upper(t) and a_low >= 0) or (m > 0 and not a_low > 0):
        return unbounded  # NaN, or a ≤ 0 possible: t⁻ᵐ or e^{−a/t²} unbounded near t = 0
    t1 = ev.interval(ev.upper(t), ev.upper(t))  # exact: every t of the interval is ≤ it
    bounds = []
    if m <= 0 or ev.upper(m * square(t1) - 2 * a) <= 0:
        bounds.append(power(t1) * exp(-a / square(t1)))
    if m > 0:
        bounds.append(ipow(sqrt(m / (2 * e * a)), m))
    return hull0(min(bounds, key=lambda v: ev.upper(v) if ev.upper(v) <= math.inf else math.inf))  # NaN last


_ARB_METHODS = {name: getattr(arb, name) for name in ("exp", "cos", "sin", "tan", "atan", "tanh", "cosh",
                                                      "sinh")}

ARB = Evaluator(
    name="arb (python-flint)",
    interval=_arb_interval,
    number=lambda value: arb(value if isinstance(value, str) else repr(float(value))),
    lower=_arb_lower, upper=_arb_upper,
    functions={"_ipow": _arb_ipow, "_q": _arb_q, "_pw": _arb_pw, "_nonneg": _arb_nonneg,
               "_sign": _arb_sign, "_and": _tri_and, "_or": _tri_or, "sqrt": _arb_sqrt, "log": _arb_log,
               **{name: _arb_unary(method) for name, method in _ARB_METHODS.items()},
               "min": _arb_minmax(lambda a, b: a.min(b)), "max": _arb_minmax(lambda a, b: a.max(b)),
               "abs": _arb_unary(_arb_abs), "pi": arb.pi(), "e": arb(1).exp(),
               "gauss_tail": lambda m, t, a: _tail(m, arb(t), arb(a), ARB, _arb_ipow, _arb_square, _arb_sqrt,
                                                   arb.exp, _E, _ZERO.union, arb.nan())},
)


# ---- mpmath.iv --------------------------------------------------------------------------------

def _mpmath_iv():
    from mpmath import iv, mp, mpf

    whole = iv.mpf([mpf("-inf"), mpf("inf")])
    widen = mpf(2) ** -(iv.prec + 4)

    def bound(fn, x, side):
        """A lower (side −1) or upper (+1) bound of fn at the endpoint x (mpmath.iv has no atan,
        tanh, sinh, cosh). fn runs at 20 bits above iv's precision — exact reading of x, whose
        endpoints have at most that many bits — and mpmath's elementary functions are accurate
        to a few units in the last place there (relatively, also for tiny and huge x); moving
        the value by 2⁻⁽ᵖʳᵉᶜ⁺⁴⁾ of itself, 2¹⁶ of those units, is outward whatever way they rounded."""
        with mp.workprec(iv.prec + 20):
            y = fn(mp.mpf(x))
            return y if mp.isinf(y) else y + side * abs(y) * widen

    def increasing(fn):
        """f(v) = [f(a)↓, f(b)↑] for an increasing f (atan, tanh, sinh)."""
        def g(v):
            v = iv.mpf(v)  # a constant of the expression (atan(2)) comes as an int
            return iv.mpf([bound(fn, v.a, -1), bound(fn, v.b, 1)]) if defined(v) else whole
        return g

    def cosh(v):
        """cosh decreases on (−∞, 0], increases on [0, ∞): min 1 where v holds 0."""
        v = iv.mpf(v)
        if not defined(v):
            return whole
        if v.a >= 0:
            return iv.mpf([bound(mp.cosh, v.a, -1), bound(mp.cosh, v.b, 1)])
        if v.b <= 0:
            return iv.mpf([bound(mp.cosh, v.b, -1), bound(mp.cosh, v.a, 1)])
        return iv.mpf([1, max(bound(mp.cosh, v.a, 1), bound(mp.cosh, v.b, 1))])

    def defined(v):
        """Endpoints may be infinite (a coordinate far outside the box is [w, +∞]); NaN is not."""
        return not (math.isnan(float(v.a)) or math.isnan(float(v.b)))

    def guarded(fn, low, strict):
        def g(v):
            if not defined(v) or v.a < low or (strict and v.a <= low):
                return whole
            return fn(v)
        return g

    def ipow(v, n):
        n = int(n)
        if n < 0:
            return 1 / ipow(v, -n)
        return v ** n if defined(v) else whole

    def sign(d, strict):
        if not defined(d):
            return None
        if d.a > 0 or (not strict and d.a >= 0):
            return True
        if d.b < 0 or (strict and d.b <= 0):
            return False
        return None

    def pw(condition, a, b):
        if condition is True or condition == 1:
            return a
        if condition is False or condition == 0:
            return b
        a, b = iv.mpf(a), iv.mpf(b)
        return iv.mpf([min(a.a, b.a), max(a.b, b.b)])

    def minmax(pick):
        def fn(*args):
            args = [iv.mpf(a) for a in args]  # sympy's Max(N, 0) passes the integer 0
            lows, highs = [a.a for a in args], [a.b for a in args]
            return iv.mpf([pick(lows), pick(highs)])
        return fn

    def absolute(v):
        if v.a >= 0:
            return v
        if v.b <= 0:
            return -v
        return iv.mpf([0, max(-v.a, v.b)])

    functions = {"_ipow": ipow, "_nonneg": lambda v: iv.mpf([max(v.a, 0), max(v.b, 0)]),
                 "_q": lambda p, q: iv.mpf(p) / iv.mpf(q), "_pw": pw, "_sign": sign,
                 "_and": _tri_and, "_or": _tri_or,
                 "sqrt": guarded(iv.sqrt, 0, False), "log": guarded(iv.log, 0, True),
                 "exp": iv.exp, "cos": iv.cos, "sin": iv.sin, "tan": iv.tan, "cosh": cosh,
                 **{name: increasing(getattr(mp, name)) for name in ("atan", "tanh", "sinh")},
                 "min": minmax(min), "max": minmax(max), "abs": absolute, "pi": iv.pi, "e": iv.e,
                 "gauss_tail": lambda m, t, a: _tail(m, iv.mpf(t), iv.mpf(a), evaluator, ipow,
                                                     lambda v: ipow(v, 2), iv.sqrt, iv.exp, iv.e,
                                                     lambda v: iv.mpf([0, v.b]), iv.mpf([0, mpf("inf")]))}
    evaluator = Evaluator(
        name="mpmath.iv",
        interval=lambda lo, hi: iv.mpf([float(lo), float(hi)]),
        number=lambda value: iv.mpf(value if isinstance(value, str) else repr(float(value))),
        lower=lambda v: _float_below(float(v.a), v.a) if defined(v) else math.nan,
        upper=lambda v: _float_above(float(v.b), v.b) if defined(v) else math.nan,
        functions=functions)
    return evaluator


MPMATH_IV = _mpmath_iv()


# ---- compiled forms ---------------------------------------------------------------------------

def _with_signs(exprs, symbols, parameters):
    """The expressions with coordinates declared real and parameters declared by the sign of
    their value, so sympy can see which arguments are ≥ 0 (then renamed back). Every symbol is
    renamed, even one that has these assumptions already: the rebuilt tree is evaluated, so an
    unevaluated x·x still becomes x², whose enclosure is ≥ 0."""
    def declared(symbol, value=None):
        if value is None:
            return sp.Dummy(str(symbol), real=True)
        return sp.Dummy(str(symbol), **{_declared_sign(value): True})
    forward = {s: declared(s) for s in symbols}
    forward.update({p: declared(p, v) for p, v in parameters.items()})
    back = {d: s for s, d in forward.items()}
    return [_Rename(sp.sympify(e).xreplace(forward), back) for e in exprs]


def _declared_sign(value) -> str:
    """The assumption a parameter's value declares: positive, negative or zero (also NaN)."""
    value = float(value)
    return "positive" if value > 0 else "negative" if value < 0 else "zero"


def _form_key(exprs, symbols, parameters, evaluator) -> str:
    """What the translated source depends on: the expressions, the variables, the parameters'
    names and signs (their values are arguments at call time), the evaluator's function names
    (lambdify prints a call of a namespace's function by its name). Not the evaluator itself:
    evaluators with the same function names share the source, each running it on its own
    functions (:func:`~synverify.model.compiled.lambdify_by_key` binds them from ``modules``)."""
    return expression_key("interval", ",".join(sorted(evaluator.functions)),
                          ",".join(map(_declared_sign, parameters.values())), structure_digest(symbols),
                          structure_digest(list(parameters)), structure_digest(exprs),
                          sources=(__file__,))


ARITHMETIC = f"python-flint {flint.__version__}, mpmath {mpmath.__version__}"
"""The interval libraries' releases: part of the key of every cached value computed with them
(a table's cells, a choice among equal forms by their widths), so a value is the one a fresh
computation under these releases gives."""


def reserved_symbol(name, **assumptions):
    """A symbol of synverify's own (a table's variable, an enclosed factor …): the same in every
    process, unlike a Dummy, so the forms that hold it are found in the persistent cache
    (synverify.cache); prefixed, so no design's coordinate or parameter can be it. Real unless
    other ``assumptions`` are given."""
    return sp.Symbol(f"_synverify_{name}", **(assumptions or {"real": True}))


class _Rename:
    """An expression in declared symbols and the map back (applied after translation)."""

    def __init__(self, expr, back):
        self.expr, self.back = expr, back


class IntervalForm:
    """Expressions compiled once into ``form(box) -> list of intervals``.

    Parameters
    ----------
    exprs : list of sympy expressions
    symbols : the variables, in the order of a box's intervals
    parameters : mapping Symbol → value; values enter as the decimal the user wrote
    evaluator : :data:`ARB` (default) or :data:`MPMATH_IV`
    gradient : if True, ``exprs`` is one expression and the form is of its partial derivatives
        in ``symbols`` (formed only when the compiled source is not cached: sympy's ``diff`` of
        a long expression costs more than its compilation)
    """

    def __init__(self, exprs, symbols, parameters=None, evaluator=ARB, gradient=False):
        parameters = dict(parameters or {})
        self.evaluator = evaluator
        self.size = len(symbols) if gradient else len(exprs)
        params = list(parameters)

        def translated():
            formed = [sp.diff(exprs[0], v) for v in symbols] if gradient else exprs
            return [_translate(e) for e in _with_signs(formed, symbols, parameters)]

        key = _form_key([sp.Function("gradient")(*exprs)] if gradient else exprs, symbols, parameters,
                        evaluator)
        try:  # the source is cached (synverify.cache): on a hit nothing is translated
            self._fn = lambdify_by_key(key, list(symbols) + params, translated, [evaluator.functions],
                                       cse=_lazy_cse)
        except (TypeError, NotImplementedError) as error:  # incl. sympy's PrintMethodNotImplementedError
            raise NotCompilable(f"not expressible in interval arithmetic: {error}".splitlines()[0]) from error
        unsound = sorted(set(self._fn.__code__.co_names) - set(evaluator.functions))
        if unsound:  # lambdify's fallbacks (math.acos, copysign, floor …) read a ball's midpoint
            raise NotCompilable(f"not expressible in {evaluator.name}: no enclosure of "
                                f"{', '.join(unsound)}")
        self._values = [evaluator.number(parameters[p]) for p in params]

    def __call__(self, box):
        """Enclosures of every expression over ``box`` (a list of intervals)."""
        out = self._fn(*box, *self._values)
        number = self.evaluator.number
        return [v if not isinstance(v, (int, float)) else number(v) for v in out]

    def bounds(self, box):
        """(lower, upper) float bounds of every expression (NaN where not finite)."""
        values = self(box)
        return ([self.evaluator.lower(v) for v in values], [self.evaluator.upper(v) for v in values])


_STEPS = (sp.sign, sp.Heaviside, sp.floor, sp.ceiling, sp.frac)


def switching_functions(exprs) -> list:
    """The functions whose sign selects a branch somewhere in ``exprs``: lhs − rhs of every
    Piecewise condition, the argument of every sign, Heaviside, floor, ceiling and frac. Where
    none of them vanishes on a box, each expression is one analytic branch on all of it."""
    out = []
    for expr in exprs:
        expr = sp.sympify(expr)
        for pw in expr.atoms(sp.Piecewise):
            for _, cond in pw.args:
                if isinstance(cond, sp.logic.boolalg.Boolean) and cond not in (sp.true, sp.false):
                    out += [r.lhs - r.rhs for r in cond.atoms(sp.core.relational.Relational)]
        out += [f.args[0] for f in expr.atoms(*_STEPS)]
    return list(dict.fromkeys(out))


class BranchGuard:
    """``guard(box)``: True where the mean value theorem holds for the expressions on the box,
    because no switching function (:func:`switching_functions`) can vanish there, so no branch
    changes — the premise of every derivative-based step (Krawczyk, centred and mean-value
    forms), which a jump across a branch boundary would make unsound. Always True for
    expressions without branches."""

    def __init__(self, exprs, symbols, parameters=None, evaluator=ARB):
        switching = switching_functions(exprs)
        self.evaluator = evaluator
        self._form = IntervalForm(switching, symbols, parameters, evaluator) if switching else None

    def __call__(self, box) -> bool:
        """True (or, for a batch evaluator, a mask of the boxes) where no branch changes."""
        if self._form is None:
            return True
        lower, upper = self.evaluator.lower, self.evaluator.upper
        if self.evaluator.batch:
            count = np.size(lower(box[0]))
            return np.all([np.broadcast_to((lower(v) > 0) | (upper(v) < 0), (count,)) for v in self._form(box)],
                          axis=0)
        return all(lower(v) > 0 or upper(v) < 0 for v in self._form(box))


@functools.lru_cache(maxsize=512)
def _cached_form(exprs, symbols, parameters, evaluator):
    return IntervalForm(list(exprs), list(symbols), dict(parameters), evaluator)


def compile_form(exprs, symbols, parameters=None, evaluator=ARB) -> IntervalForm:
    """An :class:`IntervalForm`, compiled once per (expressions, symbols, parameters)."""
    params = tuple(sorted(((k, float(v)) for k, v in dict(parameters or {}).items()), key=str))
    return _cached_form(tuple(sp.sympify(e) for e in exprs), tuple(symbols), params, evaluator)


def to_arb(value) -> arb:
    """A ball containing the decimal ``value`` (a float is read as its shortest repr)."""
    return value if isinstance(value, arb) else arb(repr(float(value)))


def enclose(expr, values: dict) -> arb:
    """A ball containing ``expr`` at the balls/numbers in ``values`` (Symbol → value); the
    compiled form is cached, so repeated enclosures of one expression compile it once.

    Raises
    ------
    IntervalUndecided
        If the enclosure is not finite (an undecided Piecewise branch, a log near 0 …).
    """
    symbols = tuple(values)
    out = compile_form([expr], symbols)([to_arb(values[s]) for s in symbols])[0]
    if not out.is_finite():
        raise IntervalUndecided(f"the enclosure of {expr} is not finite on the given balls")
    return out
