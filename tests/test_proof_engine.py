"""The interval engine on its own: sound, tight enclosures; paving; Krawczyk zero enclosures."""

from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from synverify.proof.batch import CRIVAL
from synverify.proof.engine import interval_forms
from synverify.proof.forms import ARB, MPMATH_IV, IntervalForm
from synverify.proof.krawczyk import enclose_zeros
from synverify.proof.paving import PavingBudget, pave

x, y = sp.symbols("x y", real=True)
EXPRS = [x ** 2, sp.Rational(1, 3) * x, sp.Abs(x), sp.Max(x, y), sp.pi * x,
         sp.Piecewise((x ** 2 * sp.log(1 / x), x <= 1), (0, True)), x ** 3 - 2 * x * y,
         sp.sqrt(x ** 2 + y ** 2), sp.exp(-x) * sp.cos(y)]


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV, CRIVAL], ids=["arb", "mpmath", "crival"])
@pytest.mark.parametrize("lo, hi", [((-1.0, 0.0), (2.0, 1.0)), ((0.25, -3.0), (0.5, -2.0)),
                                    ((1e-3, 1e-3), (2e-3, 5.0))])
def test_enclosures_contain_every_sampled_value(evaluator, lo, hi):
    """Soundness on the box: 2,000 random points' float values lie inside the enclosure
    (to 1 ulp-scale slack: the float evaluation itself rounds)."""
    form = IntervalForm(EXPRS, (x, y), {}, evaluator)
    lower, upper = form.bounds(evaluator.box(lo, hi))
    Z = np.random.default_rng(0).uniform(lo, hi, size=(2000, 2))
    values = sp.lambdify((x, y), EXPRS, "numpy")(Z[:, 0], Z[:, 1])
    for k, v in enumerate(values):
        v = np.broadcast_to(np.asarray(v, float), Z[:, :1].shape[:1])
        finite = np.isfinite(v)
        if not np.isfinite(lower[k]):  # undefined somewhere on the box (log of x ≤ 0)
            assert lo[0] <= 0 and k == 5
            continue
        slack = 1e-12 * (1 + np.abs(v[finite]))
        assert np.all(v[finite] >= lower[k] - slack) and np.all(v[finite] <= upper[k] + slack), EXPRS[k]


def test_squares_and_rationals_are_tight():
    form = IntervalForm([x ** 2, x ** 3, sp.Rational(1, 3) * x], (x,), {})
    lower, upper = form.bounds(ARB.box([-1.0], [2.0]))
    assert lower[0] == pytest.approx(0.0, abs=1e-15) and lower[0] >= 0 and upper[0] == pytest.approx(4)
    assert lower[1] == pytest.approx(-1) and upper[1] == pytest.approx(8)
    low, high = IntervalForm([sp.Rational(1, 3) * (1 + x)], (x,), {}).bounds(ARB.box([0.0], [0.0]))
    assert Fraction(low[0]) <= Fraction(1, 3) <= Fraction(high[0])  # exact 1/3, not the float


def test_intervals_and_integer_powers_enclose_the_exact_values():
    """A box's balls contain its endpoints; x**n (n = −3 … 4) on a ball contains the exact
    n-th power of both endpoints and of points between (rational arithmetic), with the
    endpoint-tight lower bound 0 of an even power across 0."""
    from flint import arb

    rng = np.random.default_rng(3)
    powers = list(range(-3, 5))
    form = IntervalForm([x ** n for n in powers], (x,), {})
    for lo in rng.uniform(-3, 3, 40):
        hi = lo + 10.0 ** rng.uniform(-12, 0.5)
        (ball,) = ARB.box([lo], [hi])
        assert ball.contains(arb(lo)) and ball.contains(arb(hi))
        values = form(ARB.box([lo], [hi]))
        for n, v in zip(powers, values):
            if n < 0 and lo <= 0 <= hi:
                continue
            for t in (lo, hi, *rng.uniform(lo, hi, 5)):
                exact = Fraction(t) ** n
                assert Fraction(ARB.lower(v)) <= exact <= Fraction(ARB.upper(v)), (n, lo, hi, t)
            if n % 2 == 0 and n > 0 and lo < 0 < hi:
                assert ARB.lower(v) == 0.0


def test_paving_evaluates_each_box_on_its_own_intervals():
    """pave keeps a box's intervals with it (a half shares all but the halved one with its
    parent): every leaf of the tree was evaluated on exactly ``evaluator.box`` of that leaf."""
    from synverify.proof.paving import leaves_of_tree

    g = x ** 2 + y ** 2 - sp.Rational(1, 10)
    inner = IntervalForm([g], (x, y), {})
    seen = set()

    def form(box):
        seen.add(tuple((b.mid().str(30), b.rad().str(30)) for b in box))
        return inner(box)

    margin = sp.lambdify((x, y), g, "numpy")
    paving = pave(form, [-0.3, -0.7], [0.9, 0.5], where=lambda box: "in", strict=True,
                  margin=lambda Z: margin(Z[:, 0], Z[:, 1]), in_region=lambda Z: np.ones(len(Z), bool),
                  budget=PavingBudget(max_boxes=400))
    leaves = list(leaves_of_tree(paving.tree(), [-0.3, -0.7], [0.9, 0.5]))
    assert paving.status == "refuted" and len(leaves) > 20
    for code, a, b in leaves:
        if code != "U":
            assert tuple((v.mid().str(30), v.rad().str(30)) for v in ARB.box(a, b)) in seen


def test_undecided_piecewise_takes_both_branches():
    form = IntervalForm([sp.Piecewise((5, x <= 0), (-5, True))], (x,), {})
    (low,), (high,) = form.bounds(ARB.box([-1.0], [1.0]))
    assert low == pytest.approx(-5, rel=1e-8) and high == pytest.approx(5, rel=1e-8)
    assert form.bounds(ARB.box([0.5], [1.0])) == ([-5.0], [-5.0])


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV, CRIVAL], ids=["arb", "mpmath", "crival"])
def test_nested_piecewise_evaluates_the_selected_branches(evaluator):
    """Branches are evaluated lazily (a decided condition skips the other branch), each
    condition under its own name: nested Piecewise give the branch or the hull of both."""
    inner = lambda a, b: sp.Piecewise((a, y <= 0), (b, True))
    form = IntervalForm([sp.Piecewise((inner(1, 2), x <= 0), (inner(3, 4) * sp.log(x), True))], (x, y), {},
                        evaluator)
    cases = {((-1, -1), (-0.5, -0.5)): (1, 1), ((-1, 0.5), (-0.5, 1)): (2, 2), ((-1, -1), (-0.5, 1)): (1, 2),
             ((2, -1), (2, 1)): (3 * np.log(2), 4 * np.log(2)), ((-1, 0.5), (np.e, 1)): (None, None),
             ((-1, -1), (np.e, -0.5)): (None, None)}
    for (lo, hi), (low, high) in cases.items():
        (lower,), (upper,) = form.bounds(evaluator.box(lo, hi))
        if low is None:  # log of x ≤ 0 on part of the box: undefined
            assert not (np.isfinite(lower) and np.isfinite(upper))
        else:
            assert lower == pytest.approx(low, rel=1e-8) and upper == pytest.approx(high, rel=1e-8)


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV, CRIVAL], ids=["arb", "mpmath", "crival"])
def test_branch_only_subexpressions_give_the_eager_values(evaluator):
    """Common subexpressions needed only in one branch are computed only where that branch is
    (forms._lazy_cse): on boxes where the conditions hold, fail or are undecided, every value is
    the one of the plainly generated code, which computes everything."""
    from synverify.proof import forms

    r = sp.sqrt(x ** 2 + y ** 2)
    shared = sp.log(r) * r ** 2
    exprs = [sp.Piecewise((shared * x, r <= 1), (0, True)) + sp.Piecewise((shared * y, r <= 1), (x, True)),
             sp.Piecewise((sp.Piecewise((shared, x <= 0), (shared ** 2, True)), y <= 0), (r, True)),
             shared + sp.Piecewise((shared * x, r <= 1), (1, True))]
    lazy = IntervalForm(exprs, (x, y), {}, evaluator)
    translated = [forms._translate(e) for e in forms._with_signs(exprs, (x, y), {})]
    eager = sp.lambdify((x, y), translated, modules=[evaluator.functions], cse=True)
    for lo, hi in [((0.1, 0.1), (0.3, 0.2)), ((2.0, 2.0), (3.0, 3.0)), ((0.5, 0.5), (0.9, 0.9)),
                   ((-0.3, -0.4), (0.2, -0.1)), ((-2.0, -0.1), (0.5, 0.3))]:
        box = evaluator.box(lo, hi)
        got = [(evaluator.lower(v), evaluator.upper(v)) for v in lazy(box)]
        want = [(evaluator.lower(v), evaluator.upper(v)) for v in
                (evaluator.number(v) if isinstance(v, (int, float)) else v for v in eager(*box))]
        np.testing.assert_array_equal(got, want, err_msg=str((lo, hi)))


def test_a_coordinate_declared_positive_is_enclosed_as_merely_real():
    """A user's positive=True on a coordinate is not an assumption on the box: √p over p ∈ [−1, 4]
    is undefined (not clipped at 0 as if p ≥ 0), as for a plain real p; a parameter's sign is
    its value's (a ≥ 0 makes √(a·x²) defined); an unevaluated product is evaluated first."""
    p = sp.Symbol("p", positive=True)
    box = ARB.box([-1.0], [4.0])
    assert np.isnan(IntervalForm([sp.sqrt(p)], (p,), {}).bounds(box)[0][0])
    assert np.isnan(IntervalForm([sp.sqrt(x)], (x,), {}).bounds(box)[0][0])
    low, high = IntervalForm([sp.sqrt(p * x ** 2)], (x,), {p: 2.0}).bounds(box)
    assert np.isfinite(low[0]) and low[0] <= 0 and high[0] >= 4 * np.sqrt(2.0)
    # an unevaluated x·x is evaluated (to x², enclosed ≥ 0) before it is translated
    assert IntervalForm([sp.Mul(x, x, evaluate=False)], (x,), {}).bounds(box)[0][0] == 0.0


def test_log_of_a_possibly_negative_argument_is_undefined_not_a_number():
    form = IntervalForm([sp.log(x)], (x,), {})
    assert np.isnan(form.bounds(ARB.box([-1e-9], [1.0]))[0][0])


def test_paving_proves_refutes_and_reports_volumes():
    g = 1 - x ** 2 - y ** 2 + sp.Rational(3, 2) * sp.exp(-((x - 0.6) ** 2 + y ** 2) / 1e-4)
    form = IntervalForm([g], (x, y), {})
    margin = sp.lambdify((x, y), g, "numpy")
    kwargs = dict(where=lambda box: "in", margin=lambda Z: margin(Z[:, 0], Z[:, 1]),
                  in_region=lambda Z: np.ones(len(Z), bool), budget=PavingBudget(max_boxes=5000))
    inside = pave(form, [-0.9, -0.4], [0.4, 0.4], **kwargs)
    assert inside.status == "proved" and inside.volumes()["proved"] == pytest.approx(1.3 * 0.8)
    outside = pave(form, [0.9, -1.0], [1.2, 1.0], **kwargs)
    assert outside.status == "refuted"
    w = outside.witness
    assert margin(*w) < 0 and 0.9 <= w[0] <= 1.2


def test_krawczyk_encloses_the_paper_critical_set_in_the_box(paper_design):
    """Exactly two zeros of F in the search box: 𝒜 and p* = (0, 7.26902926…), θ = 0
    (the closed form of analysis.py, computed independently)."""
    q = paper_design.hybrid
    iq = interval_forms(q)
    lo, hi = q.search_box
    found = enclose_zeros(iq.F, iq.jac_F, lo, hi, where=iq.where,
                          budget=PavingBudget(max_boxes=200_000, seconds=120))
    assert found.complete, found.summary()
    centres = sorted(((a + b) / 2 for a, b in found.enclosures), key=lambda c: c[1])
    assert len(centres) == 2
    assert np.allclose(centres[0], [0, 0, 0], atol=1e-12)
    assert np.allclose(centres[1], [0, 7.2690292642546, 0], atol=1e-10)
    assert all(np.all(b - a < 1e-9) for a, b in found.enclosures)


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV, CRIVAL], ids=["arb", "mpmath", "crival"])
def test_step_functions_enclose_every_value_on_a_box_across_their_switch(evaluator):
    """lambdify prints sign as copysign(1, d) and Heaviside as float tests, which read a ball's
    midpoint: sign over [−0.1, 0.2] came out as exactly 1. They are enclosed as the Piecewise
    they are."""
    x = sp.Symbol("x", real=True)
    box = evaluator.box(np.array([-0.1]), np.array([0.2]))
    for expr, values in [(sp.sign(x), (-1, 0, 1)), (sp.Heaviside(x), (0, 0.5, 1)),
                         (sp.diff(sp.Abs(x), x), (-1, 1))]:
        v = IntervalForm([expr], [x], {}, evaluator)(box)[0]
        assert all(evaluator.lower(v) <= a <= evaluator.upper(v) for a in values), (expr, v)
    v = IntervalForm([sp.sign(x)], [x], {}, evaluator)(evaluator.box(np.array([0.1]), np.array([0.2])))[0]
    assert evaluator.lower(v) == evaluator.upper(v) == 1


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV, CRIVAL], ids=["arb", "mpmath", "crival"])
@pytest.mark.parametrize("make", [sp.acos, sp.asin, sp.erf, sp.floor, lambda x: sp.atan2(1, x)],
                         ids=["acos", "asin", "erf", "floor", "atan2"])
def test_a_function_without_an_interval_enclosure_is_not_compilable(evaluator, make):
    """A function the evaluator has no enclosure for used to fall through to lambdify's math
    module, which evaluates a ball at its midpoint (acos over [0.1, 0.5] gave one number):
    no form is made, so no proof can rest on it."""
    from synverify.proof.forms import NotCompilable

    x = sp.Symbol("x", real=True)
    with pytest.raises(NotCompilable):
        IntervalForm([make(x) + x], [x], {}, evaluator)


def _theta_line(periodic=()):
    """ẋ = −x, θ̇ = −θ(θ − 3)(θ + 7)/10 on x ∈ [−1, 1], θ ∈ [−2, 2]: zeros at θ = 0, 3 and −7."""
    from synverify.model.quadruple import Quadruple

    x, th = sp.symbols("x theta", real=True)
    return Quadruple(name="line", x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1),
                     V=x ** 2 / 2 + th ** 2 / 2, kappa=sp.Matrix([-x]),
                     varpi=sp.Matrix([-th * (th - 3) * (th + 7) / 10]), Theta=((1.0,),), delta=0.1,
                     desired=((0.0, 0.0),), domain=(), parameters={}, periodic=periodic,
                     search_box=(np.array([-1.0, -2.0]), np.array([1.0, 2.0])))


def test_psi_runs_over_the_search_box_widened_in_theta_and_no_further():
    """Ψ's box: θ's range doubled about its centre, x's kept (a periodic θ keeps its period).
    The zero at θ = 3, beyond the search box but inside Ψ's box, is enclosed; the one at
    θ = −7 is beyond both, so the exterior is not proved zero-free and Ψ is not complete."""
    from synverify.checks import critical
    from synverify.proof.krawczyk import psi_box_words, psi_quadruple
    from synverify.search.budget import budget

    q = _theta_line()
    psi = psi_quadruple(q)
    assert np.array_equal(psi.search_box[0], [-1.0, -4.0]) and np.array_equal(psi.search_box[1], [1.0, 4.0])
    assert psi_quadruple(q) is psi and "theta ∈ [-4, 4]" in psi_box_words(q)
    zeros = critical._zeros_in_box(q, budget("quick"))
    assert zeros.complete
    centres = sorted(float((a[1] + b[1]) / 2) for a, b in zeros.enclosures)
    assert len(centres) == 2 and abs(centres[0]) < 1e-9 and abs(centres[1] - 3) < 1e-9
    outside = critical._zero_free_outside(q, budget("quick"), zeros)
    assert outside.status != "proved"
    th = q.theta[0]
    periodic = _theta_line(periodic=(th,))
    assert psi_quadruple(periodic) is periodic and psi_box_words(periodic) == "the search box"
