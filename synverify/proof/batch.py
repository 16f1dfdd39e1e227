"""Interval forms over many boxes in one call: crival's ``ival`` (IEEE 1788.1, every bound the
tightest double around the exact one, on CORE-MATH's correctly rounded functions).

:data:`CRIVAL` is an :class:`~synverify.proof.forms.Evaluator` whose intervals are *arrays* of
intervals: a box of N boxes in d coordinates is d ``ival.Interval`` arrays of N entries, and
one call of a compiled form encloses its expressions on all N. It shares the translation of
:mod:`synverify.proof.forms` with arb and mpmath.iv, with the same conventions:

- a function outside its domain anywhere on a box (sqrt below 0, log at or below 0) is
  *undefined* there, the empty interval [NaN, NaN], never the 1788 enclosure of the part
  inside the domain: a point outside the domain is not evidence;
- a Piecewise condition is decided per box (:class:`Tri`); where it is undecided the value is
  the hull of both branches, NaN if either is;
- only finite bounds decide anything (:func:`bounds` and the callers' masks): an empty or
  unbounded enclosure proves nothing.

An interval may have an infinite end (the exterior's coordinates beyond the box, z = c + σ/t
with t reaching 0): it is the set of reals it bounds, as 1788 defines it, and a condition on it
is decided where its bounds decide it.
"""

from __future__ import annotations

import dataclasses
import fractions
import functools

import ival
import numpy as np

from .forms import Evaluator

__all__ = ["CRIVAL", "CRIVAL_UNBOUNDED", "Tri", "bounds", "finite_rows", "interval", "ordered_sum", "take"]

_FALSE, _UNDECIDED, _TRUE = 0, 1, 2


class Tri:
    """A condition decided per box: certainly false, undecided or certainly true.

    The generated code asks ``c != 0`` (is branch a needed anywhere: somewhere not certainly
    false) and ``c != 1`` (is branch b needed: somewhere not certainly true), as it asks arb's
    True/False/None; the answers are for the whole batch."""

    __slots__ = ("state",)

    def __init__(self, state):
        self.state = state

    def __ne__(self, other):
        if other in (0, False):
            return bool(np.any(self.state != _FALSE))
        if other in (1, True):
            return bool(np.any(self.state != _TRUE))
        return NotImplemented


def _state(part):
    """A condition's states: a Tri's, or a constant's (the translation writes 1 and 0)."""
    if isinstance(part, Tri):
        return part.state
    return np.int8(_TRUE if part else _FALSE)


def _tri_and(*parts):
    return Tri(np.minimum.reduce([np.broadcast_to(_state(p), np.shape(_state(p))) for p in parts]))


def _tri_or(*parts):
    return Tri(np.maximum.reduce([np.broadcast_to(_state(p), np.shape(_state(p))) for p in parts]))


def _iv(v):
    """An interval: a constant of the expression (an int or float) is the point it is."""
    return v if isinstance(v, ival.Interval) else ival.Interval(v)


def _ends(v):
    """(lo, hi) of an interval or constant as float arrays (NaN for empty)."""
    v = _iv(v)
    return np.asarray(v.lo, float), np.asarray(v.hi, float)


def _sign(d, strict):
    lo, hi = _ends(d)
    defined = ~np.isnan(lo) & ~np.isnan(hi)   # an infinite end is a set of reals unbounded there
    true = defined & ((lo > 0) | ((not strict) & (lo >= 0)))
    false = defined & ((hi < 0) | (bool(strict) & (hi <= 0)))
    return Tri(np.where(true, _TRUE, np.where(false, _FALSE, _UNDECIDED)).astype(np.int8))


def _pw(condition, a, b):
    if not isinstance(condition, Tri):
        return a if condition in (1, True) else b
    if b is None:
        return a
    if a is None:
        return b
    (a_lo, a_hi), (b_lo, b_hi) = _ends(a), _ends(b)
    s = condition.state
    lo = np.where(s == _TRUE, a_lo, np.where(s == _FALSE, b_lo, np.minimum(a_lo, b_lo)))  # NaN stays
    hi = np.where(s == _TRUE, a_hi, np.where(s == _FALSE, b_hi, np.maximum(a_hi, b_hi)))
    return interval(lo, hi)


def interval(lo, hi):
    """The intervals [lo, hi] (float arrays, lo ≤ hi or NaN) as they are: no rounding needed."""
    out = object.__new__(ival.Interval)
    out.lo, out.hi = np.ascontiguousarray(lo, float), np.ascontiguousarray(hi, float)
    return out


def _defined_where(ok, v):
    """v where ``ok`` (a mask of the boxes where the function's argument stays in its domain),
    empty elsewhere."""
    lo, hi = _ends(v)
    return interval(np.where(ok, lo, np.nan), np.where(ok, hi, np.nan))


def _sqrt(v):
    v = _iv(v)
    return _defined_where(np.asarray(v.lo) >= 0, ival.sqrt(v))


def _log(v):
    v = _iv(v)
    return _defined_where(np.asarray(v.lo) > 0, ival.log(v))


def _nonneg(v):
    lo, hi = _ends(v)
    return interval(np.maximum(lo, 0.0), np.maximum(hi, 0.0))   # NaN stays NaN


def _ipow(v, n):
    """vⁿ; for n < 0 (every division of the translated expression) undefined where v may be 0,
    as in arb — 1788 would drop the point (1/[0, 1] = [1, ∞]), and a point where the
    expression is undefined is no evidence."""
    n, v = int(n), _iv(v)
    if n >= 0:
        return ival.pown(v, n)
    lo, hi = _ends(v)
    return _defined_where((lo > 0) | (hi < 0), ival.pown(v, n))


@functools.lru_cache(maxsize=4096)
def _q(p, q):
    """The interval around the rational p/q (cached: the generated code asks for it per call)."""
    return ival.Interval(fractions.Fraction(int(p), int(q)))


def _number(value):
    """The interval around the decimal ``value`` (text, or a float read as its shortest repr)."""
    text = value if isinstance(value, str) else repr(float(value))
    return ival.Interval.from_text(f"[{text}]")


def _gauss_tail(m, t, a):
    """:class:`~synverify.proof.forms.gauss_tail` over each box: the natural enclosure where
    t > 0 on the box, else [0, the least bound of forms._tail that applies at t's upper end],
    undefined (empty) where neither applies (a may be ≤ 0)."""
    m, t, a = int(m), _iv(t), _iv(a)
    (t_lo, t_hi), (a_lo, _) = _ends(t), _ends(a)
    power = (lambda v: ival.pown(1 / v, m)) if m > 0 else (lambda v: ival.pown(v, -m))
    natural = _ends(power(t) * ival.exp(-a / ival.sqr(t)))
    t1 = interval(t_hi, t_hi)
    with np.errstate(invalid="ignore"):
        applies = (m <= 0) | (_ends(m * ival.sqr(t1) - 2 * a)[1] <= 0)
        high = np.where(applies, _ends(power(t1) * ival.exp(-a / ival.sqr(t1)))[1], np.inf)
        if m > 0:
            peak = _ends(ival.pown(_sqrt(m / (2 * _E * a)), m))[1]
            high = np.fmin(high, np.where(np.isnan(peak), np.inf, peak))
        near = (t_lo <= 0) & (0 < t_hi) & (a_lo >= 0) & ((m <= 0) | (a_lo > 0))
        lo = np.where(t_lo > 0, natural[0], np.where(near, 0.0, np.nan))
        hi = np.where(t_lo > 0, natural[1], np.where(near, high, np.nan))
    return interval(lo, hi)


def _minmax(pick):
    def fn(*args):
        out = _iv(args[0])
        for a in args[1:]:
            out = pick(out, _iv(a))
        return out
    return fn


def _unary(fn):
    return lambda v: fn(_iv(v))


_PI = ival.Interval.from_text("[3.14159265358979323846264338327950288419, 3.14159265358979323846264338327950288420]")
_E = ival.Interval.from_text("[2.71828182845904523536028747135266249775, 2.71828182845904523536028747135266249776]")

CRIVAL = Evaluator(
    name=f"crival {ival.version()} (ival)",
    interval=lambda lo, hi: ival.Interval(np.asarray(lo, float), np.asarray(hi, float)),
    number=_number,
    lower=lambda v: np.asarray(v.lo, float), upper=lambda v: np.asarray(v.hi, float),
    functions={"_ipow": _ipow, "_q": _q, "_pw": _pw, "_nonneg": _nonneg, "_sign": _sign,
               "_and": _tri_and, "_or": _tri_or, "sqrt": _sqrt, "log": _log,
               **{name: _unary(getattr(ival, name)) for name in ("exp", "cos", "sin", "tan", "atan", "tanh",
                                                                 "cosh", "sinh")},
               "min": _minmax(ival.min), "max": _minmax(ival.max), "abs": _unary(abs), "pi": _PI, "e": _E,
               "gauss_tail": _gauss_tail},
    batch=True,
)


def bounds(values, count):
    """(lo, hi): float arrays of shape (count, len(values)) of a batch form's values (constants
    broadcast); NaN where a value is empty."""
    lo = np.empty((count, len(values)))
    hi = np.empty((count, len(values)))
    for k, v in enumerate(values):
        lo[:, k], hi[:, k] = _ends(v)
    return lo, hi


def finite_rows(lo, hi):
    """The boxes (rows) whose every bound is finite: where an enclosure may decide."""
    return np.all(np.isfinite(lo) & np.isfinite(hi), axis=1)


def take(values, rows, count):
    """The intervals of a batch form's ``values`` (constants broadcast to ``count`` boxes) at the
    boxes ``rows``."""
    lo, hi = bounds(values, count)
    return [interval(lo[rows, k], hi[rows, k]) for k in range(len(values))]


def ordered_sum(terms, axis):
    """The interval sum of ``terms`` (an ``ival.Interval`` array) along ``axis``, from an exact 0
    in the order of the index — the rounding of Σₖ tₖ written out term by term, in d calls
    over every other index at once (a Krawczyk matrix product: 2d calls, not 2d³)."""
    lo, hi = np.moveaxis(terms.lo, axis, 0), np.moveaxis(terms.hi, axis, 0)
    total = interval(np.zeros(lo.shape[1:]), np.zeros(lo.shape[1:]))
    for k in range(len(lo)):
        total = total + interval(lo[k], hi[k])
    return total


def _ipow_unbounded(v, n):
    """vⁿ with 1788's division for n < 0: 1/[0, b] = [1/b, ∞] — the compactified exterior's t,
    whose 0 is the point at infinity, not a point of the space (mpmath.iv's semantics there)."""
    n, v = int(n), _iv(v)
    return ival.pown(v, n) if n >= 0 else 1 / ival.pown(v, -n)


CRIVAL_UNBOUNDED = dataclasses.replace(CRIVAL, name=CRIVAL.name + ", unbounded ends",
                                       functions={**CRIVAL.functions, "_ipow": _ipow_unbounded})
""":data:`CRIVAL` for the exterior's forms that must carry infinite endpoints (where arb falls
back to mpmath.iv): a division by an interval holding 0 is unbounded, not undefined."""
