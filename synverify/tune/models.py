"""What a candidate Θ is worth at the undesired critical points Ψ_V ∖ 𝒜: two evaluators, one face.

Both give, for candidate sets Θ as an array ``thetas`` of shape (N, L, r) (N candidates, L
elements, r = dim θ), the gap in the *affine form* the inner LP needs,

    δ_{V,Θ} = max_l (A[:, l] − W[:, l] γ)     (`eqn:mu_V`, `eqn:mu_V_delta`),

Assumption 1's smallest c_κ and the size of the control jump, all vectorized with numpy.

- a design's :meth:`~synverify.design.Design.closed_form_gap`, when it has one — the navigation
  instance's :class:`~synverify.navigation.tuning.NavigationGap` (the closed forms of §IV: the
  undesired critical point (p*, 0) lies on the ray from p_d through p_o and depends on neither
  γ_θ nor Θ, and μ there is d₁d₂(1 − cos θ̄) − γ_θθ̄²/2 (`eqn:V_nav_gap_step_2`), so
  W = θ̄²/2 and γ = γ_θ);
- :class:`CriticalPointGap` — any design: the critical points come from the Ψ machinery
  (:mod:`synverify.checks.critical`), warm-started from a neighbouring candidate's points when
  one is given; μ is the compiled V at them (W = 0: the LP sees the gap as a constant).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = ["CriticalPointGap", "gap_model"]


class CriticalPointGap:
    """The gap of any design at its undesired critical points, found by the Ψ machinery.

    ``warm`` (K, n + r): a neighbouring candidate's undesired critical points; the root finder
    then starts from them (and from them nudged) instead of searching the whole box again.
    Θ and δ do not enter F, so the points serve every candidate Θ of this design.
    """

    linear = None

    def __init__(self, design, budget, seed=0, warm=None):
        from ..checks.critical import critical_set
        from ..checks.context import Context
        from ..search.optimize import find_equilibria
        from ..search.worst import box_scale

        self.q = q = design.hybrid
        self.cq = cq = q.compiled()
        neighbour = np.zeros((0, q.n + q.r)) if warm is None else np.asarray(warm, float).reshape(-1, q.n + q.r)
        points = neighbour
        if len(neighbour):
            found = find_equilibria(cq, np.vstack([neighbour, neighbour * (1 + 1e-3) + 1e-3]))
            points = found[cq.distance_to_desired(found) > 1e-6 * box_scale(q)] if len(found) else found
            self.method = "Levenberg–Marquardt warm-started from the neighbour's critical points"
        if len(points) < len(neighbour) or not len(neighbour):
            # no neighbour, or some of its points did not persist: search Ψ afresh
            points = critical_set(q, budget, seed, Context()).undesired
            self.method = f"Ψ search ({budget.name} budget)"
        if not len(points) and not len(neighbour):
            raise ParameterError("design", "no undesired critical point was found: the gap is +∞ "
                                 "(Ψ_V ∖ 𝒜 empty) and there is nothing to tune")
        self.points = np.asarray(points, float).reshape(-1, q.n + q.r)
        self.here = cq.V(self.points) if len(self.points) else np.zeros(0)

    def _at(self, thetas, fn):
        """fn at every (x_k, θ̄_l) for every candidate: shape (N, L, K, ·)."""
        N, L, r = thetas.shape
        K = len(self.points)
        Z = np.repeat(self.points[None, None], N * L, axis=0).reshape(N, L, K, -1)
        Z[..., self.q.n:] = thetas[:, :, None, :]
        out = fn(Z.reshape(N * L * K, -1))
        return out.reshape(N, L, K, -1)

    def _mu_terms(self, thetas):
        """V(z_k) − V(x_k, θ̄_l), shape (N, L, K)."""
        return self.here[None, None, :] - self._at(thetas, lambda Z: self.cq.V(Z)[:, None])[..., 0]

    def affine_gap(self, thetas):
        """(A, W) with A = min_k max_l μ-terms as one column (the gap itself), W = 0."""
        gap = self.gap(thetas, None)
        return gap[:, None], np.zeros((len(gap), 1))

    def gap(self, thetas, gamma=None):
        """inf over Ψ_V ∖ 𝒜 of μ_{V,Θ} (`eqn:mu_V_delta`), +∞ when Ψ_V ∖ 𝒜 is empty."""
        if not len(self.points):
            return np.full(len(thetas), np.inf)
        return np.min(np.max(self._mu_terms(thetas), axis=1), axis=1)

    def c_kappa(self, thetas):
        """max over Ψ_V ∖ 𝒜 and Θ of ½‖σ(x, θ) − σ(x, θ̄)‖² (NaN without a decomposition)."""
        if self.q.decomposition is None or not len(self.points):
            return np.full(len(thetas), np.nan if self.q.decomposition is None else 0.0)
        here = self.cq.sigma(self.points)
        there = self._at(thetas, self.cq.sigma)
        return np.max(((there - here[None, None]) ** 2).sum(axis=-1) / 2, axis=(1, 2))

    def control_jump(self, thetas, gamma=None):
        """max over Ψ_V ∖ 𝒜 of ‖κ(x, θ⁺) − κ(x, θ)‖, θ⁺ the jump's minimizer of V over Θ."""
        if not len(self.points):
            return np.zeros(len(thetas))
        target = np.argmax(self._mu_terms(thetas), axis=1)                       # (N, K)
        kappa = self._at(thetas, self.cq.kappa)                                   # (N, L, K, m)
        chosen = np.take_along_axis(kappa, target[:, None, :, None], axis=1)[:, 0]
        return np.max(np.linalg.norm(chosen - self.cq.kappa(self.points)[None], axis=-1), axis=1)


def gap_model(design, budget, seed=0, warm=None):
    """The design's closed forms (:meth:`~synverify.design.Design.closed_form_gap`) when it has
    them, else the Ψ machinery."""
    closed = type(design).closed_form_gap(design.parameters)
    return CriticalPointGap(design, budget, seed, warm) if closed is None else closed
