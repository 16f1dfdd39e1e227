"""mpmath.iv enclosures of atan, tanh, sinh, cosh (proof/forms.py): mpmath.iv has none, so a
claim about a design with atan could not be re-checked. Each must contain the true range —
computed in 50-digit mpmath — on random intervals of every scale, from subnormal to 10³⁰⁸, and
be tight (a few units in the last place) where the interval is a point."""

import math

import mpmath
import numpy as np
import pytest
import sympy as sp

from synverify.proof.forms import MPMATH_IV, IntervalForm

FUNCTIONS = {"atan": mpmath.atan, "tanh": mpmath.tanh, "sinh": mpmath.sinh, "cosh": mpmath.cosh}


def _endpoints(rng, count):
    """Signed floats of every magnitude: 10^U(−320, 308), plus zeros, ones and infinities."""
    x = np.sign(rng.uniform(-1, 1, count)) * 10.0 ** rng.uniform(-320, 308, count)
    x[:count // 8] = rng.uniform(-3, 3, count // 8)  # the region where the functions bend
    special = [0.0, -0.0, 1.0, -1.0, 5e-324, -5e-324, 1e-300, 710.0, -710.0, math.inf, -math.inf]
    return np.concatenate([x, special])


def _true_range(name, a, b):
    """[min, max] of f over [a, b] in 50-digit arithmetic (f monotone, cosh: min at 0)."""
    f = FUNCTIONS[name]
    with mpmath.workdps(50):
        ends = [f(mpmath.mpf(a)), f(mpmath.mpf(b))]
        low = mpmath.mpf(1) if name == "cosh" and a <= 0 <= b else min(ends)
        return low, max(ends)


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_the_enclosure_holds_the_true_range(name):
    rng = np.random.default_rng(7)
    points = _endpoints(rng, 400)
    pairs = [sorted(p) for p in zip(points, rng.permutation(points))]
    pairs += [[p, p] for p in points]  # point intervals
    pairs += [[p, math.nextafter(p, math.inf)] for p in points if math.isfinite(p)]
    fn = MPMATH_IV.functions[name]
    for a, b in pairs:
        out = fn(mpmath.iv.mpf([a, b]))
        low, high = _true_range(name, a, b)
        with mpmath.workdps(50):
            assert mpmath.mpf(out.a) <= low and high <= mpmath.mpf(out.b), (name, a, b, out)
        if a == b and math.isfinite(a) and mpmath.isfinite(high) and high != 0:
            with mpmath.workdps(50):  # tight: ≤ 2⁻⁵⁰ relative, a few ulp of a double
                assert (mpmath.mpf(out.b) - mpmath.mpf(out.a)) <= abs(high) * mpmath.mpf(2) ** -50, (name, a, out)


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_endpoints_beyond_double_range_and_constants(name):
    fn = MPMATH_IV.functions[name]
    for lo, hi in (("-1e-1000", "1e-1000"), ("1e-1000", "2e-1000"), ("1e1000", "1e1001"), ("-1e400", "3")):
        out = fn(mpmath.iv.mpf([lo, hi]))
        low, high = _true_range(name, mpmath.mpf(lo), mpmath.mpf(hi))
        with mpmath.workdps(50):
            assert mpmath.mpf(out.a) <= low and high <= mpmath.mpf(out.b), (name, lo, hi, out)
    out = fn(2)  # a constant the expression left an int
    with mpmath.workdps(50):
        assert mpmath.mpf(out.a) <= FUNCTIONS[name](2) <= mpmath.mpf(out.b)


def test_a_form_with_atan_compiles_and_encloses_in_mpmath_iv():
    """atan(x) + tanh(x)·sinh(x) − cosh(x) on random boxes: the float value at points of the
    box inside the enclosure (it used to raise NotCompilable: no enclosure of atan)."""
    x = sp.Symbol("x", real=True)
    expr = sp.atan(x) + sp.tanh(x) * sp.sinh(x) - sp.cosh(x)
    form = IntervalForm([expr], [x], {}, MPMATH_IV)
    value = sp.lambdify(x, expr, "mpmath")
    rng = np.random.default_rng(3)
    for centre, radius in zip(rng.uniform(-20, 20, 50), 10.0 ** rng.uniform(-12, 0, 50)):
        out = form([MPMATH_IV.interval(centre - radius, centre + radius)])[0]
        for t in np.linspace(centre - radius, centre + radius, 5):
            with mpmath.workdps(50):
                assert out.a <= value(mpmath.mpf(t)) <= out.b


def test_c1_by_the_compactified_exterior_applies_to_a_design_with_atan():
    """V = (2 + atan x)(x² + θ²)/2 grows like ‖z‖² (2 + atan x ≥ 2 − π/2): the exterior's
    tᵏV ≥ α > 0 with k ≥ 1 needs atan enclosed where it cannot be dropped as a term ≥ 0. It was
    "not applicable: no enclosure of atan" in mpmath.iv; now it proves C1 in either evaluator."""
    from synverify.model.quadruple import Quadruple
    from synverify.proof.exterior import exterior_positive
    from synverify.proof.forms import ARB

    x, th = sp.symbols("x theta", real=True)
    V = (2 + sp.atan(x)) * (x ** 2 + th ** 2) / 2
    q = Quadruple(name="atan", x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1), V=V,
                  kappa=sp.Matrix([-sp.diff(V, x)]), varpi=sp.Matrix([-sp.diff(V, th)]), Theta=((1.0,),),
                  delta=0.1, desired=((0.0, 0.0),), domain=(), parameters={},
                  search_box=(np.array([-3.0, -3.0]), np.array([3.0, 3.0])))
    for evaluator in (MPMATH_IV, ARB):
        outside = exterior_positive(q, q.V, q.compiled().V, k_min=1, evaluator=evaluator)
        assert outside.status == "proved", (evaluator.name, outside.summary())
        assert min(outside.k.values()) >= 1 and outside.lower_bound > 0
