"""The paper preset's quick certificate, compared with the one recorded in tests/data before the
speed work of issue 12: every verdict, method and message the same, every number the same to a
relative 1e-6 (the confirming arcs are integrated at rtol 1e-8, so a reordered right-hand side
moves their end states by far less; the proofs' numbers are closed forms or arb midpoints).
Timings and the creation date are left out.

A change that means to alter the certificate re-records the file:
``python tests/test_certificate_unchanged.py --record``."""

import json
import math
import sys
from pathlib import Path

RECORDED = Path(__file__).parent / "data" / "paper_quick_certificate.json"
UNTIMED = {"created", "timings", "seconds"}
RTOL, ATOL = 1e-6, 1e-9


def comparable(data):
    """The certificate without the keys that time the run."""
    if isinstance(data, dict):
        return {k: comparable(v) for k, v in data.items() if k not in UNTIMED}
    if isinstance(data, list):
        return [comparable(v) for v in data]
    return data


def differences(recorded, now, path="$"):
    """Where two certificates differ beyond the tolerances, as 'path: recorded → now' lines."""
    if isinstance(recorded, dict) and isinstance(now, dict):
        out = [f"{path}.{k}: missing now" for k in recorded if k not in now]
        out += [f"{path}.{k}: new" for k in now if k not in recorded]
        for k in recorded.keys() & now.keys():
            out += differences(recorded[k], now[k], f"{path}.{k}")
        return out
    if isinstance(recorded, list) and isinstance(now, list):
        if len(recorded) != len(now):
            return [f"{path}: {len(recorded)} items → {len(now)}"]
        return [d for i, (a, b) in enumerate(zip(recorded, now)) for d in differences(a, b, f"{path}[{i}]")]
    numbers = (int, float)
    if isinstance(recorded, numbers) and isinstance(now, numbers) and not isinstance(recorded, bool):
        if math.isclose(recorded, now, rel_tol=RTOL, abs_tol=ATOL):
            return []
    elif recorded == now:
        return []
    return [f"{path}: {recorded!r} → {now!r}"]


def test_the_paper_certificate_is_as_recorded(paper_certificate):
    now = comparable(json.loads(json.dumps(paper_certificate.to_json())))
    recorded = json.loads(RECORDED.read_text())
    found = differences(recorded, now)
    assert not found, "\n".join(found[:40])


def test_the_comparison_sees_a_changed_verdict_and_number():
    recorded = {"C4": {"status": "proved", "gap": 0.185619591075}, "witness": [1.0, 2.0]}
    assert differences(recorded, recorded) == []
    assert differences(recorded, {**recorded, "witness": [1.0, 2.0 + 1e-9]}) == []
    assert differences(recorded, {**recorded, "C4": {"status": "passed", "gap": 0.185619591075}})
    assert differences(recorded, {**recorded, "C4": {"status": "proved", "gap": 0.1856}})
    assert differences(recorded, {**recorded, "witness": [1.0]})


if __name__ == "__main__" and sys.argv[1:] == ["--record"]:
    from synverify.navigation.certify import certify_design
    from synverify.navigation.model import build_design
    from synverify.navigation.params import preset
    from synverify.search.budget import budget

    certificate = certify_design(build_design(preset("paper")), ("hybrid", "smooth", "backstepping"),
                                 budget("quick"), seed=0)
    RECORDED.write_text(json.dumps(comparable(json.loads(json.dumps(certificate.to_json()))),
                                   indent=1, ensure_ascii=False) + "\n")
    print(f"recorded {RECORDED}")
