"""§IV-C reproduced, confirmations in the certificate, and broken designs contradicted by simulation."""

import json

import numpy as np
import pytest

from synverify.checks.result import Verdict
from synverify.cli import main
from synverify.navigation.analysis import critical_point_on_ray
from synverify.navigation.runs import run_controller
from synverify.navigation.scenarios import confirmation_starts
from synverify.simulation.arc_checks import check_hybrid_time_domain
from synverify.simulation.closed_loop import initial_state
from synverify.simulation.confirm import confirm


@pytest.fixture(scope="module")
def evident_runs(paper_design):
    """The start Fig. 4a evidently uses: behind the obstacle on the ray, (0, 12)."""
    return {c: run_controller(paper_design, c, (0.0, 12.0), 200.0) for c in ("hybrid", "smooth", "nonhybrid")}


def test_nonhybrid_stalls_at_the_undesired_critical_point(evident_runs, paper):
    run = evident_runs["nonhybrid"]
    _, p_star, _ = critical_point_on_ray(paper)
    assert np.linalg.norm(run.solution.final_state[:2] - p_star) < 1e-6
    assert run.outcome.startswith("stalled")


@pytest.mark.parametrize("controller", ["hybrid", "smooth"])
def test_hybrid_controllers_reach_the_destination_without_collision(evident_runs, paper, controller):
    run = evident_runs[controller]
    assert run.outcome == "converged to p_d"
    assert run.final_distance < 1e-3 and abs(run.final_theta) < 1e-3        # θ → 0
    assert run.solution.arc.jump_count == 1                                    # one jump, at t = 0
    assert run.solution.arc.jump_times[0] == 0.0
    assert run.min_clearance >= paper.epsilon                                  # never inside the margin
    assert check_hybrid_time_domain(run.solution.arc).ok


def test_paper_stated_start_does_not_stall(paper_design):
    """The disagreement the certificate reports: from (12, 0) Non-Hybrid reaches p_d."""
    run = run_controller(paper_design, "nonhybrid", (12.0, 0.0), 50.0)
    assert run.outcome == "converged to p_d"


def test_certificate_confirmations(paper_certificate):
    for name in ("hybrid", "smooth", "backstepping"):
        c = paper_certificate.results and paper_certificate.confirmations[name]
        assert c.status == Verdict.PASSED, c.message
        data = c.to_json()
        # the constructions add a start on ∂𝒳 just inside their certified level
        assert data["arcs_run"] == (3 if name == "hybrid" else 4)
        assert data["worst_flow_increase"] <= 1e-6
        assert data["worst_jump_drop_margin"] >= 0 and data["min_constraint"] >= 0


def test_gap_below_delta_is_contradicted_by_simulation(paper):
    from synverify.navigation.design import build_design

    q = build_design(paper.replace(delta=0.2), proofs=False).hybrid
    # at p* itself (an equilibrium in C: μ = gap < δ, so no jump) the arc stalls: a contradiction
    result = confirm(q, {"p*": initial_state(q, critical_point_on_ray(paper)[1])}, 60.0)
    assert result.status == Verdict.FALSIFIED
    assert any("did not converge: stalls" in f for a in result.arcs for f in a.failures)
    # next to the saddle the arc drifts off slowly: not at 𝒜 after 60 s, but still moving, which
    # contradicts nothing (a longer horizon would tell)
    starts = {k: v for k, v in confirmation_starts(q, paper, 5).items() if k.startswith("next_to")}
    assert starts
    drifting = confirm(q, starts, 60.0)
    assert drifting.status in (Verdict.INCONCLUSIVE, Verdict.PASSED)
    assert not any(a.failures for a in drifting.arcs)


def test_wrong_sign_varpi_is_contradicted_by_simulation(paper_design, paper):
    q = paper_design.hybrid.with_changes(varpi=-paper_design.hybrid.varpi)
    result = confirm(q, {"behind": initial_state(q, (0.0, 12.0))}, 20.0)
    assert result.status == Verdict.FALSIFIED
    assert any("rises" in f for f in result.arcs[0].failures)


def test_simulate_cli_writes_summary(tmp_path, capsys):
    path = tmp_path / "sim.json"
    code = main(["simulate", "--preset", "paper", "--controller", "nonhybrid", "--x0", "0,12",
                 "--x0", "12,0", "--T", "30", "--json", str(path)])
    assert code == 0
    data = json.loads(path.read_text())
    outcomes = {tuple(r["p0"]): r["outcome"] for r in data["runs"]}
    assert outcomes[(0.0, 12.0)].startswith("stalled") and outcomes[(12.0, 0.0)] == "converged to p_d"
    assert data["notes"] and {"final_state", "jumps", "jump_times", "min_clearance",
                              "termination_cause"} <= set(data["runs"][0])


@pytest.mark.parametrize("x0", ["1,2,3", "a,b", "0,5", "nan,1"])
def test_simulate_cli_rejects_bad_starts(capsys, x0):
    assert main(["simulate", "--preset", "paper", "--x0", x0, "--T", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "x0" in err
