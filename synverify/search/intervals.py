"""Interval backend: rigorous enclosures of sympy expressions with python-flint's arb balls.

Every operation rounds outward, so the true value lies in the returned ball. Parameter values
enter as the decimal numbers the user wrote (``arb(repr(value))``), not their binary rounding.
A Piecewise branch is taken only when its condition is certain on the whole ball.
"""

from __future__ import annotations

import sympy as sp
from flint import arb

__all__ = ["to_arb", "enclose", "IntervalUndecided"]


class IntervalUndecided(ArithmeticError):
    """The enclosure is too wide to decide a Piecewise condition (or a comparison)."""


def _integer_power(base, exponent):
    """base**n for integer n by repeated squaring (arb's ``**`` gives NaN on balls around 0)."""
    n = int(exponent)
    if n < 0:
        return 1 / _integer_power(base, -n)
    result, square = arb(1), to_arb(base) if not isinstance(base, arb) else base
    while n:
        if n & 1:
            result = result * square
        square = square * square
        n >>= 1
    return result


class _ipow(sp.Function):
    """Marker for integer powers in interval code."""


_FUNCS = {"_ipow": _integer_power, "sqrt": lambda v: v.sqrt(), "log": lambda v: v.log(), "exp": lambda v: v.exp(),
          "cos": lambda v: v.cos(), "sin": lambda v: v.sin(), "Abs": lambda v: abs(v),
          "pi": arb.pi()}


def to_arb(value) -> arb:
    """A ball containing the decimal ``value`` (a float is read as its shortest repr)."""
    if isinstance(value, arb):
        return value
    return arb(repr(float(value)))


def _compile(expr, symbols):
    expr = sp.sympify(expr).replace(lambda e: e.is_Pow and e.exp.is_Integer,
                                    lambda e: _ipow(e.base, e.exp))
    return sp.lambdify(list(symbols), expr, modules=[_FUNCS])


def _truth(rel, symbols, values):
    """True/False if the relational is certain on the balls, else raise IntervalUndecided."""
    if rel in (sp.true, True):
        return True
    if rel in (sp.false, False):
        return False
    if isinstance(rel, sp.And):
        return all(_truth(a, symbols, values) for a in rel.args)
    if isinstance(rel, sp.Or):
        return any(_truth(a, symbols, values) for a in rel.args)
    diff = _compile(rel.lhs - rel.rhs, symbols)(*values)
    diff = to_arb(diff) if not isinstance(diff, arb) else diff
    if isinstance(rel, (sp.LessThan, sp.StrictLessThan)):
        certain, impossible = diff.upper() <= 0 if isinstance(rel, sp.LessThan) else diff.upper() < 0, diff.lower() > 0
    elif isinstance(rel, (sp.GreaterThan, sp.StrictGreaterThan)):
        certain, impossible = diff.lower() >= 0 if isinstance(rel, sp.GreaterThan) else diff.lower() > 0, diff.upper() < 0
    else:
        raise IntervalUndecided(f"cannot decide {rel} with intervals")
    if certain:
        return True
    if impossible:
        return False
    raise IntervalUndecided(f"condition {rel} is undecided on the enclosure")


def _resolve(expr, symbols, values):
    """Replace every Piecewise by the branch that certainly applies on the balls."""
    def pick(*pairs):
        for branch, cond in pairs:
            if _truth(cond, symbols, values):
                return branch
        raise IntervalUndecided("no Piecewise branch applies")
    return expr.replace(lambda e: isinstance(e, sp.Piecewise), lambda e: pick(*e.args))


def enclose(expr, values: dict) -> arb:
    """A ball containing ``expr`` evaluated at the balls/numbers in ``values`` (Symbol → value).

    Raises
    ------
    IntervalUndecided
        If a Piecewise condition cannot be decided on the given balls.
    """
    symbols = list(values)
    balls = [to_arb(values[s]) for s in symbols]
    resolved = _resolve(sp.sympify(expr), symbols, balls)
    out = _compile(resolved, symbols)(*balls)
    return out if isinstance(out, arb) else to_arb(out)
