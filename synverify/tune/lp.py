"""The inner problem for a fixed Θ: a linear program over (γ_θ, δ, γ_s, δ_s) (cvxpy + Clarabel).

For a fixed Θ and the element θ̄_l that attains the gap, δ_{V,Θ} = A_l − W_l γ_θ is affine
(:mod:`synverify.tune.models`), and every condition the tuner keeps is linear in the unknowns:

- C4 with a certified margin, (1 − ρ) δ_{V,Θ} ≥ δ (`eqn:mu_V_delta`, δ < gap);
- Prop. 1's requirement δ_s ≤ δ − γ_s c_κ, kept with margin ρδ when the smooth controller is
  tuned (Assumption 1: c_κ is fixed by Θ);
- with ``--paper-bounds``: Lemma 3's γ_θ < 4r_o‖p_d − p_o‖/π², Prop. 3's δ ≤ δ_V* =
  (2r_o‖p_d − p_o‖/π² − γ_θ/2)θ̄_M², Prop. 4's γ_s c_k < δ;
- the user's ``gap``/``margin`` constraints, and the bounds of each varied parameter.

One problem per element l (with "θ̄_l attains the maximum" as linear constraints) is compiled
once with cvxpy Parameters (DPP) and re-solved for each Θ; which constraint binds is read from
the duals. A second stage keeps the optimum and centres the remaining freedom: it maximizes
the smallest slack of the named conditions, so δ (say) is not left at an arbitrary vertex.
For a Θ no values fit, a third problem measures the *shortfall*: the smallest amount by which
every named condition would have to be relaxed (bounds kept), so that the outer search sees how
far a candidate is from feasible instead of a flat penalty.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

__all__ = ["LPResult", "InnerLP", "RHO"]

RHO = 1e-3
"""Relative margin kept on C4 and on Prop. 1's requirement (0.1 %), so that the verified
inequalities hold strictly, with room for the interval enclosures."""

VARIABLES = ("gamma_theta", "delta", "gamma_s", "delta_s")


@dataclasses.dataclass(frozen=True)
class LPResult:
    """The inner LP's outcome for one Θ: ``status`` ("optimal" or "infeasible"), the objective
    value, the chosen values, the active element of Θ and the binding constraints (by dual)."""

    status: str
    value: float
    values: dict
    element: int
    binding: tuple
    message: str
    shortfall: float = 0.0
    """For an infeasible Θ: the smallest uniform relaxation of the named conditions that would
    admit values in the bounds (0 when feasible)."""

    @property
    def ok(self) -> bool:
        return self.status == "optimal"


class _ElementLP:
    """The LP for Θ of size L when element ``l`` attains the gap."""

    def __init__(self, size, l, objective, names, fixed, smooth, paper, user):
        import cvxpy as cp

        self.A, self.W = cp.Parameter(size), cp.Parameter(size, nonneg=True)
        self.c = cp.Parameter(nonneg=True)
        self.theta_max2 = cp.Parameter(nonneg=True)
        self.lo = {k: cp.Parameter() for k in names}
        self.hi = {k: cp.Parameter() for k in names}
        self.x = {k: cp.Variable(name=k) for k in names}
        v = {k: self.x.get(k, fixed.get(k, 0.0)) for k in VARIABLES}
        gap = self.A[l] - self.W[l] * v["gamma_theta"]
        named = [("C4: δ < δ_{V,Θ} (with 0.1 % margin)", (1 - RHO) * gap - v["delta"])]
        for j in range(size):
            if j != l:
                named.append((f"element {l} attains the gap", gap - (self.A[j] - self.W[j] * v["gamma_theta"])))
        if smooth:
            named.append(("Prop. 1: δ_s ≤ δ − γ_s c_κ", (1 - RHO) * v["delta"] - v["gamma_s"] * self.c
                          - v["delta_s"]))
        if paper is not None:
            named.append(("Lemma 3: γ_θ < 4r_o‖p_d − p_o‖/π²", (1 - RHO) * paper - v["gamma_theta"]))
            named.append(("Prop. 3: δ ≤ δ_V*", (paper / 2 - v["gamma_theta"] / 2) * self.theta_max2
                          - v["delta"]))
            if smooth:
                named.append(("Prop. 4: γ_s < δ/c_k", (1 - RHO) * v["delta"] - v["gamma_s"] * self.c))
        for constraint in user:
            measure = gap if constraint.measure == "gap" else gap - v["delta"]
            named.append((str(constraint), constraint.slack(measure)))
        self.named = named
        bounds = [(f"{k} ≥ lower bound", self.x[k] - self.lo[k]) for k in names]
        bounds += [(f"{k} ≤ upper bound", self.hi[k] - self.x[k]) for k in names]
        self.constraints = [expr >= 0 for _, expr in named + bounds]
        self.labels = [name for name, _ in named + bounds]
        self.goal = goal = gap if objective == "gap" else gap - v["delta"]
        self.stage1 = cp.Problem(cp.Maximize(goal), self.constraints)
        self.floor, self.t = cp.Parameter(), cp.Variable()
        self.stage2 = cp.Problem(cp.Maximize(self.t), self.constraints + [goal >= self.floor] +
                                 [expr >= self.t for _, expr in named])
        self.relax = cp.Variable(nonneg=True)
        self.phase1 = cp.Problem(cp.Minimize(self.relax), [expr + self.relax >= 0 for _, expr in named] +
                                 [expr >= 0 for _, expr in bounds])

    def _set(self, A, W, c, theta_max2, lo, hi):
        self.A.value, self.W.value = np.asarray(A, float), np.asarray(W, float)
        self.c.value, self.theta_max2.value = float(c) if np.isfinite(c) else 0.0, float(theta_max2)
        for k in self.lo:
            self.lo[k].value, self.hi[k].value = lo[k], hi[k]

    def _slacks(self):
        """With nothing to choose (no varied γ_θ, δ, γ_s, δ_s): the named conditions' slacks,
        evaluated without a solver."""
        return [float(getattr(expr, "value", expr)) for _, expr in self.named]

    def shortfall(self, A, W, c, theta_max2, lo, hi):
        """The smallest relaxation of the named conditions admitting values in the bounds (+∞
        when the solver fails)."""
        import cvxpy as cp

        self._set(A, W, c, theta_max2, lo, hi)
        if not self.x:
            return max(0.0, -min(self._slacks()))
        try:
            self.phase1.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return math.inf
        return float(self.phase1.value) if self.phase1.status in ("optimal", "optimal_inaccurate") else math.inf

    def solve(self, A, W, c, theta_max2, lo, hi, centre=True):
        import cvxpy as cp

        self._set(A, W, c, theta_max2, lo, hi)
        if not self.x:
            slacks = self._slacks()
            binding = tuple(label for label, slack in zip(self.labels, slacks) if slack == 0)
            return (float(self.goal.value), {}, binding) if min(slacks) >= 0 else None
        try:
            self.stage1.solve(solver=cp.CLARABEL)
        except cp.error.SolverError:
            return None
        if self.stage1.status not in ("optimal", "optimal_inaccurate"):
            return None
        value = float(self.stage1.value)
        duals = [0.0 if c.dual_value is None else float(c.dual_value) for c in self.constraints]
        binding = tuple(label for label, d in zip(self.labels, duals) if d > 1e-7 * (1 + abs(value)))
        stage1_values = {k: float(x.value) for k, x in self.x.items()}
        ok = False
        if centre:
            self.floor.value = value - 1e-9 * (1 + abs(value))
            try:
                self.stage2.solve(solver=cp.CLARABEL)
                ok = self.stage2.status in ("optimal", "optimal_inaccurate")
            except cp.error.SolverError:
                pass
        values = {k: float(x.value) for k, x in self.x.items()} if ok else stage1_values
        return value, {k: _snap(v, lo[k], hi[k]) for k, v in values.items()}, binding


def _snap(value, lo, hi):
    """A value the solver left within its tolerance (1e-7 relative) of a bound, put on it."""
    for bound in (lo, hi):
        if abs(value - bound) <= 1e-7 * (1 + abs(bound)):
            return float(bound)
    return min(max(value, lo), hi)


class InnerLP:
    """Maximize ``objective`` (gap or margin) over the varied ones of (γ_θ, δ, γ_s, δ_s).

    ``fixed``: values of those not varied; ``bounds``: {name: (lo, hi)} of the varied ones;
    ``smooth``: keep Prop. 1's requirement; ``paper``: Lemma 3's 4r_o‖p_d − p_o‖/π² to add
    the paper's bounds (None: leave them out); ``user``: the gap/margin constraints.
    """

    def __init__(self, objective, bounds, fixed, smooth=False, paper=None, user=()):
        self.objective, self.bounds = objective, dict(bounds)
        self.names = tuple(k for k in VARIABLES if k in self.bounds)
        self.fixed = {k: float(v) for k, v in fixed.items() if k in VARIABLES and k not in self.bounds}
        self.smooth, self.paper = smooth, paper
        self.user = tuple(c for c in user if c.measure in ("gap", "margin"))
        self._problems = {}

    def _problem(self, size, l):
        key = (size, l)
        if key not in self._problems:
            self._problems[key] = _ElementLP(size, l, self.objective, self.names, self.fixed,
                                             self.smooth, self.paper, self.user)
        return self._problems[key]

    def solve(self, A, W, c_kappa, theta_max, bounds=None, centre=True) -> LPResult:
        """The best over the elements of Θ (A, W of shape (L,)); ``bounds`` overrides some;
        ``centre=False`` skips the second stage (the search needs only the optimal value)."""
        bounds = {**self.bounds, **(bounds or {})}
        lo = {k: bounds[k][0] for k in self.names}
        hi = {k: bounds[k][1] for k in self.names}
        best = None
        for l in range(len(A)):
            out = self._problem(len(A), l).solve(A, W, c_kappa, theta_max ** 2, lo, hi, centre)
            if out is not None and (best is None or out[0] > best[0][0]):
                best = (out, l)
        if best is None:
            short = min(self._problem(len(A), l).shortfall(A, W, c_kappa, theta_max ** 2, lo, hi)
                        for l in range(len(A)))
            return LPResult("infeasible", -math.inf, {}, -1, (), "no (γ_θ, δ, γ_s, δ_s) in the bounds "
                            f"meets the conditions for this Θ (shortfall {short:.4g})", short)
        (value, values, binding), l = best
        return LPResult("optimal", value, {**self.fixed, **values}, l, binding,
                        "binding: " + (", ".join(binding) or "none"))

    def culprit(self, A, W, c_kappa, theta_max):
        """The named condition that makes this Θ infeasible: each one left out in turn, the first
        whose removal makes the LP feasible (None if no single one does)."""
        for index in range(len(self.user)):
            relaxed = InnerLP(self.objective, self.bounds, self.fixed, self.smooth, self.paper,
                              self.user[:index] + self.user[index + 1:])
            if relaxed.solve(A, W, c_kappa, theta_max).ok:
                return str(self.user[index])
        for smooth, paper, name in ((False, self.paper, "Prop. 1: δ_s ≤ δ − γ_s c_κ"),
                                    (self.smooth, None, "the paper's bounds (--paper-bounds)")):
            if (smooth, paper) != (self.smooth, self.paper) and InnerLP(
                    self.objective, self.bounds, self.fixed, smooth, paper, self.user).solve(
                    A, W, c_kappa, theta_max).ok:
                return name
        return None
