"""Comparing certificates: the untimed content, and where two differ beyond a tolerance.

A certificate's numbers come from closed forms, arb enclosures and searches; a search's numbers
(its worst sample, its witness) depend on the versions of hypothesis, numpy and scipy that drew
the samples. So tests compare numbers exactly only between runs of the same versions, and with
``rel_tol`` otherwise (see each caller for why its tolerance suffices)."""

import json
import math
from importlib import metadata
from pathlib import Path

import pytest

RECORDED_RELEASES = Path(__file__).parent / "data" / "paper_quick_certificate.versions.json"
"""The releases of the dependencies tests/data was recorded with."""

UNTIMED = frozenset({"created", "timings", "seconds", "synverify_version"})


def comparable(data, leave_out=UNTIMED):
    """The certificate without the keys that time the run (or any other ``leave_out``)."""
    if isinstance(data, dict):
        return {k: comparable(v, leave_out) for k, v in data.items() if k not in leave_out}
    if isinstance(data, list):
        return [comparable(v, leave_out) for v in data]
    return data


def differences(recorded, now, *, rel_tol, abs_tol, path="$"):
    """Where two certificates differ beyond the tolerances, as 'path: recorded → now' lines."""
    def walk(a, b, path):
        if isinstance(a, dict) and isinstance(b, dict):
            out = [f"{path}.{k}: missing now" for k in a if k not in b]
            out += [f"{path}.{k}: new" for k in b if k not in a]
            for k in a.keys() & b.keys():
                out += walk(a[k], b[k], f"{path}.{k}")
            return out
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                return [f"{path}: {len(a)} items → {len(b)}"]
            return [d for i, (x, y) in enumerate(zip(a, b)) for d in walk(x, y, f"{path}[{i}]")]
        numbers = (int, float)
        if isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool):
            if math.isclose(a, b, rel_tol=rel_tol, abs_tol=abs_tol):
                return []
        elif a == b:
            return []
        return [f"{path}: {a!r} → {b!r}"]

    return walk(recorded, now, path)


def verdicts(certificate):
    """Every condition's verdict and method, by quadruple: what no dependency's release may move."""
    return {name: {cond: (r["status"], r["method"]) for cond, r in q["conditions"].items()}
            for name, q in certificate["quadruples"].items()}


def recorded_releases(*packages):
    """Whether the installed releases of ``packages`` (default: all recorded) are those tests/data
    was recorded with: a bit-for-bit comparison with a dependency's output (or with numbers it
    drew) holds only there."""
    recorded = json.loads(RECORDED_RELEASES.read_text())
    return all(recorded.get(name) == metadata.version(name) for name in packages or recorded)


def under_recorded_releases(*packages):
    """A skipif mark: the test compares exactly with the output of ``packages``' recorded releases."""
    return pytest.mark.skipif(not recorded_releases(*packages),
                              reason=f"compared bit for bit only under the releases of {', '.join(packages)} "
                                     f"recorded in {RECORDED_RELEASES.name}")
