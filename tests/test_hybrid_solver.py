"""Tests of the hybrid-equation solver against closed-form answers and HyEQ semantics."""

import math
from pathlib import Path

import numpy as np
import pytest
from compare import recorded_releases, under_recorded_releases
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import RK45

from synverify.simulation import (
    ArcRule,
    HybridArc,
    HybridSystem,
    Priority,
    TerminationCause,
    check_against_data,
    check_hybrid_time_domain,
    solve_hybrid,
)

G = 9.81
# RK45 happens to be exact on the ball's quadratic flights, so tight tolerances make the 1e-9
# bounds a statement about solver accuracy in general rather than that coincidence: the jump
# times come from root finding on the dense output (to ~4 eps), not from the step size, so no
# max_step is needed, and rtol = atol = 1e-12 keeps the integration error of ten flights far
# below 1e-9.
TIGHT = dict(rtol=1e-12, atol=1e-12)


def bouncing_ball(e, priority=Priority.JUMP):
    """h'' = -g on C = {h >= 0}; v+ = -e v on D = {h <= 0, v <= 0}."""
    return HybridSystem(
        flow_map=lambda x: np.array([x[1], -G]),
        jump_map=lambda x: np.array([x[0], -e * x[1]]),
        flow_set=lambda x: x[0],
        jump_set=lambda x: min(-x[0], -x[1]),
        priority=priority,
    )


def ball_jump_times(e, h0, k):
    """Closed-form times of the first k bounces from rest at height h0."""
    t1 = math.sqrt(2 * h0 / G)
    i = np.arange(k)
    return t1 + 2 * t1 * e * (1 - e**i) / (1 - e)


def ball_post_jump_speeds(e, h0, k):
    return math.sqrt(2 * G * h0) * e ** np.arange(1, k + 1)


def timer(priority=Priority.JUMP, *, flow_top=1.0, jump_from=1.0):
    """x' = 1 on C = {x <= flow_top}; x+ = 0 on D = {x >= jump_from}."""
    return HybridSystem(
        flow_map=lambda x: np.ones(1),
        jump_map=lambda x: np.zeros(1),
        flow_set=lambda x: flow_top - x[0],
        jump_set=lambda x: x[0] - jump_from,
        priority=priority,
    )


def solve_checked(system, x0, T, J, **options):
    """solve_hybrid, asserting that the arc lies on a hybrid time domain and matches the data."""
    sol = solve_hybrid(system, x0, T, J, **options)
    domain = check_hybrid_time_domain(sol.arc)
    assert domain.ok, repr(domain)
    data = check_against_data(system, sol.arc, tol=1e-8)
    assert data.ok, repr(data)
    return sol


# --- closed forms -------------------------------------------------------------------------------


def test_ball_jump_times_and_speeds_match_closed_form():
    e, k = 0.8, 10
    sol = solve_checked(bouncing_ball(e), [1.0, 0.0], T=100.0, J=k, **TIGHT)
    arc = sol.arc
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED and sol.success
    assert arc.jump_count == k
    np.testing.assert_allclose(arc.jump_times, ball_jump_times(e, 1.0, k), rtol=0, atol=1e-9)
    np.testing.assert_allclose(arc.x[arc.jumps + 1, 1], ball_post_jump_speeds(e, 1.0, k), rtol=0, atol=1e-9)
    np.testing.assert_allclose(arc.x[arc.jumps, 0], 0.0, atol=1e-9)
    np.testing.assert_array_equal(arc.j[arc.jumps + 1], np.arange(1, k + 1))


def test_reflected_oscillator_jump_times_are_accurate_to_tolerance():
    # x = cos t reflected at x = 0 (v+ = -v): jumps at pi/2 + k pi; RK45 is not exact here.
    system = HybridSystem(
        flow_map=lambda x: np.array([x[1], -x[0]]),
        jump_map=lambda x: np.array([x[0], -x[1]]),
        flow_set=lambda x: x[0],
        jump_set=lambda x: min(-x[0], -x[1]),
    )
    sol = solve_checked(system, [1.0, 0.0], T=100.0, J=10, **TIGHT)
    np.testing.assert_allclose(sol.arc.jump_times, np.pi / 2 + np.pi * np.arange(10), rtol=0, atol=1e-9)


@settings(max_examples=15, deadline=None, derandomize=True)
@given(e=st.floats(0.3, 0.95), h0=st.floats(0.1, 10.0))
def test_ball_matches_closed_form_for_any_restitution_and_height(e, h0):
    sol = solve_checked(bouncing_ball(e), [h0, 0.0], T=1e3, J=8, **TIGHT)
    np.testing.assert_allclose(sol.arc.jump_times, ball_jump_times(e, h0, 8), rtol=0, atol=1e-9)


def test_zeno_ball_stops_near_the_zeno_time():
    e = 0.5
    t_zeno = math.sqrt(2 / G) * (1 + e) / (1 - e)
    sol = solve_checked(bouncing_ball(e), [1.0, 0.0], T=10.0, J=math.inf, **TIGHT)
    assert sol.termination_cause is TerminationCause.ZENO and not sol.success
    assert sol.arc.t[-1] == pytest.approx(t_zeno, abs=1e-6)
    assert "Zeno" in sol.message


def test_jumps_without_flow_are_zeno_at_once():
    always_jump = HybridSystem(lambda x: x, lambda x: x, lambda x: 1.0, lambda x: 1.0)
    sol = solve_checked(always_jump, [1.0], T=1.0, J=1000, zeno_jumps=5)
    assert sol.termination_cause is TerminationCause.ZENO
    assert sol.arc.jump_count == 5 and sol.arc.t[-1] == 0.0


# --- priority, initial state, sets --------------------------------------------------------------


def test_overlap_under_jump_priority_jumps_at_once():
    # C = {x <= 2} and D = {x >= 1} overlap on [1, 2]; x0 = 1.5 lies in both.
    sol = solve_checked(timer(Priority.JUMP, flow_top=2.0), [1.5], T=10.0, J=3)
    np.testing.assert_allclose(sol.arc.jump_times, [0.0, 1.0, 2.0], atol=1e-9)


def test_overlap_under_flow_priority_flows_until_leaving_c():
    sol = solve_checked(timer(Priority.FLOW, flow_top=2.0), [1.5], T=10.0, J=3)
    np.testing.assert_allclose(sol.arc.jump_times, [0.5, 2.5, 4.5], atol=1e-9)
    np.testing.assert_allclose(sol.arc.x[sol.arc.jumps, 0], 2.0, atol=1e-9)


def test_flow_priority_ball_matches_jump_priority():
    sol = solve_checked(bouncing_ball(0.8, Priority.FLOW), [1.0, 0.0], T=100.0, J=10, **TIGHT)
    np.testing.assert_allclose(sol.arc.jump_times, ball_jump_times(0.8, 1.0, 10), rtol=0, atol=1e-9)


def test_initial_state_in_d_jumps_at_time_zero():
    sol = solve_checked(bouncing_ball(0.5), [0.0, -2.0], T=1.0, J=1)
    arc = sol.arc
    assert arc.jump_times.tolist() == [0.0]
    np.testing.assert_array_equal(arc.x[:2], [[0.0, -2.0], [0.0, 1.0]])
    np.testing.assert_array_equal(arc.j[:2], [0, 1])


def test_a_state_from_the_jump_map_just_outside_c_and_d_ends_the_solution():
    # Membership of a post-jump state is exact: h = -1e-12 is below C = {h >= 0} and (v > 0)
    # outside D, so the solution cannot be continued (it used to flow on within set_tol = 1e-9).
    nudged = HybridSystem(
        flow_map=lambda x: np.array([x[1], -G]),
        jump_map=lambda x: np.array([-1e-12, -0.8 * x[1]]),
        flow_set=lambda x: x[0],
        jump_set=lambda x: min(-x[0], -x[1]),
    )
    sol = solve_checked(nudged, [1.0, 0.0], T=100.0, J=5, **TIGHT)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert sol.arc.jump_count == 1 and "after jump 1" in sol.message
    assert sol.arc.jump_times[0] == pytest.approx(ball_jump_times(0.8, 1.0, 1)[0], abs=1e-9)


def test_no_jump_from_a_post_jump_state_outside_d_by_a_tiny_amount():
    # C is empty, D = {x >= 0}; the jump map lands 1e-12 below D: one jump, then the end. With the
    # old absolute set_tol = 1e-9 the solver kept jumping from outside D until the Zeno rule fired.
    creeping = HybridSystem(lambda x: np.zeros(1), lambda x: x - 1e-12, lambda x: -1.0, lambda x: x[0])
    sol = solve_checked(creeping, [0.0], T=1.0, J=100)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert sol.arc.jump_count == 1 and sol.final_state[0] == -1e-12


def hyeq_ball(e=0.9):
    """The HyEQ Toolbox's ball: C = {h >= 0 or v >= 0}, D = {h <= 0 and v <= 0}."""
    return HybridSystem(
        flow_map=lambda x: np.array([x[1], -9.8]),
        jump_map=lambda x: np.array([x[0], -e * x[1]]),
        flow_set=lambda x: max(x[0], x[1]),
        jump_set=lambda x: min(-x[0], -x[1]),
    )


def test_ball_at_rounding_level_state_jumps_only_from_d():
    # HyEQ's testBouncingBallStaysAboveGround. x0 is in D; after the jump at t = 0 the state
    # (-1.45e-37, +2.95e-18) is in C and outside D, so the ball flows before bouncing again.
    system = hyeq_ball()
    sol = solve_checked(system, [-1.4492455619629799e-37, -3.2736386525349252e-18], T=1.0, J=10)
    arc = sol.arc
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED and arc.jump_count == 10
    assert arc.jump_times[0] == 0.0 and np.all(arc.jump_times[1:] > 0.0)
    assert all(system.jump_set(arc.x[k]) >= 0.0 for k in arc.jumps)          # every jump from D
    assert all(system.flow_set(arc.x[k + 1]) >= 0.0 for k in arc.jumps)      # every landing in C
    assert np.all(arc.x[:, 0] >= -1e-7)


@pytest.mark.parametrize("priority", list(Priority))
@pytest.mark.parametrize("delta", [0.3, 0.35, 0.5 + 1e-3, 0.55, 0.7, 0.85])
def test_set_functions_that_cancel_large_terms_still_cover_everything(priority, delta):
    # mu = (B + x^2) - B with B = 1e13 is known to ~1e-3 only, C = {mu <= delta} and
    # D = {mu >= delta} still cover every state: the flow must never end outside C and D (the
    # old absolute set_tol = 1e-9 ended such runs LEFT_FLOW_AND_JUMP_SETS at the first crossing).
    big = 1e13

    def mu(x):
        return (big + x[0] ** 2) - big

    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1),
                          lambda x: delta - mu(x), lambda x: mu(x) - delta, priority=priority)
    sol = solve_hybrid(system, [0.0], T=50.0, J=5)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED, sol.message
    arc = sol.arc
    assert check_hybrid_time_domain(arc).ok
    # The set functions are known to ~1e-3 here, so is the pre-jump state's distance to C; D
    # membership is exact.
    assert check_against_data(system, arc, tol=1e-2).ok
    assert all(system.jump_set(arc.x[k]) >= 0.0 for k in arc.jumps)
    np.testing.assert_allclose(np.diff(np.r_[0.0, arc.jump_times]), math.sqrt(delta), atol=1e-3)


@pytest.mark.parametrize("x0", [0.0, -1e-12])
def test_flow_heading_out_of_c_from_its_boundary_stops_at_once(x0):
    falling = HybridSystem(lambda x: -np.ones(1), lambda x: x, lambda x: x[0], lambda x: -1.0)
    sol = solve_checked(falling, [x0], T=5.0, J=5)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert sol.arc.t.tolist() == [0.0]


def test_leaving_c_outside_d_is_reported():
    sol = solve_checked(timer(jump_from=5.0), [0.0], T=10.0, J=5)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert sol.arc.t[-1] == pytest.approx(1.0, abs=1e-9)
    assert "left C" in sol.message


def test_initial_state_outside_c_and_d_is_reported():
    sol = solve_checked(timer(jump_from=5.0), [2.0], T=10.0, J=5)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert "neither C nor D" in sol.message and sol.arc.t.size == 1


def test_jump_outside_c_and_d_is_reported():
    # C = {x <= 1}, D = [1, 2]; the jump from x = 1 lands at 11, in neither.
    escape = HybridSystem(
        lambda x: np.ones(1), lambda x: x + 10.0, lambda x: 1.0 - x[0], lambda x: min(x[0] - 1.0, 2.0 - x[0])
    )
    sol = solve_checked(escape, [0.0], T=10.0, J=5)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert "after jump 1" in sol.message and sol.arc.jump_count == 1


# --- limits and failures ------------------------------------------------------------------------


def test_time_limit():
    sol = solve_checked(timer(), [0.0], T=2.5, J=100)
    assert sol.termination_cause is TerminationCause.TIME_REACHED and sol.success
    assert sol.arc.t[-1] == 2.5 and sol.final_state[0] == pytest.approx(0.5)
    np.testing.assert_allclose(sol.arc.jump_times, [1.0, 2.0], atol=1e-9)


def test_reaching_j_takes_precedence_over_the_zeno_rule():
    # C empty, D everything, x+ = -x (HyEQ's testOnlyJumps): the tenth jump reaches J = 10 and is
    # also the tenth in zero flow time; the arc ends because it reached J.
    only_jumps = HybridSystem(lambda x: np.zeros(1), lambda x: -x, lambda x: -1.0, lambda x: 1.0)
    for J in (9, 10):
        sol = solve_checked(only_jumps, [1.0], T=1.0, J=J)
        assert sol.termination_cause is TerminationCause.JUMPS_REACHED and sol.success, J
        assert sol.arc.jump_count == J
    sol = solve_checked(only_jumps, [1.0], T=1.0, J=11)
    assert sol.termination_cause is TerminationCause.ZENO and sol.arc.jump_count == 10


def test_reaching_j_takes_precedence_over_a_landing_outside_c_and_d():
    # C = {x <= 1}, D = [1, 2]: the jump from x = 1 lands at 11, in neither set, and reaches J = 1.
    escape = HybridSystem(
        lambda x: np.ones(1), lambda x: x + 10.0, lambda x: 1.0 - x[0], lambda x: min(x[0] - 1.0, 2.0 - x[0])
    )
    sol = solve_checked(escape, [0.0], T=10.0, J=1)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED and sol.final_state[0] == pytest.approx(11.0)


def test_jump_limit_ends_right_after_the_last_jump():
    sol = solve_checked(timer(), [0.0], T=100.0, J=3)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED
    assert sol.arc.jump_count == 3 and sol.arc.t[-1] == pytest.approx(3.0) and sol.final_state[0] == 0.0


def test_many_jumps():
    sol = solve_checked(timer(), [0.0], T=1e4, J=300, dense_output=False)
    np.testing.assert_allclose(sol.arc.jump_times, np.arange(1, 301), rtol=0, atol=1e-9)


def test_non_finite_flow_is_detected():
    blow_up = HybridSystem(
        flow_map=lambda x: np.array([1.0 if x[0] < 1.0 else np.nan]),
        jump_map=lambda x: x,
        flow_set=lambda x: 1.0,
        jump_set=lambda x: -1.0,
    )
    sol = solve_checked(blow_up, [0.0], T=5.0, J=5)
    assert sol.termination_cause is TerminationCause.NON_FINITE_STATE
    assert np.isfinite(sol.arc.x).all() and sol.arc.t[-1] <= 1.0 + 1e-9
    assert "flow map" in sol.message


def test_non_finite_jump_is_detected_and_not_recorded():
    system = HybridSystem(
        lambda x: np.ones(1), lambda x: np.full(1, np.inf), lambda x: 1.0 - x[0], lambda x: x[0] - 1.0
    )
    sol = solve_checked(system, [0.0], T=5.0, J=5)
    assert sol.termination_cause is TerminationCause.NON_FINITE_STATE
    assert sol.arc.jump_count == 0 and sol.final_state[0] == pytest.approx(1.0)
    assert "jump map" in sol.message


def test_finite_escape_is_reported_as_such():
    # x' = x^2 from 1 escapes at t = 1; solve_ivp's step collapses there.
    blow_up = HybridSystem(lambda x: x**2, lambda x: x, lambda x: 1.0, lambda x: -1.0)
    sol = solve_checked(blow_up, [1.0], T=2.0, J=1)
    assert sol.termination_cause is TerminationCause.FINITE_ESCAPE and not sol.success
    assert sol.arc.t[-1] == pytest.approx(1.0, abs=1e-6) and sol.final_state[0] > 1e6
    assert "finite time" in sol.message


def test_solver_failure_is_reported_with_its_message():
    class FailingRK45(RK45):
        def _step_impl(self):
            return False, "forced step failure"

    sol = solve_checked(timer(), [0.0], T=5.0, J=5, method=FailingRK45)
    assert sol.termination_cause is TerminationCause.SOLVER_FAILED
    assert "forced step failure" in sol.message


def test_solution_repr_starts_with_cause_and_message():
    sol = solve_hybrid(timer(), [0.0], T=2.5, J=100)
    first = repr(sol).splitlines()[0]
    assert first.startswith("HybridSolution: TIME_REACHED") and sol.message in first


# --- the arc ------------------------------------------------------------------------------------


def test_at_interpolates_the_ball_mid_flight():
    e = 0.8
    sol = solve_checked(bouncing_ball(e), [1.0, 0.0], T=100.0, J=4, **TIGHT)
    arc = sol.arc
    times = ball_jump_times(e, 1.0, 4)
    speeds = ball_post_jump_speeds(e, 1.0, 4)
    for j in (1, 2, 3):
        s = np.linspace(times[j - 1], times[j], 7)[1:-1]
        tau = s - times[j - 1]
        expected = np.column_stack([speeds[j - 1] * tau - G / 2 * tau**2, speeds[j - 1] - G * tau])
        np.testing.assert_allclose(arc.at(s, j), expected, rtol=0, atol=1e-9)
    # Both sides of a jump, at the same t.
    t1 = arc.jump_times[0]
    assert arc.at(t1, 0)[1] == pytest.approx(-math.sqrt(2 * G), abs=1e-9)
    assert arc.at(t1, 1)[1] == pytest.approx(e * math.sqrt(2 * G), abs=1e-9)


def test_at_without_dense_output_interpolates_samples_linearly():
    sol = solve_checked(timer(), [0.0], T=2.5, J=100, dense_output=False)
    assert all(segment.interpolant is None for segment in sol.arc.segments)
    np.testing.assert_allclose(sol.arc.at([2.25, 2.5], 2), [[0.25], [0.5]], atol=1e-12)
    np.testing.assert_allclose(sol.arc.at(1.5, 1), [0.5], atol=1e-12)


def test_at_outside_the_domain_raises():
    arc = solve_checked(timer(), [0.0], T=2.5, J=100).arc
    with pytest.raises(ValueError, match=r"t=1\.5 is outside"):
        arc.at(1.5, 0)
    with pytest.raises(ValueError, match=r"j=7 is not in the arc's domain"):
        arc.at(0.5, 7)


def test_arc_derived_quantities_and_immutability():
    arc = solve_checked(timer(), [0.0], T=2.5, J=100).arc
    np.testing.assert_allclose(arc.flow_lengths, [1.0, 1.0, 0.5], atol=1e-9)
    assert [segment.j for segment in arc.segments] == [0, 1, 2]
    with pytest.raises(ValueError):
        arc.x[0, 0] = 1.0


def test_domain_check_catches_each_rule():
    x = np.zeros((3, 1))
    cases = {
        ArcRule.JUMP_STEP: ([0.0, 1.0, 1.0], [0, 0, 2]),
        ArcRule.FLOW_TIME: ([0.0, 1.0, 0.5], [0, 0, 0]),
        ArcRule.JUMP_TIME: ([0.0, 1.0, 1.5], [0, 0, 1]),
    }
    for rule, (t, j) in cases.items():
        check = check_hybrid_time_domain(HybridArc(t, j, x))
        failed = [finding.rule for finding in check.findings if not finding.ok]
        assert not check.ok and failed == [rule], repr(check)


def test_data_check_catches_a_wrong_jump_and_a_jump_outside_d():
    arc = HybridArc(t=[0.0, 0.5, 0.5], j=[0, 0, 1], x=[[0.0], [0.5], [0.3]])
    check = check_against_data(timer(), arc, tol=1e-8)
    worst = {finding.rule: finding for finding in check.findings}
    assert not check.ok
    assert not worst[ArcRule.JUMP_MAP].ok and worst[ArcRule.JUMP_MAP].value == pytest.approx(0.3)
    assert not worst[ArcRule.JUMP_SET].ok and worst[ArcRule.JUMP_SET].index == 1
    assert worst[ArcRule.FLOW_SET].ok


# --- arguments ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(T=-1.0), "T must be"),
        (dict(T=np.nan), "T must be"),
        (dict(J=-1), "J must be"),
        (dict(J=2.5), "J must be"),
        (dict(x0=[[0.0]]), "x0 must be a non-empty 1-D array"),
        (dict(x0=[np.nan]), "x0 must be finite"),
        (dict(x0=["a"]), "x0 must be a 1-D array of real numbers"),
        (dict(zeno_jumps=1), "zeno_jumps must be"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(kwargs, match):
    arguments = dict(x0=[0.0], T=1.0, J=1) | kwargs
    with pytest.raises(ValueError, match=match):
        solve_hybrid(timer(), **arguments)


def test_bad_system_data_raise_naming_the_map():
    with pytest.raises(TypeError, match="priority must be a Priority"):
        HybridSystem(lambda x: x, lambda x: x, lambda x: 1.0, lambda x: 1.0, priority="jump")
    wrong_shape = HybridSystem(lambda x: np.ones(2), lambda x: x, lambda x: 1.0, lambda x: -1.0)
    with pytest.raises(ValueError, match="system.flow_map must return an array of shape"):
        solve_hybrid(wrong_shape, [0.0], T=1.0, J=1)


def test_a_work_limit_ends_a_stiff_flow_instead_of_running_on():
    """ẋ = −10⁶(x − cos t) under an explicit method needs ~10⁶ steps per unit of time: with a
    budget of flow-map evaluations the run ends WORK_LIMIT_REACHED, having spent at most it."""
    import math

    from synverify.simulation.arcs import TerminationCause
    from synverify.simulation.hybrid import HybridSystem, solve_hybrid

    stiff = HybridSystem(flow_map=lambda x: -1e6 * (x - 1.0), jump_map=lambda x: x,
                         flow_set=lambda x: 1.0, jump_set=lambda x: -1.0)
    sol = solve_hybrid(stiff, [0.0], T=10.0, J=0 + math.inf, max_nfev=20_000)
    assert sol.termination_cause is TerminationCause.WORK_LIMIT_REACHED and not sol.success
    assert sol.nfev <= 20_000
    free = solve_hybrid(stiff, [0.0], T=1e-3, J=math.inf, max_nfev=20_000)
    assert free.termination_cause is TerminationCause.TIME_REACHED


def test_a_flow_map_whose_shape_changes_mid_flow_is_refused():
    """The shape is compared at every call: a (1,) value after correct ones would otherwise
    broadcast silently into the solver's stage array."""
    calls = []

    def flow(x):
        calls.append(1)
        return np.array([1.0, 0.0]) if len(calls) < 5 else np.array([1.0])

    system = HybridSystem(flow_map=flow, jump_map=lambda x: x, flow_set=None, jump_set=lambda x: -1.0)
    with pytest.raises(ValueError, match="shape"):
        solve_hybrid(system, [0.0, 0.0], T=10.0, J=1)


# --- the flows are solve_ivp's ------------------------------------------------------------------
# bit for bit under the scipy and numpy releases recorded in tests/data: another release may
# change solve_ivp's loop or an interpolant's arithmetic (the closed-form tests above hold for any)
SOLVE_IVPS = under_recorded_releases("scipy", "numpy")


@SOLVE_IVPS
@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853", "LSODA", "Radau"])
@pytest.mark.parametrize("kind", ["callable", "flow field", "flow field of a list"])
@pytest.mark.parametrize("t_bound", [2.0, 30.0])  # the run ends at t_bound, or at an event
@pytest.mark.parametrize("dense_output", [True, False])
def test_a_flow_takes_solve_ivps_steps_samples_event_and_dense_output(method, kind, t_bound, dense_output):
    """`_integrate` runs solve_ivp's loop: the same samples, event time, nfev and interpolant,
    for a plain right-hand side and for a `_FlowField` (a list value converted as scipy converts
    it; under DOP853 it is stepped by `dop853.Dop853`, the same steps bit for bit)."""
    import math

    from scipy.integrate import solve_ivp

    from synverify.simulation.hybrid import _FlowField, _Guard, _integrate, _solver_class

    def pendulum(x):
        return np.array([x[1], -np.sin(x[0]) - 0.1 * x[1]])

    def pendulum_list(x):
        return [float(x[1]), -math.sin(x[0]) - 0.1 * float(x[1])]

    def events():  # leave C = {x0 >= -2.5}, or enter D = {x1 >= 1.9}, as solve_hybrid's guards
        return [_Guard(lambda x: x[0] + 2.5, direction=-1.0), _Guard(lambda x: x[1] - 1.9, direction=1.0)]

    flow_map = pendulum_list if kind == "flow field of a list" else pendulum
    fun = (lambda t, x: pendulum(x)) if kind == "callable" else _FlowField(flow_map, (2,))
    options = dict(rtol=1e-8, atol=1e-10, max_step=np.inf)
    ours = _integrate(fun, 0.0, t_bound, np.array([1.0, -1.5]), events(), _solver_class(method),
                      dense_output, **options)
    reference = solve_ivp(lambda t, x: flow_map(x), (0.0, t_bound), np.array([1.0, -1.5]), method=method,
                          events=events(), dense_output=dense_output, **options)
    assert ours.status == reference.status and ours.nfev == reference.nfev
    if kind != "callable" and method not in ("Radau", "LSODA"):  # their Jacobians call it too, uncounted
        assert ours.nfev == fun.calls
    np.testing.assert_array_equal(ours.t, reference.t)
    np.testing.assert_array_equal(ours.x, reference.y.T)
    fired = [k for k, times in enumerate(reference.t_events) if times.size]
    assert ours.event == (fired[0] if fired else None)
    if dense_output:
        t = np.linspace(0.0, ours.t[-1], 997)
        np.testing.assert_array_equal(ours.sol(t), reference.sol(t))


@SOLVE_IVPS
def test_the_dense_states_of_a_dop853_flow_are_its_interpolants_values():
    """FlowSegment.state_at evaluates DOP853 steps together (`dense_values`): bit for bit
    what the OdeSolution gives, point by point or all at once; the steps are `Dop853Step`s."""
    from synverify.simulation.dop853 import Dop853Step

    system = HybridSystem(flow_map=lambda x: np.array([x[1], -np.sin(x[0])]), jump_map=lambda x: x,
                          flow_set=lambda x: 1.0, jump_set=lambda x: -1.0)
    segment = solve_hybrid(system, [2.0, 0.0], T=40.0, J=1, method="DOP853", rtol=1e-9, atol=1e-12).arc.segments[0]
    assert all(type(step) is Dop853Step for step in segment.interpolant.interpolants)
    t = np.linspace(segment.t[0], segment.t[-1], 8 * segment.t.size)
    np.testing.assert_array_equal(segment.state_at(t), segment.interpolant(t).T)
    np.testing.assert_array_equal(segment.state_at(segment.t), segment.interpolant(segment.t).T)  # the step ends
    assert np.array_equal(segment.state_at(t[5]), segment.interpolant(t[5]))


# --- DOP853 stepped by dop853.Dop853: scipy's steps, without its wrappers -----------------------

DOP853_SYSTEMS = {
    "damped pendulum": (lambda x: np.array([x[1], -np.sin(x[0]) - 0.1 * x[1]]), [1.0, -1.5], 30.0),
    "van der Pol, mu = 5": (lambda x: np.array([x[1], 5.0 * (1.0 - x[0] ** 2) * x[1] - x[0]]), [2.0, 0.0], 20.0),
    "Kepler orbit, e = 0.6": (lambda x: np.r_[x[2:], -x[:2] / np.linalg.norm(x[:2]) ** 3], [0.4, 0.0, 0.0, 2.0], 20.0),
}


def dop853_pair(name, rtol, atol):
    """(ours, scipy's) for one system: step ends (N,), states (N, n), nfev, dense states at 997 times."""
    from scipy.integrate import solve_ivp

    from synverify.simulation.dop853 import Dop853

    f, y0, T = DOP853_SYSTEMS[name]
    calls = []
    stepper = Dop853(lambda x: calls.append(1) or f(x), 0.0, np.array(y0), T, rtol=rtol, atol=atol)
    ts, ys, steps = [0.0], [stepper.y], []
    while stepper.status == "running":
        assert stepper.step() is None
        ts.append(stepper.t)
        ys.append(stepper.y)
        steps.append(stepper.dense_output())
    t = np.linspace(0.0, T, 997)
    k = np.clip(np.searchsorted(ts, t, side="left") - 1, 0, len(steps) - 1)
    dense = np.array([steps[i](s) for i, s in zip(k, t)])
    reference = solve_ivp(lambda t, x: f(x), (0.0, T), y0, method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    return (np.array(ts), np.array(ys), len(calls), dense), (reference.t, reference.y.T, reference.nfev, reference.sol(t).T)


@SOLVE_IVPS
@pytest.mark.parametrize("name", DOP853_SYSTEMS)
@pytest.mark.parametrize("rtol, atol", [(1e-3, 1e-6), (1e-8, 1e-10), (1e-12, 1e-14)])
def test_dop853_is_solve_ivps_dop853_bit_for_bit(name, rtol, atol):
    """The same initial step, accepted and rejected attempts (nfev), step ends, states and dense
    output: its sums are scipy's, in scipy's order."""
    ours, scipys = dop853_pair(name, rtol, atol)
    assert ours[2] == scipys[2]
    for mine, theirs in zip(ours, scipys):
        np.testing.assert_array_equal(mine, theirs)


@pytest.mark.parametrize("name", DOP853_SYSTEMS)
@pytest.mark.parametrize("rtol, atol", [(1e-6, 1e-9), (1e-9, 1e-12)])
def test_dop853_takes_solve_ivps_steps_under_any_release(name, rtol, atol):
    """Under other releases a sum may round differently; an error estimate cancels ~10 digits, so
    one ulp there moves the next step size by up to ~1e-10 relative and the states then differ
    by what the error control allows. Each solution's error at T is at most 260 (rtol |y| + atol)
    on these systems (against rtol = 1e-13), hence the bound 1,000 on their difference; the step
    sequence is the same but for an attempt whose error norm was within rounding of 1."""
    (t, y, nfev, dense), (t_ref, y_ref, nfev_ref, dense_ref) = dop853_pair(name, rtol, atol)
    assert abs(t.size - t_ref.size) <= 2 and abs(nfev - nfev_ref) <= 2 * 16
    scale = rtol * np.abs(y_ref[-1]) + atol
    assert np.all(np.abs(y[-1] - y_ref[-1]) <= 1e3 * scale)
    assert np.max(np.abs(dense - dense_ref) / (rtol * np.abs(dense_ref) + atol)) <= 1e3


def test_dop853_calls_the_flow_map_without_scipy_between():
    """The field is evaluated by our stepper itself: no scipy frame between the step and
    flow_map (scipy's OdeSolver puts two wrappers around ``fun``); the same steps' evaluations,
    as many as solve_ivp makes."""
    import inspect

    from scipy.integrate import solve_ivp

    callers = set()

    def flow(x):
        frame = inspect.currentframe().f_back  # the first caller outside hybrid.py (its _FlowField)
        while Path(frame.f_code.co_filename).name == "hybrid.py":
            frame = frame.f_back
        callers.add(Path(frame.f_code.co_filename).name)
        return np.array([x[1], -np.sin(x[0])])

    system = HybridSystem(flow_map=flow, jump_map=lambda x: x, flow_set=lambda x: 1.0, jump_set=lambda x: -1.0)
    sol = solve_hybrid(system, [2.0, 0.0], T=10.0, J=1, method="DOP853", rtol=1e-9, atol=1e-12)
    assert callers == {"dop853.py"}
    reference = solve_ivp(lambda t, x: flow(x), (0.0, 10.0), [2.0, 0.0], method="DOP853", rtol=1e-9,
                          atol=1e-12, dense_output=True)
    assert sol.nfev == reference.nfev and sol.arc.t.size == reference.t.size


def test_dop853_fails_where_solve_ivps_step_collapses():
    """x' = x² from 1 escapes at t = 1: the step size falls below 10 ulps of t, as in solve_ivp
    (the same message); solve_hybrid reports the finite escape."""
    from scipy.integrate import solve_ivp

    from synverify.simulation.dop853 import Dop853

    stepper = Dop853(lambda x: x**2, 0.0, np.array([1.0]), 2.0, rtol=1e-6, atol=1e-9)
    while stepper.status == "running":
        message = stepper.step()
    reference = solve_ivp(lambda t, x: x**2, (0.0, 2.0), [1.0], method="DOP853", rtol=1e-6, atol=1e-9)
    assert stepper.status == "failed" and message == reference.message
    assert stepper.t == pytest.approx(1.0, abs=1e-6) and stepper.t == pytest.approx(reference.t[-1], rel=1e-9)
    blow_up = HybridSystem(lambda x: x**2, lambda x: x, lambda x: 1.0, lambda x: -1.0)
    assert solve_hybrid(blow_up, [1.0], T=2.0, J=1, method="DOP853").termination_cause is TerminationCause.FINITE_ESCAPE


@pytest.mark.parametrize("options, match", [(dict(atol=-1.0), "`atol` must be positive"),
                                            (dict(max_step=0.0), "`max_step` must be positive")])
def test_dop853_refuses_the_options_scipy_refuses(options, match):
    system = HybridSystem(flow_map=lambda x: -x, jump_map=lambda x: x, flow_set=lambda x: 1.0, jump_set=lambda x: -1.0)
    with pytest.raises(ValueError, match=match):
        solve_hybrid(system, [1.0], T=1.0, J=1, method="DOP853", **options)
    with pytest.warns(UserWarning, match="rtol"):
        solve_hybrid(system, [1.0], T=1.0, J=1, method="DOP853", rtol=1e-20)


def test_jumps_of_a_paper_run_are_those_of_scipys_dop853(paper_design):
    """The paper's closed loop with ϖ's sign flipped (μ reaches δ while flowing: jumps between
    steps), by `Dop853` and by scipy's own class (a subclass, which `_integrate` leaves to
    scipy): the same jumps. Their flows agree to rounding (bit for bit under the recorded
    releases); a jump time is located to 4 eps (1 + t) by the same brentq, so 1e-9 allows
    rounding-level differences of the states magnified by the error control (as in test_batch)."""
    from scipy.integrate import DOP853

    from synverify.simulation.closed_loop import hybrid_closed_loop, initial_state

    class ScipysDOP853(DOP853):
        pass

    q = paper_design.hybrid.with_changes(varpi=-paper_design.hybrid.varpi)
    system = hybrid_closed_loop(q)
    for p in [(-12.0, -8.0), (-6.5, 4.5)]:
        z0 = initial_state(q, p)
        ours, scipys = (solve_hybrid(system, z0, 10.0, 10_000, rtol=1e-8, atol=1e-10, method=method)
                        for method in ("DOP853", ScipysDOP853))
        assert ours.termination_cause is scipys.termination_cause and ours.nfev == scipys.nfev
        assert ours.arc.jump_count == scipys.arc.jump_count and np.count_nonzero(ours.arc.jump_times > 0) > 10
        np.testing.assert_allclose(ours.arc.jump_times, scipys.arc.jump_times, rtol=0, atol=1e-9)
        if recorded_releases("scipy", "numpy"):
            np.testing.assert_array_equal(ours.arc.x, scipys.arc.x)


def test_a_failed_flow_names_the_non_finite_value_it_met():
    """Non-finite values are looked for only when a flow fails (its second, checked run)."""
    system = HybridSystem(flow_map=lambda x: np.array([1.0 / (1.0 - x[0]) if x[0] < 1.0 else np.nan]),
                          jump_map=lambda x: x, flow_set=None, jump_set=lambda x: -1.0)
    sol = solve_hybrid(system, [0.0], T=5.0, J=1)
    assert sol.termination_cause is TerminationCause.NON_FINITE_STATE
    assert "flow_map(x) = [nan]" in sol.message
