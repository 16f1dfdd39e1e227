"""The paper preset: what the mathematics gives, condition by condition."""

import pytest

from synverify.checks.result import Verdict
from synverify.verify import CONDITIONS

P, F = Verdict.PROVED, Verdict.FALSIFIED


@pytest.mark.parametrize("name", ["hybrid", "smooth", "backstepping"])
def test_definition_1_and_assumption_1_are_proved(paper_certificate, name):
    """Definition 1 for all three; Assumption 1 belongs to the constructions (Thms 2/3) only."""
    results = paper_certificate.results[name]
    for condition in ("C1", "C2", "C3", "C4", "Ψ") + (("A1",) if name != "hybrid" else ()):
        assert results[condition].status == P, (name, results[condition])
    assert ("A1" in results) == (name != "hybrid")


def test_tangent_cone_verdicts(paper_certificate):
    """Thm 1's hypothesis holds; Thms 2 and 3 quantify over every η / u, where it fails."""
    T = {name: paper_certificate.results[name]["T"] for name in ("hybrid", "smooth", "backstepping")}
    assert T["hybrid"].status == P and T["hybrid"].margin > 0
    assert T["smooth"].status == F and T["smooth"].margin < 0
    assert T["backstepping"].status == F
    assert T["smooth"].details["holds_within"] >= T["smooth"].details["holds_within_exact"] - 1e-9


def test_falsified_tangent_witness_really_leaves_the_domain(paper_certificate, paper_design):
    import numpy as np

    for name in ("smooth", "backstepping"):
        q = getattr(paper_design, name)
        T = paper_certificate.results[name]["T"]
        z = np.array([T.witness[str(c)] for c in q.coordinates])
        cq = q.compiled()
        assert abs(cq.h(z[None])[0, 0]) < 1e-9                       # on ∂𝒳
        n = (z[:2] - np.array([0.0, 5.0])) / 2.1              # unit normal into 𝒳
        assert cq.F(z[None])[0, :2] @ n < 0                         # moving out of 𝒳


def test_gaps_and_margins(paper_certificate):
    hybrid, smooth = paper_certificate.results["hybrid"], paper_certificate.results["smooth"]
    assert hybrid["C4"].details["gap"] == pytest.approx(0.1856195910748, abs=1e-10)
    assert hybrid["C4"].margin == pytest.approx(0.1856195910748 - 0.0365, abs=1e-10)
    # Prop. 1's bound: gap_s ≥ gap − γ_s c_κ; here the direct value is far above δ_s
    assert smooth["C4"].details["gap"] >= hybrid["C4"].details["gap"] - 0.0659 * smooth["A1"].details["c_kappa"] - 1e-12
    assert smooth["C4"].details["gap"] > 0.0036


def test_sufficient_conditions_hold_for_the_paper(paper_certificate):
    s = paper_certificate.sufficient
    assert s.status == P
    assert all(row["holds"] is True for row in s.details["rows"])


def test_exit_code_reflects_falsified_tangent(paper_certificate):
    assert paper_certificate.exit_code == 1


def test_certificate_json_shape(paper_certificate):
    data = paper_certificate.to_json()
    assert data["seed"] == 0 and data["synverify_version"]
    for name in ("hybrid", "smooth"):
        conditions = data["quadruples"][name]["conditions"]
        expected = set(CONDITIONS) - ({"A1"} if name == "hybrid" else set())
        assert set(conditions) == expected
        for c in expected:
            assert {"status", "margin", "witness"} <= set(conditions[c])
        assert "gap" in conditions["C4"] and "critical_points" in conditions["C4"]
    assert "c_kappa" in data["quadruples"]["smooth"]["conditions"]["A1"]
    assert data["parameters"]["hybrid"]["theta_set"] == [0.2]
    assert data["timings"]["total"] > 0
    assert any("5.6865" in note for note in data["paper_notes"])
