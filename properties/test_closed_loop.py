"""Closed-loop claims of the navigation instance on short simulations of
`eqn:hybrid_closed_loop1` (and `2`, `3` for the smooth and backstepping quadruples): no collision
and convergence (Theorem 1, Prop. 3), and the barrier bound that keeps p off the obstacle. The
Lyapunov argument itself (V non-increasing during flows, the drop of δ at jumps, J ≤ V(z₀)/δ)
is checked for any design by ``synverify.properties.test_closed_loop``."""

import numpy as np
from hypothesis import given, settings, strategies as st

from synverify.navigation.analysis import boundary_normal_velocity_min
from synverify.pytest_plugin import examples
from synverify.simulation.closed_loop import initial_state, simulate
from synverify.navigation.strategies import positions, states
from synverify.strategies import describe_state

from . import _paper
from ._support import require

# LSODA, the package default, can take a trial step across the thin barrier band into the
# obstacle, where V_nav is undefined, and the arc then ends NON_FINITE_STATE (paper preset,
# p₀ = (0, 16)); DOP853 steps through these closed loops without that failure.
METHOD = "DOP853"
# Far-away starts are left out: there V ≳ 10¹² and μ, a difference of two such values, is
# below float resolution, so the jump logic would be deciding on rounding noise.
START_REGIONS = ("bulk", "boundary", "critical")
SIMULATIONS = settings(max_examples=examples(0.25), deadline=None)


def horizon(params):
    """Thirty time constants 1/k_p of the position dynamics ṗ = −k_p∇_p𝒱 (at most 20 s)."""
    return min(20.0, 30.0 / params.k_p)


def _simulate(q, z0, params):
    sol = simulate(q, z0, horizon(params), method=METHOD)
    require(0.0 if sol.success else -1.0, "the simulation reaches T", q, z0,
            f"{sol.termination_cause.name}: {sol.message}")
    return sol


def _at(q, arc, k):
    return f"t = {arc.t[k]:.6g}, j = {arc.j[k]}, {describe_state(q, arc.x[k])}"


@SIMULATIONS
@given(data=st.data())
def test_hybrid_controller_never_enters_the_margin(synverify_design, synverify_params, data):
    """Theorem 1 with Prop. 3 (T holds): 𝒳 is forward invariant, d_o(p(t)) ≥ ε along the arc."""
    q, params = synverify_design.hybrid, synverify_params
    z0 = data.draw(states(q, params, regions=START_REGIONS), label="start")
    arc = _simulate(q, z0, params).arc
    h = q.compiled().h(arc.x)[:, 0]
    k = int(np.argmin(h))
    # integrator error: rtol 1e-8 of ‖p‖ (the starts on ∂𝒳 themselves round to |h| ≲ 1e-15)
    tol = 1e-8 * (1 + np.linalg.norm(params.obstacle_center) + params.obstacle_radius + params.epsilon)
    # Theorem 1 asks f + gκ ∈ T_𝒳 on ∂𝒳; Prop. 3's choices do not imply it, so say whether it holds
    normal = boundary_normal_velocity_min(params)
    hypothesis_t = (f"Theorem 1's tangent-cone hypothesis holds (min normal speed on ∂𝒳 {normal:.4g})"
                    if normal >= 0 else f"Theorem 1's tangent-cone hypothesis FAILS for this design: "
                    f"min normal speed on ∂𝒳 = {normal:.4g} < 0, i.e. ϱ|φ'(ε)| < ‖p_o − p_d‖ + r_o + ε")
    require(h[k] + tol, "no collision (Theorem 1: d_o ≥ ε)", q, z0,
            f"d_o − ε = {h[k]:.3g} < 0 at {_at(q, arc, k)}; {hypothesis_t}", scale=params.epsilon)


@SIMULATIONS
@given(data=st.data())
def test_barrier_stays_below_V0_along_solutions(synverify_quadruple, synverify_params, data):
    """Proof of Theorem 1 (Thms 2, 3 alike) for the navigation instance: ϱφ(d_o) ≤ V ≤ V(z₀)
    along the arc keeps p off the obstacle ("bounded by the initial conditions", §IV-B)."""
    q, params = synverify_quadruple, synverify_params
    z0 = data.draw(states(q, params, regions=START_REGIONS, offsets=("on", "near")), label="start")
    arc = _simulate(q, z0, params).arc
    V0 = float(q.compiled().V(arc.x[:1])[0])
    # along flows V is exact up to the integrator's error, ~2·rtol·V (rtol = 1e-8)
    flow_tol = 1e-6 * (1 + V0)
    barrier = params.rho * _paper.phi(params, _paper.d_o(params, arc.x[:, :2]))
    k = int(np.argmax(barrier))
    require(V0 + flow_tol - barrier[k], "ϱφ(d_o) ≤ V(z₀): no collision (§IV-B)", q, z0,
            f"ϱφ(d_o) = {barrier[k]:.6g} > V(z₀) = {V0:.6g} at {_at(q, arc, k)}", scale=1 + V0)


@SIMULATIONS
@given(data=st.data())
def test_hybrid_controller_approaches_p_d(synverify_design, synverify_params, data):
    """Theorem 1 (𝒜 = (p_d, 0) GAS) over a short horizon from θ₀ = 0: V and ‖p − p_d‖ both
    decrease (p settles in 1/k_p; θ decays slowly, at rate k_θγ_θ)."""
    q, params = synverify_design.hybrid, synverify_params
    p0 = data.draw(positions(params, START_REGIONS), label="p₀")
    z0 = initial_state(q, p0)
    arc = _simulate(q, z0, params).arc
    pd = np.asarray(params.destination, float)
    d0, dT = float(np.linalg.norm(p0 - pd)), float(np.linalg.norm(arc.x[-1, :2] - pd))
    V = q.compiled().V(arc.x[[0, -1]])
    # below the integrator's resolution (atol 1e-10, rtol 1e-8 of ‖p_d‖) p₀ is p_d itself:
    # there the claim is only that p stays put
    resolution = 1e-6 * (1 + np.linalg.norm(pd))
    if d0 <= resolution:
        require(resolution - dT, "𝒜 is an equilibrium (Theorem 1)", q, z0,
                f"from p₀ next to p_d, ‖p − p_d‖ = {dT:.3g} after {horizon(params):g} s")
        return
    require(d0 - dT, "convergence toward p_d (Theorem 1)", q, z0,
            f"‖p − p_d‖ went from {d0:.6g} to {dT:.6g} in {horizon(params):g} s", strict=True)
    require(V[0] - V[1], "V decreases along the solution (Theorem 1)", q, z0,
            f"V went from {V[0]:.6g} to {V[1]:.6g} in {horizon(params):g} s", strict=True)
