"""The paper preset's quick certificate, compared with the one recorded in tests/data before the
speed work of issue 12: every verdict, method and message the same, every number the same to a
relative 1e-6 (the confirming arcs are integrated at rtol 1e-8, so a reordered right-hand side
moves their end states by far less; the proofs' numbers are closed forms or arb midpoints).
Timings and the creation date are left out. The numbers are compared only under the releases of
numpy, scipy, sympy, hypothesis, python-flint, cvxpy and clarabel they were recorded with
(``paper_quick_certificate.versions.json``): a search's worst sample follows those releases, and
no tolerance bounds how far. The verdicts and methods are compared under any release.

A change that means to alter the certificate re-records the file:
``python tests/test_certificate_unchanged.py --record``."""

import json
import sys
from importlib import metadata
from pathlib import Path

import pytest
from compare import comparable, differences, verdicts

RECORDED = Path(__file__).parent / "data" / "paper_quick_certificate.json"
RECORDED_VERSIONS = RECORDED.with_suffix(".versions.json")
# the packages whose releases move a search's samples or its optimizer's path
SEARCH_PACKAGES = ("numpy", "scipy", "sympy", "hypothesis", "python-flint", "cvxpy", "clarabel")
RTOL, ATOL = 1e-6, 1e-9


def installed_versions():
    return {name: metadata.version(name) for name in SEARCH_PACKAGES}


def test_the_paper_certificate_is_as_recorded(paper_certificate):
    now = comparable(json.loads(json.dumps(paper_certificate.to_json())))
    recorded = comparable(json.loads(RECORDED.read_text()))
    assert verdicts(recorded) == verdicts(now)  # whatever the versions
    if json.loads(RECORDED_VERSIONS.read_text()) != installed_versions():
        pytest.skip(f"recorded with {RECORDED_VERSIONS.read_text().strip()}: the verdicts agree; the "
                    "searches' numbers follow those releases and are compared only under them")
    found = differences(recorded, now, rel_tol=RTOL, abs_tol=ATOL)
    assert not found, "\n".join(found[:40])


def test_the_comparison_sees_a_changed_verdict_and_number():
    recorded = {"C4": {"status": "proved", "gap": 0.185619591075}, "witness": [1.0, 2.0]}
    tol = {"rel_tol": RTOL, "abs_tol": ATOL}
    assert differences(recorded, recorded, **tol) == []
    assert differences(recorded, {**recorded, "witness": [1.0, 2.0 + 1e-9]}, **tol) == []
    assert differences(recorded, {**recorded, "C4": {"status": "passed", "gap": 0.185619591075}}, **tol)
    assert differences(recorded, {**recorded, "C4": {"status": "proved", "gap": 0.1856}}, **tol)
    assert differences(recorded, {**recorded, "witness": [1.0]}, **tol)


def test_verdicts_see_a_changed_status_or_method():
    certificate = {"quadruples": {"hybrid": {"conditions": {"C4": {"status": "proved", "method": "arb"}}}}}
    changed = {"quadruples": {"hybrid": {"conditions": {"C4": {"status": "passed", "method": "arb"}}}}}
    assert verdicts(certificate) != verdicts(changed)


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    from synverify.navigation.certify import certify_design
    from synverify.navigation.design import build_design
    from synverify.navigation.params import preset
    from synverify.search.budget import budget

    certificate = certify_design(build_design(preset("paper")), ("hybrid", "smooth", "backstepping"),
                                 budget("quick"), seed=0)
    RECORDED.write_text(json.dumps(comparable(json.loads(json.dumps(certificate.to_json()))),
                                   indent=1, ensure_ascii=False) + "\n")
    RECORDED_VERSIONS.write_text(json.dumps(installed_versions()) + "\n")
    print(f"recorded {RECORDED}")
