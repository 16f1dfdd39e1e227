"""Designs in parts of disjoint coordinates (synverify.model.separable): C1 and C2 of a V in
parts (the engine "V's parts in disjoint coordinates") and Ψ of a closed loop in independent
parts (Krawczyk part by part, ZeroSearch.product): the splits found, refused where they would
not be sound, proved and re-checked part by part, and broken parts never proved."""

import copy
import functools
import json

import numpy as np

import pytest
import sympy as sp

import zoo
from synverify.checks.definition import check_c1, check_c2
from synverify.checks.result import Verdict
from synverify.certificate import Certificate, load_certificate
from synverify.model.separable import flow_parts, separable_parts
from synverify.proof.factored import not_closed
from synverify.registry import preset_design
from synverify.proof.krawczyk import ZeroSearch
from synverify.recheck import Session, recheck_certificate, recheck_claim
from synverify.registry import load_design
from synverify.search.budget import budget
from synverify.verify import certify, verify_quadruple


@functools.cache
def valley_2d():
    return zoo.ZOO["planar-valley-2d"]().quadruple


def symbols(q):
    return {str(c): c for c in q.coordinates}


def test_the_planar_valley_with_two_thetas_splits_into_its_two_valleys():
    q = valley_2d()
    parts = separable_parts(q)
    assert [p.label for p in parts] == ["x1, theta1", "x2, theta2"]
    assert [p.indices for p in parts] == [(0, 2), (1, 3)]
    assert sp.simplify(q.V - sum(p.quadruple.V for p in parts)) == 0
    z = symbols(q)
    assert parts[0].quadruple.V.free_symbols == {z["x1"], z["theta1"]}
    assert all(p.quadruple.desired == ((0.0, 0.0),) for p in parts)
    assert [list(p.quadruple.search_box[0]) for p in parts] == [[-8.0, -8.0], [-8.0, -8.0]]


def test_a_constant_is_moved_so_that_every_part_vanishes_on_its_desired_points():
    """The torus's V = 1 − cos(x₁ − θ₁) + 1 − cos(x₂ − θ₂) + … is written 2 − cos … − cos …:
    each part is shifted by its value at its 𝒜ᵢ, and the sum stays V exactly."""
    q = zoo.ZOO["torus"]().quadruple
    parts = separable_parts(q)
    assert [p.label for p in parts] == ["x1, theta1", "x2, theta2"]
    for part in parts:
        at = part.quadruple.V.xreplace(dict(zip(part.quadruple.coordinates, [0, 0])))
        assert sp.simplify(at) == 0, part.quadruple.V
    assert sp.simplify(q.V - sum(p.quadruple.V for p in parts)) == 0


def test_a_switching_free_group_joins_a_part_with_a_switching_coordinate():
    """V = W(x₁ − θ) + x₂²/2: the x₂ group has no θ, so it joins (x₁, θ): no split."""
    x1, x2, theta = sp.symbols("x1 x2 theta", real=True)
    q = zoo._quadruple("joined", (x1, x2), (theta,), (x1 - theta) ** 2 + x2 ** 2 / 2 + theta ** 2,
                       Theta=((1.0,),), delta=0.1, box=4)
    assert separable_parts(q) is None


def test_no_split_where_the_product_argument_would_not_hold():
    q = valley_2d()
    x1, x2, t1, t2 = q.coordinates
    # 𝒜 of two points whose projections' product has four: V > 0 off 𝒜 is not V_i > 0 off 𝒜ᵢ
    assert separable_parts(q.with_changes(desired=((0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 0.0, 0.0)))) is None
    # a constraint of 𝒳 over both parts' coordinates: 𝒳 is no product
    assert separable_parts(q.with_changes(domain=(100 - x1 * x2,))) is None
    # a term coupling the parts
    assert separable_parts(q.with_changes(V=q.V + (x1 - x2) ** 2 / 100)) is None
    assert separable_parts(zoo.ZOO["quartic"]().quadruple) is None
    assert separable_parts(zoo.ZOO["sphere"]().quadruple) is None  # a manifold


def test_a_constraint_of_one_part_goes_with_that_part():
    q = valley_2d()
    x1 = q.coordinates[0]
    parts = separable_parts(q.with_changes(domain=(x1 + 9,)))
    assert [p.quadruple.domain for p in parts] == [(x1 + 9,), ()]


VALLEYS = """import sys
sys.path.insert(0, {tests!r})
import zoo


def build(parameters):
    return zoo.ZOO["planar-valley-2d"]().quadruple
"""


@pytest.fixture(scope="module")
def valley_certificate(tmp_path_factory):
    """planar-valley-2d verified at quick as a user's design file would be (≈ 4 s), and the
    path of its certificate."""
    folder = tmp_path_factory.mktemp("valleys")
    (folder / "valleys.py").write_text(VALLEYS.format(tests=str(zoo.__file__.rsplit("/", 1)[0])), encoding="utf-8")
    (folder / "valleys.toml").write_text('[design]\nmodule = "valleys.py:build"\n', encoding="utf-8")
    cert = certify(load_design(folder / "valleys.toml"), budget=budget("quick"), simulate=False)
    path = folder / "valleys.json"
    path.write_text(json.dumps(cert.to_json()), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def parts_proof(valley_certificate):
    """planar-valley-2d's C1 and C2 at quick, as the certificate records them."""
    results = Certificate.from_json(load_certificate(valley_certificate)).results["hybrid"]
    return valley_2d(), results["C1"], results["C2"]


@pytest.mark.parametrize("condition", ["C1", "C2"])
def test_the_planar_valley_with_two_thetas_is_proved_part_by_part_and_rechecks(condition, parts_proof):
    q, c1, c2 = parts_proof
    result = {"C1": c1, "C2": c2}[condition]
    assert result.status == Verdict.PROVED and result.argument_kind == "separable", result.message
    parts = result.details["separable"]["parts"]
    assert [p["coordinates"] for p in parts] == [["x1", "theta1"], ["x2", "theta2"]]
    needed = {"C1": {"C1", "C2"}, "C2": {"C2"}}[condition]
    assert all(set(p["conditions"]) == needed for p in parts)
    assert all(p["conditions"][c]["status"] == "proved" for p in parts for c in needed)
    claim = recheck_claim(Session(), q, "planar-valley-2d", condition, result)
    assert claim.ok, [step for step in claim.steps if not step.ok]
    assert any("V ≡ Σ Vᵢ" in step.text for step in claim.steps)


def _edited(result, edit):
    details = copy.deepcopy(result.details)
    edit(details["separable"]["parts"])
    return type(result)(**{**result.__dict__, "details": details})


@pytest.mark.parametrize("edit", [
    lambda parts: parts.reverse(),                                      # the parts swapped
    lambda parts: parts.pop(),                                          # a part dropped
    lambda parts: parts[1]["conditions"]["C2"].update(status="inconclusive"),
    lambda parts: parts[1]["conditions"]["C2"].update(argument_kind="separable"),
], ids=["swapped", "dropped", "part-not-proved", "nested"])
def test_an_edited_part_record_fails_the_recheck(edit, parts_proof):
    q, _, c2 = parts_proof
    claim = recheck_claim(Session(), q, "planar-valley-2d", "C2", _edited(c2, edit))
    assert not claim.ok


def test_the_recheck_fails_when_the_rebuilt_V_no_longer_splits(parts_proof):
    q, _, c2 = parts_proof
    x1, x2 = q.coordinates[:2]
    coupled = q.with_changes(V=q.V + (x1 - x2) ** 2 / 100)
    assert not recheck_claim(Session(), coupled, "planar-valley-2d", "C2", c2).ok


@pytest.mark.parametrize("broken", ["negative-well", "flat-valley"])
def test_a_broken_part_is_not_proved(broken):
    """One part not positive definite: V₂ − x₂²/10 < 0 at the second well (x₂ = 3/2:
    W₂ = 9/64 < 9/40), or V₂ without θ₂²/80 (zero along x₂ = θ₂). C2 is never proved, and
    never by the parts."""
    q = valley_2d()
    x1, x2, t1, t2 = q.coordinates
    V = q.V - x2 ** 2 / 10 if broken == "negative-well" else q.V - t2 ** 2 / 80
    result = check_c2(q.with_changes(V=V), budget("quick"), 0)
    assert result.status in (Verdict.FALSIFIED, Verdict.INCONCLUSIVE), result.message
    assert result.argument_kind != "separable"
    if broken == "negative-well":
        assert result.status == Verdict.FALSIFIED


def test_no_split_where_a_part_is_undefined_at_its_desired_point():
    q = valley_2d()
    x2 = q.coordinates[1]
    assert separable_parts(q.with_changes(V=q.V + 1 / x2 ** 2)) is None


def _W(s):
    return s ** 2 + sp.sin(s) ** 2


@pytest.mark.parametrize("broken", ["jump", "open"])
def test_C1_is_not_proved_where_a_sublevel_set_is_not_closed(broken):
    """Found by a review. V = W(x₁ − θ₁) + θ₁² + W(x₂ − θ₂) + θ₂² (+ 5 where x₂ ≥ 1): {V ≤ 2}
    holds (0, s, 0, 0) for s ∈ [0, 1) but not s = 1 — not closed, so C1 is false; the same V
    on 𝒳 = {1/(1 − x₂) ≥ 0} = {x₂ < 1}, an open 𝒳. Each part's exterior shows growth, and
    growth is only boundedness: no C1 engine may run, and recheck refuses such a claim."""
    x1, x2, t1, t2 = sp.symbols("x1 x2 theta1 theta2", real=True)
    smooth = _W(x1 - t1) + t1 ** 2 + _W(x2 - t2) + t2 ** 2
    if broken == "jump":
        V, domain = smooth + sp.Piecewise((5, x2 >= 1), (0, True)), ()
    else:
        V, domain = smooth, (1 / (1 - x2),)
    q = zoo._quadruple(broken, (x1, x2), (t1, t2), V, Theta=((1.0, 1.0),), delta=0.1, box=4, domain=domain)
    reason = not_closed(q)
    assert reason is not None and ("jump" in reason if broken == "jump" else "not shown closed" in reason)
    result = check_c1(q, budget("quick"), 0)
    assert result.status == Verdict.INCONCLUSIVE and reason in result.message, result.message
    closed = zoo._quadruple("closed", (x1, x2), (t1, t2), smooth, Theta=((1.0, 1.0),), delta=0.1, box=4)
    c1 = check_c1(closed, budget("quick"), 0)
    assert c1.status == Verdict.PROVED and c1.argument_kind == "separable"   # the same V on ℝ⁴ ...
    assert recheck_claim(Session(), closed, "closed", "C1", c1).ok
    assert not recheck_claim(Session(), q, broken, "C1", c1).ok              # ... not on the broken design


def test_the_presets_and_the_zoo_have_closed_sublevel_sets_by_structure():
    """The disk workspace's barrier φ(h) is continuous at h = r_s once its branches are written
    in the condition's argument; the presets' constraints √(…) − r − ε are continuous on ℝ²."""
    for make in zoo.ZOO.values():
        assert not_closed(make().quadruple) is None
    for name in ("paper", "circle", "two-obstacles", "torus-6d"):
        design = preset_design(name)
        for controller in design.controllers:
            assert not_closed(design.quadruple(controller)) is None, (name, controller)


# -- Ψ of a closed loop in independent parts -----------------------------------------------------

def test_the_closed_loop_of_two_bumps_splits_into_its_two_bumps():
    q = zoo.ZOO["bumps-6d"]().quadruple
    parts = flow_parts(q)
    assert [p.label for p in parts] == ["x1, x2, theta1", "x3, x4, theta2"]
    assert [p.indices for p in parts] == [(0, 1, 4), (2, 3, 5)]
    F = list(q.closed_loop)
    for part in parts:
        rows = list(part.quadruple.closed_loop)
        assert rows == [F[i] for i in part.indices]
        assert set().union(*(r.free_symbols for r in rows)) <= set(part.quadruple.coordinates)


def test_no_flow_split_where_a_row_couples_the_parts_or_a_part_has_no_theta():
    q = zoo.ZOO["bumps-6d"]().quadruple
    x3 = q.coordinates[2]
    coupled = q.with_changes(varpi=q.varpi + sp.Matrix([x3 / 100, 0]))
    assert flow_parts(coupled) is None
    # (x₂, x₃) rotate among themselves but have no θ: they join (x₁, θ), so no split
    assert flow_parts(zoo.ZOO["rotating-drift"]().quadruple) is None
    assert flow_parts(zoo.ZOO["sphere"]().quadruple) is None   # a manifold


def test_the_product_of_zero_searches_combines_boxes_and_shares():
    """Part 1 over (z₀, z₂) ∈ [0, 1]²: two zeros; part 2 over z₁ ∈ [0, 4]: one zero and an
    undecided quarter. The product: 2 × 1 enclosures placed by the parts' coordinates, one
    undecided cylinder, and the undecided share 1 − (1 − 0)(1 − 1/4)."""
    one = ZeroSearch(enclosures=[(np.array([0.1, 0.2]), np.array([0.11, 0.21])),
                                 (np.array([0.5, 0.6]), np.array([0.51, 0.61]))],
                     boxes=7, root=(np.zeros(2), np.ones(2)))
    two = ZeroSearch(enclosures=[(np.array([2.0]), np.array([2.01]))], boxes=5,
                     undecided=[(np.array([3.0]), np.array([4.0]))], root=(np.zeros(1), np.array([4.0])))
    joined = ZeroSearch.product([one, two], [(0, 2), (1,)], [["a", "c"], ["b"]])
    assert [(list(a), list(b)) for a, b in joined.enclosures] == [
        ([0.1, 2.0, 0.2], [0.11, 2.01, 0.21]), ([0.5, 2.0, 0.6], [0.51, 2.01, 0.61])]
    assert [(list(a), list(b)) for a, b in joined.undecided] == [([0.0, 3.0, 0.0], [1.0, 4.0, 1.0])]
    assert joined.boxes == 12 and not joined.complete
    summary = joined.summary()
    assert summary["undecided_fraction"] == pytest.approx(0.25, abs=1e-15)
    assert [p["coordinates"] for p in summary["parts"]] == [["a", "c"], ["b"]]


def test_a_closed_loop_in_two_independent_parts_is_proved_at_quick_and_rechecks(valley_certificate):
    """planar-valley-2d: Ψ's 3 × 3 critical points from the two parts' 3 each, every condition
    proved at quick, and the certificate re-checks part by part. (bumps-6d, six coordinates,
    is proved the same way at quick in ≈ 12 s: benchmarks/bench_zoo.py, docs/zoo.md.)"""
    data = load_certificate(valley_certificate)
    hybrid = data["quadruples"]["hybrid"]
    assert {c: e["status"] for c, e in hybrid["conditions"].items()} == dict.fromkeys(
        ("C3", "C1", "C2", "C4", "T"), "proved")
    psi = hybrid["critical_set"]
    assert psi["status"] == "proved"
    assert psi["argument_kind"] == "krawczyk" and "2 independent parts" in psi["message"]
    assert [p["coordinates"] for p in psi["interval_engine"]["parts"]] == [["x1", "theta1"], ["x2", "theta2"]]
    assert psi["interval_engine"]["zeros_enclosed"] == 9    # 3 × 3, every pair of the valleys' zeros
    assert [p["zeros_enclosed"] for p in psi["interval_engine"]["parts"]] == [3, 3]
    result = recheck_certificate(data, str(valley_certificate))
    assert result.exit_code == 0, [c.failure() for c in result.claims if not c.ok]
    texts = [s.text for c in result.claims if c.condition == "Ψ" for s in c.steps]
    assert any("F in 2 independent parts" in t for t in texts)
    assert any("on each of the 2 parts, encloses 9 zero(s)" in t for t in texts)


def test_a_zero_listed_twice_fails_the_recheck(valley_certificate):
    """Found by a review: a copy of an undesired point 1e-12 away, added to Ψ's list and to C4's,
    lies in the same unique-zero enclosure; recheck matched enclosures and points only one way,
    and accepted 9 undesired points for F's 8."""
    data = copy.deepcopy(load_certificate(valley_certificate))
    hybrid = data["quadruples"]["hybrid"]
    point = copy.deepcopy(next(p for p in hybrid["critical_set"]["critical_points"] if not p["desired"]))
    point["point"]["x1"] += 1e-12
    hybrid["critical_set"]["critical_points"].append(point)
    hybrid["conditions"]["C4"]["critical_points"].append(dict(point["point"]))
    result = recheck_certificate(data, str(valley_certificate))
    assert result.exit_code == 1
    psi = next(c for c in result.claims if c.condition == "Ψ")
    assert not psi.ok and "1 enclosure(s) holding several stored points" in psi.failure()


def test_a_part_of_switching_coordinates_alone_is_a_part():
    """F = (−x₁ + θ₁/2, −θ₁ + x₁/2, θ₂ − θ₂³): the part (θ₂) has no x (its quadruple has n = 0;
    it crashed when built). Ψ = {x₁ = θ₁ = 0} × {θ₂ ∈ {0, ±1}}, the two undesired points at
    μ = 1 (V = x₁² + θ₁² + θ₂², Θ = {0})."""
    x1, t1, t2 = sp.symbols("x1 theta1 theta2", real=True)
    q = zoo._quadruple("theta-part", (x1,), (t1, t2), x1 ** 2 + t1 ** 2 + t2 ** 2, Theta=((0.0, 0.0),),
                       delta=0.1, box=2)
    q = q.with_changes(f=sp.Matrix([-x1 + t1 / 2]), g=sp.zeros(1, 1), kappa=sp.zeros(1, 1),
                       varpi=sp.Matrix([-t1 + x1 / 2, t2 - t2 ** 3]))
    parts = flow_parts(q)
    assert [p.label for p in parts] == ["x1, theta1", "theta2"] and parts[1].quadruple.n == 0
    results = verify_quadruple(q, budget("quick"), 0)
    assert results["Ψ"].status == Verdict.PROVED, results["Ψ"].message
    points = sorted(round(p["point"]["theta2"], 9) for p in results["Ψ"].details["critical_points"])
    assert points == [-1.0, 0.0, 1.0]
    assert results["C4"].status == Verdict.PROVED
    assert results["C4"].details["gap"] == pytest.approx(1.0, abs=1e-12)


def test_each_part_is_rechecked_in_the_arithmetic_its_own_search_did_not_use(valley_certificate):
    """A part whose search ran in arb (no crival form) is re-run in mpmath.iv, the others in arb:
    one arithmetic for all would re-run that part in the arithmetic that proved it."""
    data = copy.deepcopy(load_certificate(valley_certificate))
    data["quadruples"]["hybrid"]["critical_set"]["interval_engine"]["parts"][1]["arithmetic"] = "arb"
    result = recheck_certificate(data, str(valley_certificate))
    steps = [s for c in result.claims if c.condition == "Ψ" for s in c.steps if s.text.startswith("completeness")]
    assert len(steps) == 1 and steps[0].evaluator == "arb and mpmath.iv" and steps[0].ok, steps
