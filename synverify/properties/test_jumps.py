"""Jumps of the hybrid closed loops (`eqn:hybrid_closed_G`, `eqn:def_G_theta`): Theorem 1's
decrease `eqn:V^+`, and where a jump lands (`eqn:def_F_set`, `eqn:def_J_set`), for every
quadruple of the design under test."""

import numpy as np
from hypothesis import assume, given, strategies as st

from synverify.simulation.closed_loop import hybrid_closed_loop
from synverify.strategies import quadruple_states

from ._support import critical_points, require, rounding

__all__ = ["test_V_drops_by_delta_across_a_jump", "test_a_jump_lands_in_the_flow_set_with_mu_zero"]


def _states(q):
    return quadruple_states(q, critical=critical_points(q))


@given(data=st.data())
def test_V_drops_by_delta_across_a_jump(synverify_quadruple, data):
    """`eqn:V^+`: V(x⁺, θ⁺) ≤ V(x, θ) − δ for every (x, θ) in the jump set 𝒥 = {μ_{V,Θ} ≥ δ}
    (`eqn:def_J_set`)."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    z = data.draw(_states(q), label="z")
    mu = cq.mu(z[None])[0]
    assume(mu >= q.delta)
    after = hybrid_closed_loop(q).jump_map(z)
    Z = np.vstack([z, after])
    V, V_after = cq.V(Z)
    # V⁺ = min over Θ is computed like V itself: V − μ up to the rounding of the two values
    tol = float(rounding(q, "V")(Z).sum())
    require(V - q.delta - V_after + tol, "Theorem 1's jump decrease (eqn:V^+)", q, z,
            f"V = {V:.10g}, V⁺ = {V_after:.10g}, drop {V - V_after:.6g} < δ = {q.delta:g}",
            scale=q.delta)


@given(data=st.data())
def test_a_jump_lands_in_the_flow_set_with_mu_zero(synverify_quadruple, data):
    """`eqn:hybrid_closed_G`, `eqn:def_G_theta`: x⁺ = x, θ⁺ ∈ Θ and μ(x⁺, θ⁺) = 0 ≤ δ, so the
    state after a jump is in the flow set (`eqn:def_F_set`) and not in the jump set (no second
    jump at the same instant)."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    z = data.draw(_states(q), label="z")
    after = hybrid_closed_loop(q).jump_map(z)
    n = q.n
    theta_gap = float(np.min(np.max(np.abs(cq.theta_values - after[n:]), axis=1)))
    require(-float(np.max(np.abs(after[:n] - z[:n]))), "x⁺ = x (eqn:hybrid_closed_G)", q, z,
            f"the jump moved x to {np.array2string(after[:n])}")
    require(-theta_gap, "θ⁺ ∈ Θ (eqn:def_G_theta)", q, z, f"θ⁺ = {after[n:]} is {theta_gap:.3g} from Θ")
    mu_after = cq.mu(after[None])[0]
    # μ⁺ = V(x, θ⁺) − min_θ̄ V(x, θ̄) with θ⁺ the minimizer: 0 up to the rounding of V there
    tol = float(rounding(q, "V")(after[None])[0])
    require(tol - abs(mu_after), "μ = 0 after a jump (eqn:def_G_theta, eqn:def_F_set)", q, z,
            f"μ(x⁺, θ⁺) = {mu_after:.3g} (δ = {q.delta:g}, rounding tolerance {tol:.3g})",
            scale=tol or 1.0)
