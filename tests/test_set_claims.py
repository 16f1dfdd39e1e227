"""Set-valued claims (issue 22, item 2): Ψ by search is a lower bound, never *passed*; a zero is
desired only when its unique-zero box is proved to hold a point of 𝒜; C4 is decided only on a
proved Ψ or falsified by a proved critical point (a small ‖F‖ is not a zero); C1's growth bound
fitted on samples is not a verdict. Each design's answer is worked out by hand in its docstring."""

import numpy as np
import pytest
import sympy as sp

from synverify.checks.context import Context
from synverify.checks.critical import check_c4, check_critical_set, holds_desired, unique_zero_box
from synverify.checks.definition import check_c1, check_c3
from synverify.checks.result import Verdict
from synverify.model.quadruple import Quadruple
from synverify.proof.engine import MAX_DIMENSION

x, th = sp.symbols("x theta", real=True)
x1, x2 = sp.symbols("x1 x2", real=True)


def gradient_design(name, xs, V, half, delta=0.1):
    """ẋ = u, κ = −∇ₓV, ϖ = −∂_θV, Θ = {1}, 𝒜 = {0}, the search box [−half, half]^(n+1)."""
    d = len(xs) + 1
    return Quadruple(name=name, x=tuple(xs), theta=(th,), f=sp.zeros(len(xs), 1), g=sp.eye(len(xs)),
                     V=V, kappa=sp.Matrix([-sp.diff(V, s) for s in xs]),
                     varpi=sp.Matrix([-sp.diff(V, th)]), Theta=((1.0,),), delta=delta,
                     desired=((0.0,) * d,), domain=(), parameters={},
                     search_box=(-np.full(d, float(half)), np.full(d, float(half))))


def near_A(a, b, scale, half):
    """V = W(x) + θ²/2 with W′ = scale·x(x − a)(x − b): W > 0 off 0 (W(a), W(b) > 0 for
    b = 1.5a), so C1–C3 hold; Ψ = {(0, 0)} ∪ {(a, 0), (b, 0)}, the last two undesired with
    μ = V(·, 0) − V(·, 1) = −½ < δ: C4 fails, however close a and b are to 𝒜."""
    Wp = scale * x * (x - a) * (x - b)
    return gradient_design("near-A", (x,), sp.integrate(Wp, x) + th ** 2 / 2, half)


def run(q, quick, *checks):
    context = Context()
    return {r.condition: r for r in (check(q, quick, 0, context) for check in checks)}


@pytest.mark.parametrize("a, scale, half", [(sp.Rational(2, 10 ** 6), sp.Integer(10) ** 12, 1),
                                            (sp.Rational(2, 100), 1, 5e4)],
                         ids=["2e-6-in-box-1", "0.02-in-box-5e4"])
def test_undesired_points_near_A_are_undesired_and_falsify_C4(a, scale, half, quick):
    q = near_A(a, 3 * a / 2, scale, half)
    results = run(q, quick, check_c3, check_critical_set, check_c4)
    psi, c4 = results["Ψ"], results["C4"]
    points = psi.details["critical_points"]
    assert sum(p["desired"] for p in points) == 1
    undesired = sorted(p["point"]["x"] for p in points if not p["desired"])
    assert undesired == pytest.approx([float(a), 1.5 * float(a)], rel=1e-6)
    assert psi.status in (Verdict.PROVED, Verdict.INCONCLUSIVE)
    assert c4.status == Verdict.FALSIFIED, c4.message
    assert c4.details["mu_enclosure"].upper() < -0.49


def test_a_box_is_desired_only_if_it_holds_a_point_of_A(quick):
    q = near_A(sp.Rational(2, 10 ** 6), sp.Rational(3, 10 ** 6), sp.Integer(10) ** 12, 1)
    assert holds_desired(q, np.array([-1e-9, -1e-9]), np.array([1e-9, 1e-9])) is True
    assert holds_desired(q, np.array([1e-12, -1e-9]), np.array([1e-9, 1e-9])) is False  # 0 ∉ [1e-12, …]
    box = unique_zero_box(q, np.array([2.0000001e-6, 0.0]))
    assert box is not None and box[0][0] <= 2e-6 <= box[1][0] and holds_desired(q, *box) is False


def seven_coordinates():
    """x ∈ ℝ⁶, V = W(x₁) + ½(x₂² + … + x₆²) + θ²/2, W′(s) = s(s − 1)(s − 2): Ψ ∖ 𝒜 =
    {(1, 0, …, 0), (2, 0, …, 0)} with μ = −½: C4 fails. Beyond the engine's paving limit
    (seven coordinates, MAX_DIMENSION six), so only the search and single enclosures apply."""
    xs = sp.symbols("x1:7", real=True)
    W = sp.integrate(xs[0] * (xs[0] - 1) * (xs[0] - 2), xs[0])
    return gradient_design("seven", xs, W + sum(s ** 2 for s in xs[1:]) / 2 + th ** 2 / 2, 3)


def test_beyond_the_engine_psi_is_a_lower_bound_and_C4_falsified_at_proved_points(quick):
    q = seven_coordinates()
    assert len(q.coordinates) > MAX_DIMENSION
    results = run(q, quick, check_c3, check_critical_set, check_c4)
    assert results["Ψ"].status == Verdict.INCONCLUSIVE
    assert "lower bound" in results["Ψ"].message
    assert results["C4"].status == Verdict.FALSIFIED
    assert results["C4"].witness["x1"] == pytest.approx(1.0, abs=1e-9) or \
        results["C4"].witness["x1"] == pytest.approx(2.0, abs=1e-9)


def test_an_empty_search_never_makes_psi_or_C4_pass(quick, search_only):
    """A design with no undesired critical point (V = x² + θ²/2): with the engine Ψ and C4 are
    proved; with the search alone both are inconclusive, never passed."""
    q = gradient_design("bowl", (x,), x ** 2 + th ** 2 / 2, 2)
    engine = run(q, quick, check_c3, check_critical_set, check_c4)
    assert engine["Ψ"].status == Verdict.PROVED and engine["C4"].status == Verdict.PROVED
    search = run(q, search_only, check_c3, check_critical_set, check_c4)
    assert search["Ψ"].status == Verdict.INCONCLUSIVE and "lower bound" in search["Ψ"].message
    assert search["C4"].status == Verdict.INCONCLUSIVE and "lower bound" in search["C4"].message


def valley():
    """V = (x₂ − x₁²)² + 1 − 1/(1 + atan²x₁) + θ²/2 stays below 1.5 + θ²/2 along x₂ = x₁² to
    infinity: {V ≤ 1.5} is unbounded (C1 fails). ∇V = 0 only at the origin, so every point the
    search finds far out, where ‖F‖ is merely small, is no equilibrium."""
    return gradient_design("valley", (x1, x2), (x2 - x1 ** 2) ** 2 + 1 - 1 / (1 + sp.atan(x1) ** 2)
                           + th ** 2 / 2, 3)


@pytest.mark.parametrize("budget_name", ["quick", "search_only"])
def test_a_growth_bound_fitted_on_samples_is_no_C1_verdict(budget_name, request):
    """V = (x₂ − x₁²)² + atan²x₁ + θ²/2 < π²/4 + θ²/2 along the valley x₂ = x₁²: {V ≤ 3} is
    unbounded, yet the samples (which never follow the valley) admit a quadratic growth fit."""
    q = gradient_design("atan-valley", (x1, x2), (x2 - x1 ** 2) ** 2 + sp.atan(x1) ** 2 + th ** 2 / 2, 3)
    c1 = check_c1(q, request.getfixturevalue(budget_name), 0)
    assert c1.status == Verdict.INCONCLUSIVE, c1.message
    assert "fitted by search" in c1.message or "no quadratic lower bound" in c1.message


def test_a_small_F_is_not_a_zero(quick):
    """C4 is never falsified at the valley's far points, nor where V saturates
    (V = x²/(1 + x²) + θ²/2: F = −2x/(1 + x²)² → 0 as x → ∞ with no zero there)."""
    saturating = gradient_design("saturating", (x,), x ** 2 / (1 + x ** 2) + th ** 2 / 2, 3)
    for q in (valley(), saturating):
        results = run(q, quick, check_c3, check_critical_set, check_c4)
        assert results["C4"].status == Verdict.INCONCLUSIVE, (q.name, results["C4"].message)
        assert results["Ψ"].status == Verdict.INCONCLUSIVE


def test_no_set_valued_claim_of_the_paper_certificate_is_passed(paper_certificate):
    """Ψ, C4 and A1 (and C1) of every paper quadruple are proved there; none is ever passed."""
    for name, quadruple in paper_certificate.to_json()["quadruples"].items():
        for condition, result in quadruple["conditions"].items():
            if condition in ("C1", "C4", "A1"):
                assert result["status"] != "passed", (name, condition, result["message"])
        assert quadruple["critical_set"]["status"] != "passed", name


def test_a_periodic_coordinate_is_taken_modulo_its_period(quick):
    """φ̇ = u, V = 1 − cos(φ + θ) + θ²/10 with φ an angle (tests/designs.py's ``angle``): the root
    finder also lands on 2πk, the same point as 𝒜 = {(0, 0)}; the one undesired point of S¹ is
    φ = π (enclosed at both ends of the period), μ = 2 − (1 + π²/40) > δ = 0.3: Ψ and C4 proved."""
    from designs import angle

    results = run(angle(periodic=True), quick, check_c3, check_critical_set, check_c4)
    assert results["Ψ"].status == Verdict.PROVED, results["Ψ"].message
    points = results["Ψ"].details["critical_points"]
    assert all(-np.pi <= p["point"]["phi"] <= np.pi for p in points)
    assert sum(p["desired"] for p in points) == 1
    assert all(abs(abs(p["point"]["phi"]) - np.pi) < 1e-9 for p in points if not p["desired"])
    assert results["C4"].status == Verdict.PROVED
    assert results["C4"].details["gap"] == pytest.approx(1 - np.pi ** 2 / 40, rel=1e-9)


def test_a_zero_at_pi_of_a_periodic_coordinate_is_not_missed(quick):
    """Found by a review. ẋ₁ = −sin x₁ written as a Piecewise that switches at cos x₁ = −1 (its
    branches agree there), ẋ₂ = −x₂, θ̇₁ = −(θ₁ − cos x₁), θ̇₂ = −θ₂: F = 0 at (π, 0, −1, 0),
    undesired with μ = −1 < δ. The box along an angle was [−fl(π), fl(π)], which misses an arc of
    2.4e-16 at π (fl(π) < π): the engine called the search complete, and a root-finder point
    there without a unique-zero box (the branch switch) was dropped as a small ‖F‖, so Ψ and C4
    were proved. The box now holds the whole period; Krawczyk cannot run across the switch, so Ψ
    and C4 stay inconclusive — never proved."""
    x1, x2, t1, t2 = sp.symbols("x1 x2 theta1 theta2", real=True)
    F1 = sp.Piecewise((-sp.sin(x1), sp.cos(x1) > -1), (-sp.sin(x1) * (2 + sp.cos(x1)), True))
    q = Quadruple(name="pi-face", x=(x1, x2), theta=(t1, t2), f=sp.Matrix([F1, -x2]), g=sp.zeros(2, 1),
                  V=1 - sp.cos(x1) + x2 ** 2 + (t1 - sp.cos(x1)) ** 2 + t2 ** 2, kappa=sp.zeros(1, 1),
                  varpi=sp.Matrix([-(t1 - sp.cos(x1)), -t2]), Theta=((0.0, 0.0),), delta=0.1,
                  desired=((0.0, 0.0, 1.0, 0.0),), domain=(), periodic=(x1,), parameters={},
                  search_box=(-np.full(4, 3.0), np.full(4, 3.0)))
    lo, hi = q.search_box
    assert lo[0] < -np.pi and hi[0] > np.pi and float(sp.N(sp.pi - hi[0], 30)) < 0
    results = run(q, quick, check_c3, check_critical_set, check_c4)
    assert results["Ψ"].status == Verdict.INCONCLUSIVE, results["Ψ"].message
    assert results["C4"].status != Verdict.PROVED, results["C4"].message
