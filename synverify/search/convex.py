"""Convex programs (cvxpy + Clarabel): the growth bound of C1 as a linear program (cvxpy is
imported when a program is solved: loading it takes about a second)."""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["fit_growth_bound"]


def fit_growth_bound(values, radii_squared, scale):
    """Fit V(z) ≥ α‖z − z_𝒜‖² − β over samples: maximize α − β/scale², α, β ≥ 0 (an LP).

    Returns (α, β, solver status string).
    """
    import cvxpy as cp

    alpha, beta = cp.Variable(nonneg=True), cp.Variable(nonneg=True)
    weight = 1.0 / (1.0 + radii_squared)  # row scaling: every coefficient in [0, 1] …
    # … but V/(1 + r²): with α ≤ 10⁶ a row with V/(1 + r²) > 2·10⁶ can never bind, so clipping
    # it there keeps the program well scaled for V growing faster than r² (no effect on the optimum)
    scaled = np.minimum(weight * values, 2e6)
    constraints = [scaled >= cp.multiply(weight * radii_squared, alpha)
                   - cp.multiply(weight, beta), alpha <= 1e6]
    problem = cp.Problem(cp.Maximize(alpha - beta / scale ** 2), constraints)
    try:
        with warnings.catch_warnings():  # an inaccurate solve is reported through the status
            warnings.simplefilter("ignore")
            problem.solve(solver=cp.CLARABEL)
    except cp.error.SolverError as exc:
        return np.nan, np.nan, f"solver error: {exc}"
    if alpha.value is None:
        return np.nan, np.nan, problem.status
    return float(alpha.value), float(beta.value), problem.status
