"""Definition 1 (C1–C4) and Assumption 1 on every quadruple of the design under test.

Each property runs on the nominal quadruple (Theorem 1) and on the smooth (Prop. 1) and
backstepping (Prop. 2) quadruples when the design has them (fixture ``synverify_quadruple``),
each relative to its own 𝒜 and δ, from the quadruple alone: states in 𝒳 × ℝʳ are drawn by
:func:`synverify.strategies.quadruple_states`.
"""

import numpy as np
import pytest
from hypothesis import event, given, settings, strategies as st

from synverify.pytest_plugin import examples
from synverify.strategies import describe_state, free_coordinates, quadruple_states

from ._support import at_A_tolerance, critical_points, equilibria, require, rounding, undesired

__all__ = ["test_c1_V_leaves_every_level_along_rays", "test_c2_V_vanishes_on_A", "test_c2_positive_definite_wrt_A",
           "test_c3_V_does_not_increase_along_flows", "test_c4_gap_at_every_equilibrium_found",
           "test_a1_sigma_bound_at_the_critical_points_of_the_base"]

RAY = (1e4, 1e5, 1e6)
"""Distances along a ray, in box scales, where C1 looks at V."""

EQUILIBRIUM_ITERATIONS = 15
"""Iterations of :func:`~synverify.search.optimize.find_equilibria` from one drawn start."""


def _states(q, **kwargs):
    return quadruple_states(q, critical=critical_points(q), **kwargs)


def _starts(q):
    """Starts for the equilibrium searches: at and next to the equilibria found once (on or near
    the lifted manifold for a construction), or anywhere in the search box."""
    return quadruple_states(q, regions=("critical", "bulk"), offsets=("on", "near"), critical=equilibria(q))


def _level(q):
    """c*: the largest finite V over the Sobol points of 𝒳 in the search box (cached)."""
    key = "synverify.properties.c1_level"
    if key not in q.cache:
        from synverify.search.sampling import domain_points

        cq = q.compiled()
        V = cq.V(domain_points(cq, 256, 3))
        q.cache[key] = float(np.max(V[np.isfinite(V)], initial=0.0))
    return q.cache[key]


@given(data=st.data())
def test_c1_V_leaves_every_level_along_rays(synverify_quadruple, data):
    """C1 (Def. 1: every sublevel set {V ≤ c} is compact), on samples: along a ray from a state
    of 𝒳 in the coordinates where 𝒳 × ℝʳ is unbounded, V at 10⁴, 10⁵ and 10⁶ box scales is
    finite or +∞, and at the farthest exceeds c* = the largest V over Sobol points of 𝒳 in the
    search box — so {V ≤ c*}, which holds all of them, does not reach out there. (V need not
    increase monotonically along a ray: C1 asks only that it leaves every level.)"""
    from synverify.search.worst import box_scale
    from synverify.strategies import into_domain

    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    free = free_coordinates(q)
    if not free.any():
        pytest.skip("𝒳 × ℝʳ is bounded in every coordinate: every closed sublevel set is compact")
    z = data.draw(_states(q, regions=("bulk", "critical")), label="z")
    direction = np.zeros(q.n + q.r)
    direction[free] = data.draw(st.lists(st.floats(-1.0, 1.0), min_size=int(free.sum()),
                                         max_size=int(free.sum())), label="direction")
    norm = float(np.linalg.norm(direction))
    if norm < 1e-3:
        event("direction too short to point anywhere")
        return
    direction /= norm
    points = [into_domain(q, z + t * box_scale(q) * direction) for t in RAY]
    if any(p is None for p in points):
        event("the ray leaves 𝒳")
        return
    V = cq.V(np.array(points))
    level = _level(q)
    far = points[-1]
    require(-1.0 if np.isnan(V).any() else 0.0, "C1 (Def. 1: compact sublevel sets)", q, far,
            f"V is NaN along the ray from {describe_state(q, z)}: {V}", scale=0)
    require(V[-1] - level, "C1 (Def. 1: compact sublevel sets)", q, far,
            f"V = {V[-1]:.6g} at {RAY[-1]:g} box scales is not above the box level c* = {level:.6g}, "
            f"so {{V ≤ c*}} reaches out there (ray from {describe_state(q, z)})",
            scale=1 + abs(level), strict=True)


def test_c2_V_vanishes_on_A(synverify_quadruple):
    """C2 (Def. 1): V = 0 at every point of 𝒜 (within the rounding tolerance of V there)."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    A = cq.desired
    V, tol = cq.V(A), rounding(q, "V")(A)
    for z, v, t in zip(A, V, tol, strict=True):
        require(t - abs(v) if np.isfinite(v) else -1.0, "C2 (Def. 1: V = 0 on 𝒜)", q, z,
                f"V = {v:.6g} (rounding tolerance {t:.3g})")


@given(data=st.data())
def test_c2_positive_definite_wrt_A(synverify_quadruple, data):
    """C2 (Def. 1): V ≥ 0 on 𝒳 × ℝʳ and V > 0 off 𝒜: V exceeds its rounding tolerance (from
    the size of its terms) wherever the state is more than 10⁻⁶ (relative) from 𝒜; closer to
    𝒜 (where V rounds to 0) only V ≥ −tolerance is asked."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    z = data.draw(_states(q), label="z")
    Z = z[None]
    V, dist, tol = cq.V(Z)[0], cq.distance_to_desired(Z)[0], rounding(q, "V")(Z)[0]
    if dist > at_A_tolerance(q):
        require(V - tol, "C2 (Def. 1: V positive definite w.r.t. 𝒜)", q, z,
                f"V = {V:.6g} at distance {dist:.3g} from 𝒜 (rounding tolerance {tol:.3g})",
                scale=tol or 1.0, strict=True)
    else:
        require(V + tol, "C2 (Def. 1: V ≥ 0)", q, z,
                f"V = {V:.6g} at distance {dist:.3g} from 𝒜 (rounding tolerance {tol:.3g})",
                scale=tol or 1.0)


@given(data=st.data())
def test_c3_V_does_not_increase_along_flows(synverify_quadruple, data):
    """C3 (Def. 1, `eqn:prop_kappa`): ⟨∇V, f + gκ⟩ ≤ 0 on 𝒳 × ℝʳ (with ϖ for θ), up to the
    rounding tolerance of the fused expression V̇, derived from the size of its terms."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    z = data.draw(_states(q), label="z")
    Z = z[None]
    v_dot, tol = cq.V_dot(Z)[0], rounding(q, "V_dot")(Z)[0]
    require(tol - v_dot, "C3 (eqn:prop_kappa)", q, z,
            f"V̇ = ⟨∇V, F⟩ = {v_dot:.6g} > 0 (rounding tolerance {tol:.2g})", scale=tol or 1.0)


def _equilibria(q, start):
    """Undesired equilibria of q's flow found from one start (in 𝒳, finite)."""
    from synverify.search.optimize import find_equilibria

    found = find_equilibria(q.compiled(), start[None], iterations=EQUILIBRIUM_ITERATIONS)
    if not len(found):
        event("no equilibrium found from this start")
    points = undesired(q, found)
    if len(found) and not len(points):
        event("converged to 𝒜")
    return points


@settings(max_examples=examples(0.2))
@given(data=st.data())
def test_c4_gap_at_every_equilibrium_found(synverify_quadruple, data):
    """C4 (Def. 1, `eqn:mu_V_delta`): μ_{V,Θ}(z) > δ at every undesired critical point z (a
    zero of the closed-loop flow F off 𝒜, a point of Ψ_V ∖ 𝒜) that
    :func:`~synverify.search.optimize.find_equilibria` finds from a start drawn at, next to
    (on or near the lifted manifold) or away from the critical points."""
    q, cq = synverify_quadruple, synverify_quadruple.compiled()
    start = data.draw(_starts(q), label="start")
    for z in _equilibria(q, start):
        event("converged to a point of Ψ_V ∖ 𝒜")
        mu = cq.mu(z[None])[0]
        require(mu - q.delta, "C4 (eqn:mu_V_delta)", q, z,
                f"μ_{{V,Θ}} = {mu:.8g} ≤ δ = {q.delta:g} at a point of Ψ_V ∖ 𝒜 (‖F‖ = "
                f"{np.linalg.norm(cq.F(z[None])[0]):.2g}; found from {describe_state(q, start)})",
                scale=q.delta, strict=True)


@settings(max_examples=examples(0.2))
@given(data=st.data())
def test_a1_sigma_bound_at_the_critical_points_of_the_base(synverify_quadruple, data):
    """Assumption 1 (`assum:sigma_bound`) as Prop. 1/2 use it: at every undesired critical
    point (x, θ) of the base quadruple found from a drawn start, c = max_θ̄∈Θ ½‖σ(x, θ) −
    σ(x, θ̄)‖² ≤ (δ − δ_*)/γ_s, the c_κ the construction's gap affords (`eqn:delta_V_s`:
    δ_* ≤ δ − γ_s c_κ; `eqn:delta_V_b` alike)."""
    from synverify.model.constructions import GAMMA_S

    q = synverify_quadruple
    if q.base is None:
        pytest.skip(f"Assumption 1 is a hypothesis of the constructions (Prop. 1/2); the {q.name} "
                    "quadruple is not one")
    if GAMMA_S not in q.parameters or q.base.decomposition is None:
        pytest.skip(f"the {q.name} quadruple was not built by synverify.model.constructions "
                    "(no γ_s or no decomposition κ = ς + Υσ of its base)")
    base = q.base
    bq = base.compiled()
    start = data.draw(_starts(base), label="start")
    affordable = (base.delta - q.delta) / q.parameters[GAMMA_S]
    for z in _equilibria(base, start):
        event("converged to a point of Ψ_V ∖ 𝒜 of the base")
        here = bq.sigma(z[None])[0]
        others = bq.sigma(np.array([np.concatenate([z[:base.n], t]) for t in bq.theta_values]))
        c = float(np.max(0.5 * np.sum((others - here) ** 2, axis=1)))
        # σ is evaluated twice at the same x: its squared differences carry ~1e-16·‖σ‖² rounding
        tol = 1e-12 * (1.0 + float(np.max(np.sum(others ** 2, axis=1))) + float(here @ here))
        require(affordable - c + tol, "Assumption 1 (assum:sigma_bound, eqn:delta_V_s)", base, z,
                f"max_θ̄ ½‖σ(x, θ) − σ(x, θ̄)‖² = {c:.8g} > (δ − δ_*)/γ_s = {affordable:.8g} "
                f"(δ = {base.delta:g}, δ_* = {q.delta:g}, γ_s = {q.parameters[GAMMA_S]:g}; "
                f"{q.name} quadruple)", scale=max(abs(affordable), tol))
