"""The mean value form (synverify.proof.centred) and C2 on a manifold paved as L = V − Σλe.

The mean value form g(m) + ∇g(X)·(X − m) must enclose g on every box (dense samples, arb and
crival); next to a minimum it decides boxes the natural enclosure cannot. On the sphere of the
zoo, V < 0 just off S², so paving V leaves thin boxes along it; L = V − ½(1 − |x|²) equals V on
S² and is ½|x − (cos θ, sin θ, 0)|² + γθ²/2 > 0 off 𝒜 in the whole box: C2 is proved. A design
negative somewhere on S² is never proved that way."""

import dataclasses

import numpy as np
import pytest
import sympy as sp

import zoo
from synverify.checks.definition import check_c2
from synverify.checks.result import Verdict
from synverify.proof.batch import CRIVAL, bounds
from synverify.proof.centred import MeanValueForm, centred_leaf_failure
from synverify.proof.forms import ARB, MPMATH_IV, IntervalForm, NotCompilable
from synverify.proof.minimum import manifold_lagrangian
from synverify.search.budget import budget

x, y = sp.symbols("x y", real=True)
G = x ** 2 / 2 - x * sp.cos(y) + sp.Rational(1, 2) + y ** 2 / 10   # minimum 0 at (1, 0)


def _lower(evaluator, form, lo, hi):
    if evaluator.batch:
        return bounds(form(evaluator.box(np.array([lo]), np.array([hi]))), 1)[0][0, 0]
    return evaluator.lower(form(evaluator.box(lo, hi))[0])


@pytest.mark.parametrize("evaluator", [ARB, CRIVAL], ids=["arb", "crival"])
def test_the_mean_value_form_encloses_dense_samples(evaluator):
    rng = np.random.default_rng(0)
    form = MeanValueForm(G, (x, y), {}, evaluator)
    g = sp.lambdify((x, y), G, "numpy")
    for _ in range(40):
        centre, half = rng.uniform(-3, 3, 2), 10.0 ** rng.uniform(-4, 0, 2)
        lo, hi = centre - half, centre + half
        if evaluator.batch:
            low, high = (v[0, 0] for v in bounds(form(evaluator.box(lo[None], hi[None])), 1))
        else:
            value = form(evaluator.box(lo, hi))[0]
            low, high = evaluator.lower(value), evaluator.upper(value)
        samples = g(*rng.uniform(lo, hi, (2000, 2)).T)
        assert low <= samples.min() and samples.max() <= high


@pytest.mark.parametrize("evaluator", [ARB, CRIVAL], ids=["arb", "crival"])
def test_next_to_the_minimum_the_mean_value_form_decides_where_the_natural_one_cannot(evaluator):
    """On a box of half-width 10⁻³ at distance 0.05 from the minimum, G ≥ 10⁻³ but the natural
    enclosure's width (about 2·10⁻³ from −x·cos y) reaches below 0."""
    lo, hi = np.array([1.049, -0.001]), np.array([1.051, 0.001])
    natural = IntervalForm([G], (x, y), {}, evaluator)
    assert _lower(evaluator, natural, lo, hi) < 0 < _lower(evaluator, MeanValueForm(G, (x, y), {}, evaluator), lo, hi)


def test_a_switching_expression_has_no_mean_value_form():
    """Nor does a leaf F of its paving hold in ``synverify recheck`` (the paper's V is
    Piecewise and has no factored form: its recheck builds this and must not fail early)."""
    with pytest.raises(NotCompilable):
        MeanValueForm(sp.Abs(x) + y, (x, y), {}, ARB)
    q = zoo.ZOO["trig-well"]().quadruple.with_changes(V=sp.Abs(zoo.ZOO["trig-well"]().quadruple.V))
    failure = centred_leaf_failure(q.V, q, MPMATH_IV)
    assert "no second enclosure" in failure(np.zeros(2), np.ones(2))


def test_the_sphere_C2_is_proved_as_its_lagrangian():
    """(``synverify recheck`` of such a paving: tests/test_recheck_dispatch.py, on the circle.)"""
    q = zoo.ZOO["sphere"]().quadruple
    L, lam = manifold_lagrangian(q)
    assert lam == [sp.Rational(1, 2)]
    x1, x2, x3, theta = q.coordinates
    expected = ((x1 - sp.cos(theta)) ** 2 + (x2 - sp.sin(theta)) ** 2 + x3 ** 2) / 2 + 0.1 * theta ** 2
    assert sp.simplify(sp.expand_trig(L - expected)) == 0
    result = check_c2(q, budget("standard"), 0)
    assert result.status == Verdict.PROVED and result.argument_kind == "paving", result.message
    box = result.details["interval_engine"]["box"]
    assert box["multipliers"] == ["1/2"] and box["status"] == "proved"
    assert "which is V on the manifold" in result.message, result.message


def test_a_sphere_design_negative_on_the_sphere_is_not_proved():
    """V − 3x₂² is −2 at (e₂, 0) on S² while its multiplier at 𝒜 = (e₁, 0) is still ½: the
    Lagrangian paving must fail there, and C2 must not be proved."""
    q = zoo.ZOO["sphere"]().quadruple
    x1, x2, x3, theta = q.coordinates
    broken = q.with_changes(V=q.V - 3 * x2 ** 2)
    assert manifold_lagrangian(broken) is not None
    result = check_c2(broken, dataclasses.replace(budget("quick"), proof_boxes=30_000), 0)
    assert result.status in (Verdict.FALSIFIED, Verdict.INCONCLUSIVE), result.message


def test_a_manifold_design_whose_V_has_no_mean_value_form_is_still_paved():
    """V + x₃⁴ for x₃ > 0 (a Piecewise) on S²: its Lagrangian has no mean value form; the
    Lagrangian paving runs with the natural enclosure alone (and V's own after it), and C2's
    engine is not made 'not applicable' by it."""
    from synverify.checks.paving import positive_in_box

    q = zoo.ZOO["sphere"]().quadruple
    x3 = q.coordinates[2]
    switching = q.with_changes(V=q.V + sp.Piecewise((x3 ** 4, x3 > 0), (0, True)))
    assert manifold_lagrangian(switching) is not None
    _, details = positive_in_box(switching, dataclasses.replace(budget("quick"), proof_boxes=2000))
    assert details["box"] is not None and details["box"]["boxes_evaluated"] > 0
