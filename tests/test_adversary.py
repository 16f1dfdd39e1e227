"""Adversarial designs against the set-valued rules (Ψ, C4, A1): a desired point given rounded,
a periodic seam, coordinates the root finder carries out of the period, and expressions with no
arb enclosure. Each design's answer is worked out by hand in its docstring."""

import numpy as np
import pytest
import sympy as sp

from synverify.checks.context import Context
from synverify.checks.critical import check_a1, check_c4, check_critical_set, holds_desired, unique_zero_box
from synverify.checks.definition import check_c3
from synverify.checks.result import Verdict
from synverify.model.constructions import smooth
from synverify.model.quadruple import Decomposition, Quadruple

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


x1, x2 = sp.symbols("x1 x2", real=True)


def circle_manifold():
    """𝒳 = S¹ given by the equality 1 − ‖x‖² = 0, ẋ = u·Jx (tangent), V = 1 − x₁ + θ²/2,
    κ = −L_gV = −x₂, ϖ = −θ, Θ = {1}, 𝒜 = {(1, 0, 0)}. On S¹ the flow vanishes at x = (±1, 0),
    θ = 0: the point (−1, 0, 0) is undesired with μ = V(·, 0) − V(·, 1) = −½ < δ = 0.1, so C4
    fails, and it is a proved critical point even when Ψ as a whole is not proved."""
    J, X = sp.Matrix([[0, -1], [1, 0]]), sp.Matrix([x1, x2])
    return Quadruple(name="S1-manifold", x=(x1, x2), theta=(th,), f=sp.zeros(2, 1), g=J * X,
                     V=1 - x1 + th ** 2 / 2, kappa=sp.Matrix([-x2]), varpi=sp.Matrix([-th]),
                     Theta=((1.0,),), delta=0.1, desired=((1.0, 0.0, 0.0),), domain=(),
                     manifold=(1 - x1 ** 2 - x2 ** 2,), parameters={},
                     search_box=(-np.full(3, 2.0), np.full(3, 2.0)))


def test_a_proved_critical_point_on_a_manifold_falsifies_C4(search_only):
    """Before: a box on a manifold is never "in" 𝒳 for the region test (e = 0 is only met, not
    contained), so no witness on a manifold was accepted and C4 stayed inconclusive."""
    results = run(circle_manifold(), search_only)
    assert results["Ψ"].status == Verdict.INCONCLUSIVE
    assert results["C4"].status == Verdict.FALSIFIED, results["C4"].message
    assert results["C4"].witness["x1"] == pytest.approx(-1.0, abs=1e-9)


def test_a_zero_one_ulp_from_A_is_not_desired(quick):
    """V = (x − 3/10)² + θ²/2 (3/10 exact), 𝒜 = {(0.1 + 0.2, 0)} = {(0.30000000000000004, 0)}.
    Ψ = {(3/10, 0)}, which is not in 𝒜 as written: Ψ ∖ 𝒜 = {(3/10, 0)} with μ = −½ < δ, so
    C4 fails as written (C2 too: V(𝒜) > 0), and is at best undecided if 𝒜 is read as rounded;
    it is not proved."""
    q = gradient_design("one-ulp", (x - sp.Rational(3, 10)) ** 2 + th ** 2 / 2, ((0.1 + 0.2, 0.0),))
    assert run(q, quick)["C4"].status != Verdict.PROVED


def shifted_base():
    """A base with κ ≡ ς + Υσ: V = W(x) + ½(θ − x)², W′ = x(x − 1)(x − 2), ς = −W′, Υ = 1,
    σ = θ − x, ϖ = x − θ, Θ = {1, 3}, 𝒜 = {(0, 0)}. Ψ = {θ = x, W′(x) = 0} = {(0, 0), (1, 1),
    (2, 2)}. At (1, 1): ½(σ − σ(·, θ̄))² = ½(θ̄ − 1)² ∈ {0, 2}; at (2, 2): ½ for both θ̄. So
    c_κ = 2 exactly (the jump to θ̄ = θ = 1 is 0, a ball holding 0)."""
    W = sp.integrate(x * (x - 1) * (x - 2), x)
    return gradient_design("shifted", W + (th - x) ** 2 / 2, ((0.0, 0.0),), Theta=((1.0,), (3.0,)),
                           delta=0.3, decomposition=Decomposition(varsigma=sp.Matrix([-sp.diff(W, x)]),
                                                                 Upsilon=sp.Matrix([[1]]),
                                                                 sigma=sp.Matrix([th - x])))


@pytest.mark.parametrize("gamma_s, verdict", [(0.01, Verdict.PROVED), (1.0, Verdict.FALSIFIED)])
def test_a1_is_decided_where_a_sigma_jump_is_zero(gamma_s, verdict, quick):
    """The construction affords c_κ ≤ (δ − δ_s)/γ_s = 0.25/γ_s: 25 > 2 (A1 holds) for γ_s = 0.01,
    0.25 < 2 (A1 fails) for γ_s = 1. Before: arb's (a − b)**2 is NaN on the ball of the zero
    jump at (1, 1), so c_κ was NaN and A1 was never proved (γ_s = 0.01 inconclusive)."""
    a1 = check_a1(smooth(shifted_base(), gamma_s, 1.0, 0.05), quick, 0)
    assert a1.status == verdict, a1.message
    assert a1.details["c_kappa_enclosure"].contains(2) and a1.details["c_kappa_enclosure"].rad() < 1e-9


def test_far_points_with_a_small_relative_residual_do_not_block_a_proved_psi(quick):
    """V = eˣ − x − 1 + θ²/2: ∇V = (eˣ − 1, θ) vanishes only at 𝒜 = {(0, 0)}, and F → (1, −θ) as
    x → −∞, so the root finder's far points (x ≈ −10¹², ‖F‖ = 1, small only relative to ‖z‖)
    are no zeros; the engine and the exterior prove there are none: Ψ = 𝒜 is proved and C4
    holds vacuously. Before: those points made Ψ "disagree" with the engine (inconclusive)."""
    q = gradient_design("exp-valley", sp.exp(x) - x - 1 + th ** 2 / 2, ((0.0, 0.0),))
    results = run(q, quick)
    assert results["Ψ"].status == Verdict.PROVED, results["Ψ"].message
    assert [p["desired"] for p in results["Ψ"].details["critical_points"]] == [True]
    assert results["C4"].status == Verdict.PROVED


def test_a_zero_just_outside_X_does_not_falsify_C4(quick):
    """𝒳 = {2 − x² ≥ 0} = [−√2, √2], F = (x(x − c)(x + 3), −θ) with c = √2 + 10⁻¹⁷: the zeros
    (c, 0) and (−3, 0) lie outside 𝒳, so Ψ_V ∖ 𝒜 = ∅ (𝒜 = {(0, 0)}) and C4 holds. The unique-
    zero box of c straddles ∂𝒳 (it is 10⁻¹⁷ outside): μ ≤ δ enclosed on it is no witness.
    Before: the proved Ψ's gap, taken over that box too, 'falsified' C4."""
    c = sp.sqrt(2) + sp.Rational(1, 10 ** 17)
    W = sp.integrate(-x * (x - c) * (x + 3), x)
    q = gradient_design("outside-X", W + th ** 2 / 2, ((0.0, 0.0),), domain=(2 - x ** 2,))
    assert run(q, quick)["C4"].status != Verdict.FALSIFIED


def test_a_point_of_A_given_in_another_period_is_found(quick):
    """x an angle, V = 1 − cos(x − π/3) + θ²/2, 𝒜 written at x = π/3 + 4π (the same point of the
    circle): Ψ = {(π/3, 0), (−2π/3, 0)} mod 2π, the first one 𝒜's. Before: only ±2π shifts were
    tried, so (π/3, 0) was 'proved' undesired and Ψ proved with 0 desired points."""
    q = gradient_design("other-period", 1 - sp.cos(x - sp.pi / 3) + th ** 2 / 2,
                        ((np.pi / 3 + 4 * np.pi, 0.0),), half=3.0, periodic=(x,))
    psi = run(q, quick)["Ψ"]
    at_A = [p for p in psi.details["critical_points"] if abs(p["point"]["x"] - np.pi / 3) < 1e-9]
    assert len(at_A) == 1 and (at_A[0]["desired"] or at_A[0].get("desired_undecided")), psi.message
