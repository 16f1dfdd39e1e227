"""Ψ's zero search (issue 9): the regrouped critical system, the continuity analysis that
decides where Krawczyk may run, the intersection of natural and factored enclosures, and the
object-array Krawczyk step in both arithmetics."""

import numpy as np
import pytest
import sympy as sp

from synverify.proof.factored import Intersection, continuous_in_one_argument, jumps, regroup
from synverify.proof.forms import ARB, MPMATH_IV, BranchGuard, IntervalForm
from synverify.proof.krawczyk import enclose_zeros, krawczyk_step
from synverify.proof.paving import PavingBudget

x, y, t = sp.symbols("x y t", real=True)
EVERYWHERE = lambda box: "in"  # noqa: E731


def _widths(form, box):
    return np.array([ARB.upper(v) - ARB.lower(v) for v in form(box)])


def test_regroup_is_an_identity_that_cancels_a_rotation():
    """‖R(t)(x, y)‖²-like terms: x cos²t + x sin²t − y sin t cos t + y cos t sin t is x, which
    the natural enclosure of the written form cannot see; regrouped it is exactly x. A Piecewise
    and a square root stay whole (one generator each) and the value is unchanged."""
    w = sp.Piecewise((1 - x ** 2, x < 1), (0, True))
    e = (x * sp.cos(t) ** 2 + x * sp.sin(t) ** 2 + (y - x) * sp.sin(t) * sp.cos(t)
         + (x - y) * sp.cos(t) * sp.sin(t) + w * sp.sqrt(x ** 2 + 1) * (2 - sp.cos(t)) + 3 * w * sp.cos(t))
    r = regroup(e, (x, y, t))
    assert r.atoms(sp.Piecewise) == {w}
    f, g = (sp.lambdify((x, y, t), v) for v in (e, r))
    for point in np.random.default_rng(0).uniform(-3, 3, (50, 3)):
        assert f(*point) == pytest.approx(g(*point), rel=1e-12, abs=1e-12)
    assert sp.expand(r - x - w * sp.sqrt(x ** 2 + 1) * (2 - sp.cos(t)) - 3 * w * sp.cos(t)) == 0
    natural, regrouped = (IntervalForm([v], (x, y, t)) for v in (e, r))
    box = ARB.box([1.5, -1.0, 0.0], [2.0, 1.0, 0.5])
    assert _widths(regrouped, box)[0] < 0.5 * _widths(natural, box)[0]


def test_regroup_never_widens_the_closed_loop_of_the_presets():
    """The regrouped critical system of two designs encloses no wider than the written one on
    random boxes (of the search box; for two-obstacles around obstacle 1, where its weight
    rotates the target) and is narrower on many."""
    from synverify.proof.engine import interval_forms
    from synverify.registry import preset_design

    rng = np.random.default_rng(2)
    for name, near in (("paper", None), ("two-obstacles", ([1.5, -2.0], [6.5, 3.0]))):
        q = preset_design(name, proofs=False).quadruple("hybrid")
        written = IntervalForm(list(q.closed_loop), q.coordinates, q.parameters)
        regrouped = interval_forms(q).critical_system[0]
        lo, hi = (np.asarray(b, float).copy() for b in q.search_box)
        if near is not None:
            lo[:2], hi[:2] = near
        narrower = 0
        for _ in range(60):
            w = (hi - lo) * 2.0 ** -rng.integers(3, 8, len(lo))
            a = lo + rng.random(len(lo)) * (hi - lo - w)
            box = ARB.box(a, a + w)
            new, old = _widths(regrouped, box), _widths(written, box)
            finite = np.isfinite(new) & np.isfinite(old)
            assert np.all(new[finite] <= old[finite] * (1 + 1e-9) + 1e-12), (name, a)
            narrower += bool(np.any(new[finite] < 0.9 * old[finite]))
        assert narrower >= 10, name


def test_continuity_of_a_piecewise_of_one_argument():
    s = sp.Symbol("s", real=True)
    smoothstep = sp.Piecewise((1, s <= 1), (1 - (s - 1) ** 3 * (10 - 15 * (s - 1) + 6 * (s - 1) ** 2), s < 2),
                              (0, True))
    assert continuous_in_one_argument(smoothstep, s)
    assert continuous_in_one_argument(sp.Piecewise((-s, s <= 0), (s, True)), s)          # a kink
    assert not continuous_in_one_argument(sp.Piecewise((s, s <= 0), (s + 1, True)), s)  # a jump
    assert not continuous_in_one_argument(sp.Piecewise((sp.log(s), s > 0), (0, True)), s)  # pole


def test_jumps_names_what_may_jump_and_only_that():
    """A jump and a step function are named; a kink, a smoothstep of a distance and a barrier
    that vanishes at its threshold are not (they are continuous); a condition of two unrelated
    arguments is named (not proved continuous)."""
    d = sp.sqrt(x ** 2 + y ** 2)
    jump = sp.Piecewise((x, x <= 0), (x + 1, True))
    kink = sp.Piecewise((-x - sp.Rational(1, 10), x <= 0), (x - sp.Rational(1, 10), True))
    barrier = sp.Piecewise(((d - 3) ** 2 * sp.log(3 / (d - 1)) * x, d <= 3), (0, True))
    two = sp.Piecewise((x, x + y ** 3 <= sp.sin(y)), (0, True))
    found = jumps([jump + kink, barrier * y + sp.sign(y), two], (x, y))
    assert set(found) == {jump, sp.sign(y), two}


def test_krawczyk_runs_across_a_kink_and_finds_both_zeros():
    """F = |x| − 0.1 written as a Piecewise: continuous, so the guard built from :func:`jumps`
    lets Krawczyk work on boxes across the kink; both zeros are enclosed (never one for two:
    𝒟F(X) = [−1, 1] there) and the search is complete. With the jump the guard stays."""
    kink = [sp.Piecewise((-x - sp.Rational(1, 10), x <= 0), (x - sp.Rational(1, 10), True))]
    F, J = IntervalForm(kink, [x]), IntervalForm([sp.diff(kink[0], x)], [x])
    guard = BranchGuard(jumps(kink, [x]), [x])
    assert guard(ARB.box([-1.0], [1.0]))
    found = enclose_zeros(F, J, np.array([-1.0]), np.array([0.7]), where=EVERYWHERE,
                          budget=PavingBudget(max_boxes=2_000), smooth=guard)
    assert found.complete
    centres = sorted(float((a + b)[0] / 2) for a, b in found.enclosures)
    assert centres == pytest.approx([-0.1, 0.1], abs=1e-12)
    jump = [sp.Piecewise((x, x <= 0), (x + 1, True))]
    assert not BranchGuard(jumps(jump, [x]), [x])(ARB.box([-0.01], [0.3]))


def test_the_intersection_takes_the_natural_form_at_a_point_and_meets_elsewhere():
    calls = []

    def counted(form, name):
        def f(box):
            calls.append(name)
            return form(box)
        return f

    tight = IntervalForm([x - 2], [x])
    wide = IntervalForm([x - 2 + sp.Mul(x, 1 - x, evaluate=False) + x ** 2 - x], [x])  # x − x² + x² − x
    both = Intersection(counted(wide, "wide"), counted(tight, "tight"))
    value = both(ARB.box([1.5], [2.5]))[0]
    assert calls == ["wide", "tight"]
    assert ARB.lower(value) >= -0.5 - 1e-6 and ARB.upper(value) <= 0.5 + 1e-6   # a ball's radius rounds up
    both(ARB.box([1.25], [1.25]))
    assert calls == ["wide", "tight", "wide"]


@pytest.mark.parametrize("ev", [ARB, MPMATH_IV], ids=["arb", "mpmath"])
def test_a_krawczyk_step_contains_the_zero_in_both_arithmetics(ev):
    """F = (x² + y² − 4, x − y): the zero (√2, √2) lies in K(X), K(X) ⊂ int X."""
    exprs = [x ** 2 + y ** 2 - 4, x - y]
    F = IntervalForm(exprs, [x, y], evaluator=ev)
    J = IntervalForm(list(sp.Matrix(exprs).jacobian([x, y])), [x, y], evaluator=ev)
    lo, hi = np.array([1.3, 1.35]), np.array([1.5, 1.45])
    k_lo, k_hi = krawczyk_step(F, J, lo, hi, ev)
    assert np.all(k_lo > lo) and np.all(k_hi < hi)
    assert np.all(k_lo <= np.sqrt(2)) and np.all(np.sqrt(2) <= k_hi)
