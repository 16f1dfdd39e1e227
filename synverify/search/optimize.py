"""Local optimization from the best samples (scipy.optimize); NaN or 𝒳ᶜ counts as +∞."""

from __future__ import annotations

import numpy as np

__all__ = ["refine_minimum", "nelder_mead", "find_equilibria"]


def _pattern_search(objective, starts, cq, free, step, iterations, keep=None):
    """Vectorized compass search from all starts at once: one objective call per iteration."""
    Z = starts.copy()
    values = _safe(objective, Z, cq, keep)
    d = np.flatnonzero(free)
    directions = np.zeros((2 * len(d), Z.shape[1]))
    directions[np.arange(len(d)), d] = 1.0
    directions[len(d) + np.arange(len(d)), d] = -1.0
    steps = np.full(len(Z), step)
    for _ in range(iterations):
        trial = Z[:, None, :] + steps[:, None, None] * directions[None]
        trial = cq.project(trial.reshape(-1, Z.shape[1])).reshape(trial.shape)
        trial_values = _safe(objective, trial.reshape(-1, Z.shape[1]), cq, keep).reshape(len(Z), -1)
        best = np.argmin(trial_values, axis=1)
        improved = trial_values[np.arange(len(Z)), best] < values
        Z[improved] = trial[improved, best[improved]]
        values[improved] = trial_values[improved, best[improved]]
        steps[~improved] /= 2
    return Z, values, iterations * len(Z) * len(directions)


def _safe(objective, Z, cq, keep=None):
    """Objective with NaN, points outside 𝒳 and points outside ``keep`` mapped to +∞."""
    inside = cq.in_domain(Z) if keep is None else cq.in_domain(Z) & keep(Z)
    values = np.where(inside, objective(Z), np.inf)
    return np.where(np.isfinite(values), values, np.inf)


class _Exhausted(Exception):
    """The evaluation budget of :func:`nelder_mead` is spent."""


def _sorted(sim, fsim):
    """The simplex and its values in the order of ``np.argsort`` of the values, as scipy sorts."""
    order = np.argsort(fsim)
    return np.take(sim, order, 0), np.take(fsim, order, 0)


def _trials(sim):
    """The points one iteration may evaluate from a sorted simplex ``sim`` (N + 1, N), or from
    each of a stack of them (…, N + 1, N): reflection, expansion, outside and inside
    contraction, then the N shrunk vertices (scipy's coefficients ρ, χ, ψ, σ = 1, 2, ½, ½)."""
    rho, chi, psi, sigma = 1, 2, 0.5, 0.5
    N = sim.shape[-1]
    xbar = (np.add.reduce(sim[..., :-1, :], -2) / N)[..., None, :]
    worst, best = sim[..., -1:, :], sim[..., :1, :]
    return np.concatenate([(1 + rho) * xbar - rho * worst, (1 + rho * chi) * xbar - rho * chi * worst,
                           (1 + psi * rho) * xbar - psi * rho * worst, (1 - psi) * xbar + psi * worst,
                           best + sigma * (sim[..., 1:, :] - best)], axis=-2)


def _successors(sim, trial):
    """The sorted simplices an iteration may leave when a trial point replaces the worst vertex,
    one for each rank its value may take: the expansion point only as the best, the reflection
    point anywhere but last, a contraction point anywhere. Shape (3N + 3, N + 1, N)."""
    N = sim.shape[1]
    vertices = np.concatenate([sim[:-1], trial[:4]])  # row N + j: trial point j
    outcomes = [(1, 0), *((0, k) for k in range(N)), *((j, k) for j in (2, 3) for k in range(N + 1))]
    return vertices[[[*range(k), N + j, *range(k, N)] for j, k in outcomes]]


def nelder_mead(batch, x0, maxfev, xatol, fatol):
    """scipy's Nelder–Mead (``minimize(method="Nelder-Mead")``, standard coefficients, no
    bounds) step for step, two iterations per call of ``batch(Y) -> (K,)``: with the points
    one iteration may need (:func:`_trials`) go those the next may need after every outcome
    but a shrink (:func:`_successors`); a point not among them is evaluated when asked for.

    ``batch`` must evaluate each row on its own (as every vectorized margin does). Only the
    evaluations scipy makes are used and counted, so the result is scipy's bit for bit.
    Returns (x, f(x), evaluations) = scipy's (res.x, res.fun, res.nfev).
    """
    N = len(x0)
    sim = np.repeat(np.asarray(x0, float)[None], N + 1, axis=0)
    for k in range(N):
        sim[k + 1, k] = (1 + 0.05) * x0[k] if x0[k] != 0 else 0.00025
    calls, known = [0], {}

    def count():
        if calls[0] >= maxfev:
            raise _Exhausted
        calls[0] += 1

    def take(trial, j):
        """batch at trial point j, counted. A point not known yet is evaluated with the whole
        trial and, unless it is a shrunk vertex, with the first four points of the next
        iteration after every outcome but a shrink."""
        count()
        if trial[j].tobytes() not in known:
            ahead = [_trials(_successors(sim, trial))[:, :4].reshape(-1, N)] if j < 4 else []
            P = np.vstack([trial, *ahead])
            known.clear()
            known.update(zip((p.tobytes() for p in P), batch(P)))
        return known[trial[j].tobytes()]

    fsim = np.full(N + 1, np.inf)
    try:
        for k, value in enumerate(batch(sim)):
            count()
            fsim[k] = value
    except _Exhausted:
        pass
    sim, fsim = _sorted(*_sorted(sim, fsim))  # twice, as scipy does (ties may be reordered)
    while calls[0] < maxfev:
        try:
            if (np.max(np.ravel(np.abs(sim[1:] - sim[0]))) <= xatol
                    and np.max(np.abs(fsim[0] - fsim[1:])) <= fatol):
                break
            trial = _trials(sim)
            fxr = take(trial, 0)
            if fxr < fsim[0]:
                fxe = take(trial, 1)
                sim[-1], fsim[-1] = (trial[1], fxe) if fxe < fxr else (trial[0], fxr)
            elif fxr < fsim[-2]:
                sim[-1], fsim[-1] = trial[0], fxr
            else:
                outside = fxr < fsim[-1]
                j = 2 if outside else 3
                fx = take(trial, j)
                if (fx <= fxr) if outside else (fx < fsim[-1]):
                    sim[-1], fsim[-1] = trial[j], fx
                else:
                    for k in range(1, N + 1):
                        sim[k] = trial[3 + k]
                        fsim[k] = take(trial, 3 + k)
        except _Exhausted:
            pass
        sim, fsim = _sorted(sim, fsim)
    return sim[0], np.min(fsim), calls[0]


def refine_minimum(objective, starts, cq, fixed=None, iterations=40, keep=None):
    """Minimize ``objective(Z) -> (N,)`` locally from each start.

    A vectorized compass search moves all starts together; Nelder–Mead (:func:`nelder_mead`,
    about one objective call per two iterations) then polishes the best of them. ``fixed`` (bool mask over
    coordinates) keeps coordinates at their start.
    Returns (best point, best value, number of evaluations).
    """
    starts = np.array(np.atleast_2d(starts), dtype=float)
    free = np.ones(starts.shape[1], bool) if fixed is None else ~np.asarray(fixed)
    step = 0.05 * (1.0 + np.abs(starts[:, free]).max())
    Z, values, evaluations = _pattern_search(objective, starts, cq, free, step, iterations, keep)
    start = Z[int(np.argmin(values))]

    def batch(Y):
        Z = np.repeat(start[None], len(Y), axis=0)
        Z[:, free] = Y
        return _safe(objective, cq.project(Z), cq, keep)

    x, fun, nfev = nelder_mead(batch, start[free], 100 * int(free.sum()), xatol=1e-12, fatol=1e-15)
    best = start.copy()
    if fun <= values.min():
        best[free] = x
        best = cq.project(best[None])[0]
    return best, float(min(fun, values.min())), evaluations + nfev


def _solve(A, b):
    """Batched A⁻¹b; a singular A (a flow that is flat in some direction) takes the least-squares
    solution instead of stopping the search."""
    try:
        return np.linalg.solve(A, b)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(A) @ b


def _batched_levenberg_marquardt(cq, Z, iterations):
    """Damped Gauss–Newton on F(z) = 0 for all points at once (per-point damping λ, scaled by
    diag(JᵀJ) so that slow coordinates such as θ move as readily as fast ones). The residuals
    of an accepted trial point are kept, its Jacobian evaluated once it is needed: one
    evaluation of the residuals and one of the Jacobians at the moved points per iteration."""
    d = Z.shape[1]
    lam = np.full(len(Z), 1e-3)
    R = np.nan_to_num(_residuals(cq, Z), nan=1e12)
    residual = np.linalg.norm(R[:, :d], axis=1)
    J, stale = None, np.ones(len(Z), bool)
    for _ in range(iterations):
        if J is None:
            J = np.nan_to_num(_residual_jacobians(cq, Z))
        elif stale.any():
            J[stale] = np.nan_to_num(_residual_jacobians(cq, Z[stale]))
        JT = np.transpose(J, (0, 2, 1))
        JTJ = JT @ J
        diag = np.einsum("kii->ki", JTJ) + 1e-300
        A = JTJ + lam[:, None, None] * (np.eye(d) * diag[:, None, :])  # Marquardt scaling
        step = _solve(A, JT @ R[:, :, None])[:, :, 0]
        trial = cq.project(Z - step)
        R_trial = np.nan_to_num(_residuals(cq, trial), nan=1e12)
        trial_res = np.where(cq.in_domain(trial), np.linalg.norm(R_trial[:, :d], axis=1), np.inf)
        stale = trial_res < residual
        Z = np.where(stale[:, None], trial, Z)
        R = np.where(stale[:, None], R_trial, R)
        residual = np.where(stale, trial_res, residual)
        lam = np.where(stale, lam / 3, lam * 4)
    return Z, residual


def _batched_newton(cq, Z, iterations):
    """Plain Newton steps z ← z − 𝒟F⁻¹F for all points (no globalization: near a saddle the
    first step may raise ‖F‖ before quadratic convergence; divergent points are dropped later)."""
    for _ in range(iterations):
        F = np.nan_to_num(_residuals(cq, Z), nan=0.0)
        J = np.nan_to_num(_residual_jacobians(cq, Z))
        step = np.einsum("kij,kj->ki", np.linalg.pinv(J), F)
        Z = cq.project(Z - step)
    residual = np.linalg.norm(cq.F(Z), axis=1)
    return Z, np.where(cq.in_domain(Z) & np.isfinite(residual), residual, np.inf)


def _residuals(cq, Z):
    """F(z), and e(x) on a manifold 𝒳 (the zeros sought lie on it): shape (N, n + r [+ k])."""
    if not cq.q.manifold:
        return cq.F(Z)
    return np.hstack([cq.F(Z), cq.e(Z)])


def _residual_jacobians(cq, Z):
    """𝒟F, with the rows ∇e (zero in θ) below it on a manifold: shape (N, n + r [+ k], n + r)."""
    J = cq.jac_F(Z)
    if not cq.q.manifold:
        return J
    G = cq.grad_e(Z)
    return np.concatenate([J, np.concatenate([G, np.zeros(G.shape[:2] + (cq.q.r,))], axis=2)], axis=1)


def find_equilibria(cq, starts, tol=1e-10, iterations=100):
    """Zeros of the closed-loop flow F (points of 𝓔 that are equilibria).

    All starts descend ‖F‖ together (vectorized compass search), then take batched
    Levenberg–Marquardt and, separately, plain Newton steps; the distinct converged points are
    polished by scipy's ``least_squares``.
    Returns the converged, in-domain, de-duplicated points, shape (K, n + r).
    """
    from scipy.optimize import least_squares  # scipy.optimize loads in about a second

    starts = cq.project(np.array(np.atleast_2d(starts), dtype=float))
    norm_F = lambda Z: np.linalg.norm(cq.F(Z), axis=1)
    step = 0.01 * (1.0 + np.abs(starts).max(axis=1))  # per start: far starts take far steps
    Z, _, _ = _pattern_search(norm_F, starts, cq, np.ones(starts.shape[1], bool), step, iterations)
    damped, damped_residual = _batched_levenberg_marquardt(cq, Z, iterations)
    newton, newton_residual = _batched_newton(cq, Z, 15)
    Z = np.vstack([damped, newton])
    residual = np.concatenate([damped_residual, newton_residual])
    scale = 1.0 + np.linalg.norm(Z, axis=1)
    candidates = Z[residual <= 1e-6 * scale]
    found = []
    for start in candidates:
        if any(np.linalg.norm(start - other) <= 1e-6 * (1 + np.linalg.norm(start)) for other in found):
            continue
        res = least_squares(lambda z: np.nan_to_num(_residuals(cq, z[None])[0], nan=1e12, posinf=1e12,
                                                    neginf=-1e12),
                            start, jac=lambda z: np.nan_to_num(_residual_jacobians(cq, z[None])[0]),
                            method="lm", x_scale="jac", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                            max_nfev=100)
        z = res.x
        size = 1.0 + np.linalg.norm(z)
        if (cq.in_domain(z[None])[0] and np.all(np.isfinite(res.fun))
                and np.linalg.norm(cq.F(z[None])[0]) <= tol * size
                and not any(np.linalg.norm(z - other) <= 1e-6 * size for other in found)):
            found.append(z)
    return np.array(found).reshape(-1, cq.q.n + cq.q.r)
