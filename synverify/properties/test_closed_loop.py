"""Short simulations of the hybrid closed loop of every quadruple of the design under test
(`eqn:hybrid_closed_loop1`; `2`, `3` for the smooth and backstepping quadruples): the Lyapunov
argument of Theorems 1–3 checked along every computed hybrid arc."""

import numpy as np
from hypothesis import event, given, seed, settings, strategies as st

from synverify.pytest_plugin import examples
from synverify.simulation.arcs import TerminationCause
from synverify.strategies import describe_state, quadruple_states

from ._support import critical_points, horizon, require, rounding, simulation

__all__ = ["test_c3_V_does_not_increase_along_solutions", "test_V_drops_by_delta_at_every_jump_of_a_solution"]

# Far-away starts are left out: there V is huge and μ, a difference of two such values, is
# below float resolution, so the jump logic would be deciding on rounding noise.
START_REGIONS = ("bulk", "boundary", "critical")
SIMULATIONS = settings(max_examples=examples(0.2), deadline=None)
SEED = 20240101


def _shared_starts(test):
    """Under a derandomized profile (the default, CI) both properties draw their starts from one
    seed, so they mostly draw the same starts and each arc is computed once (see
    :func:`~synverify.properties._support.simulation`); a random profile keeps them random."""
    return seed(SEED)(test) if settings.default.derandomize else test


def _start(q, data):
    return data.draw(quadruple_states(q, regions=START_REGIONS, offsets=("on", "near"),
                                      critical=critical_points(q)), label="start")


def _at(q, arc, k):
    return f"t = {arc.t[k]:.6g}, j = {arc.j[k]}, {describe_state(q, arc.x[k])}"


@_shared_starts
@SIMULATIONS
@given(data=st.data())
def test_c3_V_does_not_increase_along_solutions(synverify_design, synverify_quadruple, data):
    """The proof of Theorem 1 (Theorems 2, 3 alike) along a solution: by C3 V does not increase
    during flows (`eqn:dot_V`), and with the drop of δ at each jump (`eqn:V^+`) there are at
    most V(z₀)/δ jumps. The simulation must reach its horizon or the jump limit (an arc that
    spends the work limit is checked as far as it got)."""
    q = synverify_quadruple
    z0 = _start(q, data)
    T = horizon(synverify_design)
    sol = simulation(q, z0, T)
    if sol.termination_cause is TerminationCause.WORK_LIMIT_REACHED:
        event("the simulation spent its work limit")
    else:
        require(0.0 if sol.success else -1.0, "the simulation reaches T", q, z0,
                f"{sol.termination_cause.name}: {sol.message}", scale=0)
    arc = sol.arc
    V = q.compiled().V(arc.x)
    V0 = float(V[0])
    # along flows V is exact up to the integrator's error, ~2·rtol·V (rtol = 1e-8)
    flow_tol = 1e-6 * (1 + abs(V0))
    same_j = np.diff(arc.j) == 0
    if same_j.any():
        rise = np.where(same_j, np.diff(V), -np.inf)
        k = int(np.argmax(rise))
        require(flow_tol - rise[k], "C3 along solutions: V non-increasing during flows (eqn:dot_V)",
                q, z0, f"V rises by {rise[k]:.3g} at {_at(q, arc, k)}", scale=1 + abs(V0))
    # (the arc stops at MAX_JUMPS jumps: the bound is then checked on the jumps it made)
    require(V0 / q.delta + 1e-9 - arc.jump_count, "J ≤ V(z₀)/δ (proof of Theorem 1)", q, z0,
            f"{arc.jump_count} jumps in {arc.t[-1]:g} s, V(z₀)/δ = {V0 / q.delta:.4g}", scale=0)


@_shared_starts
@SIMULATIONS
@given(data=st.data())
def test_V_drops_by_delta_at_every_jump_of_a_solution(synverify_design, synverify_quadruple, data):
    """`eqn:V^+` along a solution: every jump lowers V by at least δ and leaves μ_{V,Θ} = 0
    (`eqn:def_G_theta`), so the solution flows on after it (`eqn:def_F_set`)."""
    q = synverify_quadruple
    cq = q.compiled()
    z0 = _start(q, data)
    arc = simulation(q, z0, horizon(synverify_design)).arc
    if not arc.jump_count:
        return
    before, after = arc.x[arc.jumps], arc.x[arc.jumps + 1]
    V_before, V_after = cq.V(before), cq.V(after)
    # a jump is taken where μ ≥ δ − 1e-9 (the solver's event location): V⁺ = V − μ
    tol = 1e-9 + rounding(q, "V")(before) + rounding(q, "V")(after)
    drops = V_before - V_after
    i = int(np.argmin(drops - q.delta + tol))
    require(drops[i] - q.delta + tol[i], "V drops by δ at a jump (eqn:V^+)", q, z0,
            f"drop {drops[i]:.6g} < δ = {q.delta:g} at {_at(q, arc, arc.jumps[i])}", scale=q.delta)
    mu = cq.mu(after)
    tol_mu = rounding(q, "V")(after)
    i = int(np.argmax(np.abs(mu) - tol_mu))
    require(tol_mu[i] - abs(mu[i]), "μ = 0 after a jump (eqn:def_G_theta)", q, z0,
            f"μ(x⁺, θ⁺) = {mu[i]:.3g} after the jump at {_at(q, arc, arc.jumps[i])}",
            scale=tol_mu[i] or 1.0)
