"""Adversarial designs against the set-valued rules (Ψ, C4, A1): a desired point given rounded,
a periodic seam, coordinates the root finder carries out of the period, and expressions with no
arb enclosure. Each design's answer is worked out by hand in its docstring."""

import numpy as np
import pytest
import sympy as sp

from synverify.checks.context import Context
from synverify.checks.critical import check_c4, check_critical_set, holds_desired, unique_zero_box
from synverify.checks.definition import check_c3
from synverify.checks.result import Verdict
from synverify.model.quadruple import Quadruple

x, th = sp.symbols("x theta", real=True)


def gradient_design(name, V, desired, half=4.0, Theta=((1.0,),), delta=0.1, **fields):
    """ẋ = u, κ = −∂ₓV, ϖ = −∂_θV on (x, θ) ∈ ℝ × ℝ, the search box [−half, half]²."""
    return Quadruple(name=name, x=(x,), theta=(th,), f=sp.zeros(1, 1), g=sp.eye(1), V=V,
                     kappa=sp.Matrix([-sp.diff(V, x)]), varpi=sp.Matrix([-sp.diff(V, th)]),
                     Theta=Theta, delta=delta, desired=desired, parameters={},
                     search_box=(-np.full(2, half), np.full(2, half)), **{"domain": (), **fields})


def run(q, quick):
    context = Context()
    return {r.condition: r for r in (check(q, quick, 0, context)
                                     for check in (check_c3, check_critical_set, check_c4))}


def seam():
    """x an angle, V = 1 + cos(x − θ) + θ²/10, Θ = {±π/2}, δ = 0.3, 𝒜 = {(π, 0)} — written
    (np.pi, 0), the float nearest π. ∇V = 0 iff sin(x − θ) = 0 and θ = 0: Ψ = {(π, 0), (0, 0)}
    (mod 2π). At (0, 0), V = 2 and min over Θ of V(0, ·) = 1 + π²/40, so μ = 1 − π²/40 ≈ 0.753
    > δ: C4 holds. The zero at π is 1.2·10⁻¹⁶ from the float of 𝒜 (F ≠ 0 there in arb): it is
    the desired point as written, not an undesired one with μ = V(π, 0) − V(π, ±π/2) < 0."""
    return gradient_design("seam", 1 + sp.cos(x - th) + th ** 2 / 10, ((np.pi, 0.0),),
                           Theta=((-np.pi / 2,), (np.pi / 2,)), delta=0.3, periodic=(x,))


def test_a_desired_point_given_rounded_never_falsifies_C4(quick):
    """Before: the zero at π (and its copies at 3π, −17π … from the root finder) was called
    undesired because F(fl π) ≠ 0, and C4 was falsified with μ ≈ −1.25 on a correct design."""
    results = run(seam(), quick)
    assert results["C4"].status != Verdict.FALSIFIED, results["C4"].message
    assert results["Ψ"].status == Verdict.INCONCLUSIVE
    box = unique_zero_box(seam(), np.array([np.pi, 0.0]))
    assert box is not None and holds_desired(seam(), *box) is None


def test_periodic_points_are_reported_in_one_period(quick):
    """The root finder's steps leave [−π, π] (points at 2π, 3π, −17π before): each point of Ψ
    is reported, classified and proved in one period."""
    points = run(seam(), quick)["Ψ"].details["critical_points"]
    assert points and all(abs(p["point"]["x"]) <= np.pi + 1e-12 for p in points)


def no_arb(where):
    """V = x²(x − 2)² + θ²/2 (+ a term with acos when ``where`` is "V"), 𝒳 = {asin(x/10) + ½ ≥ 0}
    when ``where`` is "domain". Θ = {1}, so μ = V(·, 0) − V(·, 1) = −½ < δ at the undesired
    critical point near x = 1: C4 fails, but acos/asin have no arb enclosure, so μ on a box
    (or the box's place in 𝒳) cannot be proved: C4 is inconclusive, not a crash."""
    V = x ** 2 * (x - 2) ** 2 + th ** 2 / 2
    if where == "V":
        V += (sp.acos(x / 100) - sp.pi / 2 + x / 100) / 100
        return gradient_design("acos-V", V, ((0.0, 0.0),))
    return gradient_design("asin-domain", V, ((0.0, 0.0),), domain=(sp.asin(x / 10) + sp.Rational(1, 2),))


@pytest.mark.parametrize("where", ["V", "domain"])
def test_no_arb_enclosure_is_no_crash(where, quick):
    results = run(no_arb(where), quick)
    assert results["C4"].status == Verdict.INCONCLUSIVE, results["C4"].message
    assert "no proved witness" in results["C4"].message
