"""Helpers of the property suites: the claim check, rounding tolerances from the size of the
terms, critical points to draw next to, and cached closed-loop simulations."""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from hypothesis import currently_in_test_context, target

from ..strategies import describe_state

__all__ = ["require", "ROUNDING", "error_bound", "rounding", "equilibria", "critical_points", "undesired",
           "at_A_tolerance", "horizon", "simulation"]


def require(margin, condition, q, z, detail, scale=1.0, strict=False, label=None):
    """Assert ``margin ≥ 0`` (``> 0`` if ``strict``) for the paper's claim ``condition`` at ``z``.

    A NaN margin fails (no evidence). The failure message names the condition, the margin, the
    numbers in ``detail`` and the state ``z`` of quadruple ``q`` in the design's own coordinate
    names (:func:`~synverify.strategies.describe_state`). ``target`` steers hypothesis toward
    the smallest ``margin / scale``; pass the tolerance (or the natural size of the margin) as
    ``scale`` so the score is O(1): a score that only moves in its 13th digit sends hypothesis's
    optimiser into thousands of fruitless replays. ``scale=0`` targets nothing; ``label`` (default
    ``condition``) names the target, once per test case.
    """
    margin = float(margin)
    if math.isfinite(margin) and scale > 0 and currently_in_test_context():
        target(-margin / scale, label=label or condition)
    if not (margin > 0 if strict else margin >= 0):
        raise AssertionError(f"{condition} fails for the {q.name} quadruple at {describe_state(q, z)}: "
                             f"{detail}; margin {margin:.6g}")


# ------------------------------------------------------------------ rounding of an expression

ROUNDING = 64 * 2.0 ** -53
"""Tolerance per unit of :func:`error_bound`: 64 unit roundoffs. The bound is a first-order
worst case (every operation rounds the same way); on samples of the built-in designs the
actual float64 error stays below one unit roundoff times it, so this is a 64-fold slack."""


def _exact(number) -> bool:
    """Whether a sympy number is a float64 exactly (integers, floats, dyadic rationals)."""
    if number.is_Integer or number.is_Float:
        return True
    return bool(number.is_Rational and number.q & (number.q - 1) == 0)


def error_bound(exprs):
    """Expressions E with |fl(e) − e| ≲ u·E(x) for each e of ``exprs`` (u the unit roundoff).

    A running error bound by first-order propagation through the expression tree: a sum adds
    the errors of its terms and their sizes, a product the errors of its factors times the
    sizes of the others plus its own size, a function f(a) carries |f'(a)|·E(a) + |f(a)|, a
    Piecewise the bound of its branch. Inputs (states and parameter values) are exact; an
    inexact constant (π, 1/3) counts its own size. "The size of the terms": for a polynomial,
    E is the sum of the absolute values of the monomials, times their operation counts.
    """
    memo: dict = {}

    def size(e):
        return abs(e) if e.is_Number else sp.Abs(e, evaluate=False)

    def walk(e):
        found = memo.get(e)
        if found is not None:
            return found
        if e.is_Number:
            out = sp.S.Zero if _exact(e) else abs(e)
        elif e.is_Symbol:
            out = sp.S.Zero
        elif e.is_NumberSymbol:  # π, E: rounded to float64
            out = abs(e)
        elif isinstance(e, sp.Piecewise):
            out = sp.Piecewise(*[(walk(value), cond) for value, cond in e.args])
        elif e.is_Add:
            terms = [walk(a) for a in e.args] + [size(a) for a in e.args]
            out = sp.Add(*[t for t in terms if t != 0], evaluate=False)
        elif e.is_Mul:
            terms = [size(e)]
            for i, a in enumerate(e.args):
                err = walk(a)
                if err != 0:
                    terms.append(sp.Mul(err, *[size(b) for j, b in enumerate(e.args) if j != i],
                                        evaluate=False))
            out = sp.Add(*terms, evaluate=False) if len(terms) > 1 else terms[0]
        elif isinstance(e, sp.Abs):
            out = walk(e.args[0])
        elif not e.args:  # an atom of another kind (a Dummy, a boolean): exact
            out = sp.S.Zero
        else:
            terms = [size(e)]
            for a in e.args:
                err = walk(a)
                if err == 0:
                    continue
                d = sp.Dummy()
                try:
                    slope = sp.diff(e.xreplace({a: d}), d).xreplace({d: a})
                except Exception:  # noqa: BLE001 - a function sympy cannot differentiate
                    slope = sp.S.One
                terms.append(sp.Mul(size(slope), err, evaluate=False))
            out = sp.Add(*terms, evaluate=False) if len(terms) > 1 else terms[0]
        memo[e] = out
        return out

    return [walk(sp.sympify(e)) for e in exprs]


def rounding(q, name):
    """``fn(Z) -> (N,)``: the rounding tolerance :data:`ROUNDING`·E of ``q.V`` (``name="V"``)
    or of the fused ``q.V_dot`` (``"V_dot"``) at states ``Z``, compiled once per quadruple."""
    key = f"synverify.properties.rounding.{name}"
    if key not in q.cache:
        from ..model.compiled import vectorize

        expr = {"V": q.V, "V_dot": q.V_dot}[name]
        fn = vectorize(error_bound([expr]), q.coordinates, q.parameters)
        q.cache[key] = lambda Z: ROUNDING * fn(Z)[:, 0]
    return q.cache[key]


def at_A_tolerance(q):
    """Distances from 𝒜 below which a state counts as a point of 𝒜 (where V rounds to 0):
    10⁻⁶·(1 + ‖z_𝒜‖∞)."""
    return 1e-6 * (1.0 + float(np.abs(np.asarray(q.desired, float)).max()))


# ------------------------------------------------------------------ critical points

def _equilibria_from_samples(q, flow_q, thetas, count):
    """Equilibria of ``flow_q``'s flow (a quadruple on the same state space as ``q``) from the
    local minima of its ‖F‖ over Sobol points of 𝒳 and a layer next to ∂𝒳 (θ set to each of
    ``thetas`` when given), and from 𝒜."""
    from ..checks.critical import local_minima
    from ..search.optimize import find_equilibria
    from ..search.sampling import domain_points, near_boundary_points
    from ..search.worst import box_scale

    cq, fq = q.compiled(), flow_q.compiled()
    Z = [domain_points(cq, 1024, 0)]
    if q.domain:
        Z.append(near_boundary_points(cq, 256, 1, 0.1 * box_scale(q)))
    Z = np.vstack(Z)
    starts = [cq.desired]
    for theta in ([None] if thetas is None else thetas):
        S = Z if theta is None else cq.with_theta(Z, theta)
        with np.errstate(all="ignore"):
            norm_F = np.linalg.norm(fq.F(S), axis=1)
        finite = np.isfinite(norm_F)
        if finite.any():
            starts.append(local_minima(S[finite], norm_F[finite], q, count))
    return find_equilibria(fq, np.vstack(starts), iterations=40)


def equilibria(q):
    """The equilibria of the closed-loop flow F of quadruple ``q`` (𝒜 and Ψ_V ∖ 𝒜) found once
    (cached on ``q``) by :func:`~synverify.search.optimize.find_equilibria` from 𝒜 and the local
    minima of ‖F‖ over Sobol points of 𝒳 and a layer next to ∂𝒳; for a construction, its
    base's (Prop. 1/2 lift them), in the base's coordinates. Shape (K, n₀ + r)."""
    if q.base is not None:
        return equilibria(q.base)
    key = "synverify.properties.equilibria"
    if key not in q.cache:
        q.cache[key] = _equilibria_from_samples(q, q, None, 32)
    return q.cache[key]


def critical_points(q):
    """Points to draw at and next to (the ``critical`` region of the strategies), found once
    and cached on ``q``; for a construction, its base's (Prop. 1/2 lift them), in the base's
    coordinates. Shape (K, n₀ + r). They are

    - the equilibria of the closed-loop flow F (:func:`equilibria`);
    - the equilibria of the x-part ẋ = f + gκ with θ frozen, from starts at each θ̄ ∈ Θ: there
      only ϖ moves the state, so V̇ = ∇_θV·ϖ is what C3 asks of ϖ alone.
    """
    if q.base is not None:
        return critical_points(q.base)
    key = "synverify.properties.critical"
    if key not in q.cache:
        frozen = q.with_changes(varpi=sp.zeros(q.r, 1))
        q.cache[key] = np.vstack([equilibria(q),
                                  _equilibria_from_samples(q, frozen, np.asarray(q.Theta, float), 16)])
    return q.cache[key]


def undesired(q, Z):
    """The points of ``Z`` (N, n + r) farther than 10⁻⁶ × the box scale from 𝒜 (as the
    checker's critical-set search counts them)."""
    from ..search.worst import box_scale

    Z = np.asarray(Z, float).reshape(-1, q.n + q.r)
    if not len(Z):
        return Z
    return Z[q.compiled().distance_to_desired(Z) > 1e-6 * box_scale(q)]


# ------------------------------------------------------------------ simulations

def horizon(design):
    """Thirty time constants of the nominal closed loop's fastest mode at 𝒜 (30/max|λ(𝒟F)|,
    at most 20): long enough for the jumps a start in D makes and for flows to settle."""
    q = design.hybrid
    cq = q.compiled()
    with np.errstate(all="ignore"):
        J = cq.jac_F(cq.desired)
    rates = [float(np.max(np.abs(np.linalg.eigvals(j)))) for j in J if np.all(np.isfinite(j))]
    rate = max(rates, default=0.0)
    return min(20.0, 30.0 / rate) if rate > 0 else 20.0


MAX_JUMPS = 100
MAX_NFEV = 20_000
"""Flow-map evaluations per simulation: four times what the arcs of the built-in designs and
the README's take (at most ~5400); a broken design whose flow blows up or grinds against a
barrier ends at this limit (`WORK_LIMIT_REACHED`) instead of running on."""


def simulation(q, z0, T):
    """The hybrid closed loop of ``q`` (:func:`~synverify.simulation.closed_loop.hybrid_closed_loop`)
    solved from ``z0`` over ``T`` as :func:`~synverify.simulation.closed_loop.simulate` does
    (DOP853, rtol 1e-8, atol 1e-10), with at most :data:`MAX_JUMPS` jumps and :data:`MAX_NFEV`
    flow-map evaluations; cached on ``q``, so properties drawing the same start share the arc."""
    from ..simulation.closed_loop import hybrid_closed_loop
    from ..simulation.hybrid import solve_hybrid

    arcs = q.cache.setdefault("synverify.properties.arcs", {})
    key = (np.asarray(z0, float).tobytes(), float(T))
    if key not in arcs:
        if len(arcs) > 256:
            arcs.clear()
        arcs[key] = solve_hybrid(hybrid_closed_loop(q), np.asarray(z0, float), T, MAX_JUMPS,
                                 rtol=1e-8, atol=1e-10, method="DOP853", max_nfev=MAX_NFEV)
    return arcs[key]
