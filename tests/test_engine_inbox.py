"""The interval engine alone inside the search box (issue 9): C2's paving of V > 0 and Ψ's
Krawczyk branch and bound on the paper's hybrid quadruple without its analytic arguments
(``proofs=False``), decided within box budgets (the time is only a safety cap)."""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from synverify.checks.critical import _zeros_in_box
from synverify.checks.paving import positive_in_box
from synverify.model.domain import domain_axes
from synverify.navigation import analysis
from synverify.navigation.params import preset
from synverify.proof.forms import ARB, MPMATH_IV, IntervalForm
from synverify.proof.paving import PavingBudget, leaves_of_tree, pave
from synverify.registry import preset_design
from synverify.search.budget import BUDGETS

BOXES = 40_000
"""The box budget of these tests: about 9× what C2's paving needs on the paper quadruple
(4,555 boxes) and 4× what Krawczyk needs (9,279); the standard budget allows 200,000."""


@pytest.fixture(scope="module")
def engine_only():
    return preset_design("paper", proofs=False).quadruple("hybrid")


def _budget(boxes=BOXES):
    return dataclasses.replace(BUDGETS["standard"], proof_boxes=boxes)


def test_c2_paving_of_the_search_box_is_proved(engine_only):
    """Every box of the paper's search box is proved V > 0, outside 𝒳, or inside the verified
    Hessian box around 𝒜 — and every proved leaf of the stored tree holds again in mpmath.iv."""
    from synverify.proof.engine import interval_forms

    q = engine_only
    refuted, details = positive_in_box(q, _budget())
    box = details["box"]
    assert refuted is None
    assert box["status"] == "proved", box.get("stopped")
    assert box["boxes"]["refuted"] == box["boxes"]["undecided"] == 0
    assert box["boxes_evaluated"] < BOXES
    assert all(local is not None for local in details["local"])
    tree = box["tree"]
    assert "preorder" in tree and set(tree["preorder"]) <= set("SPOC0123")
    iv = interval_forms(q, MPMATH_IV)
    lo, hi = q.search_box
    leaves = list(leaves_of_tree(tree["preorder"], lo, hi))
    assert sum(code == "C" for code, *_ in leaves) >= 1  # the box around 𝒜 is used
    assert sum(code == "P" for code, *_ in leaves) == box["boxes"]["proved"]
    for code, a, b in leaves:
        if code == "P":
            assert MPMATH_IV.lower(iv.V(MPMATH_IV.box(a, b))[0]) > 0
        elif code == "O":
            assert iv.where(MPMATH_IV.box(a, b)) == "out"


def test_krawczyk_is_complete_with_the_undesired_point_enclosed(engine_only):
    """Ψ in the box: every zero of F enclosed, the rest excluded — 𝒜 and p* on the ray behind
    the obstacle (analysis.critical_point_on_ray, a 1-D root solve, independent of the engine)."""
    zeros = _zeros_in_box(engine_only, _budget())
    assert zeros.complete, zeros.summary()
    assert zeros.boxes < BOXES
    _, p_star, inside = analysis.critical_point_on_ray(preset("paper"))
    assert inside and np.allclose(p_star, [0, 7.2690292642546], atol=1e-12)
    expected = [np.zeros(3), np.array([*p_star, 0.0])]
    assert len(zeros.enclosures) == 2
    for point in expected:
        holding = [(a, b) for a, b in zeros.enclosures
                   if np.all(a - 1e-12 <= point) and np.all(point <= b + 1e-12)]
        assert len(holding) == 1
        a, b = holding[0]
        assert np.all(b - a < 1e-9)


def test_an_undefined_enclosure_partly_outside_the_region_is_halved_along_its_coordinates():
    """g = log(x) + 1 on 𝒳 = {x ≥ 0.1}: g is undefined on boxes reaching x ≤ 0, and halving y
    never helps. With the region's coordinates (x) halved first the paving needs a fraction of
    the boxes, and its tree (a digit for a halving off the widest coordinate) gives back its
    leaves exactly."""
    x, y = sp.symbols("x y", real=True)
    g = IntervalForm([sp.log(x) + 3], (x, y), {})
    h = IntervalForm([x - sp.Rational(1, 10)], (x, y), {})

    def where(box):
        v = h(box)[0]
        return "out" if ARB.upper(v) < 0 else "in" if ARB.lower(v) >= 0 else "partial"

    kwargs = dict(where=where, margin=lambda Z: np.log(Z[:, 0]) + 3, strict=True,
                  in_region=lambda Z: Z[:, 0] >= 0.1, budget=PavingBudget(max_boxes=20_000))
    lo, hi = np.array([-1.0, 0.0]), np.array([1.0, 64.0])
    plain = pave(g, lo, hi, **kwargs)
    aware = pave(g, lo, hi, domain_axes=np.array([True, False]), **kwargs)
    assert aware.status == "proved"
    assert aware.boxes * 4 < plain.boxes
    tree = aware.tree()
    assert "0" in tree
    rebuilt = [(a.tolist(), b.tolist()) for code, a, b in leaves_of_tree(tree, lo, hi) if code == "P"]
    assert sorted(rebuilt) == sorted((a.tolist(), b.tolist()) for a, b in aware.proved)
    with pytest.raises(ValueError):
        list(leaves_of_tree(tree.replace("0", "2", 1), lo, hi))  # no coordinate 2 in the plane


def test_domain_axes_are_the_coordinates_of_the_constraints(engine_only):
    assert domain_axes(engine_only).tolist() == [True, True, False]


def test_krawczyk_never_excludes_a_zero_across_a_jump():
    """F(x) = x for x ≤ 0, x + 1 beyond: a jump at the zero x = 0. On [−0.01, 0.3] the centred
    form F(c) + F'(X)(X − c) = 1.145 + [−0.155, 0.155] excludes 0, wrongly (the mean value
    theorem fails across the jump); with the branch guard only the natural enclosure may
    exclude where the condition is undecided, so the zero is never ruled out."""
    from synverify.proof.forms import BranchGuard
    from synverify.proof.krawczyk import enclose_zeros

    x = sp.Symbol("x", real=True)
    F_expr = [sp.Piecewise((x, x <= 0), (x + 1, True))]
    F = IntervalForm(F_expr, [x])
    J = IntervalForm([sp.diff(F_expr[0], x)], [x])
    box = (np.array([-0.01]), np.array([0.3]))
    budget = PavingBudget(max_boxes=2_000, seconds=30)
    everywhere = lambda intervals: "in"
    blind = enclose_zeros(F, J, *box, where=everywhere, budget=budget)
    assert blind.complete and not blind.enclosures  # what the guard is for: 0 ruled out
    guarded = enclose_zeros(F, J, *box, where=everywhere, budget=budget, smooth=BranchGuard(F_expr, [x]))
    assert not guarded.complete or any(a[0] <= 0 <= b[0] for a, b in guarded.enclosures)
    assert any(a[0] <= 0 <= b[0] for a, b in guarded.undecided + guarded.enclosures)


# ---- Piecewise functions of one distance through certified tables (two-obstacles) ----------

@pytest.fixture(scope="module")
def two_obstacles():
    return preset_design("two-obstacles", proofs=False).quadruple("hybrid")


def test_a_split_piecewise_is_the_piecewise(two_obstacles):
    """Σ u·f(g) of every Piecewise of V and of the closed loop equals it at random points (the
    split is an identity: expansion after g → s, the radicand → s²), to rounding."""
    from synverify.model.compiled import vectorize
    from synverify.proof.factored import exact_parameters, split_piecewise

    q = two_obstacles
    values = exact_parameters(q.parameters)
    pieces = set()
    for e in [q.V, *q.closed_loop]:
        pieces |= sp.sympify(e).xreplace(values).atoms(sp.Piecewise)
    rng = np.random.default_rng(3)
    lo, hi = q.search_box
    Z = lo + rng.random((400, 4)) * (hi - lo)
    Z[:200, :2] = [4.0, 0.5] + rng.uniform(-2.6, 2.6, (200, 2))   # near obstacle 1's thresholds
    split = 0
    for pw in pieces:
        found = split_piecewise(pw, q.coordinates)
        if found is None:
            continue
        g, s, parts = found
        total = sum((u * f.xreplace({s: g}) for u, f in parts), sp.Integer(0))
        with np.errstate(all="ignore"):
            a, b = (vectorize([e], q.coordinates, {})(Z)[:, 0] for e in (pw, total))
        ok = np.isfinite(a)
        assert np.allclose(a[ok], b[ok], rtol=1e-9, atol=1e-9)
        split += 1
    assert split >= 6


def test_the_factored_form_encloses_v_and_is_tight_across_a_threshold(two_obstacles):
    """On boxes straddling obstacle 1's weight support (d₁ = 1.5), the factored enclosure of V
    contains V at every sampled point and its lower bound is far above the natural one (which
    evaluates the smoothstep polynomial beyond its interval); in mpmath.iv too."""
    from synverify.proof.factored import factored_V
    from synverify.proof.engine import interval_forms
    from synverify.model.compiled import vectorize

    q = two_obstacles
    rng = np.random.default_rng(5)
    V = vectorize([q.V], q.coordinates, q.parameters)
    for ev in (ARB, MPMATH_IV):
        form, natural = factored_V(q, ev), interval_forms(q, ev).V
        assert form is not None and len(form.tables) == 2
        for lo in ([6.4, 1.0, -7.3, -2.6], [5.0, 2.0, 1.0, 0.0], [1.2, 2.1, -0.5, 0.3]):
            lo = np.array(lo)
            hi = lo + [1.5, 1.5, 1.0, 0.5]
            box = ev.box(lo, hi)
            low, high = ev.lower(form(box)[0]), ev.upper(form(box)[0])
            values = V(lo + rng.random((2000, 4)) * (hi - lo))[:, 0]
            assert low <= values.min() and values.max() <= high
            assert low > ev.lower(natural(box)[0]) + 10


def test_a_box_beyond_the_tables_takes_the_piecewise_enclosure(two_obstacles):
    """g's enclosure leaving the range a table covers (a box beyond the search box) falls back
    to the Piecewise's own enclosure: still an enclosure of V."""
    from synverify.proof.factored import factored_V
    from synverify.model.compiled import vectorize

    q = two_obstacles
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    a, b = hi - 1.0, hi + 3.0
    value = factored_V(q)(ARB.box(a, b))[0]
    V = vectorize([q.V], q.coordinates, q.parameters)
    points = V(a + np.random.default_rng(0).random((500, 4)) * (b - a))[:, 0]
    assert ARB.lower(value) <= points.min() and points.max() <= ARB.upper(value)


def test_two_obstacles_c2_in_the_box_is_proved_by_the_factored_leaves(two_obstacles):
    """C2's paving of the two-obstacles search box is proved within 60,000 boxes (it needs
    49,829; the natural form alone left 130,886 undecided boxes at 200,000), many leaves by the
    factored form (``F``); each of a sample of them holds again in mpmath.iv, and a leaf
    around 𝒜 does not."""
    from synverify.proof.factored import factored_leaf_failure

    q = two_obstacles
    refuted, details = positive_in_box(q, _budget(60_000))
    box = details["box"]
    assert refuted is None and box["status"] == "proved"
    tree = box["tree"]
    leaves = [(a, b) for code, a, b in leaves_of_tree(tree["preorder"], *q.search_box) if code == "F"]
    assert len(leaves) > 1000
    for k in np.random.default_rng(1).choice(len(leaves), 25, replace=False):
        assert factored_leaf_failure(q, *leaves[k]) == ""
    assert "lower bound" in factored_leaf_failure(q, np.full(4, -0.5), np.full(4, 0.5))
    assert len(box["factored"]) == 2    # the record names the tables: one weight per obstacle


def test_critical_forms_enclose_the_closed_loop_and_its_jacobian(two_obstacles):
    """Ψ's system with the factored enclosures intersected in: on boxes straddling obstacle 1's
    weight thresholds G and 𝒟G contain every sampled value, and G is no wider than the natural
    enclosure (narrower somewhere); a box the natural G cannot exclude is excluded."""
    from synverify.proof.recombine import critical_forms
    from synverify.model.compiled import vectorize
    from synverify.proof.engine import interval_forms

    q = two_obstacles
    G, J, _ = critical_forms(q)
    natural = interval_forms(q).critical_system[0]
    F = sp.Matrix(q.closed_loop)
    f = vectorize(list(F), q.coordinates, q.parameters)
    jac = vectorize(list(F.jacobian(sp.Matrix(q.coordinates))), q.coordinates, q.parameters)
    rng = np.random.default_rng(7)
    narrower, excluded = 0, 0
    for _ in range(30):
        lo = np.concatenate([[4.0, 0.5] + rng.uniform(-2.8, 2.4, 2), rng.uniform(-4, 4, 2)])
        hi = lo + [0.4, 0.4, 0.3, 0.3]
        box = ARB.box(lo, hi)
        Z = lo + rng.random((300, 4)) * (hi - lo)
        Z = Z[q.compiled().in_domain(Z)]
        for form, fn in ((G, f), (J, jac)):
            values, enclosures = fn(Z), form(box)
            low = np.array([ARB.lower(v) for v in enclosures])
            high = np.array([ARB.upper(v) for v in enclosures])
            finite = np.isfinite(low) & np.isfinite(high)
            if len(Z):
                assert np.all(low[finite] <= values.min(axis=0)[finite])
                assert np.all(values.max(axis=0)[finite] <= high[finite])
        width = np.array([ARB.upper(v) - ARB.lower(v) for v in G(box)])
        wide = np.array([ARB.upper(v) - ARB.lower(v) for v in natural(box)])
        assert not np.any(width > wide * (1 + 1e-6) + 1e-12)   # a ball's rounding; NaN compares False
        narrower += bool(np.any(width < 0.5 * wide))
    assert narrower >= 10
    # a box on obstacle 1's outer threshold (d₁ ≈ 1.5) where the natural search stalled
    centre, half = np.array([5.3657, 2.5461, 3.4460, -0.0975]), np.array([0.046, 0.046, 0.065, 0.0325])
    box = ARB.box(centre - half, centre + half)
    assert all(v.contains(0) for v in natural(box)[:3]) and not all(v.contains(0) for v in G(box))


def test_split_piecewise_separates_coordinate_factors_and_refuses_mixed_functions():
    """x(g − 1)² + y/g below g = 1, x above: x·f₁(g) + y·f₂(g); log(g·x + 2) mixes g with a
    coordinate inside one function and is not split."""
    from synverify.proof.factored import split_piecewise

    x, y = sp.symbols("x y", real=True)
    g = sp.sqrt(x ** 2 + y ** 2)
    found = split_piecewise(sp.Piecewise((x * (g - 1) ** 2 + y / g, g < 1), (x, True)), (x, y))
    assert found is not None and found[0] == g
    _, s, parts = found
    assert dict(parts) == {x: sp.Piecewise(((s - 1) ** 2, s < 1), (1, True)),
                           y: sp.Piecewise((1 / s, s < 1), (0, True))}
    assert split_piecewise(sp.Piecewise((sp.log(g * x + 2), g < 1), (0, True)), (x, y)) is None


def test_a_controller_with_a_sign_is_verified_not_crashed():
    """κ = −x − sign(x)/10: F's Jacobian holds DiracDelta, which the float code used to fail on
    (NameError: an internal error). V̇ = −x² − |x|/10 − θ² ≤ 0 holds; no check may refute it,
    and the engine, which has no enclosure across the switch, decides nothing it cannot."""
    from synverify.model.quadruple import Quadruple
    from synverify.verify import verify_quadruple

    x, th = sp.symbols("x theta", real=True)
    q = Quadruple(name="sign", x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1),
                  V=x ** 2 / 2 + th ** 2 / 2, kappa=sp.Matrix([-x - sp.sign(x) / 10]),
                  varpi=sp.Matrix([-th]), Theta=((1.0,),), delta=0.1, desired=((0.0, 0.0),),
                  domain=(), parameters={}, search_box=(np.array([-3.0, -3.0]), np.array([3.0, 3.0])))
    results = verify_quadruple(q, BUDGETS["quick"], 0)
    assert not any(r.status.value == "falsified" for r in results.values()), results
    assert results["C3"].status.value in ("proved", "passed", "inconclusive")
