"""Quality tests: deliberately broken designs must be caught, with witnesses that really fail."""

import numpy as np
import pytest

from synverify.checks.context import Context

from synverify.checks.critical import check_c4, check_critical_set
from synverify.checks.definition import check_c3
from synverify.checks.result import Verdict
from synverify.navigation.certify import certify_design
from synverify.navigation.design import build_design


def point(q, witness):
    return np.array([witness[str(c)] for c in q.coordinates])


def v_dot_by_finite_difference(q, z, h=1e-6):
    cq = q.compiled()
    F = cq.F(z[None])[0]
    step = h / max(1.0, np.linalg.norm(F))
    return (cq.V((z + step * F)[None])[0] - cq.V((z - step * F)[None])[0]) / (2 * step)


@pytest.mark.parametrize("flip", ["varpi", "kappa"])
def test_sign_flip_falsifies_c3_with_a_real_witness(paper_design, quick, flip):
    q = paper_design.hybrid
    broken = q.with_changes(**{flip: -getattr(q, flip)})
    result = check_c3(broken, quick, 0)
    assert result.status == Verdict.FALSIFIED
    z = point(broken, result.witness)
    assert broken.compiled().in_domain(z[None])[0]
    assert v_dot_by_finite_difference(broken, z) > 0


def test_a_stale_certificate_is_not_accepted(paper_design, quick):
    """Keeping the original (w, Q) after flipping ϖ must not prove C3."""
    q = paper_design.hybrid
    broken = q.with_changes(varpi=-q.varpi, dissipation=q.dissipation)
    result = check_c3(broken, quick, 0)
    assert result.status == Verdict.FALSIFIED
    assert "the two sides differ" in result.details["certificate"]


def certify(params, quick, controllers=("hybrid",)):
    return certify_design(build_design(params), controllers, quick, seed=0)


@pytest.mark.parametrize("change", [{"gamma_theta": 10.0}, {"delta": 0.2}])
def test_gap_below_delta_falsifies_c4(paper, quick, change):
    cert = certify(paper.replace(**change), quick)
    c4 = cert.results["hybrid"]["C4"]
    assert c4.status == Verdict.FALSIFIED
    assert c4.margin < 0 and c4.details["gap"] <= cert.results["hybrid"]["C4"].details["delta"]
    assert cert.exit_code == 1


def test_lemma3_not_applying_is_reported_by_S(paper, quick):
    cert = certify(paper.replace(gamma_theta=10.0), quick)
    assert cert.sufficient.status == Verdict.FALSIFIED
    assert "do not apply" in cert.sufficient.message


@pytest.mark.parametrize("theta_set", [(0.0,), (2 * np.pi,)])
def test_theta_that_does_not_move_the_critical_point_falsifies_c4(paper, quick, theta_set):
    cert = certify(paper.replace(theta_set=theta_set), quick)
    c4 = cert.results["hybrid"]["C4"]
    assert c4.status == Verdict.FALSIFIED and c4.details["gap"] <= 1e-9


def test_search_alone_catches_the_gap_failure(paper, quick):
    """Without the analytic arguments the generic backends still falsify C4."""
    q = build_design(paper.replace(delta=0.2), proofs=False).hybrid
    context = Context()
    check_c3(q, quick, 0, context)
    check_critical_set(q, quick, 0, context)
    result = check_c4(q, quick, 0, context)
    assert result.status == Verdict.FALSIFIED
    z = point(q, result.witness)
    assert q.compiled().mu(z[None])[0] <= 0.2


def test_broken_design_never_keeps_proofs(paper_design):
    q = paper_design.hybrid
    assert q.proofs and not q.with_changes(kappa=-q.kappa).proofs


def test_nan_inside_the_domain_is_never_a_pass(paper_design, quick):
    """V, V̇ undefined on part of 𝒳 (a √(p1 + 10) term) must never give passed.

    The added term is also linear near 𝒜 (≈ p1/(2√10)), so V < 0 just left of p_d: C2 is
    falsified there by a witness that V re-evaluated confirms; where no violation is confirmed,
    the NaN region makes the verdict inconclusive.
    """
    import sympy as sp

    from synverify.checks.definition import check_c2

    q = paper_design.hybrid
    p1 = q.coordinates[0]
    broken = q.with_changes(V=q.V + sp.sqrt(p1 + 10) - sp.sqrt(10))  # NaN for p1 < −10: inside the box
    c2 = check_c2(broken, quick, 0)
    assert c2.status == Verdict.FALSIFIED, c2
    assert broken.compiled().V(point(broken, c2.witness)[None])[0] < 0
    c3 = check_c3(broken, quick, 0)
    assert c3.status == Verdict.FALSIFIED and c3.details["confirmed_margin"] < 0, c3
    root = sp.sqrt(p1 + 10)
    flat = q.with_changes(V=q.V + root - sp.Abs(root))  # 0 where defined, NaN for p1 < −10
    for check in (check_c2, check_c3):
        result = check(flat, quick, 0)
        assert result.status == Verdict.INCONCLUSIVE, result
        assert "not finite" in result.message
