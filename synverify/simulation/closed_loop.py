"""Closed loops of a quadruple as hybrid systems (`eqn:hybrid_closed_loop1`, `2`, `3`).

The flow set is C = {μ_{V,Θ} ≤ δ}, the jump set D = {μ_{V,Θ} ≥ δ}, both as signed functions;
the jump map sets θ⁺ to a minimizer of V(x, ·) over Θ (`eqn:def_G_theta`) and keeps the rest.
C ∪ D covers every state, so leaving 𝒳 does not stop a simulation: whether the arc stays in
𝒳 is checked afterwards (the functions stay defined up to the obstacle itself).
"""

from __future__ import annotations

import numpy as np

from .hybrid import HybridSystem, Priority, solve_hybrid

__all__ = ["hybrid_closed_loop", "nonhybrid_closed_loop", "initial_state", "simulate"]


def hybrid_closed_loop(q, priority=Priority.JUMP) -> HybridSystem:
    """The hybrid closed loop of quadruple ``q`` on z = (x, θ)."""
    cq = q.compiled()
    n = q.n

    def jump_map(z):
        z = np.array(z, dtype=float)
        z[n:] = cq.theta_values[int(np.argmin(cq.V_over_Theta(z[None])[0]))]
        return z

    mu, delta = cq.mu_point, q.delta

    def jump_set(z):  # μ − δ: evaluated at every step and root-finder iterate
        return mu(z) - delta

    # C = {μ ≤ δ} is the closure of D's complement: one event (μ − δ upward) per solver step
    return HybridSystem(flow_map=cq.F_point, jump_map=jump_map, flow_set=None, jump_set=jump_set,
                        priority=priority)


def nonhybrid_closed_loop(q) -> HybridSystem:
    """u = κ_o(x) = ς(x) (the decomposition's θ-free part, `eqn:kappa_decomp2`): a plain ODE on
    z = (x, θ) with θ frozen and no jumps."""
    x_dot = q.compiled().nonhybrid_point
    if x_dot is None:
        raise ValueError("nonhybrid: the quadruple has no decomposition κ = ς + Υσ")

    def flow_map(z):
        return np.concatenate([x_dot(z), np.zeros(q.r)])

    return HybridSystem(flow_map=flow_map, jump_map=lambda z: z, flow_set=lambda z: 1.0,
                        jump_set=lambda z: -1.0)


def initial_state(q, x0, theta0=None):
    """A full initial state for ``q`` from base coordinates x₀ (and θ₀, default 0).

    For a constructed quadruple the extra coordinates start where the construction puts them
    at θ₀: η₀ = σ(x₀, θ₀) (= 0 here: the paper's η(0) = 0) and u₀ = κ̄(x₀, η₀).
    """
    base = q.base if q.base is not None else q
    x0 = np.asarray(x0, dtype=float)
    theta0 = np.zeros(q.r) if theta0 is None else np.atleast_1d(np.asarray(theta0, dtype=float))
    if x0.shape != (base.n,):
        raise ValueError(f"x0: expected {base.n} coordinates, got shape {x0.shape}")
    return q.lift_points(np.concatenate([x0, theta0])[None])[0]


MAX_NFEV = 500_000
"""Flow-map evaluations one simulation may spend: ~20× what a paper arc of 200 s needs; a stiff
closed loop (large gains far from the obstacle) ends WORK_LIMIT_REACHED instead of running on."""


def simulate(q, z0, T, J=10_000, *, controller="hybrid", rtol=1e-8, atol=1e-10, method="DOP853",
             max_nfev=MAX_NFEV):
    """Solve the closed loop of ``q`` from the full state z₀ (see :func:`initial_state`).

    ``controller`` is ``"hybrid"`` (the quadruple's own hybrid closed loop, whichever
    quadruple ``q`` is) or ``"nonhybrid"`` (u = κ_o(x), :func:`nonhybrid_closed_loop`).
    The default method is DOP853: LSODA's trial steps can land inside the obstacle, where V is
    undefined, and end the run as non-finite (e.g. from (0, 16) on the paper preset).
    """
    if controller not in ("hybrid", "nonhybrid"):
        raise ValueError(f"controller: {controller!r} is not 'hybrid' or 'nonhybrid'; pass the "
                         "smooth or backstepping quadruple itself as q")
    system = nonhybrid_closed_loop(q) if controller == "nonhybrid" else hybrid_closed_loop(q)
    return solve_hybrid(system, z0, T, J, rtol=rtol, atol=atol, method=method, max_nfev=max_nfev)
