"""The torus example: k angles x ∈ Tᵏ, each with its own switching variable θᵢ ∈ ℝ — 2k
coordinates (k = 3, the shipped ``torus-6d`` preset: six). A user's kind of design (a builder
module, ``[design] module = "synverify.torus:build"``), shipped to show the engine on six
coordinates, its Ψ paving on Dask workers (docs/cluster.md).

ẋ = u, V = Σᵢ 1 − cos(xᵢ − θᵢ) + γ|θ|²/2 + c Σᵢ<ⱼ 1 − cos(xᵢ − xⱼ), κ = −∇ₓV, ϖ = −∇_θV, so
V̇ = −|∇V|² (the dissipation w = ∇V, Q = −I). Uncoupled (c = 0) each pair (xᵢ, θᵢ) is the angle
design of Wang & Tayebi's dynamic-synergy examples: ∇V = 0 forces θ = 0 (γθᵢ = −sin(xᵢ − θᵢ)
= ∂V/∂xᵢ = 0) and x ∈ {0, π}ᵏ. The coupling c ≥ 0 (angles pulled together, as coupled
oscillators) keeps these 2ᵏ critical points (sin(xᵢ − xⱼ) = 0 there) and, for small c, adds
none (they are non-degenerate: the implicit function theorem); a large c adds phase-locked ones
(k = 3: c = 0.1 has 39 zeros in the search box, c = 0.3 some with a negative gap — what Ψ and C4
find). With Θ = {0, ±π/2}ᵏ ∖ {0}, a critical point with m angles at π has μ_{V,Θ} = 2m −
m(1 + γπ²/8) (the coupling depends on x only and cancels): the gap is 1 − γπ²/8 (0.7533 at γ =
0.2). The coupling is exact (its decimal as a rational): V(0) = 0 exactly, which C2's local
argument needs.
"""

import itertools
import math

import numpy as np
import sympy as sp

from .errors import ParameterError
from .model.quadruple import Dissipation, Quadruple

BOX = 8.0
"""The search box's half-width in θ (x is periodic: one period)."""


def build(parameters):
    """The nominal quadruple from the ``[torus]`` table: ``angles`` (k ∈ {1, 2, 3}), ``gamma``
    (γ > 0), ``delta`` (0 < δ < 1 − γπ²/8, the gap) and ``coupling`` (c ≥ 0, default 0)."""
    table = parameters.get("torus")
    if not isinstance(table, dict):
        raise ParameterError("torus", "missing table: give [torus] with angles, gamma and delta")
    for key in ("angles", "gamma", "delta"):
        if key not in table:
            raise ParameterError(f"torus.{key}", "missing key")
    k, gamma, delta, coupling = table["angles"], table["gamma"], table["delta"], table.get("coupling", 0)
    if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 3:
        raise ParameterError("torus.angles", "must be 1, 2 or 3 (2k ≤ 6 coordinates)", k)
    for key, value in (("gamma", gamma), ("delta", delta)):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or value <= 0:
            raise ParameterError(f"torus.{key}", "must be a finite number > 0", value)
    if isinstance(coupling, bool) or not isinstance(coupling, (int, float)) or not math.isfinite(coupling) \
            or coupling < 0:
        raise ParameterError("torus.coupling", "must be a finite number ≥ 0", coupling)
    gap = 1 - gamma * math.pi ** 2 / 8
    if not delta < gap:
        raise ParameterError("torus.delta", f"must be below the gap 1 − γπ²/8 = {gap:.6g}", delta)
    x = sp.symbols(f"x1:{k + 1}", real=True)
    theta = sp.symbols(f"theta1:{k + 1}", real=True)
    V = sum(1 - sp.cos(a - b) for a, b in zip(x, theta)) + gamma * sum(b ** 2 for b in theta) / 2
    V += sp.Rational(repr(coupling)) * sum(1 - sp.cos(a - b) for a, b in itertools.combinations(x, 2))
    grad = sp.Matrix([sp.diff(V, v) for v in (*x, *theta)])
    quarter = math.pi / 2
    Theta = tuple(t for t in itertools.product((0.0, quarter, -quarter), repeat=k) if any(t))
    lo = np.concatenate([np.full(k, -np.pi), np.full(k, -BOX)])
    return Quadruple(name="hybrid", x=x, theta=theta, f=sp.zeros(k, 1), g=sp.eye(k), V=V,
                     kappa=-grad[:k, :], varpi=-grad[k:, :], Theta=Theta, delta=float(delta),
                     desired=((0.0,) * (2 * k),), domain=(), parameters={}, periodic=x,
                     search_box=(lo, -lo), dissipation=Dissipation(w=grad, Q=-sp.eye(2 * k)))
