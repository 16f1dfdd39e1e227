"""The generic engine on its own (issue: proofs for any design): the paper preset without its
hand-written §IV arguments is proved condition by condition by the interval engine, the
symbolic certificates and Prop. 1/2's lifted arguments — and the hand-written closed forms,
kept as an independent computation, agree with what the engine enclosed."""

import math

import numpy as np
import pytest

from synverify.checks.result import Verdict
from synverify.navigation.analysis import (boundary_normal_velocity_min, critical_point_on_ray,
                                           gap_closed_form)
from synverify.navigation.certify import certify_design
from synverify.navigation.design import build_design
from synverify.search.budget import budget


@pytest.fixture(scope="module")
def engine_certificate(paper):
    design = build_design(paper, proofs=False)
    assert not any(design.quadruple(n).proofs for n in design.controllers)
    return certify_design(design, ("hybrid", "smooth", "backstepping"), budget("standard"), seed=0,
                          simulate=False)


@pytest.mark.parametrize("name", ["hybrid", "smooth", "backstepping"])
def test_every_condition_is_proved_by_the_engine_alone(engine_certificate, name):
    results = engine_certificate.results[name]
    expected_t = Verdict.PROVED if name == "hybrid" else Verdict.FALSIFIED  # ‖η‖ > ρ*: T fails
    for condition, r in results.items():
        want = expected_t if condition == "T" else Verdict.PROVED
        assert r.status == want, (name, condition, r.status, r.message)
        assert "analytic argument" not in r.method, (name, condition, r.method)
    if name != "hybrid":
        assert results["T"].witness is not None and results["T"].details["confirmed_margin"] < 0


def test_the_engine_encloses_the_closed_form_critical_point_and_gap(engine_certificate, paper):
    """p* on the ray (a 1-D root, navigation/analysis.py) lies in the engine's Krawczyk
    enclosure of the undesired point, and the gap's enclosure contains the closed form."""
    _, p_star, _ = critical_point_on_ray(paper)
    psi = engine_certificate.results["hybrid"]["Ψ"]
    undesired = [p["point"] for p in psi.details["critical_points"] if not p["desired"]]
    assert len(undesired) == 1
    found = np.array([undesired[0]["p1"], undesired[0]["p2"], undesired[0]["theta"]])
    assert np.allclose(found, [*p_star, 0.0], atol=1e-9)
    c4 = engine_certificate.results["hybrid"]["C4"]
    gap = gap_closed_form(paper, critical_point_on_ray(paper)[0])
    enclosure = c4.details["gap_enclosure"]
    lower, upper = float(enclosure.lower()), float(enclosure.upper())
    assert lower <= gap <= upper and upper - lower < 1e-9


def test_the_engine_t_agrees_with_the_closed_form_bound(engine_certificate, paper):
    """The smallest normal speed on ∂𝒳 the search found is above the analytic lower bound
    −k_p[‖p_o − p_d‖ + r_o + ε + ϱφ'(ε)] written by hand, and within 1 % of it (attained at the
    far side of the obstacle, θ = 0)."""
    t = engine_certificate.results["hybrid"]["T"]
    bound = boundary_normal_velocity_min(paper)
    assert t.margin >= bound * (1 - 1e-9)
    assert t.margin <= bound * 1.01


def test_the_engine_proof_of_C2_rechecks(engine_certificate, paper):
    """The paper's hybrid V is Piecewise and has no factored form: its paving has no second
    enclosure, and the recheck of every leaf in mpmath.iv (and of the exterior in crival) holds."""
    from synverify.recheck import Session, recheck_claim

    design = build_design(paper, proofs=False)
    result = engine_certificate.results["hybrid"]["C2"]
    assert result.status == Verdict.PROVED and result.argument_kind == "paving", result.message
    claim = recheck_claim(Session(), design.quadruple("hybrid"), "hybrid", "C2", result)
    assert claim.ok, [step for step in claim.steps if not step.ok]
    assert any(step.evaluator.startswith("crival") for step in claim.steps)
