"""Verdicts are a function of the design, the budget and the seed (issue 24): the engine's
arguments stop on their box budget, never on the clock, unless the wall-clock safety stop
ends them, which says so and proves nothing more; and their search order spreads the budget
(largest box first in Krawczyk, turns between lowest enclosure and shallowest box in the
paving), so the undecided volume falls as the budget grows."""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from synverify.checks.result import Verdict
from synverify.navigation.certify import certify_design
from synverify.navigation.design import build_design
from synverify.proof import exterior, krawczyk, paving
from synverify.proof.forms import IntervalForm
from synverify.proof.krawczyk import enclose_zeros
from synverify.proof.paving import BOX_BUDGET, SAFETY_STOP, PavingBudget, pave
from synverify.search.budget import budget

x, y = sp.symbols("x y", real=True)
EVERYWHERE = lambda box: "in"  # noqa: E731
ENGINE = (krawczyk, paving, exterior)


class SlowClock:
    """``time`` for the engine modules: perf_counter advances ``step`` seconds at every call,
    as on a machine loaded far beyond any real one."""

    def __init__(self, step):
        self.step, self.now = step, 0.0

    def perf_counter(self):
        self.now += self.step
        return self.now


def slow_clock(monkeypatch, step):
    clock = SlowClock(step)
    for module in ENGINE:
        monkeypatch.setattr(module, "time", clock)


def circle():
    """F = (g, (x − y)·g), g = x² + y² − 1: zero on the whole unit circle, where 𝒟F is singular,
    so every box meeting the circle stays undecided (a hard set along a curve)."""
    g = x ** 2 + y ** 2 - 1
    F = sp.Matrix([g, (x - y) * g])
    return IntervalForm(list(F), (x, y)), IntervalForm(list(F.jacobian([x, y])), (x, y))


def edge():
    """g = x/(x + 10⁻³⁰⁰) − 2/5 + (y − 1/2)², expanded: ≥ 0.6 − 10⁻³⁰⁰ on [0, 1]², but on a box
    touching x = 0 the natural enclosure's lower bound stays below −0.4 however small the box,
    so those boxes come first by lowest enclosure, without end."""
    expr = x / (x + sp.Rational(1, 10 ** 300)) - sp.Rational(2, 5) + y ** 2 - y + sp.Rational(1, 4)
    margin = lambda Z: 0.6 + (Z[:, 1] - 0.5) ** 2  # noqa: E731
    return IntervalForm([expr], (x, y)), margin


def zero_search(boxes, **budget_options):
    F, J = circle()
    return enclose_zeros(F, J, [-2, -2], [2, 2], where=EVERYWHERE,
                         budget=PavingBudget(max_boxes=boxes, **budget_options))


def edge_paving(boxes, **budget_options):
    form, margin = edge()
    return pave(form, [0, 0], [1, 1], where=EVERYWHERE, margin=margin,
                in_region=lambda Z: np.ones(len(Z), bool),
                budget=PavingBudget(max_boxes=boxes, **budget_options))


def untimed(summary):
    return {k: v for k, v in summary.items() if k != "seconds"}


def largest_share(boxes, root):
    lo, hi = (np.asarray(v, float) for v in root)
    return max(float(np.prod((b - a) / (hi - lo))) for a, b in boxes)


def test_krawczyk_spreads_its_budget_over_the_box():
    """Doubling the budget halves the undecided volume around the circle (a tube of boxes that
    thins uniformly); depth first, one arc ate the budget and half the box was never opened."""
    runs = [zero_search(n) for n in (500, 1000, 2000)]
    fractions = [z.summary()["undecided_fraction"] for z in runs]
    assert all(z.stopped == BOX_BUDGET for z in runs)
    assert fractions[1] <= 0.6 * fractions[0] and fractions[2] <= 0.6 * fractions[1], fractions
    assert largest_share(runs[0].undecided, runs[0].root) <= 1e-3
    again = zero_search(1000)
    assert untimed(again.summary()) == untimed(runs[1].summary())
    assert all(np.array_equal(a, c) and np.array_equal(b, d)
               for (a, b), (c, d) in zip(again.undecided, runs[1].undecided, strict=True))


def test_the_paving_spreads_its_budget_past_a_hard_edge():
    """Lowest enclosure first alone refines the edge x = 0 for ever (the undecided volume stayed
    at 0.053 from 1,000 to 4,000 boxes); with the shallowest box taking every other turn, it
    halves with each doubling, and the paving is deterministic."""
    runs = [edge_paving(n) for n in (1000, 2000, 4000)]
    fractions = [p.summary()["undecided_fraction"] for p in runs]
    assert all(p.status == "undecided" and p.stopped == BOX_BUDGET for p in runs)
    assert fractions[1] <= 0.6 * fractions[0] and fractions[2] <= 0.6 * fractions[1], fractions
    again = edge_paving(2000)
    assert again.tree() == runs[1].tree() and untimed(again.summary()) == untimed(runs[1].summary())


def test_a_slow_clock_changes_no_engine_result(monkeypatch):
    """Without a safety stop, a clock that runs 1,000 s per reading changes nothing."""
    idle = untimed(zero_search(800).summary()), edge_paving(800).tree()
    slow_clock(monkeypatch, 1000.0)
    loaded = untimed(zero_search(800).summary()), edge_paving(800).tree()
    assert loaded == idle


def test_the_safety_stop_has_its_own_reason(monkeypatch):
    slow_clock(monkeypatch, 1.0)
    zeros, paved = zero_search(10 ** 6, seconds=50.0), edge_paving(10 ** 6, seconds=50.0)
    for stopped in (zeros.stopped, paved.stopped):
        assert stopped.startswith(SAFETY_STOP) and "box budget" not in stopped, stopped
    assert not zeros.complete and paved.status == "undecided"
    assert zeros.summary()["stopped"] == zeros.stopped and paved.summary()["stopped"] == paved.stopped


# the checks: the paper's hybrid quadruple without its hand-written arguments, engine only


def certify(paper, plan):
    design = build_design(paper, proofs=False)
    return certify_design(design, ("hybrid",), plan, seed=0, simulate=False)


def effort(data, path=""):
    """Every (path, boxes evaluated, why stopped) of the engine's records in a certificate."""
    if isinstance(data, dict):
        own = [(path, data["boxes_evaluated"], data.get("stopped", ""))] if "boxes_evaluated" in data else []
        return own + [e for k, v in data.items() for e in effort(v, f"{path}.{k}")]
    if isinstance(data, list):
        return [e for i, v in enumerate(data) for e in effort(v, f"{path}[{i}]")]
    return []


def verdicts(certificate):
    return {c: r.status for c, r in certificate.results["hybrid"].items()}


@pytest.fixture(scope="module")
def unlimited():
    """The quick budget without the wall-clock safety stop."""
    return dataclasses.replace(budget("quick"), proof_safety_seconds=None)


@pytest.fixture(scope="module")
def idle(paper, unlimited):
    return certify(paper, unlimited)


def test_a_loaded_machine_reaches_the_same_verdicts_and_boxes(paper, unlimited, idle, monkeypatch):
    """Each engine argument reading the clock 1,000 s later than the last (the old 4 × 1 s cap
    tripped at the first box): every verdict and every box count as on an idle run."""
    slow_clock(monkeypatch, 1000.0)
    loaded = certify(paper, unlimited)
    assert verdicts(loaded) == verdicts(idle)
    counts = effort(idle.to_json())
    assert counts and effort(loaded.to_json()) == counts
    assert not any(SAFETY_STOP in stopped for _, _, stopped in counts)


def test_a_tripped_safety_stop_is_inconclusive_and_says_so(paper, monkeypatch):
    """The quick budget's safety stop (100 s a condition) reached after a few boxes: the records
    and the messages say "wall-clock safety stop" (an argument that finished first, as T's
    205-box paving, keeps its verdict), C2 and Ψ are inconclusive, and the exit code is 3."""
    slow_clock(monkeypatch, 10.0)
    stopped = certify(paper, budget("quick"))
    assert stopped.exit_code == 3
    reasons = [reason for _, _, reason in effort(stopped.to_json())]
    assert any(r.startswith(SAFETY_STOP) for r in reasons), reasons
    assert not any(r == BOX_BUDGET for r in reasons), reasons
    results = stopped.results["hybrid"]
    for condition in ("C2", "Ψ"):
        assert results[condition].status == Verdict.INCONCLUSIVE, (condition, results[condition].message)
        assert SAFETY_STOP in results[condition].message, results[condition].message
