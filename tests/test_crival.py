"""The batch evaluator (crival's ival, many boxes per call) and the zero search that runs on it:
each box of a batch is enclosed as if alone, under the same conventions as arb (undefined is
NaN, an undecided condition the hull of both branches), and the branch and bound decides the
same boxes whatever the batch size."""

import pickle

import numpy as np
import pytest
import sympy as sp

from synverify import cluster

from synverify.proof import krawczyk
from synverify.proof.batch import CRIVAL, bounds
from synverify.proof.engine import interval_forms
from synverify.proof.forms import ARB, IntervalForm
from synverify.proof.paving import PavingBudget

x, y = sp.symbols("x y", real=True)
EXPRS = [sp.Piecewise((x ** 2 * sp.log(1 + y ** 2), x + y <= 0), (sp.sqrt(x) - y, True)),
         sp.Piecewise((sp.Piecewise((1, y <= 0), (2, True)), x <= 0), (3 * sp.exp(-x) * sp.cos(y), True)),
         sp.Max(x, y) * sp.Abs(x - y) + sp.Rational(1, 3) * sp.atan(x * y),
         sp.log(x) + x ** -2]


def _random_boxes(count, seed):
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-2, 2, (count, 2))
    half = 10.0 ** rng.uniform(-6, 0, (count, 2))
    return centre - half, centre + half


def test_each_box_of_a_batch_is_enclosed_as_if_alone_and_as_arb_decides_it():
    """400 boxes in one call: row k equals the box evaluated alone, contains 50 sampled values of
    each expression, and is undefined (NaN) exactly where arb's enclosure is not finite — a
    sqrt or log whose argument may leave its domain, which IEEE 1788 would enclose on the part
    inside (a point outside the domain is no evidence)."""
    lo, hi = _random_boxes(400, 1)
    batch = IntervalForm(EXPRS, (x, y), {}, CRIVAL)
    arb_form = IntervalForm(EXPRS, (x, y), {}, ARB)
    b_lo, b_hi = bounds(batch(CRIVAL.box(lo, hi)), len(lo))
    points = sp.lambdify((x, y), EXPRS, "numpy")
    rng = np.random.default_rng(2)
    undefined = 0
    for k in range(len(lo)):
        alone = bounds(batch(CRIVAL.box(lo[k], hi[k])), 1)
        np.testing.assert_array_equal(np.vstack([b_lo[k], b_hi[k]]), np.vstack([alone[0][0], alone[1][0]]))
        a_lo, a_hi = arb_form.bounds(ARB.box(lo[k], hi[k]))
        finite = np.isfinite(b_lo[k]) & np.isfinite(b_hi[k])
        assert np.array_equal(finite, np.isfinite(a_lo) & np.isfinite(a_hi)), (lo[k], hi[k])
        undefined += int((~finite).sum())
        Z = rng.uniform(lo[k], hi[k], (50, 2))
        with np.errstate(all="ignore"):
            values = [np.broadcast_to(np.asarray(v, float), (50,)) for v in points(Z[:, 0], Z[:, 1])]
        for j in np.flatnonzero(finite):
            v = values[j][np.isfinite(values[j])]
            slack = 1e-12 * (1 + np.abs(v))
            assert np.all(v >= b_lo[k, j] - slack) and np.all(v <= b_hi[k, j] + slack), (EXPRS[j], lo[k], hi[k])
    assert undefined > 50   # the log and sqrt near 0: the convention was exercised


def test_a_condition_is_decided_box_by_box():
    """One batch holding a box where x ≤ 0, one where x > 0 and one across 0: the first branch,
    the second, and the hull of both."""
    form = IntervalForm([sp.Piecewise((5, x <= 0), (-5, True))], (x,), {}, CRIVAL)
    lo, hi = bounds(form(CRIVAL.box(np.array([[-2.0], [0.5], [-1.0]]), np.array([[-1.0], [1.0], [1.0]]))), 3)
    np.testing.assert_array_equal(lo[:, 0], [5, -5, -5])
    np.testing.assert_array_equal(hi[:, 0], [5, -5, 5])


def test_pi_and_rationals_are_enclosed_not_rounded():
    """π and 1/3 come as intervals around the exact numbers (a double is never either)."""
    from fractions import Fraction

    form = IntervalForm([sp.pi * (1 + 0 * x), sp.Rational(1, 3) * (1 + 0 * x)], (x,), {}, CRIVAL)
    lo, hi = bounds(form(CRIVAL.box([0.0], [0.0])), 1)
    assert lo[0, 0] < np.pi or hi[0, 0] > np.pi   # an interval, not the double π
    assert lo[0, 0] <= 3.14159265358979323846 <= hi[0, 0]
    assert Fraction(lo[0, 1]) < Fraction(1, 3) < Fraction(hi[0, 1])


def _paper_search(q, evaluator, boxes=200_000, runner=None):
    """Ψ's paving of the paper's box; with a ``runner``, on it (the system sent as its recipe)."""
    from synverify import cluster
    from synverify.model.domain import domain_axes
    from synverify.proof.krawczyk import enclose_critical_zeros, psi_quadruple
    from synverify.proof.recombine import critical_forms, critical_system

    psi = psi_quadruple(q)
    iq = interval_forms(psi, evaluator)
    system = critical_forms(psi, evaluator)
    with cluster.using(runner):
        return enclose_critical_zeros(psi, system, where=iq.where, budget=PavingBudget(max_boxes=boxes),
                                      evaluator=evaluator, domain_axes=domain_axes(psi, system[2]),
                                      smooth=iq.critical_guard,
                                      recipe=None if runner is None else (critical_system, (psi, evaluator.name)))


def test_the_batch_search_encloses_the_zeros_the_box_by_box_search_does(paper_design):
    """The paper's Ψ box: crival in batches and arb box by box both end complete with the two
    zeros, 𝒜 and p* = (0, 7.2690292642546, 0) (the closed form, analysis.py), each enclosure
    tightened below 10⁻⁹."""
    q = paper_design.hybrid
    results = [_paper_search(q, ev) for ev in (CRIVAL, ARB)]
    for found in results:
        assert found.complete, found.summary()
        centres = sorted(((a + b) / 2 for a, b in found.enclosures), key=lambda c: c[1])
        assert len(centres) == 2 and np.allclose(centres[0], 0, atol=1e-12)
        assert np.allclose(centres[1], [0, 7.2690292642546, 0], atol=1e-10)
        assert all(np.all(b - a < 1e-9) for a, b in found.enclosures)
    assert [r.arithmetic for r in results] == ["crival", "arb"]


def test_the_boxes_decided_do_not_depend_on_the_batch_size(paper_design, monkeypatch):
    """A box's fate depends on the box alone: a complete search decides the same tree with
    tasks of 16, 250 and 2,048 boxes and waves of 1 or 64 tasks (same counts, same enclosures),
    and a budget cut keeps the largest-first prefix — twice the budget leaves no more undecided
    volume."""
    q = paper_design.hybrid
    summaries = {}
    for size, wave in ((16, 1), (250, 64), (2048, 64), (2048, 1)):
        monkeypatch.setattr(krawczyk, "TASK", size)
        monkeypatch.setattr(krawczyk, "WAVE", wave)
        found = _paper_search(q, CRIVAL)
        summary = found.summary()
        summary.pop("seconds")
        summaries[size, wave] = (summary, [(tuple(a), tuple(b)) for a, b in found.enclosures])
    assert len(set(map(repr, summaries.values()))) == 1, summaries
    monkeypatch.setattr(krawczyk, "TASK", 2048)
    monkeypatch.setattr(krawczyk, "WAVE", 64)
    fractions = [_paper_search(q, CRIVAL, boxes).summary()["undecided_fraction"] for boxes in (500, 1000, 2000)]
    assert fractions[0] >= fractions[1] >= fractions[2] and fractions[0] > 0


class _Rehearsal(cluster.Runner):
    """A runner that says it is a cluster of ``workers`` but runs every task here, on the system
    rebuilt from its pickle as a worker rebuilds it; it keeps each map's tasks."""

    distributed = True

    def __init__(self, workers):
        super().__init__(cluster.INPROCESS)
        self.count, self.system, self.tasks = workers, None, []

    @property
    def worker_count(self):
        return self.count

    def map(self, fn, tasks, progress=None, what="tasks", shared=None, stop=None):
        self.system = self.system or pickle.loads(pickle.dumps(shared))
        self.tasks.append(len(tasks))
        return [fn(self.system, task) for task in tasks]


@pytest.mark.parametrize("boxes", [700, 200_000])
def test_deciding_boxes_ahead_on_a_cluster_changes_nothing(paper_design, boxes):
    """A cluster's tasks decide their boxes' halves LOOKAHEAD levels ahead of the waves (and
    with 3 workers in up to 12 tasks a wave): a complete search and one the box budget cuts find the
    same counts, enclosures and undecided boxes as in this process, and some waves need no
    round trip."""
    q = paper_design.hybrid
    here = _paper_search(q, CRIVAL, boxes)
    for workers in (1, 3):
        runner = _Rehearsal(workers)
        there = _paper_search(q, CRIVAL, boxes, runner)
        assert _outcome(there) == _outcome(here)
        assert krawczyk.SHARES * (workers - 1) < max(runner.tasks) <= krawczyk.SHARES * workers
        assert 0 in runner.tasks   # a wave decided ahead needs no task
    assert here.complete == (boxes == 200_000) and here.boxes == min(boxes, 8923)


def _outcome(found):
    summary = found.summary()
    summary.pop("seconds")
    return summary, [(tuple(a), tuple(b)) for a, b in found.enclosures], [(tuple(a), tuple(b)) for a, b in found.undecided]


@pytest.mark.parametrize("boxes", [50, 500])
def test_undecided_share_on_a_manifold_counts_the_searched_box_once(boxes):
    """On the circle (a manifold: the search adds a multiplier λ) the undecided boxes projected
    out of λ overlap; the undecided fraction is their share of the (x, θ, λ) box searched, at
    most 1, not the projections' summed volume (2.0 at 50 boxes, found by a review)."""
    from synverify.model.domain import domain_axes
    from synverify.proof.krawczyk import enclose_critical_zeros, psi_quadruple, volume_fraction
    from synverify.proof.recombine import critical_forms
    from synverify.registry import preset_design

    q = psi_quadruple(preset_design("circle").hybrid)
    iq, system = interval_forms(q, ARB), critical_forms(q, ARB)
    found = enclose_critical_zeros(q, system, where=iq.where, budget=PavingBudget(max_boxes=boxes), evaluator=ARB,
                                   domain_axes=domain_axes(q, system[2]), smooth=iq.critical_guard)
    summary = found.summary()
    assert found.undecided and 0 < summary["undecided_fraction"] <= 1
    assert volume_fraction(found.undecided, found.root) > summary["undecided_fraction"]   # the overlap
    lo, hi = found.root
    assert summary["undecided_volume"] == pytest.approx(summary["undecided_fraction"] * np.prod(hi - lo))


@pytest.mark.parametrize("budget_boxes", [300, 301])
def test_the_last_batch_is_cut_to_the_budget(paper_design, budget_boxes):
    """The box budget counts boxes, not batches: exactly that many are evaluated."""
    found = _paper_search(paper_design.hybrid, CRIVAL, budget_boxes)
    assert found.boxes == budget_boxes and found.stopped
