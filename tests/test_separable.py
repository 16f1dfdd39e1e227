"""C1 and C2 of a V in parts of disjoint coordinates (synverify.model.separable, the engine
"V's parts in disjoint coordinates"): the split found, refused where it would not be sound,
proved and re-checked part by part, and broken parts never proved."""

import copy
import functools

import pytest
import sympy as sp

import zoo
from synverify.checks.definition import check_c1, check_c2
from synverify.checks.result import Verdict
from synverify.model.separable import separable_parts
from synverify.recheck import Session, recheck_claim
from synverify.search.budget import budget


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


@pytest.fixture(scope="module")
def parts_proof():
    """planar-valley-2d's C1 and C2 at quick (≈ 2 s)."""
    q = valley_2d()
    return q, check_c1(q, budget("quick"), 0), check_c2(q, budget("quick"), 0)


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
