"""T through the design's boundary chart: proved on the navigation presets by the generic engine,
falsified on a design whose barrier is too weak to repel, and its record re-checked in mpmath.iv."""

import copy
import dataclasses
import math

import numpy as np
import pytest

from synverify.checks.region import validated_chart
from synverify.checks.result import Verdict
from synverify.checks.tangent import check_tangent
from synverify.checks.tangent_chart import recheck_tangent_chart
from synverify.navigation.design import build_design
from synverify.navigation.params import preset


def _hybrid(name, **changes):
    params = preset(name)
    return build_design(params.replace(**changes) if changes else params, proofs=False).hybrid


@pytest.fixture(scope="module")
def paper_t(quick):
    q = _hybrid("paper")
    return q, check_tangent(q, quick, 0)


@pytest.mark.parametrize("name", ["paper", "fig2"])
def test_t_is_proved_through_the_chart(name, quick, paper_t):
    """No analytic argument: the paving of (φ, θ) over the chart × one period proves T."""
    q, result = paper_t if name == "paper" else (_hybrid(name), None)
    result = result or check_tangent(q, quick, 0)
    assert result.status == Verdict.PROVED, result.message
    assert result.method.startswith("interval engine")
    (record,) = result.details["interval_engine"]
    assert record["route"] == "chart" and record["variables"] == ["varphi", "theta"]
    paving = record["paving"]
    assert paving["status"] == "proved" and paving["boxes"]["undecided"] == 0
    assert paving["proved_lower_bound"] > 0
    # the paved box holds the chart's range and one full period of θ (both widened outward)
    root = paving["tree"]["root"]
    assert root["lower"][0] < 0 and root["upper"][0] > 2 * math.pi
    assert root["upper"][1] - root["lower"][1] > 2 * math.pi


def _speed_by_hand(params, z):
    """N = −k_p[⟨n, R(θ)ᵀ(p_o − p_d)⟩ + r_o + ε + ϱφ'(ε)] on ∂𝒳 (n the outward unit normal of the
    obstacle, φ'(z) = 2(z − r_s)log(r_s/z) − (z − r_s)²/z): eqn:def_synergistic_navigation2."""
    p, theta = np.array(z[:2]), z[2]
    po, pd = np.array(params.obstacle_center), np.array(params.destination)
    n = (p - po) / np.linalg.norm(p - po)
    R = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    e, rs = params.epsilon, params.r_s
    dphi = 2 * (e - rs) * np.log(rs / e) - (e - rs) ** 2 / e
    return -params.k_p * (n @ R.T @ (po - pd) + params.obstacle_radius + e + params.rho * dphi)


def test_a_weak_barrier_is_falsified_with_a_witness_on_the_boundary(quick):
    """ϱ = 1: ϱφ'(ε) = −2.89 no longer beats r_o + ε + ‖p_o − p_d‖ on the obstacle's far side,
    where N = −12(5 − 0.79) ≈ −50.5 < 0 (by hand); near p_d's side N > 0."""
    params = preset("paper").replace(rho=1.0)
    q = build_design(params, proofs=False).hybrid
    result = check_tangent(q, quick, 0)
    assert result.status == Verdict.FALSIFIED
    assert "through its chart" in result.message
    z = np.array([result.witness[str(c)] for c in q.coordinates])
    h = q.compiled().h(z[None])[0, 0]
    assert 0 <= h < 1e-9                                      # on ∂𝒳, inside 𝒳
    assert _speed_by_hand(params, z) < -1.0
    assert _speed_by_hand(params, z) == pytest.approx(result.margin, rel=1e-6)


def test_the_record_rechecks_in_mpmath(paper_t):
    q, result = paper_t
    ok, text = recheck_tangent_chart(q, result.details["interval_engine"][0], index=0)
    assert ok, text
    assert "leaves of the stored chart paving verified in mpmath.iv" in text


def _edit(record, edit):
    record = copy.deepcopy(record)
    edit(record)
    return record


def _set_preorder(record, text):
    record["paving"]["tree"]["preorder"] = text


@pytest.mark.parametrize("edit, message", [
    (lambda r: _set_preorder(r, r["paving"]["tree"]["preorder"].replace("P", "O", 1)),
     "not certainly outside"),
    (lambda r: _set_preorder(r, r["paving"]["tree"]["preorder"][:-1]), "incomplete"),
    (lambda r: _set_preorder(r, "P"), "lower bound"),       # one leaf: the whole box
    (lambda r: r["paving"]["tree"]["root"]["upper"].__setitem__(0, 3.0), "root"),
    (lambda r: r["paving"]["tree"]["root"]["upper"].__setitem__(1, 1.0), "root"),
    (lambda r: r["chart"]["X"].__setitem__(0, "po1 + r_o*cos(varphi)"), "not the rebuilt design's"),
    (lambda r: r.__setitem__("variables", ["varphi"]), "variables"),
    (lambda r: r.__setitem__("rewrites", {}), "rewrites"),
], ids=["leaf verdict", "tree truncated", "tree merged", "chart range", "period", "chart", "variables",
         "rewrites"])
def test_a_tampered_record_fails(paper_t, edit, message):
    q, result = paper_t
    ok, text = recheck_tangent_chart(q, _edit(result.details["interval_engine"][0], edit))
    assert not ok and message in text, text


def test_a_record_read_for_another_component_fails(paper_t):
    q, result = paper_t
    ok, text = recheck_tangent_chart(q, result.details["interval_engine"][0], index=1)
    assert not ok and "says component 0" in text, text


def test_the_record_fails_on_a_design_where_t_fails(paper_t):
    """The paper's record against the weak-barrier design (ϱ = 1): its leaves do not hold there."""
    _, result = paper_t
    ok, text = recheck_tangent_chart(_hybrid("paper", rho=1.0), result.details["interval_engine"][0])
    assert not ok and "lower bound" in text, text


def test_without_a_tree_the_chart_paving_runs_again_in_mpmath(paper_t):
    q, result = paper_t
    record = _edit(result.details["interval_engine"][0], lambda r: r["paving"]["tree"].pop("preorder"))
    ok, text = recheck_tangent_chart(q, record)
    assert ok and "paved again in mpmath.iv: proved" in text, text


def test_a_chart_over_half_the_circle_is_refused_and_the_cartesian_route_runs(quick):
    q = _hybrid("paper")
    phi, X, _ = q.charts[0]
    half = dataclasses.replace(q, charts={0: (phi, X, (0.0, math.pi))})
    with pytest.raises(Exception, match="misses sampled points"):
        validated_chart(half, 0)
    result = check_tangent(half, quick, 0)
    (record,) = result.details["interval_engine"]
    assert "route" not in record and record["chart"]["status"] == "not applicable"
    assert result.status != Verdict.FALSIFIED


def test_a_rewriting_needs_the_declared_signs():
    """√((r_o + ε)²) = r_o + ε only for r_o + ε > 0: with a value against r_o's declared sign the
    chart's radicals are left alone (the paving then proves less, never something false)."""
    from synverify.checks.tangent_chart import chart_speed

    q = _hybrid("paper")
    chart = validated_chart(q, 0)
    assert len(chart_speed(q, 0, chart)[1]) == 2
    r_o = next(s for s in q.parameters if str(s) == "r_o")
    wrong = dataclasses.replace(q, parameters={**q.parameters, r_o: -2.0})
    assert chart_speed(wrong, 0, chart)[1] == {}
