"""The Runge–Kutta solvers' flows of a `_FlowField` (issue 12; DOP853's stepped by our own
`dop853.Dop853`): nfev counts every evaluation, the work limit and the non-finite
diagnosis hold, and a wrong value of the flow map gets its clear error (that the flows stay
solve_ivp's bit for bit: tests/test_hybrid_solver.py)."""

import math
import re

import numpy as np
import pytest

from synverify.simulation.arcs import TerminationCause
from synverify.simulation.hybrid import HybridSystem, solve_hybrid


@pytest.mark.parametrize("method", ["RK23", "RK45", "DOP853"])
@pytest.mark.parametrize("bad_call", [1, 5, 16])  # at construction, in a step, in DOP853's dense output
@pytest.mark.parametrize("bad_value", [np.array([1.0]), 1.0, np.ones(3)])
def test_a_wrong_shaped_value_is_refused_with_its_shape_at_any_call(method, bad_call, bad_value):
    calls = []

    def flow(x):
        calls.append(1)
        return np.array([1.0, 0.0]) if len(calls) != bad_call else bad_value

    system = HybridSystem(flow_map=flow, jump_map=lambda x: x, flow_set=None, jump_set=lambda x: -1.0)
    with pytest.raises(ValueError, match=re.escape(f"shape (2,), got {np.shape(bad_value)}")):
        solve_hybrid(system, [0.0, 0.0], T=10.0, J=1, method=method)
    assert len(calls) == bad_call


@pytest.mark.parametrize("method", ["RK23", "DOP853"])
def test_nfev_counts_every_flow_map_evaluation_of_the_run(method):
    """A bouncing ball: solve_hybrid's nfev is the number of calls of flow_map (every flow's)."""
    calls = []

    def flow(x):
        calls.append(1)
        return np.array([x[1], -9.81])

    ball = HybridSystem(flow_map=flow, jump_map=lambda x: np.array([x[0], -0.5 * x[1]]),
                        flow_set=lambda x: x[0], jump_set=lambda x: min(-x[0], -x[1]))
    sol = solve_hybrid(ball, [1.0, 0.0], T=2.0, J=6, method=method)
    assert sol.arc.jump_count == 6 and sol.nfev == len(calls) > 0


def test_the_work_limit_still_ends_a_stiff_flow_under_dop853():
    stiff = HybridSystem(flow_map=lambda x: -1e6 * (x - 1.0), jump_map=lambda x: x,
                         flow_set=lambda x: 1.0, jump_set=lambda x: -1.0)
    sol = solve_hybrid(stiff, [0.0], T=10.0, J=math.inf, method="DOP853", max_nfev=5_000)
    assert sol.termination_cause is TerminationCause.WORK_LIMIT_REACHED and sol.nfev == 5_000


def test_a_non_finite_value_is_named_under_dop853():
    """The checked re-run (`_CheckedFlowField`) is called directly by the solver too."""
    system = HybridSystem(flow_map=lambda x: np.array([1.0 / (1.0 - x[0]) if x[0] < 1.0 else np.nan]),
                          jump_map=lambda x: x, flow_set=None, jump_set=lambda x: -1.0)
    sol = solve_hybrid(system, [0.0], T=5.0, J=1, method="DOP853")
    assert sol.termination_cause is TerminationCause.NON_FINITE_STATE
    assert "flow_map(x) = [nan]" in sol.message
