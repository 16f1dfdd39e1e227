"""HyEQ Toolbox semantics, re-expressed for `solve_hybrid`.

Each test names the HyEQ Toolbox (MATLAB, v3) test whose behaviour it mirrors: the classes
``hybrid.tests.HyEQsolverTest``, ``HybridSystemTest`` and ``TerminationCauseTest`` and the helper
``hybrid.tests.internal.verifyHybridSolutionDomain``. HyEQ describes C and D by 0/1 indicator
functions; here they are signed functions (``x in C`` iff ``flow_set(x) >= 0``), and every
membership below is tested exactly, without tolerance. Where the two tools differ on purpose the
docstring says so.
"""

import math

import numpy as np
import pytest

from synverify.simulation import (
    HybridSystem,
    Priority,
    TerminationCause,
    check_against_data,
    check_hybrid_time_domain,
    solve_hybrid,
)

EVERYWHERE = lambda x: 1.0  # noqa: E731  (a set function whose set is every state)
NOWHERE = lambda x: -1.0  # noqa: E731  (a set function whose set is empty)
GRAVITY = 9.8


def hyeq_ball(e=0.9, priority=Priority.JUMP):
    """HyEQ's bouncing ball: C = {h >= 0 or v >= 0}, D = {h <= 0 and v <= 0}, v+ = -e v."""
    return HybridSystem(
        flow_map=lambda x: np.array([x[1], -GRAVITY]),
        jump_map=lambda x: np.array([x[0], -e * x[1]]),
        flow_set=lambda x: max(x[0], x[1]),
        jump_set=lambda x: min(-x[0], -x[1]),
        priority=priority,
    )


def ball_jump_times(e, h0, k):
    """Closed-form times of the first k bounces of a ball released at rest from height h0."""
    t1 = math.sqrt(2 * h0 / GRAVITY)
    i = np.arange(k)
    return t1 + 2 * t1 * e * (1 - e**i) / (1 - e)


def verify_domain(system, arc):
    """Exact-membership version of HyEQ's ``verifyHybridSolutionDomain``.

    Between consecutive samples exactly one of t and j increases (j by 1); t increases only from
    a state in C, and under jump priority only from one outside D; j increases only from a state
    in D. (HyEQ also requires, under flow priority, that j never increases from C; a state on the
    boundary of C from which the flow leaves C at once must jump, so that rule is not applied.)
    """
    in_c = lambda x: system.flow_set(x) >= 0.0  # noqa: E731
    in_d = lambda x: system.jump_set(x) >= 0.0  # noqa: E731
    for k in range(arc.t.size - 1):
        dt, dj = arc.t[k + 1] - arc.t[k], arc.j[k + 1] - arc.j[k]
        assert (dt > 0) != (dj > 0) and dt >= 0 and dj in (0, 1), f"sample {k}: dt = {dt}, dj = {dj}"
        if dt > 0:
            assert in_c(arc.x[k]), f"t increased outside C at sample {k}: {arc.x[k]}"
            if system.priority is Priority.JUMP:
                assert not in_d(arc.x[k]), f"t increased in D under jump priority at sample {k}"
        else:
            assert in_d(arc.x[k]), f"j increased outside D at sample {k}: {arc.x[k]}"
    assert check_hybrid_time_domain(arc).ok


# --- priority and the initial state -------------------------------------------------------------


def test_default_priority_is_jumps():
    """HyEQsolverTest.testDefaultPriorityIsJumps and testContinuousTimeConstantWhenPriorityIsJumps:
    with C = D = everything and no rule given, the state jumps at t = 0 and never flows."""
    system = HybridSystem(lambda x: np.full(1, 1e5), lambda x: np.zeros(1), EVERYWHERE, EVERYWHERE)
    assert system.priority is Priority.JUMP
    sol = solve_hybrid(system, [1.0], T=100.0, J=5)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED
    assert np.all(sol.arc.t == 0.0) and sol.arc.jump_count == 5
    assert sol.final_state[0] == 0.0  # x(end) = g(x(1))
    verify_domain(system, sol.arc)


def test_flow_priority_keeps_j_constant():
    """HyEQsolverTest.testDiscreteTimeConstantWhenPriorityIsFlows: with C = D = everything and
    flow priority, j stays 0 and x (with f = 0) stays constant. (HyEQ's own test records a
    spurious jump before the last entry; here there is none.)"""
    system = HybridSystem(lambda x: np.zeros(1), lambda x: np.full(1, 23.0), EVERYWHERE, EVERYWHERE,
                          priority=Priority.FLOW)
    sol = solve_hybrid(system, [1.0], T=100.0, J=100)
    assert sol.termination_cause is TerminationCause.TIME_REACHED and sol.arc.t[-1] == 100.0
    assert sol.arc.jump_count == 0 and np.all(sol.arc.x == 1.0)


def test_flow_priority_jumps_where_the_flow_cannot_continue_from_the_boundary_of_c():
    """HyEQsolverTest.testFlowPriorityFromBoundaryOfC: x0 = 1.5 on the boundary of C = {x <= 1.5},
    D = everything, f = 1, flow priority: x never exceeds 1.5 and the state jumps (at t = 0)."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1), lambda x: 1.5 - x[0], EVERYWHERE,
                          priority=Priority.FLOW)
    sol = solve_hybrid(system, [1.5], T=5.0, J=1)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED
    assert np.all(sol.arc.x <= 1.5) and sol.arc.j[-1] == 1 and sol.arc.jump_times.tolist() == [0.0]


@pytest.mark.parametrize("priority", list(Priority))
def test_initial_state_in_c_and_d_follows_the_priority(priority):
    """The priority rule of ``verifyHybridSolutionDomain`` on C ∩ D at t = 0: C = {x <= 2},
    D = {x >= 1}, x0 = 1.5, f = 1, g = 0. Jump priority jumps at once; flow priority flows to the
    boundary of C (t = 0.5) and jumps there, from D \\ C."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1), lambda x: 2.0 - x[0], lambda x: x[0] - 1.0,
                          priority=priority)
    sol = solve_hybrid(system, [1.5], T=10.0, J=1)
    first_jump = 0.0 if priority is Priority.JUMP else 0.5
    assert sol.arc.jump_times[0] == pytest.approx(first_jump, abs=1e-12)
    verify_domain(system, sol.arc)
    if priority is Priority.FLOW:
        assert system.flow_set(sol.arc.x[sol.arc.jumps[0]]) <= 0.0  # left C before jumping


@pytest.mark.parametrize("priority", list(Priority))
def test_initial_state_in_d_outside_c_jumps_at_once(priority):
    """Initial state in D \\ C: a jump at t = 0 under either priority (``verifyHybridSolutionDomain``:
    t may not increase outside C)."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1), lambda x: 1.0 - x[0], lambda x: x[0] - 1.0,
                          priority=priority)
    sol = solve_hybrid(system, [3.0], T=10.0, J=1)
    assert sol.arc.jump_times.tolist() == [0.0] and sol.final_state[0] == 0.0
    verify_domain(system, sol.arc)


@pytest.mark.parametrize("priority", list(Priority))
def test_initial_state_in_c_outside_d_flows(priority):
    """Initial state in C \\ D: a flow under either priority (j may not increase outside D)."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1), lambda x: 1.0 - x[0], lambda x: x[0] - 1.0,
                          priority=priority)
    sol = solve_hybrid(system, [0.25], T=10.0, J=1)
    assert sol.arc.jump_times[0] == pytest.approx(0.75, abs=1e-12)
    verify_domain(system, sol.arc)


def test_trivial_solution_outside_c_and_d():
    """HyEQsolverTest.testTrivialSolution and TerminationCauseTest.testNotInFlowOrJumpSets: with
    C = D = empty the solution is the initial state alone, ended because it is in neither set."""
    system = HybridSystem(lambda x: x, lambda x: np.zeros(1), NOWHERE, NOWHERE, priority=Priority.FLOW)
    sol = solve_hybrid(system, [1.5], T=5.0, J=5)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS and not sol.success
    assert sol.arc.t.tolist() == [0.0] and sol.arc.j.tolist() == [0] and sol.arc.x.tolist() == [[1.5]]


def test_leaving_c_outside_d_ends_at_the_last_state_in_c():
    """TerminationCause STATE_NOT_IN_C_UNION_D reached by a flow: C = {x <= 1}, D = {x >= 5},
    f = 1. The arc ends at the crossing, at a state that is (exactly) still in C."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: x, lambda x: 1.0 - x[0], lambda x: x[0] - 5.0)
    sol = solve_hybrid(system, [0.0], T=10.0, J=5)
    assert sol.termination_cause is TerminationCause.LEFT_FLOW_AND_JUMP_SETS
    assert sol.arc.t[-1] == pytest.approx(1.0, abs=1e-12) and system.flow_set(sol.final_state) >= 0.0
    verify_domain(system, sol.arc)


# --- flows only, jumps only ---------------------------------------------------------------------


def test_only_jumps_until_j():
    """HybridSystemTest.testOnlyJumps: C empty, D everything, g = -x from 1, jspan [0, 10]: x
    alternates 1, -1 and the run ends because j reached J = 10, although those ten jumps also
    took no flow time (the Zeno rule's window)."""
    system = HybridSystem(lambda x: np.zeros(1), lambda x: -x, NOWHERE, EVERYWHERE)
    sol = solve_hybrid(system, [1.0], T=1.0, J=10)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED and sol.success
    assert np.all(sol.arc.x[0::2] == 1.0) and np.all(sol.arc.x[1::2] == -1.0) and sol.arc.j[-1] == 10
    verify_domain(system, sol.arc)


def test_only_flows():
    """HybridSystemTest.testOnlyFlows: C everything, D empty, f = 2 from 0: x = 2 t until T."""
    system = HybridSystem(lambda x: np.full(1, 2.0), lambda x: np.full(1, np.nan), EVERYWHERE, NOWHERE)
    sol = solve_hybrid(system, [0.0], T=1.0, J=10)
    assert sol.termination_cause is TerminationCause.TIME_REACHED and sol.arc.jump_count == 0
    np.testing.assert_allclose(sol.arc.x[:, 0], 2 * sol.arc.t, rtol=0, atol=1e-8)


# --- limits and termination causes --------------------------------------------------------------


def test_t_limit():
    """TerminationCauseTest.testContinuousTimeLeftTSpan: the arc ends at t = T exactly; a jump
    due at t = T is not taken (the timer C = {x <= 1}, D = {x >= 1} reaches D at t = T = 1)."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1), lambda x: 1.0 - x[0], lambda x: x[0] - 1.0)
    sol = solve_hybrid(system, [0.0], T=1.0, J=10)
    assert sol.termination_cause is TerminationCause.TIME_REACHED and sol.arc.t[-1] == pytest.approx(1.0)
    assert sol.arc.jump_count == 0
    sol = solve_hybrid(system, [0.0], T=2.5, J=10)
    assert sol.termination_cause is TerminationCause.TIME_REACHED and sol.arc.t[-1] == 2.5
    assert sol.arc.jump_count == 2


def test_j_limit():
    """TerminationCauseTest.testDiscreteTimeLeftJSpan: the arc ends right after the J-th jump."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.zeros(1), lambda x: 1.0 - x[0], lambda x: x[0] - 1.0)
    sol = solve_hybrid(system, [0.0], T=100.0, J=3)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED
    assert sol.arc.j[-1] == 3 and sol.final_state[0] == 0.0 and sol.arc.t[-1] == pytest.approx(3.0)


@pytest.mark.parametrize("limits, cause", [(dict(T=0.0, J=5), TerminationCause.TIME_REACHED),
                                           (dict(T=5.0, J=0), TerminationCause.JUMPS_REACHED)])
def test_limits_take_precedence_over_leaving_c_and_d(limits, cause):
    """``TerminationCause.getCause`` checks T and J before C ∪ D: an initial state in neither set
    with T = 0 (or J = 0) ends because the limit is reached."""
    sol = solve_hybrid(HybridSystem(lambda x: x, lambda x: x, NOWHERE, NOWHERE), [1.0], **limits)
    assert sol.termination_cause is cause and sol.arc.t.size == 1


def test_non_finite_jump_map():
    """TerminationCauseTest.testInfinite / testNaN: a non-finite state ends the solution (the
    non-finite post-jump state itself is not recorded)."""
    system = HybridSystem(lambda x: np.ones(1), lambda x: np.full(1, np.inf), lambda x: 1.0 - x[0],
                          lambda x: x[0] - 1.0)
    sol = solve_hybrid(system, [0.0], T=5.0, J=5)
    assert sol.termination_cause is TerminationCause.NON_FINITE_STATE and np.isfinite(sol.arc.x).all()


def test_finite_time_blowup():
    """HyEQsolverTest.testFiniteTimeBlowup: f = x^2 from x0 = (0, 1, 1, 0) escapes at t = 1.
    HyEQ reports STATE_IS_NAN (MATLAB's ode45 runs on into NaN); here the integrator's step
    collapses first and the run ends FINITE_ESCAPE, not as a solver failure."""
    system = HybridSystem(lambda x: x**2, lambda x: x, EVERYWHERE, NOWHERE)
    sol = solve_hybrid(system, [0.0, 1.0, 1.0, 0.0], T=400.0, J=1)
    assert sol.termination_cause is TerminationCause.FINITE_ESCAPE and not sol.success
    assert sol.arc.t[-1] == pytest.approx(1.0, abs=1e-6) and np.max(sol.final_state) > 1e6
    assert sol.final_state[0] == 0.0 and sol.final_state[3] == 0.0


@pytest.mark.parametrize("x0, match", [
    ({"This": " is not numeric"}, "x0 must be a 1-D array of real numbers"),
    (np.ones((2, 2)), "x0 must be a non-empty 1-D array"),
    ([np.nan, np.nan], "x0 must be finite"),
])
def test_error_if_x0_not_valid(x0, match):
    """HyEQsolverTest.testErrorIfX0NotValid: not numeric, not a vector, NaN."""
    with pytest.raises(ValueError, match=match):
        solve_hybrid(hyeq_ball(), x0, T=1.0, J=1)


# --- the bouncing ball and the hybrid time domain -----------------------------------------------


def test_bouncing_ball_stays_above_ground():
    """HyEQsolverTest.testBouncingBallStaysAboveGround: from (h, v) = (-1.45e-37, -3.27e-18),
    in D, the ball jumps at t = 0 to a state in C \\ D and flows; it never jumps from outside D
    (the old solver jumped ten times at t = 0) and h stays above -1e-7."""
    system = hyeq_ball(0.9)
    sol = solve_hybrid(system, [-1.4492455619629799e-37, -3.2736386525349252e-18], T=1.0, J=10)
    assert sol.termination_cause is TerminationCause.JUMPS_REACHED
    assert np.count_nonzero(sol.arc.jump_times == 0.0) == 1
    assert np.all(sol.arc.x[:, 0] >= -1e-7)
    verify_domain(system, sol.arc)


def test_validity_of_hybrid_solution_domain():
    """HyEQsolverTest.testValidityOfHybridSolutionDomain: the ball with C = everything and
    D = {h <= 0, v <= 0}, from (1, 0), tspan [0, 10], jspan [0, 10]; also the bounce times against
    the closed form."""
    system = HybridSystem(
        flow_map=lambda x: np.array([x[1], -GRAVITY]),
        jump_map=lambda x: np.array([x[0], -0.9 * x[1]]),
        flow_set=EVERYWHERE,
        jump_set=lambda x: min(-x[0], -x[1]),
    )
    sol = solve_hybrid(system, [1.0, 0.0], T=10.0, J=10, rtol=1e-12, atol=1e-12)
    verify_domain(system, sol.arc)
    assert check_against_data(system, sol.arc, tol=1e-8).ok
    k = sol.arc.jump_count
    np.testing.assert_allclose(sol.arc.jump_times, ball_jump_times(0.9, 1.0, k), rtol=0, atol=1e-9)


def test_one_argument_functions():
    """HyEQsolverTest.test1ArgFunctions (``verifySolver``): f = x, g = 0.1 x, C = {|x| <= 2},
    D = {|x| >= 2} from (1, 0): a valid domain, jumps that apply g, and flows that follow f. |x|
    doubles to 2 by t = ln 2 and then grows from 0.2 to 2 in ln 10 after every jump."""
    system = HybridSystem(lambda x: x, lambda x: 0.1 * x, lambda x: 2.0 - np.linalg.norm(x),
                          lambda x: np.linalg.norm(x) - 2.0)
    sol = solve_hybrid(system, [1.0, 0.0], T=10.0, J=10, rtol=1e-10, atol=1e-12)
    arc = sol.arc
    verify_domain(system, arc)
    assert check_against_data(system, arc, tol=1e-8).ok
    np.testing.assert_allclose(arc.jump_times, math.log(2) + math.log(10) * np.arange(arc.jump_count),
                               rtol=0, atol=1e-8)
    for segment in arc.segments:  # x(t) = x(t_j) exp(t - t_j) along every flow
        expected = segment.x[0] * np.exp(segment.t - segment.t[0])[:, None]
        np.testing.assert_allclose(segment.x, expected, rtol=1e-8, atol=0)


def test_bouncing_ball_jump_times_match_the_closed_form():
    """HybridSystemTest.testBouncingBall (``hybrid.examples.BouncingBall`` from (1, 0), the height
    staying above -1e-2), with the bounce times checked against the closed form."""
    system = hyeq_ball(0.9)
    sol = solve_hybrid(system, [1.0, 0.0], T=1.0, J=10, rtol=1e-12, atol=1e-12)
    assert np.all(sol.arc.x[:, 0] > -1e-2)
    np.testing.assert_allclose(sol.arc.jump_times, ball_jump_times(0.9, 1.0, sol.arc.jump_count),
                               rtol=0, atol=1e-9)
    verify_domain(system, sol.arc)


def test_zeno_ball_stops_at_the_zeno_time():
    """The Zeno bouncing ball of HyEQ's examples, run without a jump limit: the bounces
    accumulate at t = t1 (1 + e) / (1 - e) and the run ends ZENO there."""
    e = 0.5
    system = hyeq_ball(e)
    sol = solve_hybrid(system, [1.0, 0.0], T=10.0, J=math.inf, rtol=1e-12, atol=1e-12)
    assert sol.termination_cause is TerminationCause.ZENO
    assert sol.arc.t[-1] == pytest.approx(math.sqrt(2 / GRAVITY) * (1 + e) / (1 - e), abs=1e-6)
    verify_domain(system, sol.arc)
