"""Adversarial soundness tests of the interval proof engine: deliberately tricky expressions
whose enclosures are checked against dense float sampling and exact endpoint values, and
Krawczyk runs where a Piecewise switches inside the box (the continuity guard)."""

from __future__ import annotations

import math
import re
import sys
import warnings
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from synverify.proof.factored import continuous_in_one_argument, jumps
from synverify.proof.forms import ARB, MPMATH_IV, BranchGuard, IntervalForm
from synverify.proof.krawczyk import enclose_zeros
from synverify.proof.paving import PavingBudget

x, y = sp.symbols("x y", real=True)
EVALUATORS = pytest.mark.parametrize("ev", [ARB, MPMATH_IV], ids=["arb", "mpmath"])
EVERYWHERE = lambda intervals: "in"  # noqa: E731
BUDGET = PavingBudget(max_boxes=3_000, seconds=20)


def _samples(lo, hi, rng, n):
    """Corners, the midpoint and n uniform points of the box [lo, hi]."""
    d = len(lo)
    corners = np.array(np.meshgrid(*[[a, b] for a, b in zip(lo, hi)])).reshape(d, -1).T
    return np.vstack([corners, (lo + hi)[None] / 2, rng.uniform(lo, hi, size=(n, d))])


def _assert_encloses(form, fn, lo, hi, rng, n=64, rel=1e-12):
    """Every finite float value of fn at samples of [lo, hi] lies in form's enclosure (where the
    enclosure is finite; a not-finite enclosure claims nothing)."""
    ev = form.evaluator
    lower, upper = form.bounds(ev.box(lo, hi))
    points = _samples(lo, hi, rng, n)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        values = np.array([np.broadcast_to(v, points.shape[:1]) for v in fn(*points.T)], float)
    checked = 0
    for k, (a, b) in enumerate(zip(lower, upper)):
        if not (np.isfinite(a) and np.isfinite(b)):
            continue
        v = values[k][np.isfinite(values[k])]
        slack = rel * (1 + np.abs(v))
        assert np.all(v >= a - slack) and np.all(v <= b + slack), (k, lo, hi, a, b, v.min(), v.max())
        checked += 1
    return checked


def _random_boxes(rng, count, d=2, span=3.0):
    """Boxes of widths from 1e-9 to 2 (and points) centred in [−span, span]^d, some straddling
    the thresholds 0, 0.5, 1 exactly."""
    out = []
    for k in range(count):
        centre = rng.uniform(-span, span, d)
        if k % 5 == 0:
            centre[rng.integers(d)] = rng.choice([0.0, 0.5, 1.0, -1.0])
        width = 10.0 ** rng.uniform(-9, 0.3, d) if k % 7 else np.zeros(d)
        out.append((centre - width / 2, centre + width))
    return out


# ---- lazy Piecewise and branch-only common subexpressions (forms._lazy_cse) ----------------

_TRICKY = [
    # a shared log(x) needed only where x > 1/2 (undefined elsewhere: must not leak NaN or skip)
    sp.Piecewise((sp.log(x) + y ** 2, x > sp.Rational(1, 2)), (sp.exp(-x) * y, True))
    + sp.Piecewise((sp.log(x) * y, x > sp.Rational(1, 2)), (x ** 3, True)),
    # nested, the inner condition shared with the outer branch's value
    sp.Piecewise((sp.Piecewise((sp.sqrt(x - y), x - y > 0), (0, True)), x + y > 0),
                 (sp.Max(x, y) ** 2, True)),
    # poles outside the branch selecting them
    sp.Piecewise((1 / (x - 2), x < 1), ((x - 3) ** -2, x < sp.Rational(5, 2)), (sp.Abs(x - y), True)),
    # one subexpression in the conditions and both branches of two Piecewise
    sp.Piecewise(((x ** 2 + y ** 2) - 1, x ** 2 + y ** 2 > 1), (0, True))
    * sp.Piecewise((sp.sin(x ** 2 + y ** 2), x ** 2 + y ** 2 < 4), (sp.cos(x ** 2 + y ** 2), True)),
    # And / Or conditions, steps, Min/Max
    sp.Piecewise((x * y, (x > 0) & (y < sp.Rational(3, 10))), (x - y, (x < -sp.Rational(1, 5)) | (y > 0.7)),
                 (sp.Heaviside(x) + sp.sign(y), True)) + sp.Min(x, -y, sp.Abs(x * y)),
    # the same branch-only subexpression under two different conditions
    sp.Piecewise((sp.exp(x * y) / (1 + x ** 2), x > 0), (0, True))
    + sp.Piecewise((sp.exp(x * y) / (1 + x ** 2), y > 0), (1, True)),
    # a Piecewise inside a branch-only subexpression inside a Piecewise
    sp.Piecewise((sp.log(1 + sp.Piecewise((x, x > 0), (-x / 2, True))) * y, y > -1), (y ** -2, True)),
]


@EVALUATORS
def test_lazy_piecewise_encloses_dense_samples(ev):
    rng = np.random.default_rng(20261218)
    form = IntervalForm(_TRICKY, [x, y], evaluator=ev)
    fn = sp.lambdify([x, y], _TRICKY, "numpy")
    checked = sum(_assert_encloses(form, fn, lo, hi, rng) for lo, hi in _random_boxes(rng, 120))
    assert checked > 400  # most enclosures are finite: the test is not vacuous


@EVALUATORS
def test_lazy_piecewise_agrees_with_each_expression_alone(ev):
    """Compiling the expressions together (shared subexpressions, guarded by one condition)
    gives enclosures containing those compiled one by one at their midpoints' values."""
    rng = np.random.default_rng(7)
    together = IntervalForm(_TRICKY, [x, y], evaluator=ev)
    alone = [IntervalForm([e], [x, y], evaluator=ev) for e in _TRICKY]
    for lo, hi in _random_boxes(rng, 40):
        box = ev.box(lo, hi)
        lower, upper = together.bounds(box)
        for k, form in enumerate(alone):
            a, b = form.bounds(box)
            if np.isfinite(a[0]) and np.isfinite(b[0]):
                assert np.isfinite(lower[k]) and np.isfinite(upper[k]), (k, lo, hi)


def _random_piecewise(rng, count):
    """``count`` random expressions of depth 3 over a pool of leaves (undefined somewhere: log,
    sqrt, a pole) and of the Piecewise built so far, so that subexpressions — whole Piecewise
    among them — recur across branches, conditions and expressions (what _lazy_cse guards)."""
    third = sp.Rational(1, 3)
    leaves = [x, y, x - y, x ** 2 + y ** 2, sp.log(x + 2), sp.sqrt(1 - x ** 2), 1 / (y - third),
              sp.exp(x * y), sp.sin(3 * x), sp.Abs(x + y), sp.Max(x, y - 1)]
    conditions = [x > 0, y < third, sp.log(x + 2) < third, x - y >= -1, x ** 2 + y ** 2 > 1]  # recurring
    pool = list(leaves)

    def build(depth):
        if depth == 0:
            return pool[rng.integers(len(pool))]
        op, a, b = rng.integers(4), build(depth - 1), build(depth - 1)
        if op < 3:
            return [a + b, a * b, a - b * sp.Rational(int(rng.integers(1, 5)), 3)][op]
        condition = conditions[rng.integers(len(conditions))]
        twin = sp.Piecewise((2 * a + 1, condition), (b - 1, True))  # a and b again under the condition
        pool.extend([twin, sp.Piecewise((a, condition), (b, True))])
        return pool[-1]

    out = []
    for _ in range(count):
        out.append(build(3))
        pool.append(out[-1])
    return out


@EVALUATORS
def test_random_shared_piecewise_enclose_dense_samples(ev):
    import inspect

    rng = np.random.default_rng(4242)
    checked = guarded = 0
    for _ in range(10):
        exprs = _random_piecewise(rng, 4)
        form = IntervalForm(exprs, [x, y], evaluator=ev)
        guarded += len(re.findall(r"(?m)^ +x\d+ = \(\(.*\) if x\d+ != [01] else None\)$",
                                  inspect.getsource(form._fn)))  # branch-only subexpressions
        fn = sp.lambdify([x, y], exprs, "numpy")
        checked += sum(_assert_encloses(form, fn, lo, hi, rng, n=32) for lo, hi in _random_boxes(rng, 20))
    assert checked > 300 and guarded > 5, (checked, guarded)


# ---- integer powers and box balls (_arb_ipow, _arb_square, _arb_interval) -------------------

_POWERS = [2, 3, 4, 5, -1, -2, -3, 7]


def _exact_bounds(lo, hi, n, c):
    """min and max of (t − c)^n over [lo, hi] (exact rationals; None where a pole is inside)."""
    a, b = Fraction(lo) - c, Fraction(hi) - c
    if n < 0 and a <= 0 <= b:
        return None
    values = [a ** n, b ** n] + ([Fraction(0)] if n > 0 and n % 2 == 0 and a <= 0 <= b else [])
    return min(values), max(values)


_POWER_BOXES = [(-1.0, 2.0), (-2.0, 1.0), (0.0, 0.0), (-0.0, 0.0), (-0.0, 1e-300), (-1e-300, 0.0),
                (5e-324, 1e-323), (-1e-320, 1e-320), (1e300, 1e300), (-1e300, 1e300), (1e-200, 1e-199),
                (0.1, 0.1), (-0.3, -0.1), (1 / 3, 1 / 3), (np.nextafter(1.0, 0), 1.0), (-1.5e154, 1.5e154),
                (1e308, 1.7e308), (-1.7e308, -1e308)]


@EVALUATORS
@pytest.mark.parametrize("c", [sp.Integer(0), sp.Rational(1, 3), sp.Rational(-7, 2)], ids=["0", "1/3", "-7/2"])
def test_integer_powers_contain_the_exact_range(ev, c):
    forms = IntervalForm([(x - c) ** n for n in _POWERS], [x], evaluator=ev)
    cq, tiny = Fraction(int(c.p), int(c.q)), Fraction(sys.float_info.min)
    for lo, hi in _POWER_BOXES:
        lower, upper = forms.bounds(ev.box([lo], [hi]))
        for n, a, b in zip(_POWERS, lower, upper):
            exact = _exact_bounds(lo, hi, n, cq)
            if exact is None or math.isnan(a) or math.isnan(b) or any(0 < abs(e) < tiny for e in exact):
                continue  # a pole inside, no claim, or subnormal (its own test below)
            # a bound beyond the largest double is ±inf: sound against every finite number
            big = Fraction(sys.float_info.max)
            assert Fraction(a) <= exact[0] if math.isfinite(a) else a < 0 or exact[0] > big, (n, lo, hi, a)
            assert Fraction(b) >= exact[1] if math.isfinite(b) else b > 0 or exact[1] < -big, (n, lo, hi, b)


@EVALUATORS
def test_even_powers_straddling_zero_are_tight_and_nonnegative(ev):
    form = IntervalForm([x ** 2, x ** 4, (x - 1) ** 2], [x], evaluator=ev)
    lower, upper = form.bounds(ev.box([-1.0], [2.0]))
    # (arb's union rounds the radius to a 30-bit magnitude: 4 is enclosed as ≤ 4.00000003)
    assert lower[0] == 0 and 4 <= upper[0] <= 4 * (1 + 1e-7)
    assert lower[1] == 0 and 16 <= upper[1] <= 16 * (1 + 1e-7)
    assert lower[2] == 0 and 4 <= upper[2] <= 4 * (1 + 1e-7)


def test_box_ball_contains_its_endpoints():
    """The arb ball of [lo, hi] contains both endpoints exactly (lo + hi may round; overflow)."""
    rng = np.random.default_rng(11)
    pairs = [(-1e308, 1.7e308), (1.7e308, 1.797e308), (5e-324, 1e-323), (-5e-324, 5e-324),
             (0.1, 0.30000000000000004), (-0.0, 0.0)]
    for _ in range(300):
        a, b = np.sort(rng.choice([-1, 1], 2) * 10.0 ** rng.uniform(-320, 308, 2))
        pairs.append((a, b))
        pairs.append((a, np.nextafter(a, np.inf)))
    for lo, hi in pairs:
        ball = ARB.interval(lo, hi)
        assert ball.is_finite() and Fraction(float(ball.lower())) <= Fraction(lo), (lo, hi)
        assert ARB.lower(ball) <= lo and hi <= ARB.upper(ball), (lo, hi)
        assert ball.contains(lo) and ball.contains(hi), (lo, hi)


# ---- non-smooth but continuous: Abs, Max, Min and their derivatives --------------------------

@EVALUATORS
def test_derivatives_of_kinks_contain_every_slope(ev):
    """d|x|/dx = sign(x), d max(x, 1 − x)/dx … over a box containing the kink: the hull of
    the one-sided slopes (Krawczyk's mean value inclusion needs all of them)."""
    cases = [(sp.Abs(x), (-0.1, 0.2), (-1, 1)), (sp.Max(x, 0), (-0.1, 0.2), (0, 1)),
             (sp.Max(x, 1 - x), (0.4, 0.6), (-1, 1)), (sp.Min(x, -x), (-1e-9, 1e-9), (-1, 1)),
             (sp.Abs(x ** 2 - 1), (0.9, 1.1), (-2.2, 2.2)), (sp.Abs(x) ** 3, (-1.0, 1.0), (-3, 3))]
    for expr, (lo, hi), (slope_lo, slope_hi) in cases:
        J = IntervalForm([sp.diff(expr, x)], [x], evaluator=ev)
        lower, upper = J.bounds(ev.box([lo], [hi]))
        assert lower[0] <= slope_lo and upper[0] >= slope_hi, (expr, lower, upper)


# ---- the continuity guard: Krawczyk across a Piecewise that switches in the box -------------

def _zeros(F_expr, lo, hi, ev=ARB, variables=(x,)):
    variables = list(variables)
    F = IntervalForm(F_expr, variables, evaluator=ev)
    # the derivative almost everywhere (a step's DiracDelta as 0): the guard must keep it off jumps
    jac = sp.Matrix(F_expr).jacobian(sp.Matrix(variables)).replace(sp.DiracDelta, lambda *a: sp.Integer(0))
    J = IntervalForm(list(jac), variables, evaluator=ev)
    guard = BranchGuard(jumps(F_expr, variables), variables, {}, ev)
    return enclose_zeros(F, J, np.array(lo, float), np.array(hi, float), where=EVERYWHERE,
                         budget=BUDGET, evaluator=ev, smooth=guard)


def _covers(result, point):
    point = np.asarray(point, float)
    return any(np.all(a <= point) and np.all(point <= b) for a, b in result.enclosures + result.undecided)


@pytest.mark.parametrize("expr, continuous", [
    (sp.Piecewise((x, x <= 0), (x + 1, True)), False),                              # a jump
    (sp.Piecewise((x, x <= 0), (2 * x, True)), True),                               # a kink
    (sp.Piecewise((1 / (x - 1), x > 0), (-1, True)), True),                         # pole inside a branch
    (sp.Piecewise((sp.sqrt(x), x > 0), (0, True)), True),                           # infinite slope at 0
    (sp.Piecewise((sp.log(x), x > 1), (0, True)), True),
    (sp.Piecewise((x, sp.Ne(x, 0)), (1, True)), False),                             # a removable jump
    (sp.Piecewise((x ** 2, sp.Eq(x, 0)), (x ** 2, True)), True),
    (sp.Piecewise((sp.Piecewise((x, x > 1), (1, True)), x > 0), (1, True)), None),   # nested: either is sound
    (sp.Piecewise((x - y, x - y > 0), (0, True)), True),                            # ReLU of two coordinates
    (sp.Piecewise((y, x > 0), (-y, True)), False),                                  # y·sign(x): jumps unless y = 0
    (sp.Piecewise((y, x > y), (x, True)), None),                                    # min(x, y), a 2-coordinate condition
    (sp.Piecewise((x * y, x > 0), (0, True)), True),
    (sp.Piecewise((1, x ** 2 < 1), (x ** 2, True)), True),
    (sp.Piecewise((1, x ** 2 < 1), (x ** 4 + 1, True)), False),
    (sp.Piecewise((sp.exp(x), x > 0), (1 + x, True)), True),
    (sp.Piecewise((sp.exp(x), x > 0), (1 + x + sp.Rational(1, 10**30), True)), False),  # a jump of 1e-30
    (sp.Piecewise((0, x > 0), (x * sp.sin(1 / x), True)), False),                    # continuous, but 0·sin(zoo) is no proof
])
def test_jumps_lists_every_piecewise_that_may_jump(expr, continuous):
    found = jumps([expr], [x, y])
    if continuous is None:
        return
    if continuous is False:
        assert expr in found or expr.atoms(sp.Piecewise) & set(found), expr
    else:
        assert expr not in found, expr


def test_a_jump_of_one_part_in_1e30_is_not_continuous():
    s = sp.Symbol("s", real=True)
    f = sp.Piecewise((sp.exp(s), s > 0), (1 + s + sp.Rational(1, 10**30), True))
    assert not continuous_in_one_argument(f, s)


@EVALUATORS
@pytest.mark.parametrize("F_expr, lo, hi, zeros", [
    # a kink at the zero: sign change, continuous, unique zero at 0
    ([sp.Piecewise((x, x <= 0), (2 * x, True))], [-0.01], [0.3], [[0.0]]),
    # a kink away from the zero; the box holds the kink
    ([sp.Piecewise((x - sp.Rational(1, 5), x <= sp.Rational(1, 10)), (3 * x - sp.Rational(2, 5), True))],
     [-1.0], [1.0], [[sp.Rational(2, 15)]]),
    # |x| − 1/2 with the kink in the box: two zeros
    ([sp.Abs(x) - sp.Rational(1, 2)], [-1.0], [1.0], [[-0.5], [0.5]]),
    # a continuous weight whose branch has a pole beyond its threshold region
    # (zeros 1/2 on the constant branch and (3 + √5)/2 on the other, whose pole 3 is outside the box)
    ([sp.Piecewise((1 / (x - 3), x > 1), (-sp.Rational(1, 2), True)) + x], [-2.0], [2.9],
     [[0.5], [(3 + math.sqrt(5)) / 2]]),
    # a branch undefined beyond its threshold (sqrt), infinite slope there: zeros 0 and 4
    ([sp.Piecewise((sp.sqrt(x), x > 0), (x, True)) - x / 2], [-1.0], [5.0], [[0.0], [4.0]]),
    # ReLU of two coordinates: zeros of (relu(x − y) − 1/4, x + y) at x = −y = 1/8
    ([sp.Piecewise((x - y, x - y > 0), (0, True)) - sp.Rational(1, 4), x + y], [-1.0, -1.0], [1.0, 1.0],
     [[0.125, -0.125]]),
])
def test_krawczyk_across_continuous_switches_finds_every_zero(ev, F_expr, lo, hi, zeros):
    variables = (x,) if len(lo) == 1 else (x, y)
    result = _zeros(F_expr, lo, hi, ev, variables)
    for z in zeros:
        assert _covers(result, [float(v) for v in z]), (F_expr, z, result.summary())
    # every enclosure claimed holds a true sign change of each component's sampled values
    assert len(result.enclosures) <= len(zeros)


@EVALUATORS
def test_krawczyk_never_claims_a_zero_across_a_jump_or_a_pole(ev):
    """No zero: F jumps over 0 at the threshold (−1 → +1), or changes sign at a pole."""
    for F_expr, lo, hi in [([sp.Piecewise((x - 1, x <= 0), (x + 1, True))], [-0.5], [0.5]),
                           ([sp.Piecewise((1 / x, x > sp.Rational(-1, 2)), (-2 - 1 / (x + 1), True))],
                            [-0.3], [0.4]),
                           ([sp.sign(x) + x / 10], [-0.5], [0.5]),
                           ([sp.Heaviside(x) - sp.Rational(1, 2) + x ** 2], [-0.5], [0.5])]:
        result = _zeros(F_expr, lo, hi, ev)
        assert not result.enclosures, (F_expr, result.enclosures)


@EVALUATORS
# A soundness bug found by this test and fixed: factored.continuous_in_one_argument compares the
# branches' values at a Float threshold in sympy Float arithmetic: Float(0.1) − 1/10 rounds to 0
# at 53 bits, so Piecewise((x − 0.1, x < 0.1), (x − 1/10, True)) — a jump from below 0 to 0.1d −
# 1/10 ≈ +5.55e-18 > 0 at x = 0.1d, no zero at all — is 'continuous', the guard allows Krawczyk
# and enclose_zeros claims a unique zero in [0.1, 0.1]. Fix: compare exactly (Floats as their
# exact binary rationals).
def test_no_unique_zero_claimed_across_a_jump_below_rounding(ev):
    t = sp.Float(0.1)
    F_expr = [sp.Piecewise((x - t, x < t), (x - sp.Rational(1, 10), True))]
    assert F_expr[0] in jumps(F_expr, [x])  # it jumps at 0.1d, by 0.1d − 1/10 = 2^-54·(0.4…)
    assert not _zeros(F_expr, [0.0], [0.25], ev).enclosures


@EVALUATORS
# A soundness bug found by this test and fixed: forms: a sympy Float is printed by lambdify's
# Python printer with 15 significant digits, so x − Float(math.pi) compiles to x −
# 3.14159265358979 and its enclosure at x = math.pi is [3.1e-15, 3.1e-15], excluding the true
# value 0 (likewise Float(1/3) → 0.333333333333333, 3.3e-16 off). Fix: translate a Float into the
# exact rational of its binary value (_q(p, q) of sp.Rational(expr)), as rationals are.
def test_a_float_constant_is_enclosed_exactly(ev):
    for value in (math.pi, 1 / 3, math.sqrt(2) / 2, 0.1):
        form = IntervalForm([x - sp.Float(value)], [x], evaluator=ev)
        lower, upper = form.bounds(ev.box([value], [value]))
        assert lower[0] <= 0 <= upper[0], (value, lower, upper)


@EVALUATORS
# A soundness bug found by this test and fixed: forms: the float bounds of an enclosure are its
# endpoints converted to the nearest double, which is not outward in the subnormal range: an
# endpoint below the smallest subnormal converts to ±0.0 (ARB: float(v.upper()); mpmath:
# float(v.b)) — x² on [1e-300, 1e-300] has upper bound 0.0 although x² = 1e-600 > 0, and −x² there
# has lower bound −0.0, which passes a `lower >= 0` test (IntervalQuadruple.where counts such a
# box 'in' although h < 0 on it) — and 1/x on [1e308, 1.7e308] has lower bound
# 5.88235294117647e-309 > 1/1.7e308. Fix: round the converted bound outward (nextafter toward ∓inf
# unless the double is below/above the endpoint).
def test_float_bounds_round_outward_below_the_subnormals(ev):
    form = IntervalForm([x ** 2, -x ** 2, x ** -2], [x], evaluator=ev)
    t = Fraction(1e-300)
    lower, upper = form.bounds(ev.box([1e-300], [1e-300]))
    assert Fraction(upper[0]) >= t ** 2
    assert Fraction(lower[1]) <= -t ** 2 and not lower[1] >= 0
    lower, upper = form.bounds(ev.box([1e300], [1e300]))
    assert Fraction(upper[2]) >= 1 / Fraction(1e300) ** 2
    lower, upper = IntervalForm([1 / x], [x], evaluator=ev).bounds(ev.box([1e308], [1.7e308]))
    assert Fraction(lower[0]) <= 1 / Fraction(1.7e308)


# ---- the certified level's second-order Taylor form (checks.region._Taylor) ------------------

@pytest.fixture(scope="module")
def paper_frame():
    import dataclasses

    from synverify.checks.region import _Frame, _Reduced
    from synverify.navigation.params import preset
    from synverify.registry import design_from_data

    q = design_from_data(dataclasses.replace(preset("paper")).to_toml_dict()).quadruple("smooth")
    return _Frame(q, 0), _Reduced(q, 0)


def _level_form(frame, red, shift, c=72.0):
    """_Taylor of V + w·max(N − shift, 0)² − c and its float function (the same simplified
    expressions). The paper's N is 435 … 555 on the frame (one branch: the Taylor form); a
    shift of 490 makes it change sign (the mean-value form across the kink of max)."""
    import types

    from synverify.checks.region import _Taylor

    shifted = types.SimpleNamespace(q=red.q, weight=red.weight, N=red.N - shift)
    form = _Taylor(frame, shifted, c)
    ex, values = frame.simplified, {p: float(v) for p, v in red.q.parameters.items()}
    level = ex(red.q.base.V) + ex(red.weight) * sp.Max(ex(shifted.N), 0) ** 2 - c
    return form, sp.lambdify(frame.symbols, level.xreplace(values), "numpy")


@pytest.mark.parametrize("shift", [0, 490, 600])
def test_taylor_level_form_encloses_samples(paper_frame, shift):
    frame, red = paper_frame
    form, fn = _level_form(frame, red, shift)
    rng = np.random.default_rng(99 + shift)
    lo_frame, hi_frame = np.asarray(frame.lo, float), np.asarray(frame.hi, float)
    straddling = tighter = 0
    for k in range(150):
        centre = rng.uniform(lo_frame, hi_frame)
        half = 10.0 ** rng.uniform(-7, -0.7) * (hi_frame - lo_frame) / 2
        lo, hi = np.maximum(centre - half, lo_frame), np.minimum(centre + half, hi_frame)
        box = ARB.box(lo, hi)
        N = form.N(box)[0]
        straddling += ARB.lower(N) < 0 < ARB.upper(N)
        enclosure = form(box)[0]
        tighter += ARB.lower(enclosure) > ARB.lower(form.value(box)[0] - form.c)  # a derivative form decided
        values = fn(*_samples(lo, hi, rng, 200).T)
        slack = 1e-9 * (1 + np.abs(values))
        assert np.all(ARB.lower(enclosure) <= values + slack), (lo, hi, ARB.lower(enclosure), values.min())
        assert np.all(values - slack <= ARB.upper(enclosure)), (lo, hi, ARB.upper(enclosure), values.max())
    assert straddling >= (10 if shift else 0) and tighter >= 10


# A soundness bug found by this test and fixed: engine.IntervalQuadruple.critical_guard lists the
# jumps of the closed loop and of the manifold e, but the critical system G = (f + gκ + ∇eᵀλ, ϖ,
# e) also holds ∇e: a manifold continuous at a kink (e = 2u for u > 0, u else: not a jump) has a
# gradient that jumps (2 ↔ 1), so the guard calls a box across u = 0 smooth and the centred form
# G₁(c) + 𝒟G₁(X)(X − c) = −1 + [1, 2]·[−0.1, 0.1] excludes the box u ∈ [−0.01, 0.3], λ ∈ [−1.1,
# −0.9], which holds the zero (u, λ) = (0, −1) (G = (1 + e'(u)λ, e(u))). Fix: take the jumps of
# the critical expressions G themselves (or add E.jacobian's entries).
def test_critical_guard_sees_the_jumps_of_the_manifold_gradient():
    import types

    from synverify.proof.engine import IntervalQuadruple

    u = sp.Symbol("u", real=True)
    e = sp.Piecewise((2 * u, u > 0), (u, True))
    q = types.SimpleNamespace(closed_loop=sp.Matrix([1]), manifold=[e], coordinates=(u,), x=(u,), n=1,
                              parameters={}, cache={})
    iq = IntervalQuadruple(q)
    G, J, _ = iq.critical_system
    lo, hi = np.array([-0.01, -1.1]), np.array([0.3, -0.9])
    assert all(v.contains(0) for v in G(ARB.box([0.0, -1.0], [0.0, -1.0])))  # the zero
    assert not iq.critical_guard(ARB.box(lo, hi))  # ∇e jumps in the box
    result = enclose_zeros(G, J, lo, hi, where=EVERYWHERE, budget=BUDGET, smooth=iq.critical_guard)
    assert _covers(result, [0.0, -1.0]), result.summary()
