"""Helpers shared by the navigation-only property modules: the claim check (the generic suite's
:func:`synverify.properties._support.require`) and the model at any parameter set."""

import numpy as np
import sympy as sp
from scipy.optimize import root

from synverify.model.constructions import GAMMA_B, GAMMA_S, K_B, K_ETA
from synverify.navigation.model import parameter_values
from synverify.properties._support import require  # noqa: F401 - re-exported for the modules here

from . import _paper


def parts(q, Z):
    """The columns of states ``Z`` (N, n + r) of ``q`` by name: p, eta, u (when present), theta."""
    index = {str(s): i for i, s in enumerate(q.coordinates)}
    out = {"p": Z[:, [index["p1"], index["p2"]]], "theta": Z[:, index["theta"]]}
    for name in ("eta", "u"):
        if f"{name}1" in index:
            out[name] = Z[:, [index[f"{name}1"], index[f"{name}2"]]]
    return out


def symbol_values(params):
    """Symbol → value of every parameter symbol of the navigation quadruples, for ``params``."""
    values = dict(parameter_values(params))
    if params.has_smooth:
        values.update({GAMMA_S: params.gamma_s, K_ETA: params.k_eta})
    if params.has_backstepping:
        values.update({GAMMA_B: params.gamma_b, K_B: params.k_b})
    return values


_CACHE = {}


def compiled(q, name, exprs):
    """``exprs`` (sympy, in q's coordinates) compiled with q's parameter values, once per q."""
    key = (id(q), "compiled", name)
    if key not in _CACHE:
        from synverify.model.compiled import vectorize

        _CACHE[key] = (q, vectorize(list(exprs), q.coordinates, q.parameters))
    return _CACHE[key][1]


def evaluate(q, expr_name, params, Z):
    """The model's expression ``q.<expr_name>`` (sympy, symbolic in every parameter) at states
    ``Z`` with the values of ``params`` instead of the ones ``q`` was built with."""
    key = (id(q), expr_name)
    if key not in _CACHE:
        expr = getattr(q, expr_name) if expr_name != "sigma" else q.decomposition.sigma
        symbols = sorted(q.parameters, key=str)
        exprs = list(expr) if isinstance(expr, sp.MatrixBase) else [expr]
        _CACHE[key] = (q, symbols, sp.lambdify(list(q.coordinates) + symbols, exprs, "numpy"))
    _, symbols, fn = _CACHE[key]
    values = symbol_values(params)
    Z = np.atleast_2d(Z)
    with np.errstate(all="ignore"):
        out = fn(*Z.T, *[values[s] for s in symbols])
    return np.stack([np.broadcast_to(np.asarray(o, float), Z.shape[:1]) for o in out], axis=-1)


def refine_root(fn, z0, tol):
    """A zero of ``fn`` (vectorized, (N, d) → (N, d)) from ``z0`` by MINPACK's hybrid method.

    Returns the point, or None when the solver did not reach ‖fn‖ ≤ ``tol`` at a finite point.
    """
    with np.errstate(all="ignore"):
        sol = root(lambda z: fn(z[None])[0], np.asarray(z0, float), method="hybr",
                   options={"xtol": 1e-14, "maxfev": 400})
        residual = fn(sol.x[None])[0]
    ok = np.all(np.isfinite(sol.x)) and np.all(np.isfinite(residual)) and np.linalg.norm(residual) <= tol
    return sol.x if ok else None


def gradient_scale(params, z):
    """The size of the terms that make up the gradients, which sets their rounding error.

    Lemma 2's forms have terms ‖p − p_d‖, ϱ|φ'|, ‖p_o − p_d‖, γ_θ|θ|, ‖p − p_o‖‖p_o − p_d‖; the
    model evaluates ∇_θ as 𝒟_θ𝒯ᵀ∇V_nav(𝒯) (`eqn:def_grad_zeta_V`), whose terms are
    ‖p − p_o‖(‖p − p_o‖ + ‖p_o − p_d‖) before (p − p_o)ᵀΔ(p − p_o) = 0 cancels them.
    """
    po, pd = np.asarray(params.obstacle_center), np.asarray(params.destination)
    p, theta = z[:2], z[2]
    r, d = np.linalg.norm(p - po), np.linalg.norm(po - pd)
    barrier = params.rho * abs(float(_paper.dphi(params, _paper.d_o(params, p[None]))[0]))
    return 1 + np.linalg.norm(p - pd) + barrier + 2 * d + params.gamma_theta * abs(theta) + r * (r + d)
