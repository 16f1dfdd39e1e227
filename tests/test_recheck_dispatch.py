"""``synverify recheck`` chooses the routine of a proved claim by its condition and the
``argument_kind`` the certificate records (``synverify.recheck.ROUTES``), never by the wording
of its method: rewording every method of a schema-/2 certificate changes nothing that is
re-checked; a schema-/1 certificate (no kinds: inferred from its methods, in one legacy
function) still re-checks; a kind with no route fails its claim, with a message."""

import copy
import json

import pytest

from synverify.certificate import KINDS, Certificate, design_of
from synverify.cli import main
from synverify.errors import ParameterError
from synverify.recheck import ROUTES, Session, recheck_certificate, recheck_claim


@pytest.fixture(scope="module")
def circle(circle_quick_json):
    return json.loads(circle_quick_json.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def rechecked(circle):
    return recheck_certificate(circle)


def entries(data):
    for q in data["quadruples"].values():
        yield from q["conditions"].values()
        yield q["critical_set"]


def steps(recheck):
    return [(c.label, c.ok, [(s.kind, s.evaluator, s.ok, s.text) for s in c.steps]) for c in recheck.claims]


def test_the_circle_rechecks_by_six_kinds(circle, rechecked):
    """C2 by the paving of L = V − λ(1 − |x|²), V on S¹ (before it, C2 was inconclusive at quick)."""
    assert rechecked.exit_code == 0, rechecked.render()
    proved = {e["argument_kind"] for e in entries(circle) if e["status"] == "proved"}
    assert proved == {"dissipation", "exterior", "krawczyk", "critical-set", "symbolic", "paving"}
    c2 = circle["quadruples"]["hybrid"]["conditions"]["C2"]["interval_engine"]["box"]
    assert c2["multipliers"] and c2["status"] == "proved"
    steps = next(c for c in rechecked.claims if c.quadruple == "hybrid" and c.condition == "C2").steps
    assert any(step.ok and step.text.startswith("V − Σλe > 0: all") for step in steps)


def test_rewording_the_methods_changes_nothing_rechecked(circle, rechecked):
    reworded = copy.deepcopy(circle)
    for entry in entries(reworded):
        entry["method"] = "reworded: " + " ".join(reversed(entry["method"].split()))
    assert steps(recheck_certificate(reworded)) == steps(rechecked)


def test_a_schema_1_certificate_still_rechecks(circle, rechecked, tmp_path, capsys):
    old = copy.deepcopy(circle)
    old["schema"] = "synverify-certificate/1"
    for entry in entries(old):
        del entry["argument_kind"]
    path = tmp_path / "old.json"
    path.write_text(json.dumps(old), encoding="utf-8")
    assert main(["recheck", str(path)]) == 0
    assert "every proved claim re-checks (exit 0)" in capsys.readouterr().out
    assert steps(recheck_certificate(old)) == steps(rechecked)


def test_a_kind_without_a_route_fails_its_claim(circle):
    """C4 said to be proved by an SOS certificate: no routine re-proves that, so the claim fails."""
    data = copy.deepcopy(circle)
    data["quadruples"]["hybrid"]["conditions"]["C4"]["argument_kind"] = "sos"
    certificate = Certificate.from_json(data)
    q = design_of(data).quadruple("hybrid")
    claim = recheck_claim(Session(certificate), q, "hybrid", "C4", certificate.results["hybrid"]["C4"])
    assert not claim.ok and "no route for C4 proved by the 'sos' argument" in claim.failure()


def test_a_verdict_proved_by_a_search_is_refused_when_read(circle):
    """No certificate synverify writes has one (the kernel refuses it): the file is not read."""
    data = copy.deepcopy(circle)
    data["quadruples"]["hybrid"]["conditions"]["C4"]["argument_kind"] = "search"
    with pytest.raises(ParameterError, match=r"certificate\.quadruples\.hybrid\.conditions\.C4: .*search proves nothing"):
        Certificate.from_json(data)


def test_every_route_is_of_a_known_kind():
    assert {kind for _, kind in ROUTES} <= set(KINDS)
    assert {condition for condition, _ in ROUTES} == {"C1", "C2", "C3", "Ψ", "C4", "A1", "T"}


def test_the_recheck_uses_no_private_function_of_the_checks():
    """recheck/ proves again, by its own routes: what it takes from synverify.checks is public."""
    import ast
    from pathlib import Path

    import synverify.recheck

    private = []
    for path in Path(synverify.recheck.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("checks"):
                private += [f"{path.name}: {node.module}.{a.name}" for a in node.names if a.name.startswith("_")]
    assert not private


def test_an_exterior_rerun_is_independent_only_where_every_region_changed_library():
    """The re-run (crival; mpmath.iv on the regions needing infinite endpoints) against today's
    verification (arb; crival's unbounded twin there) and an older one (arb; mpmath.iv there)."""
    from synverify.recheck.common import RERUN, RERUN_OTHER, exterior_kind

    class Rerun:
        def summary(self):
            return {"evaluator": "crival 0.2.1 (ival) (mpmath.iv on 2 regions needing infinite endpoints)"}

    today = {"evaluator": "arb (python-flint) (crival, unbounded division, on 2 regions needing infinite endpoints)"}
    older = {"evaluator": "arb (python-flint) (mpmath.iv on 2 regions needing infinite endpoints)"}
    assert exterior_kind(today, Rerun())[0] == RERUN_OTHER
    assert exterior_kind({"evaluator": "arb (python-flint)"}, Rerun())[0] == RERUN_OTHER
    kind, evaluator = exterior_kind(older, Rerun())
    assert kind == RERUN and evaluator.endswith("as in the verification on the regions needing infinite endpoints")
    assert exterior_kind(today)[0] == RERUN_OTHER   # all in mpmath.iv (T's component re-run)
    assert exterior_kind({"evaluator": "mpmath.iv (mpmath)"})[0] == RERUN
