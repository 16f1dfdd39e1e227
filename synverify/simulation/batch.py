"""Many arcs of a quadruple's hybrid closed loop at once (`eqn:hybrid_closed_loop1`, `2`, `3`).

`simulate_batch` advances N starts together: one array of shape (N, n + r) per stage, the
right-hand side evaluated by the compiled, vectorized F over all arcs still flowing. Each arc
keeps its own step size, error control, event detection and jumps, with the algorithm of
scipy's DOP853 — the method `simulate` gives `solve_hybrid` — run row by row by the formulas of
`dop853.py` that also step `solve_hybrid`'s flows: the same tableau, initial step, error norm,
step-size factors and dense output, so each arc retraces the step sequence of `solve_hybrid`
(not bit for bit: the rows' sums are formed in another order) and its jumps agree to the root
finder's resolution.

Semantics are those of `solve_hybrid` on `hybrid_closed_loop(q)` (HyEQ, jump priority):
C = {μ_{V,Θ} ≤ δ}, D = {μ_{V,Θ} ≥ δ} (`eqn:def_F_set`, `eqn:def_J_set`); a state in D jumps
(also at t = 0 and right after a jump), θ⁺ the first minimizer of V(x, ·) over Θ
(`eqn:def_G_theta`); while flowing, a jump happens where μ − δ crosses 0 upward between two
steps, located on that step's dense interpolant to a few ulps of t (Illinois iterations with
bisection safeguards), and starts from the bracket end that is exactly in D. Reaching T or J
ends an arc first; then Zeno, a non-finite state, leaving C ∪ D (μ undefined), a collapsed
step, and the per-arc work limit, each with its `TerminationCause` and a message.

Examples
--------
>>> from synverify.navigation.design import build_design
>>> from synverify.navigation.params import preset
>>> from synverify.simulation.closed_loop import initial_state
>>> q = build_design(preset("paper")).hybrid
>>> Z0 = np.array([initial_state(q, p) for p in [(0.0, 12.0), (6.0, 8.0)]])
>>> batch = simulate_batch(q, Z0, T=20.0)
>>> [cause.name for cause in batch.causes], batch.jump_counts.tolist()
(['TIME_REACHED', 'TIME_REACHED'], [1, 0])
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .arcs import HybridArc, TerminationCause
from .dop853 import STAGES, dense, error_norm, initial_step, interpolate, rk_step, step_factor

__all__ = ["BatchResult", "simulate_batch"]

_EPS = np.finfo(float).eps
_ROOT_WIDTH = 4.0 * _EPS  # a located jump time: bracket ≤ 4 eps (1 + |t|), brentq's in solve_ivp
_ROOT_ITERATIONS = 200
_DENSE_FRACTIONS = np.arange(1, 8) / 8.0  # where the domain constraint is read inside each step


@dataclass(frozen=True, repr=False, eq=False)
class BatchResult:
    """N arcs of one closed loop: samples, why each ended, and the work spent.

    The samples of all arcs are concatenated: arc ``k`` is ``t[offsets[k]:offsets[k + 1]]`` (and
    likewise ``j``, ``x``), recorded as `HybridArc` records them — every accepted step's end, and
    at a jump the pre-jump and the post-jump state at the same time.

    Attributes
    ----------
    t, j, x : ndarray
        Samples of all arcs, shapes (S,), (S,), (S, n + r).
    offsets : ndarray, shape (N + 1,)
        Where each arc's samples start.
    causes : tuple of TerminationCause
        Why each arc ended.
    messages : tuple of str
        The same, with time, jump count and values.
    nfev : ndarray, shape (N,)
        Flow-map evaluations per arc (each counted as `solve_ivp` counts them).
    min_dense_constraint : ndarray, shape (N,)
        Smallest domain constraint h_i read on each step's dense interpolant at 1/8 … 7/8 of the
        step (inf without constraints); the samples themselves are in ``x``.
    """

    t: np.ndarray
    j: np.ndarray
    x: np.ndarray
    offsets: np.ndarray
    causes: tuple
    messages: tuple
    nfev: np.ndarray
    min_dense_constraint: np.ndarray

    def __len__(self) -> int:
        return len(self.causes)

    def arc(self, k: int) -> HybridArc:
        """Arc ``k`` as a `HybridArc` (without interpolants)."""
        a, b = self.offsets[k], self.offsets[k + 1]
        return HybridArc(self.t[a:b], self.j[a:b], self.x[a:b])

    @property
    def arc_index(self) -> np.ndarray:
        """The arc of each sample, shape (S,)."""
        return np.repeat(np.arange(len(self)), np.diff(self.offsets))

    @property
    def final_states(self) -> np.ndarray:
        """Last sample of each arc, shape (N, n + r)."""
        return self.x[self.offsets[1:] - 1]

    @property
    def pre_jump(self) -> np.ndarray:
        """Indices of the pre-jump samples of every arc (each post-jump sample is the next)."""
        return np.flatnonzero(np.diff(self.j) == 1)

    @property
    def jump_counts(self) -> np.ndarray:
        """Jumps per arc, shape (N,)."""
        return self.j[self.offsets[1:] - 1]

    def jump_times(self, k: int) -> np.ndarray:
        """Flow times of the jumps of arc ``k``."""
        return self.arc(k).jump_times

    @property
    def success(self) -> np.ndarray:
        """True where the arc ended at T or J, shape (N,)."""
        return np.array([cause.success for cause in self.causes])

    def __repr__(self) -> str:
        counts = {}
        for cause in self.causes:
            counts[cause.name] = counts.get(cause.name, 0) + 1
        return (f"BatchResult: {len(self)} arcs ({', '.join(f'{v} {k}' for k, v in counts.items())}), "
                f"{int(self.jump_counts.sum())} jumps, {self.t.size} samples, {int(self.nfev.sum())} nfev")


# ----------------------------------------------------------------------------------------------
# Jumps located on a step's dense output (the step itself: dop853.py, one row per arc)
# ----------------------------------------------------------------------------------------------


def _locate(guard, Q, y, t_old, h, g_old, g_new):
    """Jump times of rows whose guard crossed 0 upward in the step: the Illinois method on the
    dense output, safeguarded by bisection, until the bracket is ≤ 4 eps (1 + |t|) wide.
    Returns the time and state of the bracket end with guard ≥ 0 (the state exactly in D)."""
    lo, hi = np.zeros_like(h), np.ones_like(h)
    g_lo, g_hi = np.minimum(g_old, 0.0), g_new
    width = _ROOT_WIDTH * (1.0 + np.abs(t_old + h)) / np.abs(h)
    open_ = hi - lo > width
    side = np.zeros(h.shape, dtype=int)  # the end kept last time (Illinois halves the other's value)
    for iteration in range(_ROOT_ITERATIONS):
        if not open_.any():
            break
        rows = np.flatnonzero(open_)
        a, b, ga, gb = lo[rows], hi[rows], g_lo[rows], g_hi[rows]
        with np.errstate(invalid="ignore", divide="ignore"):
            s = b - gb * (b - a) / (gb - ga)
        bisect = ~((s > a) & (s < b)) | (iteration % 3 == 2)
        s = np.where(bisect, 0.5 * (a + b), s)
        g = guard(interpolate(Q[:, rows], y[rows], s))
        upper = g >= 0
        hi[rows] = np.where(upper, s, b)
        lo[rows] = np.where(upper, a, s)
        kept = np.where(upper, -1, 1)
        same = side[rows] == kept
        g_hi[rows] = np.where(upper, g, np.where(same, 0.5 * gb, gb))
        g_lo[rows] = np.where(upper, np.where(same, 0.5 * ga, ga), g)
        side[rows] = kept
        open_[rows] = hi[rows] - lo[rows] > width[rows]
    return t_old + hi * h, interpolate(Q, y, hi)


# ----------------------------------------------------------------------------------------------
# The run
# ----------------------------------------------------------------------------------------------


class _Batch:
    """State of every arc: time, jump counter, state, f, step size, guard value, work, status."""

    def __init__(self, q, Z0, T, J, rtol, atol, max_nfev, zeno_jumps, zeno_time):
        self.cq = cq = q.compiled()
        self.n, self.delta = q.n, q.delta
        self.F = cq.F
        self.constrained = bool(q.domain)
        self.T, self.J, self.rtol, self.atol = T, J, rtol, atol
        self.max_nfev, self.zeno_time = max_nfev, zeno_time
        N, d = Z0.shape
        self.t, self.j, self.y = np.zeros(N), np.zeros(N, dtype=np.int64), Z0.copy()
        self.f, self.h_abs, self.g = np.zeros((N, d)), np.zeros(N), np.zeros(N)
        self.retry = np.zeros(N, dtype=bool)          # the last attempt was rejected
        self.non_finite = np.zeros(N, dtype=bool)     # F was non-finite in the current flow
        self.nfev = np.zeros(N, dtype=np.int64)
        self.recent = np.full((N, zeno_jumps), np.nan)  # latest jump times (Zeno rule)
        self.low = np.full(N, np.inf)
        self.causes, self.messages = [None] * N, [None] * N
        self.flowing = np.zeros(N, dtype=bool)
        self.log = [(np.arange(N), self.t.copy(), self.j.copy(), Z0.copy())]

    def guard(self, Z):
        """μ_{V,Θ} − δ (`eqn:mu_V`): ≥ 0 in D, ≤ 0 in C."""
        return self.cq.mu(Z) - self.delta

    def record(self, rows, t, x):
        self.log.append((rows, t, self.j[rows].copy(), x))

    def stop(self, rows, cause, describe):
        for k in rows:
            self.causes[k] = cause
            self.messages[k] = describe(k)
        self.flowing[rows] = False

    def where(self, k) -> str:
        return f"t = {self.t[k]:.10g}, j = {self.j[k]}"

    def limits(self, rows):
        """HyEQ's order: reaching T or J ends an arc before any other cause; the rows left."""
        at_T = rows[self.t[rows] >= self.T]
        self.stop(at_T, TerminationCause.TIME_REACHED, lambda k: f"The flow time reached T = {self.T:g} at j = {self.j[k]}.")
        rows = rows[self.t[rows] < self.T]
        at_J = rows[self.j[rows] >= self.J]
        self.stop(at_J, TerminationCause.JUMPS_REACHED, lambda k: f"The jump count reached J = {self.J} at {self.where(k)}.")
        return rows[self.j[rows] < self.J]

    def settle(self, rows, what):
        """From the states of ``rows`` (not flowing): jump while in D, then start a flow in C."""
        rows = self.limits(rows)
        while rows.size:
            g = self.guard(self.y[rows])
            self.g[rows] = g
            outside = ~((g >= 0) | (g <= 0))
            self.stop(rows[outside], TerminationCause.LEFT_FLOW_AND_JUMP_SETS,
                      lambda k: f"The {what} at {self.where(k)} is in neither C nor D: μ − δ = {self.g[k]:.6g}.")
            self.start_flow(rows[g < 0])
            rows = self.jump(rows[g >= 0])
            what = "state after a jump"

    def jump(self, rows):
        """θ⁺ ∈ argmin_{θ̄ ∈ Θ} V(x, θ̄) (`eqn:def_G_theta`) for ``rows`` in D; the rows still open."""
        if not rows.size:
            return rows
        image = self.y[rows].copy()
        image[:, self.n:] = self.cq.theta_values[np.argmin(self.cq.V_over_Theta(image), axis=1)]
        bad = ~np.isfinite(image).all(axis=1)
        self.stop(rows[bad], TerminationCause.NON_FINITE_STATE,
                  lambda k: f"The jump map returned a non-finite state at {self.where(k)} "
                            "(the arc ends at the pre-jump state).")
        rows, image = rows[~bad], image[~bad]
        self.j[rows] += 1
        self.y[rows] = image
        self.record(rows, self.t[rows].copy(), image)
        self.recent[rows] = np.c_[self.recent[rows, 1:], self.t[rows]]
        rows = self.limits(rows)
        span = self.recent[rows, -1] - self.recent[rows, 0]
        zeno = span <= self.zeno_time
        self.stop(rows[zeno], TerminationCause.ZENO,
                  lambda k: f"Zeno behaviour: the last {self.recent.shape[1]} jumps took "
                            f"{self.recent[k, -1] - self.recent[k, 0]:.3g} flow time "
                            f"(zeno_time = {self.zeno_time:g}); stopped at {self.where(k)}.")
        return rows[~zeno]

    def start_flow(self, rows):
        if not rows.size:
            return
        y = self.y[rows]
        f = self.F(y)
        self.f[rows] = f
        self.h_abs[rows] = initial_step(self.F, y, f, self.T - self.t[rows], self.rtol, self.atol)
        self.nfev[rows] += 2
        self.retry[rows] = False
        self.non_finite[rows] = ~np.isfinite(f).all(axis=1)
        self.flowing[rows] = True

    def advance(self):
        """One attempted step of every flowing arc."""
        rows = np.flatnonzero(self.flowing)
        t, y, f = self.t[rows], self.y[rows], self.f[rows]
        min_step = 10.0 * np.abs(np.nextafter(t, np.inf) - t)
        h_abs = np.where(self.retry[rows], self.h_abs[rows], np.maximum(self.h_abs[rows], min_step))
        collapsed = h_abs < min_step
        self.fail(rows[collapsed])
        keep = ~collapsed
        rows, t, y, f, h_abs = rows[keep], t[keep], y[keep], f[keep], h_abs[keep]
        if not rows.size:
            return
        t_new = np.minimum(t + h_abs, self.T)  # as solve_ivp: the step ends at T exactly
        h = t_new - t
        y_new, K = rk_step(self.F, y, f, h)
        self.nfev[rows] += STAGES
        self.non_finite[rows] |= ~np.isfinite(K[1:STAGES + 1]).all(axis=(0, 2))
        error = error_norm(K, h, y, y_new, self.rtol, self.atol)
        accepted = error < 1
        self.h_abs[rows] = np.abs(h) * step_factor(error, self.retry[rows])
        self.retry[rows] = ~accepted
        a = np.flatnonzero(accepted)
        self.accept(rows[a], t[a], t_new[a], y[a], y_new[a], K[:, a], h[a])
        self.over_budget(rows)

    def accept(self, rows, t, t_new, y, y_new, K, h):
        """Accepted steps: dense output, the domain constraint inside the step, jumps."""
        if not rows.size:
            return
        Q = dense(self.F, y, y_new, K, h)
        self.nfev[rows] += 3
        finite = np.isfinite(y_new).all(axis=1)
        g_new = self.guard(y_new)
        crossed = (self.g[rows] <= 0) & (g_new >= 0) & finite
        t_end, x_end, s_end = t_new, y_new, np.ones_like(h)
        c = np.flatnonzero(crossed)
        if c.size:
            t_end, x_end = t_end.copy(), x_end.copy()
            t_end[c], x_end[c] = _locate(self.guard, Q[:, c], y[c], t[c], h[c], self.g[rows[c]], g_new[c])
            s_end = np.where(crossed, (t_end - t) / h, 1.0)
        if self.constrained:
            inside = interpolate(Q[:, :, None], y[:, None], s_end[:, None] * _DENSE_FRACTIONS)
            values = self.cq.h(inside.reshape(-1, y.shape[1])).reshape(len(rows), -1)
            self.low[rows] = np.fmin(self.low[rows], np.nanmin(np.where(finite[:, None], values, np.inf), axis=1))
        self.stop(rows[~finite], TerminationCause.NON_FINITE_STATE,
                  lambda k: f"The flow map returned a non-finite value after {self.where(k)}.")
        ok = np.flatnonzero(finite)
        rows, t_end, x_end, crossed = rows[ok], t_end[ok], x_end[ok], crossed[ok]
        self.t[rows], self.y[rows], self.g[rows] = t_end, x_end, g_new[ok]
        self.f[rows] = K[STAGES][ok]
        self.record(rows, t_end, x_end)
        self.flowing[rows[crossed]] = False
        self.settle(rows[crossed], "state at the jump")
        self.limits(rows[~crossed])

    def fail(self, rows):
        """Arcs whose step size fell below 10 ulps of t (`solve_ivp`'s failure)."""
        non_finite = self.non_finite[rows]
        self.stop(rows[non_finite], TerminationCause.NON_FINITE_STATE,
                  lambda k: f"The flow map returned a non-finite value after {self.where(k)}.")
        self.stop(rows[~non_finite], TerminationCause.SOLVER_FAILED,
                  lambda k: f"The step size fell below 10 ulps of t at {self.where(k)} "
                            "(solve_ivp: required step size is less than spacing between numbers).")

    def over_budget(self, rows):
        spent = rows[self.flowing[rows] & (self.nfev[rows] > self.max_nfev)]
        self.stop(spent, TerminationCause.WORK_LIMIT_REACHED,
                  lambda k: f"{self.nfev[k]} flow-map evaluations (the limit {self.max_nfev}) were "
                            f"spent; the arc ends at {self.where(k)} (a stiff flow?).")

    def result(self) -> BatchResult:
        rows, t, j, x = (np.concatenate(column) for column in zip(*self.log))
        order = np.argsort(rows, kind="stable")
        offsets = np.r_[0, np.cumsum(np.bincount(rows, minlength=len(self.t)))]
        return BatchResult(t[order], j[order], x[order], offsets, tuple(self.causes),
                           tuple(self.messages), self.nfev, self.low)


def simulate_batch(q, Z0, T: float, J: int = 10_000, *, rtol: float = 1e-8, atol: float = 1e-10,
                   max_nfev: int | None = None, zeno_jumps: int = 10,
                   zeno_time: float = 1e-10) -> BatchResult:
    """Solve the hybrid closed loop of ``q`` from every row of ``Z0`` (full states, see
    `initial_state`), all arcs advanced together by DOP853 with per-arc step-size control.

    Parameters
    ----------
    q : Quadruple
        Its hybrid closed loop is simulated (the paper's, or a construction's).
    Z0 : array_like, shape (N, n + r)
        Finite initial states.
    T : float
        Horizon (flow time), ≥ 0.
    J : int or math.inf, optional
        Largest jump count per arc.
    rtol, atol : float, optional
        Tolerances of each arc's error control, as `solve_ivp`'s.
    max_nfev : int, optional
        Flow-map evaluations one arc may spend (default: `closed_loop.MAX_NFEV`, as `simulate`);
        an arc that spends them ends `TerminationCause.WORK_LIMIT_REACHED` where it is.
    zeno_jumps, zeno_time : optional
        Zeno rule of `solve_hybrid`.

    Returns
    -------
    BatchResult
        Samples, causes, messages, nfev and the dense minimum of the domain constraint per arc.

    Raises
    ------
    ValueError
        If ``Z0`` is not a finite (N, n + r) array or T, J, the tolerances are out of range.
    """
    from .closed_loop import MAX_NFEV

    Z0 = np.array(Z0, dtype=float, ndmin=2)
    if Z0.ndim != 2 or Z0.shape[1] != q.n + q.r or not np.isfinite(Z0).all():
        raise ValueError(f"Z0 must be a finite array of shape (N, {q.n + q.r}) (one full state per row), "
                         f"got shape {Z0.shape}{'' if np.isfinite(Z0).all() else ' with non-finite entries'}.")
    if not (math.isfinite(T) and T >= 0):
        raise ValueError(f"T must be a finite number >= 0, got {T!r}.")
    if not (J == math.inf or (int(J) == J and J >= 0)):
        raise ValueError(f"J must be an integer >= 0 or math.inf, got {J!r}.")
    if not (rtol > 0 and atol > 0):
        raise ValueError(f"rtol and atol must be > 0, got rtol={rtol!r}, atol={atol!r}.")
    if not (int(zeno_jumps) == zeno_jumps and zeno_jumps >= 2):
        raise ValueError(f"zeno_jumps must be an integer >= 2, got {zeno_jumps!r}.")
    batch = _Batch(q, Z0, float(T), J, rtol, atol, MAX_NFEV if max_nfev is None else max_nfev,
                   int(zeno_jumps), float(zeno_time))
    batch.settle(np.arange(len(Z0)), "initial state")
    while batch.flowing.any():
        batch.advance()
    return batch.result()
