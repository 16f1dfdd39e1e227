"""Verdicts a user can trust: each test failed on the code before the fix it guards.

Designs outside the paper's family come from ``tests/designs.py``; each docstring there says
what the right answer is.
"""

import gc
import weakref

import numpy as np
import pytest
import sympy as sp

from designs import annulus, circle, saturating, x1
from synverify.checks.critical import check_a1
from synverify.checks.definition import check_c1
from synverify.checks.engines import verify_dissipation
from synverify.checks.result import Verdict
from synverify.checks.tangent import check_tangent
from synverify.model.boundary import normal_velocity
from synverify.model.constructions import smooth
from synverify.checks.common import identity_points
from synverify.model.identity import check_identity, reduces_to_zero
from synverify.navigation.analysis import smooth_tangent_radius
from synverify.navigation.certify import certify_design
from synverify.navigation.design import build_design
from synverify.verify import verify_quadruple


def test_exact_threshold_decides_T_beyond_the_sampled_rays(paper, quick):
    """ε = 1e-9: Theorem 2's tangent condition fails for ‖η‖ > ρ* ≈ 3.75e9, far beyond any
    box; T must be falsified (it was 'passed', exit 0) and its threshold must match ρ*."""
    params = paper.replace(epsilon=1e-9)
    cert = certify_design(build_design(params), ("smooth",), quick, 0, simulate=False)
    T = cert.results["smooth"]["T"]
    assert T.status == Verdict.FALSIFIED, T
    assert cert.exit_code == 1
    exact = smooth_tangent_radius(params)
    # the sampled boundary points sit within |h| ≤ 1e-11 of ∂𝒳; φ' ~ 1/z at z = ε = 1e-9 turns
    # that into a relative error ≤ 1e-2 in the threshold (1e-5 seen)
    assert T.details["holds_within"] == pytest.approx(exact, rel=1e-2)
    assert T.details["confirmed_margin"] < 0


def test_paper_T_threshold_matches_the_closed_form(paper_certificate, paper):
    T = paper_certificate.results["smooth"]["T"]
    exact = smooth_tangent_radius(paper)
    # the sampled threshold is an upper estimate of the exact one (an infimum over ∂𝒳)
    assert exact - 1e-12 <= T.details["holds_within"] <= exact * (1 + 1e-6)


def _circle_with_a_zero_term():
    """The circle design with (x₁³ + x₁x₂²)/‖x‖ − x₁‖x‖ ≡ 0 added to κ: the same function, but
    ‖x‖ and 1/‖x‖ were two unrelated symbols to the old zero test ('_Dummy' residual)."""
    q = circle()
    x2 = q.x[1]
    norm = sp.sqrt(x1 ** 2 + x2 ** 2)
    return q.with_changes(kappa=q.kappa + sp.Matrix([(x1 ** 3 + x1 * x2 ** 2) / norm - x1 * norm]),
                          decomposition=q.decomposition)


def test_a_correct_decomposition_is_never_falsified(quick):
    """κ ≡ ς + Υσ written so that plain expansion does not reach 0 (was 'A1 falsified')."""
    q = _circle_with_a_zero_term()
    dec = q.decomposition
    identity = check_identity(q, "κ", q.kappa, dec.varsigma + dec.Upsilon * dec.sigma, identity_points)
    assert identity.status == "holds", identity
    a1 = check_a1(smooth(q, 0.1, 1.0, 0.05), quick, 0)
    assert a1.status != Verdict.FALSIFIED, a1


def test_an_unprovable_identity_is_unknown_not_false():
    """cosh² − sinh² − 1 ≡ 0, but the rewriting cannot show it: 'unknown', never 'fails'."""
    q = circle()
    extra = sp.cosh(x1) ** 2 - sp.sinh(x1) ** 2 - 1
    assert not reduces_to_zero(extra)
    identity = check_identity(q, "κ", q.kappa + sp.Matrix([extra]), q.kappa, identity_points)
    assert identity.status == "unknown", identity


def test_a_wrong_decomposition_is_falsified_with_a_confirmed_witness(quick):
    q = circle()
    dec = q.decomposition
    wrong = q.with_changes(kappa=q.kappa + sp.Matrix([1e-3 * x1 ** 2]))
    a1 = check_a1(smooth(wrong, 0.1, 1.0, 0.05), quick, 0)
    assert a1.status == Verdict.FALSIFIED, a1
    z = np.array([a1.witness[str(c)] for c in wrong.coordinates])
    lhs = wrong.compiled().kappa(z[None])[0, 0]
    rhs = float((dec.varsigma + dec.Upsilon * dec.sigma)[0].subs(dict(zip(wrong.coordinates, z))))
    assert abs(lhs - rhs) == pytest.approx(1e-3 * z[0] ** 2, rel=1e-6)


@pytest.mark.parametrize("form", ["plain", "sqrt"])
def test_every_boundary_component_is_searched(search_only, form):
    """Annulus 1 ≤ ‖x‖ ≤ 2: normal speed 0.1875 on the inner circle, 48 on the outer one (the
    search alone; with the engine the verdict is proved or inconclusive, see test_proof_engine)."""
    T = check_tangent(annulus(form), search_only, 0)
    assert T.status == Verdict.PASSED, T
    assert T.margin == pytest.approx(0.1875, rel=1e-9)
    minima = {c["component"]: c["min_normal_velocity"] for c in T.details["components"]}
    assert minima[0] == pytest.approx(0.1875, rel=1e-9)
    assert minima[1] == pytest.approx(48.0, rel=1e-6)


def test_a_component_that_breaks_T_is_found(quick):
    """Flip κ's radial part on the outer circle only: T fails there, witness on ‖x‖ = 2."""
    q = annulus()
    r2 = x1 ** 2 + q.x[1] ** 2
    broken = q.with_changes(kappa=q.kappa + sp.Matrix([q.x[0], q.x[1]]) * 20 * (r2 - 1))
    T = check_tangent(broken, quick, 0)
    assert T.status == Verdict.FALSIFIED, T
    z = np.array([T.witness[str(c)] for c in broken.coordinates])
    assert np.hypot(z[0], z[1]) == pytest.approx(2.0, abs=1e-9)
    assert normal_velocity(broken.compiled(), z[None], 1)[0] < 0


def test_c1_uses_a_bounded_domain(search_only):
    """x in the annulus (bounded), V ≥ θ²/2: growth is needed, and searched, in θ only."""
    c1 = check_c1(annulus(), search_only, 0)
    # the fitted bound holds on every sample, which is a search result, not a C1 verdict
    assert c1.status == Verdict.INCONCLUSIVE and c1.details.get("search_growth_bound"), c1
    assert c1.details["bounded_x_box"] is not None


@pytest.mark.parametrize("design", [lambda: circle(domain="circle"), saturating, circle])
def test_hard_designs_end_in_verdicts_not_crashes(quick, design):
    """Empty interior (the circle as two inequalities), no quadratic growth, a flat flow."""
    results = verify_quadruple(design(), quick, 0)
    assert set(results) >= {"C1", "C2", "C3", "C4", "T", "Ψ"}


def test_empty_interior_is_said_and_inconclusive(quick):
    c1 = check_c1(circle(domain="circle"), quick, 0)
    assert c1.status == Verdict.INCONCLUSIVE and "empty interior" in c1.message


def test_saturating_V_is_not_passed_as_compact(quick):
    assert check_c1(saturating(), quick, 0).status == Verdict.INCONCLUSIVE


def test_hybrid_alone_needs_no_smooth_section(paper, quick):
    """Theorem 1 needs no Assumption 1 and no [smooth] section."""
    data = paper.to_toml_dict()
    del data["smooth"], data["backstepping"]
    from synverify.navigation.params import parse_parameters

    cert = certify_design(build_design(parse_parameters(data)), ("hybrid",), quick, 0, simulate=False)
    assert "A1" not in cert.results["hybrid"]
    assert cert.exit_code == 0


def test_summary_names_every_failed_condition_and_the_fix(paper, quick):
    cert = certify_design(build_design(paper.replace(delta=0.2)), ("hybrid",), quick, 0, simulate=False)
    assert cert.results["hybrid"]["C4"].status == Verdict.FALSIFIED
    text = "\n".join(cert.summary)
    assert "C4 falsified" in text and "lower δ" in text and "0.185" in text
    assert "does not apply" in text and "every hypothesis" not in text


def test_lifted_proofs_need_the_base_proved(paper_design, quick):
    """Prop. 1's lifted C1/C2 arguments are conditional: with the base's arguments dropped
    (C1 only passed), the smooth quadruple's C1 is not proved either."""
    base = paper_design.hybrid.with_changes(dissipation=paper_design.hybrid.dissipation,
                                            decomposition=paper_design.hybrid.decomposition)
    q_s = smooth(base, 0.0659, 100.0, 0.0036)
    results = verify_quadruple(q_s, quick, 0)
    assert results["C1"].status != Verdict.PROVED and results["C2"].status != Verdict.PROVED
    assert "needs the base's C1" in results["C1"].details["argument"]


def test_checked_quadruples_are_not_kept_alive(paper_design):
    q = paper_design.hybrid.with_changes(dissipation=paper_design.hybrid.dissipation)
    assert verify_dissipation(q)[0]
    q.compiled().V(np.zeros((1, 3)))
    ref = weakref.ref(q)
    del q
    gc.collect()
    assert ref() is None


def _every_result(certificate):
    for results in certificate.results.values():
        yield from results.values()


@pytest.mark.parametrize("change", [{}, {"delta": 0.2}, {"gamma_theta": 10.0}, {"epsilon": 1e-9}])
def test_falsified_has_a_confirmed_witness_and_passed_states_its_region(paper, quick, change):
    design = build_design(paper.replace(**change), proofs=False)
    cert = certify_design(design, ("hybrid", "smooth"), quick, 0, simulate=False)
    for r in _every_result(cert):
        if r.status == Verdict.FALSIFIED:
            assert r.witness, r
            confirmed = r.details.get("confirmed_margin", r.details.get("confirmed_mu"))
            assert confirmed is not None or r.condition == "A1", r
        if r.status == Verdict.PASSED:
            assert r.effort.get("region"), r


def test_c1_fit_and_check_halves_are_not_split_by_position(search_only):
    """Taking Sobol points by parity puts the fit half in one half of the box (coordinate 2 for
    seed 2): the fresh half then 'violated' a bound that holds. A random split does not."""
    from synverify.model.quadruple import Quadruple

    y1, y2, t1, t2 = sp.symbols("y1 y2 t1 t2", real=True)
    V = (y1 ** 2 + y2 ** 2 + t1 ** 2 + t2 ** 2) / 2 - 15 * sp.exp(-((y1 - 2) ** 2 + (y2 - 3) ** 2)) * (1 - sp.cos(t2))
    q = Quadruple(name="bump", x=(y1, y2), theta=(t1, t2), f=sp.zeros(2, 1), g=sp.eye(2), V=V,
                  kappa=sp.Matrix([-y1, -y2]), varpi=sp.Matrix([-t1, -t2]), Theta=((1.0, 0.0),),
                  delta=0.1, desired=((0.0, 0.0, 0.0, 0.0),), domain=(), parameters={},
                  search_box=(-3 * np.ones(4), 3 * np.ones(4)))
    result = check_c1(q, search_only, 2)
    assert result.details.get("search_growth_bound") and result.details["fresh_violations"] == 0, result
    assert result.status == Verdict.INCONCLUSIVE  # a fitted bound is never a verdict on its own


def test_a_periodic_coordinate_is_searched_over_one_period_and_measured_mod_2pi(quick):
    """φ = 2π is 𝒜 again when φ is declared an angle (C2 proved by the engine over one period
    and beyond it in θ; the gap is 1 − γπ²/8 at φ = π), and a counterexample to C2 when it is
    not (V = 0 at distance 2π from 𝒜)."""
    from designs import angle
    from synverify.checks.definition import check_c2

    declared = verify_quadruple(angle(), quick, 0)
    assert declared["C2"].status == Verdict.PROVED, declared["C2"]
    assert declared["C4"].details["gap"] == pytest.approx(1 - 0.2 * np.pi ** 2 / 8, abs=1e-9)
    from synverify.model.quadruple import PERIOD

    # φ's box is one whole period (rounded outward: fl(π) < π), θ's the design's own
    assert tuple(angle().search_box[0]) == (PERIOD[0], -np.pi) and PERIOD[0] < -np.pi
    undeclared = check_c2(angle(periodic=False), quick, 0)
    assert undeclared.status == Verdict.FALSIFIED, undeclared
    assert abs(abs(undeclared.witness["phi"]) - 2 * np.pi) < 1e-3


def test_backends_are_picked_by_the_expression_class_they_declare(paper_design, quick, monkeypatch):
    """A backend that declares only polynomial expressions runs on the (polynomial) annulus and
    not on the paper's piecewise barrier; adding it touched no check."""
    import synverify.search.backends as backends
    from synverify.checks.definition import check_c3

    calls = []

    def spy(problem, starts):
        calls.append(problem.cq.q.name)
        return starts[:1], {"spy": 1}

    extra = backends.Backend("spy", frozenset({"polynomial"}), False, spy)
    monkeypatch.setattr(backends, "BACKENDS", backends.BACKENDS + (extra,))
    assert backends.expression_class(annulus()) == "polynomial"
    assert backends.expression_class(paper_design.hybrid) == "piecewise"
    assert backends.expression_class(circle()) == "analytic"
    assert "spy" in check_c3(annulus(), quick, 0).effort["backends"]
    assert "spy" not in check_c3(paper_design.hybrid, quick, 0).effort["backends"]
    assert calls == ["annulus"]


def test_a_quadruple_holds_the_exact_values_of_its_floats():
    """sympy's Float arithmetic rounds (3·0.1 ≠ 0.3), so an identity between Float expressions
    may leave round-off: the quadruple replaces each Float by the Rational of its binary value."""
    q = circle(gamma=0.1)
    dec = q.decomposition
    parts = (q.f, q.g, q.V, q.kappa, q.varpi, dec.varsigma, dec.Upsilon, dec.sigma)
    assert not any(sp.sympify(p).atoms(sp.Float) for p in parts)
    assert sp.Rational(0.1) / 2 in q.V.atoms(sp.Rational)  # γ/2 with γ = 0.1
    assert sp.Rational(0.1) != sp.Rational(1, 10)  # the binary value, not the decimal one
    same = q.with_changes(kappa=sp.Matrix([sp.Float(0.1) * x1 + sp.Float(0.2) * x1]))
    check = check_identity(same, "κ", same.kappa, sp.Matrix([sp.Float(0.3) * x1]), identity_points)
    assert check.status == "fails", check  # binary 0.1 + 0.2 is not binary 0.3
    assert "float-rounding level" in check.message, check
