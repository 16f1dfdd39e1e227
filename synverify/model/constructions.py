"""The constructions of Prop. 1 (smoothing) and Prop. 2 (backstepping): quadruple → quadruple.

Each construction also extends the dissipation certificate block-wise, exactly as the proofs
`eqn:prop_kappa_s` and `eqn:prop_kappa_b` do, and records how base points lift. The symbolic
part of each depends on the base's expressions alone and is kept in the persistent cache
(:func:`~synverify.model.quadruple.cached_expressions`).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..errors import ModelError
from .compiled import vectorize
from .quadruple import Dissipation, Quadruple, cached_expressions, gradient, jacobian, symbolic_inputs

__all__ = ["smooth", "backstepping", "GAMMA_S", "K_ETA", "GAMMA_B", "K_B"]

GAMMA_S, K_ETA = sp.symbols("gamma_s k_eta", positive=True)
GAMMA_B, K_B = sp.symbols("gamma_b k_b", positive=True)


def _box_halfwidth(fn, q, seed=0, n=4096):
    """A search half-width for new coordinates: twice the 95th percentile of |fn| over q's box."""
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    Z = lo + (hi - lo) * np.random.default_rng(seed).random((n, len(lo)))
    vals = np.abs(fn(Z))
    vals = vals[np.isfinite(vals)]
    return max(1.0, 2.0 * float(np.percentile(vals, 95))) if vals.size else 1.0


def _extended_box(q, halfwidth, count):
    lo, hi = (np.asarray(b, float) for b in q.search_box)
    n = q.n
    ext_lo = np.concatenate([lo[:n], -halfwidth * np.ones(count), lo[n:]])
    ext_hi = np.concatenate([hi[:n], halfwidth * np.ones(count), hi[n:]])
    return ext_lo, ext_hi


def _smooth_expressions(q: Quadruple):
    """η, ẋ, κ_s, V_s, (w_s, Q_s) and the lift of Prop. 1 from q's expressions alone."""
    dec = q.decomposition
    s = dec.sigma.rows
    eta = sp.Matrix(sp.symbols(f"eta1:{s + 1}", real=True))
    kbar = dec.varsigma + dec.Upsilon * eta
    eta_tilde = eta - dec.sigma
    x_dot = q.f + q.g * kbar
    D_t_sigma = jacobian(dec.sigma, q.x) * x_dot + jacobian(dec.sigma, q.theta) * q.varpi
    grad_x_V = gradient(q.V, q.x)
    kappa_s = -K_ETA * eta_tilde + D_t_sigma - dec.Upsilon.T * q.g.T * grad_x_V / GAMMA_S
    V_s = q.V + GAMMA_S / 2 * (eta_tilde.T * eta_tilde)[0, 0]
    dissipation = None
    if q.dissipation is not None:
        dissipation = (q.dissipation.w.col_join(eta_tilde),
                       sp.diag(q.dissipation.Q, -GAMMA_S * K_ETA * sp.eye(s)))
    # (x, θ) ↦ (x, η = σ(x, θ), θ): how 𝒜 and Ψ_V lift to 𝒜_s, Ψ_{V_s} (eqn:def_A_s)
    lift = sp.Matrix(list(q.x)).col_join(dec.sigma).col_join(sp.Matrix(list(q.theta)))
    return eta, x_dot, kappa_s, V_s, dissipation, lift


def smooth(q: Quadruple, gamma_s: float, k_eta: float, delta_s: float) -> Quadruple:
    """(V_s, κ_s, ϖ, Θ) of Prop. 1 (`eqn:def_V_s`, `eqn:def_kappa_s`) for system `eqn:smooth_affine_system`.

    Requires the decomposition κ = ς + Υσ of ``q``. The new state is x_s = (x, η).
    """
    if q.decomposition is None:
        raise ModelError("smooth: the quadruple has no decomposition κ = ς + Υσ (eqn:kappa_decomp)")
    dec = q.decomposition
    s = dec.sigma.rows
    eta, x_dot, kappa_s, V_s, dissipation, lift = cached_expressions(
        "smooth", symbolic_inputs(q), lambda: _smooth_expressions(q), sources=(__file__,))
    parameters = {**q.parameters, GAMMA_S: float(gamma_s), K_ETA: float(k_eta)}
    sigma_fn = vectorize(list(dec.sigma), q.coordinates, q.parameters)
    desired = vectorize(list(lift), q.coordinates, q.parameters)(np.asarray(q.desired, float))
    return Quadruple(
        name="smooth", x=tuple(q.x) + tuple(eta), theta=q.theta,
        f=x_dot.col_join(sp.zeros(s, 1)), g=sp.zeros(q.n, s).col_join(sp.eye(s)),
        V=V_s, kappa=kappa_s, varpi=q.varpi, Theta=q.Theta, delta=float(delta_s),
        desired=tuple(tuple(map(float, row)) for row in desired), domain=q.domain,
        manifold=q.manifold, periodic=q.periodic,
        parameters=parameters, search_box=_extended_box(q, _box_halfwidth(sigma_fn, q), s),
        decomposition=None, dissipation=None if dissipation is None else Dissipation(*dissipation),
        base=q, lift=lift)


def _backstepping_expressions(qs: Quadruple):
    """u, κ̄, ẋ_b, κ_b, V_b, (w_b, Q_b) and the lift of Prop. 2 from the expressions of ``qs``
    and of its base."""
    q = qs.base
    dec, n, m = q.decomposition, q.n, q.m
    eta = sp.Matrix(qs.x[n:])
    u = sp.Matrix(sp.symbols(f"u1:{m + 1}", real=True))
    kbar = dec.varsigma + dec.Upsilon * eta
    x_dot = q.f + q.g * u
    D_t_kbar = jacobian(kbar, q.x) * x_dot + dec.Upsilon * qs.kappa
    kappa_b = -K_B * (u - kbar) + D_t_kbar - q.g.T * gradient(q.V, q.x) / GAMMA_B
    V_b = qs.V + GAMMA_B / 2 * ((u - kbar).T * (u - kbar))[0, 0]
    dissipation = None
    if qs.dissipation is not None:
        dissipation = (qs.dissipation.w.col_join(u - kbar),
                       sp.diag(qs.dissipation.Q, -GAMMA_B * K_B * sp.eye(m)))
    ns = qs.n
    # (x, θ) ↦ (x, η = σ, u = κ̄(x, σ), θ): how 𝒜 and Ψ_V lift to 𝒜_b (eqn:def_A_b)
    lifted_eta = qs.lift[q.n:ns, :]
    lift = (qs.lift[:ns, :].col_join(kbar.subs(dict(zip(eta, lifted_eta))))
            .col_join(sp.Matrix(list(q.theta))))
    return u, kbar, x_dot.col_join(qs.kappa).col_join(sp.zeros(m, 1)), kappa_b, V_b, dissipation, lift


def backstepping(qs: Quadruple, gamma_b: float, k_b: float, delta_b: float) -> Quadruple:
    """(V_b, κ_b, ϖ, Θ) of Prop. 2 (`eqn:def_V_b`, `eqn:def_kappa_b`) for `eqn:backstepping_affine_system`.

    ``qs`` is a quadruple returned by :func:`smooth`; the new state is x_b = (x, η, u).
    """
    q = qs.base
    if q is None or qs.name != "smooth":
        raise ModelError("backstepping: expects the quadruple returned by smooth()")
    m, ns = q.m, qs.n
    u, kbar, f_b, kappa_b, V_b, dissipation, lift = cached_expressions(
        "backstepping", (symbolic_inputs(qs), symbolic_inputs(q)),
        lambda: _backstepping_expressions(qs), sources=(__file__,))
    parameters = {**qs.parameters, GAMMA_B: float(gamma_b), K_B: float(k_b)}
    kbar_fn = vectorize(list(kbar), qs.coordinates, qs.parameters)
    desired = vectorize(list(lift), q.coordinates, q.parameters)(np.asarray(q.desired, float))
    return Quadruple(
        name="backstepping", x=tuple(qs.x) + tuple(u), theta=q.theta, f=f_b,
        g=sp.zeros(ns, m).col_join(sp.eye(m)),
        V=V_b, kappa=kappa_b, varpi=q.varpi, Theta=q.Theta, delta=float(delta_b),
        desired=tuple(tuple(map(float, row)) for row in desired), domain=q.domain,
        manifold=q.manifold, periodic=q.periodic,
        parameters=parameters, search_box=_extended_box(qs, _box_halfwidth(kbar_fn, qs), m),
        decomposition=None, dissipation=None if dissipation is None else Dissipation(*dissipation),
        base=q, lift=lift)
