"""simulate_batch against solve_hybrid (the reference), its HyEQ semantics, and confirm's batch path.

Tolerances: both integrate with DOP853 at rtol 1e-8, atol 1e-10 and the same step-size control,
so each batch arc retraces solve_hybrid's steps up to rounding (the vectorized and the scalar
right-hand sides differ in the last bits); a located jump time is then the same root of the
same interpolant, to the root finders' resolution (~1e-13 s), and 1e-9 s — the target of
issue 12 — leaves four orders of margin. Final states: 1e-8 (the solvers' tolerance; observed
~1e-11). The same step-size control holds under the scipy and numpy releases recorded in
tests/data (the batch copies scipy's DOP853 constants): under others, where scipy may step
differently, the agreement with solve_hybrid and its evaluation count are not compared.
"""

import dataclasses

import numpy as np
import pytest
import sympy as sp
from compare import recorded_releases, under_recorded_releases

from synverify.checks.result import Verdict
from synverify.model.quadruple import Quadruple
from synverify.simulation import confirm as confirming
from synverify.simulation.batch import simulate_batch
from synverify.simulation.closed_loop import hybrid_closed_loop, initial_state, simulate
from synverify.simulation.arc_checks import check_against_data, check_hybrid_time_domain
from synverify.simulation.arcs import TerminationCause
from synverify.simulation.starts import generic_starts

SCIPYS_STEPS = under_recorded_releases("scipy", "numpy")
JUMP_TIME_TOL = 1e-9
FINAL_STATE_TOL = 1e-8


def random_starts(q, count, seed, theta=(0.0, 0.0)):
    """Starts of the navigation plane outside the obstacle's margin, θ uniform in ``theta``."""
    rng = np.random.default_rng(seed)
    P = rng.uniform(-15, 15, size=(8 * count, 2))
    P = P[np.linalg.norm(P - [0.0, 5.0], axis=1) > 2.5][:count]
    return np.array([initial_state(q, p, rng.uniform(*theta)) for p in P])


def assert_agrees_with_solve_hybrid(q, Z0, T):
    batch = simulate_batch(q, Z0, T)
    for k, z0 in enumerate(Z0):
        reference = simulate(q, z0, T)
        arc = batch.arc(k)
        assert batch.causes[k] is reference.termination_cause
        assert arc.jump_count == reference.arc.jump_count
        np.testing.assert_allclose(arc.jump_times, reference.arc.jump_times, rtol=0, atol=JUMP_TIME_TOL)
        np.testing.assert_allclose(batch.final_states[k], reference.final_state, rtol=0, atol=FINAL_STATE_TOL)
    return batch


@SCIPYS_STEPS
def test_paper_arcs_agree_with_solve_hybrid(paper_design):
    """20 random starts (θ₀ ∈ [−3, 3]: most start in D and jump at t = 0) and the Fig. 4a start."""
    q = paper_design.hybrid
    Z0 = random_starts(q, 20, seed=1, theta=(-3.0, 3.0))
    Z0[0] = initial_state(q, (0.0, 12.0))
    batch = assert_agrees_with_solve_hybrid(q, Z0, 60.0)
    assert batch.jump_counts.sum() > 0


@SCIPYS_STEPS
def test_jumps_during_flows_agree_with_solve_hybrid(paper_design):
    """With ϖ's sign flipped θ drifts away from Θ, μ reaches δ while flowing and the arcs jump
    again and again (hundreds of jumps located between steps, none at t = 0 but the first)."""
    q = paper_design.hybrid.with_changes(varpi=-paper_design.hybrid.varpi)
    batch = assert_agrees_with_solve_hybrid(q, random_starts(q, 12, seed=3), 10.0)
    assert np.count_nonzero(batch.t[batch.pre_jump] > 0) > 100


def test_start_in_jump_set_jumps_first_with_jump_priority(paper_design):
    q = paper_design.hybrid
    cq = q.compiled()
    z0 = initial_state(q, (0.0, 12.0))  # θ = 0: μ ≥ δ there
    assert cq.mu(z0[None])[0] >= q.delta
    batch = simulate_batch(q, z0[None], 5.0)
    arc = batch.arc(0)
    assert arc.jump_times.tolist() == [0.0]
    np.testing.assert_array_equal(arc.x[0], z0)                      # the pre-jump sample is z₀
    assert arc.x[1, q.n:] == pytest.approx(cq.theta_values[0])       # θ⁺ ∈ argmin V(x, ·) over Θ
    assert cq.mu(arc.x[1:2])[0] <= q.delta                            # back in C
    system = hybrid_closed_loop(q)
    assert check_hybrid_time_domain(arc).ok and check_against_data(system, arc).ok


@pytest.mark.parametrize("J, samples", [(0, 1), (1, 2)])
def test_jump_limit_ends_the_arc(paper_design, J, samples):
    q = paper_design.hybrid
    batch = simulate_batch(q, initial_state(q, (0.0, 12.0))[None], 5.0, J=J)
    assert batch.causes == (TerminationCause.JUMPS_REACHED,) and batch.t.size == samples


def test_a_state_where_mu_is_undefined_is_in_neither_set(paper_design):
    """Inside the obstacle V (so μ) is NaN: neither C nor D, and the other arcs run on."""
    q = paper_design.hybrid
    Z0 = np.array([[0.0, 5.5, 0.0], initial_state(q, (6.0, 8.0))])
    batch = simulate_batch(q, Z0, 5.0)
    assert batch.causes == (TerminationCause.LEFT_FLOW_AND_JUMP_SETS, TerminationCause.TIME_REACHED)
    assert "neither C nor D" in batch.messages[0]


def test_a_flow_into_undefined_values_stops_non_finite_where_solve_hybrid_does():
    """ẋ = 1 + √(2 − x) is NaN past x = 2: trial steps beyond are rejected until the step
    collapses at x = 2; both solvers stop there, after the same evaluations."""
    x1, th = sp.symbols("x1 theta", real=True)
    q = Quadruple(name="edge", x=(x1,), theta=(th,), f=sp.Matrix([1 + sp.sqrt(2 - x1)]), g=sp.zeros(1, 1),
                  V=x1 ** 2 / 2 + th ** 2 / 2, kappa=sp.Matrix([0]), varpi=sp.Matrix([-th]),
                  Theta=((0.0,),), delta=0.1, desired=((0.0, 0.0),), domain=(), parameters={},
                  search_box=(np.array([-3.0, -3.0]), np.array([3.0, 3.0])))
    z0 = np.zeros(2)
    reference = simulate(q, z0, 5.0)
    batch = simulate_batch(q, z0[None], 5.0)
    assert batch.causes[0] is reference.termination_cause is TerminationCause.NON_FINITE_STATE
    assert batch.final_states[0] == pytest.approx(reference.final_state, abs=FINAL_STATE_TOL)
    assert batch.nfev[0] == reference.nfev or not recorded_releases("scipy", "numpy")


def test_bad_starts_are_refused(paper_design):
    with pytest.raises(ValueError, match=r"Z0 must be a finite array of shape \(N, 3\)"):
        simulate_batch(paper_design.hybrid, np.zeros((2, 4)), 1.0)
    with pytest.raises(ValueError, match="non-finite"):
        simulate_batch(paper_design.hybrid, [[np.nan, 1.0, 0.0]], 1.0)


def test_confirm_batch_path_judges_as_the_per_arc_path(paper_design, monkeypatch):
    """Same verdict and the same findings per arc, whether the arcs are simulated one by one
    or all at once. (Readings taken between samples, such as the largest rise of V, differ
    slightly where the two solvers' steps do: a rounding-level difference can flip one
    step's acceptance.)"""
    q = paper_design.hybrid.with_changes(varpi=-paper_design.hybrid.varpi)
    starts = {f"s{k}": z for k, z in enumerate(random_starts(q, 6, seed=5))}
    monkeypatch.setattr(confirming, "BATCH_FROM", 1)
    together = confirming.confirm(q, starts, 5.0)
    monkeypatch.setattr(confirming, "BATCH_FROM", 10 ** 9)
    one_by_one = confirming.confirm(q, starts, 5.0)
    assert together.status is one_by_one.status is Verdict.FALSIFIED
    for a, b in zip(together.arcs, one_by_one.arcs):
        assert (a.label, a.cause, a.jumps, a.failures, a.trouble, a.domain_ok) == \
               (b.label, b.cause, b.jumps, b.failures, b.trouble, b.domain_ok)


def test_batch_arc_checks_catch_a_corrupted_jump(paper_design):
    """The hybrid-arc rules are re-evaluated from the samples: a post-jump θ moved off Θ fails
    JUMP_MAP for that arc only."""
    q = paper_design.hybrid
    Z0 = np.array([initial_state(q, (0.0, 12.0)), initial_state(q, (6.0, 8.0))])
    batch = simulate_batch(q, Z0, 2.0)
    assert confirming._batch_arc_checks(q, batch) == {}
    x = batch.x.copy()
    x[batch.pre_jump[0] + 1, q.n] += 0.1
    assert confirming._batch_arc_checks(q, dataclasses.replace(batch, x=x)) == {0: ["JUMP_MAP"]}


def test_many_starts_of_every_kind_and_the_first_labels_unchanged(paper_design):
    q = paper_design.hybrid
    few = paper_design.confirmation_starts(q, 14, None)
    many = paper_design.confirmation_starts(q, 1000, None)
    assert len(many) == 1000 and list(many)[: len(few)] == list(few)
    kinds = {label.rsplit("_", 1)[0] for label in many if label.startswith("sampled_")}
    assert kinds == {"sampled_near_critical_point", "sampled_on_boundary", "sampled_in_jump_set",
                     "sampled_ordinary"}
    cq = q.compiled()
    Z = np.array(list(many.values()))
    assert cq.in_domain(Z).all()
    in_D = [z for label, z in many.items() if label.startswith("sampled_in_jump_set")]
    assert (cq.mu(np.array(in_D)) >= q.delta).all()
    on_boundary = np.array([z for label, z in many.items() if label.startswith("sampled_on_boundary")])
    assert np.abs(cq.h(on_boundary)).max() <= 1e-9
    generic = generic_starts(q, 600, np.array([initial_state(q, (0.0, 7.2))]))
    assert len(generic) == 600 and list(generic)[:3] == list(generic_starts(q, 3, np.array([initial_state(q, (0.0, 7.2))])))
