"""The compactified exterior (synverify/proof/exterior.py): growth and positivity of V outside
the search box, proved generically, and never proved for a V that lacks them."""

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from synverify.proof.exterior import _T, _trig_squares, compactify, exterior_nonzero, exterior_positive
from synverify.proof.forms import MPMATH_IV
from synverify.proof.paving import PavingBudget
from synverify.registry import preset_design

sys.path.insert(0, str(Path(__file__).parent))
from broken_suite import _quad, th, x, y  # noqa: E402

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
