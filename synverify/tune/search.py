"""The outer search over Θ: global, low-dimensional, deterministic.

For each size L of Θ the search runs scipy's ``differential_evolution`` over the L·r element
coordinates, each candidate Θ scored by the inner LP (:mod:`synverify.tune.lp`). Why scipy and
not optuna: the space has at most a handful of dimensions and box bounds, the score is cheap
(one tiny LP, ~1 ms), and the result must be the same on every machine for a given seed —
differential evolution is global over a box, seeded and dependency-free, and its population
explores the several local maxima that max_l over Θ's elements creates. The best Θ is then
polished on the closed form itself (Nelder–Mead on the gap at the LP's γ_θ, tolerance 1e-12),
so the optimum is as exact as the model, not as the LP solver's tolerance.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .lp import InnerLP, LPResult

__all__ = ["Candidate", "Scorer", "optimize_theta", "measures"]

PENALTY = 1e6
"""Score of a Θ for which no (γ_θ, δ, γ_s, δ_s) meets the conditions, plus its shortfall (the
search minimizes −value; a feasible Θ scores ≤ 0). The shortfall grades the infeasible part of
the box: with a flat penalty a population with no feasible member has no spread, and
differential evolution stops at its first generation (its convergence test is the spread)."""

LARGE = 1e12
"""Stands for an infinite gap in the LP (the parameter files' magnitude limit)."""

OUTER = ("c_kappa", "control_jump", "smooth_gap")
"""Constraint measures that depend on Θ (and the LP's values) but are not linear in the LP's."""


@dataclasses.dataclass(frozen=True)
class Candidate:
    """One design the tuner evaluated: Θ, the LP's values, and what they give."""

    theta_set: tuple
    lp: LPResult
    measures: dict

    @property
    def feasible(self) -> bool:
        return self.lp.ok


def measures(model, thetas, values) -> dict:
    """gap, margin, c_κ, control jump and (with γ_s) the smooth gap of one Θ (L, r)."""
    T = np.asarray(thetas, float)[None]
    gamma = np.array([values.get("gamma_theta", 0.0)])
    gap = float(model.gap(T, gamma)[0])
    c = float(model.c_kappa(T)[0])
    out = {"gap": gap, "margin": gap - values.get("delta", math.nan), "c_kappa": c,
           "control_jump": float(model.control_jump(T, gamma)[0])}
    if "gamma_s" in values:
        A, W = model.affine_gap(T)
        smooth = A - W * gamma[:, None] - values["gamma_s"] * _half_sigma_jump(model, T)
        out["smooth_gap"] = float(np.max(smooth)) if model.linear else gap - values["gamma_s"] * c
    return out


def _half_sigma_jump(model, T):
    """½‖σ(0) − σ(θ̄)‖² per element (navigation closed form, `eqn:kappa_decomp2`)."""
    return model.d2_squared * (1 - np.cos(T[..., 0])) if model.linear else 0.0


class Scorer:
    """Θ ↦ LP outcome and measures, with the outer constraints (c_κ, control jump, smooth gap)."""

    def __init__(self, model, lp: InnerLP, constraints=()):
        self.model, self.lp = model, lp
        self.outer = tuple(c for c in constraints if c.measure in OUTER)

    def __call__(self, thetas, bounds=None, centre=True) -> Candidate:
        """The candidate Θ; ``centre=False`` (the search's score) also skips the measures no
        condition needs (c_κ enters the LP only through Prop. 1 and 4)."""
        T = np.asarray(thetas, float)
        A, W = self.model.affine_gap(T[None])
        A = np.minimum(A, LARGE)  # Ψ_V ∖ 𝒜 empty (gap +∞): the LP sees a gap no bound binds
        c = float(self.model.c_kappa(T[None])[0]) if centre or self.lp.smooth else 0.0
        result = self.lp.solve(A[0], W[0], c, float(np.max(np.abs(T))), bounds, centre)
        theta_set = _as_set(T)
        if not result.ok or not (centre or self.outer):
            return Candidate(theta_set, result, {})
        found = measures(self.model, T, result.values)
        slacks = {str(k): k.slack(found.get(k.measure, math.nan)) for k in self.outer}
        broken = [name for name, slack in slacks.items() if not slack >= 0]
        if broken:
            short = sum(-slack if math.isfinite(slack) else LARGE for slack in slacks.values() if not slack >= 0)
            result = dataclasses.replace(result, status="infeasible", message=f"{broken[0]} fails",
                                         shortfall=short)
        return Candidate(theta_set, result, found)

    def score(self, flat, shape, bounds=None) -> float:
        candidate = self(np.reshape(flat, shape), bounds, centre=False)
        return -candidate.lp.value if candidate.feasible else PENALTY + min(candidate.lp.shortfall, LARGE)


def _as_set(T):
    """Θ as plain data: a tuple of floats (r = 1) or of tuples (r > 1), sorted."""
    rows = sorted(tuple(map(float, row)) for row in np.atleast_2d(T))
    return tuple(row[0] if len(row) == 1 else row for row in rows)


def optimize_theta(scorer: Scorer, size: int, r: int, lo: float, hi: float, seed=0, bounds=None,
                   effort=1.0, start=None) -> Candidate:
    """The best Θ of ``size`` elements in [lo, hi]^r for the scorer (global, then polished);
    ``start`` (size, r), a Θ the population is seeded with (the design's own), so the search
    returns nothing worse than it."""
    from scipy.optimize import differential_evolution, minimize

    shape = (size, r)
    box = [(lo, hi)] * (size * r)
    x0 = None if start is None else np.asarray(start, float).ravel()
    result = differential_evolution(scorer.score, box, args=(shape, bounds), seed=seed, tol=1e-10,
                                    atol=0.0, popsize=max(8, int(12 * effort)),
                                    maxiter=max(20, int(60 * effort)), polish=False, init="halton",
                                    updating="immediate", x0=x0)
    best = scorer(np.reshape(result.x, shape), bounds)
    if not best.feasible:
        return best
    fixed = best.lp.values

    def closed(flat):
        if np.any(flat < lo) or np.any(flat > hi):
            return PENALTY
        gamma = np.array([fixed.get("gamma_theta", 0.0)])
        gap = scorer.model.gap(np.reshape(flat, shape)[None], gamma)[0]
        return -(gap if scorer.lp.objective == "gap" else gap - fixed.get("delta", 0.0))

    polished = minimize(closed, result.x, method="Nelder-Mead",
                        options={"xatol": 1e-12, "fatol": 1e-15, "maxiter": 4000})
    candidate = scorer(np.reshape(polished.x, shape), bounds)
    if candidate.feasible and candidate.lp.value >= best.lp.value - 1e-12:
        return candidate
    return best
