"""The compactified exterior (synverify/proof/exterior.py): growth and positivity of V outside
the search box, proved generically, and never proved for a V that lacks them."""

import dataclasses
import math
import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from synverify.checks.result import Verdict
from synverify.proof.exterior import _T, _lifted, _trig_squares, compactify, exterior_nonzero, exterior_positive
from synverify.proof.forms import ARB, MPMATH_IV, IntervalForm, gauss_tail
from synverify.proof.paving import PavingBudget
from synverify.proof.recombine import exterior_zero_free
from synverify.registry import load_design, preset_design
from synverify.verify import verify_quadruple

sys.path.insert(0, str(Path(__file__).parent))
from broken_suite import _quad, th, x, y  # noqa: E402
from test_designs import _readme_file  # noqa: E402
from test_recombine import QUICK, boxes_only, bump_roots, readme_design  # noqa: E402,F401

BUDGET = PavingBudget(max_boxes=200_000, seconds=600)  # boxes decide; the time is a safety cap


@pytest.fixture(scope="module")
def paper():
    return preset_design("paper", proofs=False).quadruple("hybrid")


def test_trig_squares_cancel():
    """½w²sin²θ + ½w²cos²θ is w²/2 before any interval is formed (else [0, w²] on a θ-box)."""
    w = sp.Symbol("w", real=True)
    assert _trig_squares(w ** 2 * sp.sin(th) ** 2 / 2 + w ** 2 * sp.cos(th) ** 2 / 2) == w ** 2 / 2


def test_square_roots_are_compactified():
    """t·(√(x² + y²) − 1) with x = w/t is √(w² + t²y²) − t: finite at t = 0 (k = 1)."""
    q = _quad("sqrt", V=sp.sqrt(x ** 2 + y ** 2) + th ** 2)
    comp = compactify(sp.sqrt(x ** 2 + y ** 2) - 1, q, (0,))
    assert comp.k == 1 and not comp.expr.has(1 / _T)


def test_paper_exterior_grows(paper):
    """C1's growth and C2's positivity outside the box: tᵏV ≥ α > 0, k = 2, on all 54 regions;
    the barrier is off (decided region-wide) where p leaves the box and bounded below on the
    box ∩ 𝒳 where only θ does (floored), and arb did all the region boxes."""
    result = exterior_positive(paper, paper.V, paper.compiled().V, BUDGET, k_min=1)
    assert result.status == "proved" and result.regions == result.proved_regions == 54
    assert set(result.k.values()) == {2} and result.lower_bound > 0
    summary = result.summary()
    assert summary["evaluator"] == "arb (python-flint)"  # no region needed infinite endpoints
    (floored,) = summary["floored_terms"]
    assert "Piecewise" in floored["term"] and floored["regions"] == 2 and -0.1 < floored["lower_bound"] <= 0
    assert summary["dropped_terms"] == []


def test_paper_without_theta_term_does_not_grow(paper):
    """V without γ_θθ²/2 is bounded in θ (k = 0 where only θ leaves the box) and vanishes at
    p = p_o − R(θ)ᵀp_o for every θ: neither growth nor positivity may be proved."""
    gamma = [s for s in paper.V.free_symbols if str(s) == "gamma_theta"][0]
    q = dataclasses.replace(paper, V=paper.V.subs(gamma, 0))
    growth = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=20_000, seconds=120), k_min=1)
    assert growth.status != "proved" and any("no growth" in u for u in growth.undecided)
    positive = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=20_000, seconds=120), k_min=0)
    assert positive.status != "proved"


def test_negative_branch_is_not_dropped():
    """A Piecewise on the coordinates outside the box, undecided there and negative on part of
    𝒳 (V = −‖z‖²/2 where x > y), is never left out of the lower bound: not proved."""
    r2 = x ** 2 + y ** 2 + th ** 2
    bad = sp.Piecewise((-r2, x > y), (0, True))
    q = _quad("negative_branch", V=r2 / 2 + bad)
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=5_000, seconds=60), k_min=0)
    assert result.status != "proved" and result.dropped == {}


def test_nonnegative_branches_are_dropped_and_recorded():
    """The same Piecewise with x² in place of −‖z‖² is ≥ 0 branch by branch: left out of the
    lower bound (E ≥ ‖z‖²/2), and the result says so."""
    r2 = x ** 2 + y ** 2 + th ** 2
    q = _quad("nonnegative_branch", V=r2 / 2 + sp.Piecewise((x ** 2, x > y), (0, True)))
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=20_000, seconds=60), k_min=1)
    assert result.status == "proved" and result.dropped
    assert all("Piecewise" in d["term"] for d in result.summary()["dropped_terms"])


def test_mpmath_reruns_the_same_argument():
    """The other evaluator (synverify recheck) proves the same claim on the same regions."""
    q = _quad("plain")
    arb_run = exterior_positive(q, q.V, q.compiled().V, BUDGET, k_min=1)
    iv_run = exterior_positive(q, q.V, q.compiled().V, BUDGET, k_min=1, evaluator=MPMATH_IV)
    assert arb_run.status == iv_run.status == "proved" and arb_run.k == iv_run.k
    assert iv_run.summary()["evaluator"] == "mpmath.iv"


def test_domain_component_lies_inside_the_box(paper):
    """T's component {h = 0} (the obstacle's ε-circle) lies inside the box: h ≠ 0 wherever p
    leaves it (√ compactified: t·h → 1 at t = 0)."""
    result = exterior_nonzero(paper, [paper.domain[0]], PavingBudget(max_boxes=20_000, seconds=60),
                              coordinates=paper.x)
    assert result.status == "proved" and result.regions == 12  # S ⊆ {p1, p2}: 4 + 8


def _smoothstep_weight():
    """1 for r ≤ 1, 0 for r ≥ 2, 1 − τ³(10 − 15τ + 6τ²) between (τ = r − 1, r = ‖(x, y)‖)."""
    r = sp.sqrt(x ** 2 + y ** 2)
    tau = r - 1
    return sp.Piecewise((1, r <= 1), (1 - tau ** 3 * (10 - 15 * tau + 6 * tau ** 2), r < 2), (0, True))


@pytest.mark.parametrize("c, proved", [(sp.Rational(1, 4), True), (sp.Rational(3, 4), False)])
def test_smoothstep_factor_is_tabulated(c, proved):
    """V = ‖z‖²/2 − c·w(x, y)·θ²: the weight w (a Piecewise of r = ‖(x, y)‖, in the box) times
    θ² (outside it) is enclosed through w's 1-D table, whose range is [0, 1] within the table's
    tolerance. c = 1/4: V ≥ ‖z‖²/2 − θ²/4 grows, proved (with the weight's branch hull the
    polynomial branch makes the bound useless: 20,000 boxes were not enough); c = 3/4: V < 0
    at x = y = 0 for large θ, refuted there (never proved)."""
    q = _quad("weighted", V=(x ** 2 + y ** 2 + th ** 2) / 2 - c * _smoothstep_weight() * th ** 2)
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=20_000, seconds=120), k_min=1)
    (factor,) = result.summary()["bounded_factors"]
    assert factor["argument"] == "sqrt(x**2 + y**2)" and factor["regions"] == 2  # θ < box, θ > box
    low, high = factor["range"]
    assert -0.01 < low <= 0 and 1 <= high < 1.01
    if proved:
        assert result.status == "proved" and result.proved_regions == 54
    else:
        assert result.status == "refuted" and np.hypot(*result.witness[:2]) <= 1


def test_two_obstacles_exterior_is_proved():
    """The two-obstacles preset (blended transform): V = ½‖p − p_d‖² + barriers + Σ wᵢAᵢ +
    ½θᵀΓθ is positive on all 216 regions outside the box within the standard box budget;
    where only θ leaves the box, the smoothstep weights wᵢ(dᵢ) times the trigonometric Aᵢ are
    tabulated (12 regions each) and the barriers floored."""
    q = preset_design("two-obstacles", proofs=False).quadruple("hybrid")
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=100_000, seconds=600), k_min=0)
    assert result.status == "proved" and result.regions == result.proved_regions == 216
    summary = result.summary()
    assert summary["evaluator"] == "arb (python-flint)"
    assert len(summary["bounded_factors"]) == 2 and all(f["regions"] == 12 for f in summary["bounded_factors"])
    assert len(summary["floored_terms"]) == 2 and all("log" in f["term"] for f in summary["floored_terms"])


@pytest.fixture(scope="module")
def readme(tmp_path_factory):
    """The README's own design ("Verify your own design"), as written."""
    return readme_design(tmp_path_factory.mktemp("readme"))


def _tail_mp(m, t, a):
    return mpmath.mpf(t) ** -m * mpmath.exp(-mpmath.mpf(a) / mpmath.mpf(t) ** 2)


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV], ids=["arb", "mpmath"])
@pytest.mark.parametrize("m", [-2, -1, 0, 1, 2, 3, 5])
def test_gauss_tail_encloses_its_values(evaluator, m):
    """t⁻ᵐ·exp(−a/t²) and its t- and a-derivatives (fdiff, as the mean-value form uses them),
    at points of random boxes (t from 0 or from t₀ > 0, a > 0), evaluated independently in
    50-digit mpmath, lie in the enclosures over the box."""
    t, a = sp.symbols("t a", positive=True)
    exprs = [gauss_tail(m, t, a), sp.diff(gauss_tail(m, t, a), t), sp.diff(gauss_tail(m, t, a), a)]
    form = IntervalForm(exprs, [t, a], {}, evaluator)
    exact = [_tail_mp,
             lambda m, t, a: mpmath.diff(lambda u: _tail_mp(m, u, a), mpmath.mpf(t)),
             lambda m, t, a: mpmath.diff(lambda u: _tail_mp(m, t, u), mpmath.mpf(a))]
    rng = np.random.default_rng(24 + m)
    with mpmath.workdps(50):
        for k in range(40):
            t1 = 10 ** rng.uniform(-2.5, -0.3)
            t0 = 0.0 if k % 2 == 0 else t1 * rng.uniform(0.05, 0.95)
            a0 = 10 ** rng.uniform(-3, 0.5)
            a1 = a0 * (1 + 10 ** rng.uniform(-3, 0))
            values = form([evaluator.interval(t0, t1), evaluator.interval(a0, a1)])
            bounds = [(evaluator.lower(v), evaluator.upper(v)) for v in values]
            assert all(np.isfinite(lo) and np.isfinite(hi) for lo, hi in bounds)
            for tt, aa in zip(rng.uniform(max(t0, 1e-300), t1, 4), rng.uniform(a0, a1, 4)):
                for f, (lo, hi) in zip(exact, bounds):
                    value = f(m, tt, aa)
                    assert lo <= value <= hi, (m, tt, aa, float(value), lo, hi)


@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV], ids=["arb", "mpmath"])
def test_gauss_tail_tends_to_zero_and_is_unbounded_without_decay(evaluator):
    """Where a > 0 the enclosure over t ∈ [0, t₁] shrinks to 0 with t₁ (t⁻³e^{−1/t²} ≤
    10⁴⁰·e^{−10⁴} at t₁ = 10⁻²); where a may be ≤ 0 (no decay: e^{+s²}, or t⁻ᵐ at a = 0)
    nothing finite is claimed."""
    t, a, b = sp.symbols("t a b", real=True)
    form = IntervalForm([gauss_tail(3, t, a), gauss_tail(0, t, a), gauss_tail(3, t, b ** 2),
                         gauss_tail(0, t, b ** 2)], [t, a, b], {}, evaluator)
    low, high = evaluator.lower, evaluator.upper
    near, negative, square = (form([evaluator.interval(0, 1e-2), evaluator.interval(a0, a1),
                                    evaluator.interval(-1, 1)]) for a0, a1 in ((1, 2), (-1, 1), (1, 2)))
    assert -1e-300 < low(near[0]) <= 0 <= high(near[0]) < 1e-300
    assert not np.isfinite(high(negative[0])) and not np.isfinite(high(negative[1]))
    assert not np.isfinite(high(square[2])) and 1 <= high(square[3]) < 1.01   # a = b² ∈ [0, 1]


def test_readme_terms_are_gauss_tails(readme):
    """t·W′(x − θ) where x leaves the box: k = 1 (s³·exp(−(s − 2)²) no longer forces k = 3),
    each exp factor a gauss_tail of a = (w − tθ − 2t)², and no bare negative power of t."""
    xs, theta = sp.symbols("x theta", real=True)
    s = xs - theta
    dW = s + 8 * s * sp.exp(-(s - 2) ** 2) - 8 * s ** 2 * (s - 2) * sp.exp(-(s - 2) ** 2)
    comp = compactify(-dW, readme, (0,))
    assert comp.k == 1 and not comp.expr.has(sp.exp)
    tails = comp.expr.atoms(gauss_tail)
    assert {int(g.args[0]) for g in tails} == {-1, 0, 1, 2}
    w = comp.w[0]
    assert all(sp.expand(g.args[2] - (w - _T * theta - 2 * _T) ** 2) == 0 for g in tails)
    assert not any(isinstance(v, sp.Dummy) for v in comp.expr.free_symbols)  # cacheable across runs


def test_readme_rewrite_is_an_identity(readme):
    """The compactified row with gauss_tail written out, t⁻ᵐ·exp(−a/t²), equals t·(−W′(x − θ))
    at x = c + w/t (c = 0) on random points of the regions where only x leaves the box, t down
    to 10⁻⁴, half of them where exp(−(s − 2)²) is not negligible (50-digit mpmath, relative
    10⁻³⁰)."""
    xs, theta = readme.coordinates
    comp = compactify(-sp.diff(readme.V, xs), readme, (0,))
    w = comp.w[0]
    explicit = comp.expr.replace(lambda e: isinstance(e, gauss_tail),
                                 lambda e: e.args[1] ** -e.args[0] * sp.exp(-e.args[2] / e.args[1] ** 2))
    compact = sp.lambdify((_T, w, theta), explicit, "mpmath")
    slope = sp.lambdify((xs, theta), sp.diff(readme.V, xs), "mpmath")
    rng = np.random.default_rng(7)
    with mpmath.workdps(50):
        for k in range(200):  # every other point near the valley: |x| ∈ [10, 12], θ of x's sign
            sign = int(rng.choice([-1, 1]))
            t = mpmath.mpf(10 ** rng.uniform(-4, -1) if k % 2 else rng.uniform(1 / 12, 1 / 10))
            angle = mpmath.mpf(rng.uniform(-10, 10) if k % 2 else sign * rng.uniform(6, 10))
            want = -t ** comp.k * slope(sign / t, angle)
            assert abs(compact(t, sign, angle) - want) <= mpmath.mpf(10) ** -30 * (1 + abs(want))




@pytest.mark.parametrize("evaluator", [ARB, MPMATH_IV], ids=["arb", "mpmath"])
def test_readme_example_has_no_zero_outside_the_box(readme, evaluator):
    """F ≠ 0 on all 12 compactified regions outside [−10, 10]², in each evaluator (the old
    enclosure, 0·∞ at t = 0, left the 6 regions where x leads undecided)."""
    result = exterior_zero_free(readme, PavingBudget(max_boxes=10_000, seconds=math.inf), evaluator)
    assert result.status == "proved" and result.proved_regions == result.regions == 12, result.summary()


def test_readme_example_psi_and_c4_are_proved_at_quick(readme, boxes_only):
    """At --budget quick, Ψ and C4 are proved and Ψ's critical points are those of F found
    independently (mpmath roots of W′ on a grid, θ = 0; Ψ_V ∖ 𝒜 the two non-zero ones)."""
    results = verify_quadruple(readme, QUICK, 0)
    assert results["Ψ"].status == Verdict.PROVED, results["Ψ"].message
    assert results["C4"].status == Verdict.PROVED, results["C4"].message
    found = sorted((p["point"]["x"], p["point"]["theta"]) for p in results["Ψ"].details["critical_points"])
    roots = bump_roots(4, [2])
    assert len(found) == len(roots) == 3
    for (xf, tf), r in zip(found, roots):
        assert abs(xf - r) < 1e-9 and abs(tf) < 1e-9   # Krawczyk-enclosed points, Newton-refined
    undesired = sorted(p["x"] for p in results["C4"].details["critical_points"])
    assert np.allclose(undesired, [r for r in roots if r != 0.0], atol=1e-9)


def test_a_valley_beyond_the_box_is_not_proved_absent(tmp_path, boxes_only):
    """The valley moved to s = 12 (outside [−10, 10]): W′ has zeros at s ≈ 12 (mpmath), so F
    has a critical point (s, 0) with s ∈ (12.05, 12.2) outside the box (a sign change of W′ in
    30-digit mpmath); the exterior is never proved, nor Ψ or C4."""
    (tmp_path / "my_design.py").write_text(_readme_file("my_design.py").replace(
        "sp.exp(-(s - 2) ** 2)", "sp.exp(-(s - 12) ** 2)"), encoding="utf-8")
    (tmp_path / "my_design.toml").write_text(_readme_file("my_design.toml"), encoding="utf-8")
    q = load_design(tmp_path / "my_design.toml", proofs=False).quadruple("hybrid")
    s = sp.Symbol("s")
    dW = sp.lambdify(s, sp.diff(s ** 2 / 2 + 4 * s ** 2 * sp.exp(-(s - 12) ** 2), s), "mpmath")
    with mpmath.workdps(30):
        assert dW(mpmath.mpf("12.05")) > 0.1 and dW(mpmath.mpf("12.2")) < -0.1   # a zero between
    result = exterior_zero_free(q, PavingBudget(max_boxes=5_000, seconds=math.inf))
    assert result.status != "proved" and any("x > box" in u for u in result.undecided)
    results = verify_quadruple(q, QUICK, 0)
    assert results["Ψ"].status != Verdict.PROVED and results["C4"].status != Verdict.PROVED


def test_probe_boxes_halton_is_scipys():
    """recombine's probe centres (its own radical inverses, without importing scipy.stats) are
    scipy's unscrambled Halton points 1 … 24, bit for bit, in 1 to 7 dimensions."""
    from scipy.stats import qmc

    from synverify.proof.recombine import _halton

    for d in range(1, 8):
        ours = np.array([_halton(i, d) for i in range(1, 25)])
        assert np.array_equal(ours, qmc.Halton(d=d, scramble=False).random(25)[1:])


@pytest.mark.parametrize("V", [
    (x ** 2 + y ** 2 + th ** 2) / 2 - (x ** 2 + y ** 2 + th ** 2) * sp.exp(-(x - y) ** 2),  # V < 0 on x = y
    (x ** 2 + y ** 2 + th ** 2) / 2 - sp.exp((x - y) ** 2) + 1,  # exp of a positive argument: no range
])
def test_a_bump_that_hides_a_valley_to_infinity_is_not_proved(V):
    """V = ‖z‖²/2 − ‖z‖²·exp(−(x − y)²) is −‖z‖²/2 along x = y, out to infinity; the
    bump must not hide it. exp((x − y)²) is unbounded: it must not be taken as bounded."""
    q = _quad("valley", V=V)
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=5_000, seconds=600), k_min=0)
    assert result.status != "proved"


@pytest.mark.parametrize("m, expr, want", [
    (2, 1 + (x / _T) ** 2, _T ** 2 + x ** 2),                        # a root's base keeps its square
    (2, (y / _T - x) ** 2 / 2, (y - _T * x) ** 2 / 2),
    (4, (y / _T - (x / _T) ** 2 / 4) ** 2, (_T * y - x ** 2 / 4) ** 2),   # the planar valley's trough
    (3, (y / _T) ** 2 * th, _T * y ** 2 * th),
])
def test_lifting_keeps_the_structure_and_is_an_identity(m, expr, want):
    """tᵐ·E carried into E's structure (exterior._lifted): the expected form, and equal to tᵐ·E."""
    lifted = _lifted(expr, m)
    assert sp.simplify(lifted - want) == 0 and sp.simplify(lifted - _T ** m * expr) == 0
    assert lifted.count_ops() <= want.count_ops() + 2        # not multiplied out


def test_lifting_below_the_least_power_keeps_the_negative_power_outside():
    """t·(y/t)² is y²/t: finite=False lets the negative power stay (a form for lower bounds
    only, enclosed as [y²_lo/t_hi, ∞] near t = 0); finite=True refuses it."""
    assert _lifted((y / _T) ** 2, 1) is None
    lifted = _lifted((y / _T) ** 2, 1, finite=False)
    assert sp.simplify(lifted - y ** 2 / _T) == 0


def test_a_slow_term_beside_a_fast_one_is_proved_by_a_lower_power():
    """The zoo's huber-bump, V = W(x − θ) + θ²/20 with W the bump on a pseudo-Huber slope
    (|W| grows like |s|): where x leads and θ is out too, the least finite power k = 2 sends
    t²V → v²/20, 0 at v = 0 (x far, θ at the box), so one power cannot decide the region
    (before: 10 of 12 regions undecided at 200 000 boxes). The structured t²V (√(t² + (w₀ − w₁)²)
    kept whole) and tV ≥ |1 − v| + w₁²/(20t) near t = 0 prove all 12 regions, with growth."""
    import zoo

    q = zoo.ZOO["huber-bump"]().quadruple
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=20_000), k_min=1)
    assert result.status == "proved" and result.proved_regions == result.regions == 12, result.undecided
    assert min(result.k.values()) >= 1 and result.lower_bound > 0
    # the claim tᵏV ≥ α on each region, checked at far points in 40-digit mpmath (k ≤ 2, t ≤ 1/10)
    V = sp.lambdify(q.coordinates, q.V.subs(q.parameters), "mpmath")
    rng = np.random.default_rng(3)
    with mpmath.workdps(40):
        for _ in range(300):
            z = rng.choice([-1, 1], 2) * 10 ** rng.uniform(1, 8, 2)
            t = 1 / mpmath.mpf(max(abs(z)))
            assert t ** 2 * V(*map(mpmath.mpf, z)) >= result.lower_bound * t


def test_a_lower_power_does_not_prove_a_V_that_goes_negative():
    """V = √(1 + (x − θ)²) − 1 + θ²/20 − x²/40 is x²/40 on x = θ but ≈ |x| − x²/40 < 0 for θ
    bounded and x large: the lower powers (where t²V → 0) must not prove it positive, and a
    witness is found instead."""
    from broken_suite import _line

    xs = x
    V = sp.sqrt(1 + (xs - th) ** 2) - 1 + th ** 2 / 20 - xs ** 2 / 40
    q = _line("huber-negative", V=V)
    result = exterior_positive(q, q.V, q.compiled().V, PavingBudget(max_boxes=20_000), k_min=0)
    assert result.status == "refuted" and float(q.compiled().V(result.witness[None])[0]) < 0


def test_a_gaussian_of_a_sum_of_squares_is_a_gauss_tail():
    """x³·exp(−x² − (y − 2)²) where x and y both leave the box: the exponent is a sum of
    negative squares, so t·E is gauss_tail(2, t, (t·x)² + (t·y − 2t)²)-shaped (enclosed, → 0),
    not 0·∞; and the rewrite equals t·E at random far points (40-digit mpmath)."""
    q = _quad("gauss2", V=(x ** 2 + y ** 2 + th ** 2) / 2)
    E = x ** 3 * sp.exp(-x ** 2 - (y - 2) ** 2)
    comp = compactify(E, q, (0, 1))
    assert comp.expr.has(gauss_tail) and not any(isinstance(f, sp.exp) for f in comp.expr.atoms(sp.exp))
    explicit = comp.expr.replace(lambda e: isinstance(e, gauss_tail),
                                 lambda e: e.args[1] ** -e.args[0] * sp.exp(-e.args[2] / e.args[1] ** 2))
    w0, w1 = comp.w[0], comp.w[1]
    compact = sp.lambdify((_T, w0, w1, th), explicit, "mpmath")
    direct = sp.lambdify((x, y), E, "mpmath")
    rng = np.random.default_rng(5)
    with mpmath.workdps(40):
        for _ in range(100):
            t = mpmath.mpf(rng.uniform(0.05, 1 / 3))
            a, b = (mpmath.mpf(v) for v in rng.uniform(-1, 1, 2))
            want = t ** comp.k * direct(a / t, b / t)
            assert abs(compact(t, a, b, mpmath.mpf(0)) - want) <= mpmath.mpf(10) ** -30 * (1 + abs(want))


def test_a_square_beside_a_trigonometric_term_keeps_its_structure_and_V_grows():
    """valleys-5d's part W(x₁ − θ) + (x₃ − sin x₁)²/2 + θ²/20, W the bump valley. Where x₁
    alone leaves the box, t²·W(w/t − θ) multiplied out, (w − tθ)² as w² − 2wtθ + t²θ², is < 0
    on boxes of the whole t-range: only the structured (w − tθ)² decides them; the sin term,
    whose squares cancel only multiplied out, is multiplied out beside it. C2's shared exterior
    (k_min = 0) takes those boxes at k = 0; C1 asks again for growth, and gets it everywhere."""
    sys.path.insert(0, str(Path(__file__).parent))
    import zoo
    from synverify.checks.paving import exterior_of_V, growth_of_V
    from synverify.model.separable import separable_parts
    from synverify.search.budget import budget

    part = separable_parts(zoo.ZOO["valleys-5d"]().quadruple)[0].quadruple
    assert [str(c) for c in part.coordinates] == ["x1", "x3", "theta1"]
    shared = exterior_of_V(part, budget("quick"))
    assert shared.status == "proved" and min(shared.k.values()) == 0
    grown = growth_of_V(part, budget("quick"))
    assert grown.status == "proved" and grown.regions == 54 and min(grown.k.values()) >= 1
    assert grown.lower_bound > 0
